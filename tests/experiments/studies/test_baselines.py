"""The baselines document: each family's variant chosen on one half and judged on the other,
and the verdicts of "What explains the generalized policy's lead", on data whose answers are
worked out by hand; and the committed document against its data."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from absprob.experiments.studies import baselines
from absprob.experiments.stats.inference import CROSSED, hierarchical_mean, paired_difference
from absprob.experiments.studies.baselines_split import choose, split


DOCS = Path(__file__).resolve().parents[3] / "docs" / "baselines"
# per method, the value of every execution in the cells of even and of odd ordering index
HALVES = {"generalized": (0.5, 0.5), "generalized-ucb": (0.45, 0.9),
          "L25": (0.4, 0.2), "L50": (0.3, 0.45), "L25-ucb": (0.375, 0.5),
          "L25-oracle": (0.25, 0.5), "count_bonus": (0.125, 0.3), "no_transfer": (0.25, 0.125)}


def by_hand() -> dict:
    """Two targets, four orderings of two executions; each cell constant, so every held-out
    interval is its value itself. On all executions the winner would be generalized-ucb (0.675)
    and L50 (0.375); on the even orderings the choices are generalized (0.5) and L25 (0.4)."""
    values = {m: {r: {t: [[v[o % 2]] * 2 for o in range(4)] for t in ("T1", "T2")} for r in baselines.READINGS}
              for m, v in HALVES.items()}
    return {"fig10": {"map": "fv2006", "n": 20, "episodes": 200, "deltas": [0.25, 0.5], "sources": 20,
                      "targets": ["T1", "T2"], "methods": list(HALVES), "values": values}}


def test_each_family_is_chosen_on_the_even_orderings_and_judged_on_the_odd_ones():
    text, numbers = baselines.render(by_hand(), "", "cmd")
    chosen = {f: c["chosen"] for f, c in numbers["fig10"]["selection"]["families"].items()}
    assert chosen == {"generalized": "generalized", "library": "L25", "oracle": "L25-oracle",
                      "exploration": "count_bonus", "no_transfer": "no_transfer"}
    assert numbers["fig10"]["selection"]["paper"] == {"generalized": "generalized", "library": "L25"}
    families_ = numbers["fig10"]["selection"]["families"]
    assert families_["library"]["choosing_means"] == pytest.approx({"L25": 0.4, "L50": 0.3, "L25-ucb": 0.375})
    # held out: L25 scores 0.2 on the odd orderings, not the 0.4 that chose it
    assert families_["library"]["judged"]["final"]["estimate"] == pytest.approx(0.2)
    held = {f: (c["difference"]["final"]["estimate"], c["difference"]["final"]["low"], c["difference"]["final"]["high"])
            for f, c in families_.items() if f != "generalized"}
    assert held == {"library": pytest.approx((0.3, 0.3, 0.3)), "oracle": pytest.approx((0.0, 0.0, 0.0), abs=1e-15),
                    "exploration": pytest.approx((0.2, 0.2, 0.2)), "no_transfer": pytest.approx((0.375,) * 3)}
    found = numbers["fig10"]["explanation"]
    assert found["lead"]["estimate"] == pytest.approx(0.3) and found["significant"]
    rules = {f: (v["rule"], v["verdict"]) for f, v in found["families"].items()}
    assert rules == {"library": (3, "does not explain it"),  # the chosen library is the paper's best itself
                     "oracle": (1, "closes the lead"),  # 0.5 held out, as the generalized policy
                     "exploration": (2, "narrows the lead"),  # 0.3 against L25's 0.2, and below 0.5
                     "no_transfer": (3, "does not explain it")}
    assert found["families"]["exploration"]["gain"]["estimate"] == pytest.approx(0.1)
    assert "**closes the lead** (rule 1: generalized minus L25-oracle has an interval reaching 0 or below)" in text
    assert ("- conclusion for Fig. 10: the lead of generalized over L25, held out, is +0.3000 [+0.3000, +0.3000], "
            "above 0.") in text
    assert "minus count_bonus (exploration without transfer) +0.2000 [+0.2000, +0.2000], above 0" in text
    assert "The choice probabilities are not recorded" in text and "**Fig. 10**: not recorded" in text


def test_a_new_selector_suffix_joins_its_family_in_the_document(monkeypatch):
    """A suffix the library does not ship yet (-softmax: a tuned schedule) is one more variant of
    its base's family; being no paper variant, it is never the paper's best library."""
    from absprob.experiments import methods

    monkeypatch.setattr(methods, "SUFFIX_SELECTORS", (*methods.SUFFIX_SELECTORS, "softmax"))
    data = by_hand()
    exp = data["fig10"]
    exp["methods"] = [m if m != "L25-ucb" else "L50-softmax" for m in exp["methods"]]
    exp["values"]["L50-softmax"] = exp["values"].pop("L25-ucb")
    exp["values"]["L50-softmax"]["final"] = {t: [[v] * 2 for v in (0.45, 0.1, 0.45, 0.1)] for t in ("T1", "T2")}
    _, numbers = baselines.render(data, "", "cmd")
    library = numbers["fig10"]["selection"]["families"]["library"]
    assert library["variants"] == ["L25", "L50", "L50-softmax"] and library["chosen"] == "L50-softmax"
    assert numbers["fig10"]["selection"]["paper"]["library"] == "L25"
    assert numbers["fig10"]["explanation"]["families"]["library"]["residual"]["estimate"] == pytest.approx(0.4)


def test_without_a_lead_no_family_is_judged():
    data = by_hand()
    data["fig10"]["values"]["L25"] = data["fig10"]["values"]["generalized"]
    text, numbers = baselines.render(data, "", "cmd")
    found = numbers["fig10"]["explanation"]
    assert not found["significant"] and {v["rule"] for v in found["families"].values()} == {0}
    assert "**no lead to explain** (rule 0: the lead's interval reaches 0 or below" in text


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
def test_the_committed_document_is_what_render_gives_from_its_data():
    """BASELINES.md and numbers.json are render()'s output from data.json, config.toml and
    command.txt; a few numbers recomputed from the data apart from render."""
    data = baselines.load_data(DOCS / "data.json")
    command = (DOCS / "command.txt").read_text(encoding="utf-8").strip()
    tuned = json.loads((DOCS / "tuning.json").read_text(encoding="utf-8"))
    text, numbers = baselines.render(data, (DOCS / "config.toml").read_text(encoding="utf-8"), command, None, tuned)
    assert text == (DOCS / "BASELINES.md").read_text(encoding="utf-8")
    assert json.dumps(numbers, indent=1) + "\n" == (DOCS / "numbers.json").read_text(encoding="utf-8")
    exp = data["fig10"]
    for method in ("generalized", "L25", "no_transfer"):  # every execution, as the description tables
        e = hierarchical_mean(baselines.nested(exp, method, "final"), baselines.RESAMPLING)
        assert f"| {method} | " in text and f"{e.estimate:.3f} [{e.low:.3f}, {e.high:.3f}]" in text
    found = numbers["fig10"]["explanation"]
    halves = split(exp, "final")
    choosing = {m: h[0] for m, h in halves.items()}
    assert choose(choosing, ["L0", "L25", "L50", "L100"])[0] == found["paper_library"]
    held = paired_difference(halves["generalized"][1], halves[found["paper_library"]][1], baselines.RESAMPLING,
                             paired_orderings=True)
    assert [found["lead"][k] for k in ("estimate", "low", "high", "p", "df")] == pytest.approx(
        [held.estimate, held.low, held.high, held.p, held.df], abs=1e-12)
    assert f"{held.estimate:+.4f} [{held.low:+.4f}, {held.high:+.4f}] (t, {held.df:.1f} df)" in text
    assert "crossed-bootstrap t interval" in text and "each of 2000 resamples" in text
    assert "hierarchical" not in text and "percentile" not in text


@pytest.mark.skipif(not (DOCS / "numbers.json").is_file(), reason="docs/baselines has no data yet")
def test_the_readme_says_what_the_baselines_find():
    """The README's paragraph on the baselines: its numbers and verdicts are those of numbers.json
    and tuning.json."""
    numbers = json.loads((DOCS / "numbers.json").read_text(encoding="utf-8"))
    tuned = {t["name"]: t["chosen"] for t in json.loads((DOCS / "tuning.json").read_text(encoding="utf-8"))["tunings"]}
    readme = " ".join((DOCS.parents[1] / "README.md").read_text(encoding="utf-8").split())
    found = {k: numbers[k]["explanation"] for k in ("fig10", "fig12")}

    def quoted(e):
        return f"{e['estimate']:+.4f} [{e['low']:+.4f}, {e['high']:+.4f}]"
    assert {f["paper_library"] for f in found.values()} == {"L0"} and "the paper's best library (L0)" in readme
    assert (f"by {quoted(found['fig10']['lead'])} on fv2006 and {quoted(found['fig12']['lead'])} on the new map"
            in readme)
    assert all(f["significant"] for f in found.values())
    library = {k: f["families"]["library"] for k, f in found.items()}
    assert {f["generalized"] for f in found.values()} == {"generalized-ucb"}
    assert {v["chosen"] for v in library.values()} == {"L50-ucb"}
    assert {v["verdict"] for v in library.values()} == {"closes the lead"} and "both sides closes it" in readme
    assert (f"(L50-ucb) is {quoted(library['fig10']['residual'])} on fv2006 and {quoted(library['fig12']['residual'])} "
            "on the new map" in readme)
    assert {f["families"]["oracle"]["verdict"] for f in found.values()} == {"narrows the lead"}
    assert "The oracle library narrows the lead on both maps" in readme
    assert {f["families"]["exploration"]["verdict"] for f in found.values()} == {"does not explain it"}
    assert "Exploration without transfer explains it on neither" in readme
    assert (tuned["count_bonus"], tuned["optimistic"]) == (0.0, 0.0) and "(β = 0, Q0 = 0)" in readme
