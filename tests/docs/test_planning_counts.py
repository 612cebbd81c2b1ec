"""docs/experiments.md's counts of the generalized policies' plans ("Planning, once"), worked
out again from the paper scale's configuration: the task-plans the (ordering, n) ask for, those
of the distinct task sequences (the default) and of the distinct sets (generalized_order =
"sources")."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from absprob.experiments.run.cells import needed_knowledge, orderings
from absprob.experiments.run.config import scale_config

ROOT = Path(__file__).resolve().parents[2]
DOC = " ".join((ROOT / "docs" / "experiments.md").read_text(encoding="utf-8").split())


def counts(n_orderings: int) -> tuple[int, int, int, int]:
    """(the (ordering, n) asked for, their task-plans, those of the distinct sequences, of the distinct sets)."""
    config = scale_config("paper")
    config = dataclasses.replace(config, knowledge=dataclasses.replace(config.knowledge, orderings=n_orderings))
    ns, orders = sorted(needed_knowledge(config)), orderings(config)
    sequences = {order[:n] for order in orders for n in ns}
    sets = {frozenset(s) for s in sequences}
    return len(orders) * len(ns), len(orders) * sum(ns), sum(map(len, sequences)), sum(map(len, sets))


def test_the_counts_of_the_generalized_policies_plans_are_the_configurations():
    start = DOC.index("A generalized policy is planned once per distinct sequence")
    text = DOC[start:DOC.index("Its records are keyed by the order", start)]
    asked, plans, sequences, sets = counts(4)
    assert f"{sequences} task-plans of the {plans} the {asked} (ordering, n) ask for with 4 orderings" in text
    assert f"{sets} task-plans with 4 orderings" in text
    _, plans, sequences, sets = counts(20)
    assert f"{sequences:,} of {plans:,} with 20" in text and f"{sets:,} with 20" in text
    decisions = " ".join((ROOT / "docs" / "decisions.md").read_text(encoding="utf-8").split())
    assert f"{counts(4)[3]} task-plans instead of {counts(4)[2]} with 4 orderings, {sets:,} instead of {sequences:,} with 20" \
        in decisions
