"""The baselines document: verdicts of "What explains the generalized policy's lead" on data
whose answers are known and the committed document against its data."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from absprob.experiments.studies import baselines
from absprob.experiments.stats.inference import CROSSED, hierarchical_mean


DOCS = Path(__file__).resolve().parents[3] / "docs" / "baselines"
FINAL = {"generalized": 0.5, "L25": 0.3, "L50": 0.2, "L25-ucb": 0.5, "L25-oracle": 0.4, "count_bonus": 0.2,
         "no_transfer": 0.25}


def synthetic() -> dict:
    """Two targets, two orderings of three executions; every reading constant per method, so
    every interval is the value itself and every verdict is known."""
    values = {m: {r: {t: [[v] * 3, [v] * 3] for t in ("T1", "T2")} for r in baselines.READINGS}
              for m, v in FINAL.items()}
    return {"fig10": {"map": "fv2006", "n": 20, "episodes": 2000, "deltas": [0.25, 0.5], "sources": 20,
                      "targets": ["T1", "T2"], "methods": list(FINAL), "values": values}}


def test_each_explanation_gets_the_verdict_its_numbers_call_for():
    text, numbers = baselines.render(synthetic(), "", "cmd")
    found = numbers["fig10"]["explanation"]
    assert found["best_library"] == "L25" and found["lead"]["estimate"] == pytest.approx(0.2)
    explained = found["explanations"]
    # L25-ucb equals the generalized policy: residual 0, its interval reaches 0
    assert explained["a better selector (UCB1, Thompson)"]["verdict"] == "closes the lead"
    # the oracle: 0.1 behind the generalized policy, 0.1 above L25: half the lead
    oracle = explained["the oracle library"]
    assert oracle["verdict"] == "narrows the lead" and oracle["share"] == pytest.approx(0.5)
    # the best exploration baseline (no_transfer 0.25) is below L25
    assert explained["exploration without transfer"] == {**explained["exploration without transfer"],
                                                         "best": "no_transfer", "verdict": "does not explain it"}
    assert "**closes the lead**" in text and "| L25-oracle | 0.400 [0.400, 0.400]" in text


def test_a_method_without_knowledge_has_no_orderings_and_only_knowledge_pairs_them():
    """The intervals are crossed: orderings shared by both sides of a comparison only when both
    reuse knowledge; no transfer's ordering index only cuts its executions into blocks."""
    assert baselines.RESAMPLING.design == CROSSED
    shift = {"T1": 0.1, "T2": 0.3}
    ordering = [0.0, 0.05]  # each ordering's libraries serve every target: the same shift on both
    values = {"generalized": {t: [[shift[t] + o + 0.2] * 3 for o in ordering] for t in shift},
              "L25": {t: [[shift[t] + o] * 3 for o in ordering] for t in shift},
              "no_transfer": {t: [[shift[t]] * 3, [shift[t] + 0.1] * 3] for t in shift}}
    exp = {"deltas": [0.25], "sources": 20, "values": {m: {"final": v} for m, v in values.items()}}
    assert [len(a) for a in baselines.nested(exp, "generalized", "final")["T1"]] == [3, 3]
    merged = baselines.nested(exp, "no_transfer", "final")
    assert [a.tolist() for a in merged["T2"]] == [[0.3] * 3 + [0.4] * 3]  # one sample of the 6 executions
    # the same orderings on both sides: the difference is 0.2 in every cell, so no spread at all
    paired = baselines.difference(exp, "generalized", "L25")
    assert (paired.estimate, paired.low, paired.high, paired.se) == pytest.approx((0.2, 0.2, 0.2, 0.0), abs=1e-12)
    assert "the same draw for both sides" in paired.rule and "t(" in paired.rule
    # against no transfer the orderings are drawn for the generalized policy alone: they spread it
    apart = baselines.difference(exp, "generalized", "no_transfer")
    assert apart.estimate == pytest.approx(0.2 + 0.025 - 0.05) and apart.se > 0 and apart.low < apart.estimate
    assert "the same draw" not in apart.rule


@pytest.mark.skipif(not (DOCS / "data.json").is_file(), reason="docs/baselines has no data yet")
def test_the_committed_document_holds_the_numbers_of_its_data():
    data = baselines.load_data(DOCS / "data.json")
    numbers = json.loads((DOCS / "numbers.json").read_text(encoding="utf-8"))
    text = (DOCS / "BASELINES.md").read_text(encoding="utf-8")
    exp = data["fig10"]
    for method in ("generalized", "L25", "no_transfer"):  # recomputed from the data, as rendered
        e = hierarchical_mean(baselines.nested(exp, method, "final"), baselines.RESAMPLING)
        assert numbers["fig10"]["methods"][method]["final"]["estimate"] == pytest.approx(e.estimate, abs=1e-12)
        assert numbers["fig10"]["methods"][method]["final"]["low"] == pytest.approx(e.low, abs=1e-12)
        assert f"| {method} | " in text and f"{e.estimate:.3f} [{e.low:.3f}, {e.high:.3f}]" in text
    lead = numbers["fig10"]["explanation"]["lead"]
    again = baselines.difference(exp, "generalized", numbers["fig10"]["explanation"]["best_library"])
    assert [lead[k] for k in ("estimate", "low", "high", "p", "df")] == pytest.approx(
        [again.estimate, again.low, again.high, again.p, again.df], abs=1e-12)
    assert f"{lead['estimate']:+.4f} [{lead['low']:+.4f}, {lead['high']:+.4f}] (t, {lead['df']:.1f} df)" in text
    for found in (numbers[k]["explanation"] for k in numbers):
        for entry in found["explanations"].values():
            assert f"**{entry['verdict']}**" in text
    assert "crossed-bootstrap t interval" in text and "each of 2000 resamples" in text
    assert "hierarchical" not in text and "percentile" not in text


@pytest.mark.skipif(not (DOCS / "numbers.json").is_file(), reason="docs/baselines has no data yet")
def test_the_readme_says_what_the_baselines_find():
    """The README's paragraph on the baselines: its verdicts are those of numbers.json."""
    numbers = json.loads((DOCS / "numbers.json").read_text(encoding="utf-8"))
    readme = " ".join((DOCS.parents[1] / "README.md").read_text(encoding="utf-8").split())
    found = {k: numbers[k]["explanation"] for k in ("fig10", "fig12")}
    verdict = {(k, name): v["verdict"] for k, f in found.items() for name, v in f["explanations"].items()}
    assert {verdict[(k, baselines.SELECTOR)] for k in found} == {"closes the lead"}
    assert all(f["best_selectors"]["difference"]["low"] > 0 for f in found.values())
    assert "closes the lead over the paper's libraries, but with the best selector on both sides the generalized " \
           "policy still leads, on both maps" in readme
    oracle = (verdict[("fig10", "the oracle library")], verdict[("fig12", "the oracle library")])
    assert oracle == ("narrows the lead", "does not explain it")
    assert found["fig12"]["explanations"]["the oracle library"]["gain"]["low"] <= 0
    assert "The oracle library narrows the lead on fv2006 and does not explain it on the new map (its gain over " \
           "the best paper library is not significant there)" in readme
    assert {verdict[(k, "exploration without transfer")] for k in found} == {"does not explain it"}
    assert "exploration without transfer explains it on neither" in readme
