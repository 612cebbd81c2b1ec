"""The causal sentences of why.md and the README claim only what the committed one-at-a-time
study shows: the switches they name as sufficient are exactly the variants of
docs/sensitivity/sensitivity.json that flip the claim to "holds"."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from absprob.experiments.factorial_study import claim_rows, sufficient_switches, switch_list

ROOT = Path(__file__).resolve().parents[2]
AVERAGE = "Fig. 10: every transfer method beats no transfer on average (c_2000)"
WEAKEST = "Fig. 10: L0 is the weakest transfer method"


def _text(path: Path) -> str:
    return " ".join(path.read_text(encoding="utf-8").split())


@pytest.fixture(scope="module")
def done():
    return json.loads((ROOT / "docs" / "sensitivity" / "sensitivity.json").read_text(encoding="utf-8"))["runs"]


def _flips_to_holds(done, claim):
    switches = sufficient_switches(done, claim)
    runs = {r["name"]: r for r in done}
    assert switches and all(claim_rows(runs[s])[claim][1] == "holds" for s in switches)
    assert claim_rows(done[0])[claim][1] == "does not hold"
    return switches


def test_why_names_exactly_the_sufficient_switches(done):
    text = _text(ROOT / "docs" / "reproduction" / "why.md")
    average, weakest = _flips_to_holds(done, AVERAGE), _flips_to_holds(done, WEAKEST)
    assert (f'"Every transfer method beats no transfer on average" holds under each of {switch_list(average)}; '
            f'"L0 is the weakest transfer method" holds under each of {switch_list(weakest)}.') in text
    assert "single choice explains" not in text and "That is why" not in text
    # "sufficient to make both hold, and so is optimistic Q": both switches flip both claims
    assert {"learning.ties=first", "learning.q_init=1.0"} <= set(average) & set(weakest)


def test_readme_names_exactly_the_sufficient_switches(done):
    text = _text(ROOT / "README.md")
    average, weakest = _flips_to_holds(done, AVERAGE), _flips_to_holds(done, WEAKEST)
    assert (f"{switch_list(average)} each make the first hold, {switch_list(weakest)} each make the second hold."
            in text)
    assert "finds the cause" not in text
