"""The baselines' choice of each family's best variant without a winner's pick.

**Families.** A method's family is read from its kind (:func:`~absprob.experiments.methods.parse_method`),
never from how its name is spelt: every variant of a kind is one family whatever its suffix
(the generalized policy with any selector; every library L<100δ>, any δ and any selector), the
oracle library its own, ``count_bonus`` and ``optimistic`` together (exploration without
transfer), ``no_transfer`` alone, and a kind not named here (LG, a user's) a family of its own.

**Halves.** The orderings choose and judge apart: the cells of even ordering index (0, 2, ...)
form the choosing half, those of odd index the judging half. A method that reuses no knowledge
has no orderings, but its cells carry the runner's ordering index all the same (it only spreads
the executions into blocks): its choosing half is the executions of its even-index cells, its
judging half those of its odd-index cells, each one sample per target. Each family's chosen
variant is the one with the highest mean on the choosing half (the mean over targets of the
per-target mean, orderings weighing the same; a tie goes to the first in the configuration's
order); it is judged on the judging half only, so the choice never sees the executions that
measure it.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

import numpy as np

from ...errors import ResultsError
from ..methods import COUNT_BONUS, GENERALIZED, NO_TRANSFER, OPTIMISTIC, ORACLE, parse_method
from ..stats.inference import Nested

EXPLORATION = "exploration"
FAMILY_OF_KIND = {GENERALIZED: GENERALIZED, "library": "library", ORACLE: ORACLE, COUNT_BONUS: EXPLORATION,
                  OPTIMISTIC: EXPLORATION, NO_TRANSFER: NO_TRANSFER}
"""Kind of method -> family; a kind not here is a family of its own, named by the kind."""
FAMILY_TITLES = {GENERALIZED: "the generalized policy", "library": "the libraries",
                 ORACLE: "the oracle library", EXPLORATION: "exploration without transfer",
                 NO_TRANSFER: "no transfer"}
"""The families' names in the document (a family not here goes by its key)."""


def family_title(family: str) -> str:
    return FAMILY_TITLES.get(family, family)


def families(methods: Sequence[str], deltas: Sequence[float], sources: int) -> dict[str, list[str]]:
    """family -> its methods, both in the order of ``methods`` (the first method's family first)."""
    out: dict[str, list[str]] = {}
    for name in methods:
        kind = parse_method(name, deltas, sources).kind
        out.setdefault(FAMILY_OF_KIND.get(kind, kind), []).append(name)
    return out


def halves(orderings: Mapping[str, Sequence[Sequence[float]]], knowledge: bool,
           method: str = "") -> tuple[Nested, Nested]:
    """(choosing, judging) of one method's values, target -> the runner's per-ordering lists:
    the even ordering indices and the odd ones (module docstring); without ``knowledge`` each
    half is one array per target."""
    choose: dict[str, list[np.ndarray]] = {}
    judge: dict[str, list[np.ndarray]] = {}
    for target, lists in orderings.items():
        for half, parity in ((choose, 0), (judge, 1)):
            parts = [np.asarray(v, dtype=np.float64) for i, v in enumerate(lists) if i % 2 == parity and len(v)]
            if not parts:
                raise ResultsError(f"{method or 'a method'} on {target}: no executions in the cells of "
                                   f"{'even' if parity == 0 else 'odd'} ordering index (the split needs at least "
                                   "2 orderings with executions)")
            half[target] = parts if knowledge else [np.concatenate(parts)]
    return choose, judge


def mean(values: Nested) -> float:
    """The mean over targets of the per-target mean over orderings (each weighing the same) of
    the executions' mean: the point estimate of ``inference.hierarchical_mean``."""
    return float(np.mean([np.mean([np.mean(a) for a in values[t]]) for t in sorted(values)]))


def choose(choosing: Mapping[str, Nested], candidates: Sequence[str]) -> tuple[str, dict[str, float]]:
    """The candidate of the highest mean on its choosing half (the first of equals), and every
    candidate's mean there."""
    means = {m: mean(choosing[m]) for m in candidates}
    return max(candidates, key=lambda m: means[m]), means  # max keeps the first of equals


def split(exp: dict[str, Any], reading: str) -> dict[str, tuple[Nested, Nested]]:
    """method -> (choosing, judging) halves of one reading of a baselines data set."""
    out = {}
    for m in exp["methods"]:
        knowledge = parse_method(m, exp["deltas"], exp["sources"]).uses_knowledge
        out[m] = halves(exp["values"][m][reading], knowledge, m)
    return out
