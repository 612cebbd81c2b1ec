"""The causal sentences of why.md and the README claim only what the committed factorial study
shows: the switches they name as sufficient for a flip are exactly the factorial design's
(docs/sensitivity/factorial/sensitivity.json: changing that switch alone changes the verdict),
and "none is necessary" is said only where no switch is."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from absprob.experiments.studies.factorial_study import design_runs, flip_sets, switch_list

ROOT = Path(__file__).resolve().parents[3]
AVERAGE = "Fig. 10: every transfer method beats no transfer on average (c_2000)"
WEAKEST = "Fig. 10: L0 is the weakest transfer method (c_2000)"


def _text(path: Path) -> str:
    return " ".join(path.read_text(encoding="utf-8").split())


@pytest.fixture(scope="module")
def flips():
    data = json.loads((ROOT / "docs" / "sensitivity" / "factorial" / "sensitivity.json").read_text(encoding="utf-8"))
    levels = data["factorial"]["levels"]
    runs = design_runs(data["runs"], levels)
    return {claim: flip_sets(runs, levels, claim) for claim in (AVERAGE, WEAKEST)}


def _sufficient(flips, claim) -> str:
    found = flips[claim]
    assert found["baseline"] == "does not hold" and found["sufficient"] and found["necessary"] == []
    order = ("learning.ties=first", "learning.q_init=1.0", "learning.delta_tau=0.05", "learning.reuse_score=undiscounted")
    return switch_list(sorted(found["sufficient"], key=order.index))


def test_why_names_exactly_the_sufficient_switches(flips):
    text = _text(ROOT / "docs" / "reproduction" / "why.md")
    assert (f"The first claim changes its verdict at 13 of the 15 other combinations: {_sufficient(flips, AVERAGE)} "
            "are each sufficient, and none is necessary.") in text
    assert f"The second changes at 13 too: {_sufficient(flips, WEAKEST)} are each sufficient, and none is necessary." in text
    assert "single choice explains" not in text and "That is why" not in text and "the cause of" not in text


def test_readme_names_exactly_the_sufficient_switches(flips):
    text = _text(ROOT / "README.md")
    assert (f"{_sufficient(flips, AVERAGE)} are each sufficient to make the first hold, and "
            f"{_sufficient(flips, WEAKEST)} the second; none is necessary" in text)
    assert "finds the cause" not in text
