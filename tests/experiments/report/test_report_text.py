"""The words of a generated report: how a verdict is decided, BH defined, links into docs/
instead of the specification, and "not tested at this scale" where the design cannot test."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from absprob.experiments.report.document import write_report
from absprob.experiments.run.runner import reproduce
from absprob.experiments.claims.record import read_claims
from absprob.experiments.claims.verdicts import NOT_TESTED, VERDICTS, doc_link

from ..conftest import tiny_config

CHECKOUT_DOCS = Path(__file__).resolve().parents[3] / "docs"


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    run = reproduce(tiny_config(), out, jobs=1, progress=False)
    return out, write_report(run, out).read_text(encoding="utf-8")


def test_the_report_states_the_verdict_rules_and_defines_bh(report):
    _, text = report
    rules = text[text.index("## How a verdict is decided"):]
    assert text.index("## Claims of the paper") < text.index("## How a verdict is decided") < text.index("## Fig. 10")
    flat = " ".join(rules.split())  # the words, whatever the line breaks
    for words in ("**BH**, the Benjamini-Hochberg false-discovery-rate adjustment",
                  "it *holds* when the paired difference A − B is above 0 and significant",
                  "it holds only when every pair holds; it does not hold as soon as one pair does not hold; it is "
                  "identical in the data when every pair that does not hold is; otherwise it is unclear. So one pair "
                  "without a significant difference makes the claim unclear",
                  "α = 0.05 unless the claim names another level",
                  "**crossed bootstrap** (100 resamples, seed 2014)",  # the run's declared numbers
                  "the same draw for both methods when both are built from the orderings",
                  "at the Satterthwaite degrees of freedom of the crossed random-effects variance",
                  "a difference below 0 with BH p < α also does not hold",
                  "its next highest n is tested against the first n the same way",
                  "±0.01 on the discounted gain and ±0.02 on the success rate",
                  "**split-half rule**", "**identical by construction**",
                  f"**{NOT_TESTED}**: the configuration lacks what the claim needs"):
        assert words in flat, words
    assert "SPEC" not in text


def test_docs_are_linked_from_inside_the_checkout_and_named_from_elsewhere(report):
    out, text = report  # a temporary folder, outside the checkout
    assert "(`docs/experiments.md` of the absprob repository lists them)" in text
    assert "in `docs/decisions.md` of the absprob repository." in text
    # the checkout these tests belong to: the package may be installed elsewhere, without docs/
    DOCS = CHECKOUT_DOCS
    assert doc_link("experiments.md", DOCS / "reproduction", docs=Path("/nowhere/docs")).startswith("`docs/experiments.md`")
    for folder, target in ((DOCS / "reproduction", "../experiments.md"), (DOCS.parent / "reproduction", "../docs/experiments.md")):
        assert doc_link("experiments.md", folder, DOCS) == f"[docs/experiments.md]({target})"
        assert (folder / target).resolve() == DOCS / "experiments.md"
    assert doc_link("decisions.md#the-faces", DOCS / "reproduction", DOCS) == "[docs/decisions.md#the-faces](../decisions.md#the-faces)"


def test_claims_the_design_cannot_test_say_so(report):
    out, text = report
    # the tiny configuration's Fig. 12 has no L50 nor L100, and its libraries are built on 3 sources
    assert ("| Fig. 12: L25 slightly better than L50 and L100 | not measured: needs L25, L50 and L100 | "
            f"**{NOT_TESTED}** | not measured: needs L25, L50 and L100 | **{NOT_TESTED}** |") in text
    assert re.search(rf"\| library sizes after 3 tasks are 1, 5, 11, 20 \| .* \| \*\*{NOT_TESTED}\*\* \|", text)
    raw = json.loads((out / "summary.json").read_text())
    claims = read_claims(raw)
    assert {c.verdict for c in claims} <= set(VERDICTS)
    untested = {c.text: c for c in claims if c.verdict == NOT_TESTED}
    assert untested["Fig. 12: L25 slightly better than L50 and L100"].figure == "Fig. 12"
    row = next(c for c in raw["claims"] if c["text"] == "Fig. 12: L25 slightly better than L50 and L100")
    assert row["value"] is None  # no deciding number
    assert all(c.verdict != "unclear" or not c.measured.startswith("not measured") for c in claims)


def test_the_report_has_both_readings_the_tost_margins_and_the_rliable_figures(report):
    out, text = report
    assert ("| claim | discounted gain: deciding difference | verdict (gain) | success rate: deciding difference | "
            "verdict (success) |") in text
    tost = text[text.index("## Equivalence tests (TOST)"):text.index("## How a verdict is decided")]
    assert "| Fig. 10: L25, L50, L100 cannot be told apart after episode 10 | discounted gain | ±0.01 |" in tost
    assert "| success rate | ±0.02 |" in tost and "L25 - L50, episodes 11-40: TOST p" in tost
    for kind in ("iqm", "profile", "improvement"):
        assert f"![fig10_{kind}](figures/fig10_{kind}.png)" in text and (out / "figures" / f"fig10_{kind}.png").is_file()
    assert "| method | IQM | interval | P(generalized > method) |" in text
    claims = read_claims(json.loads((out / "summary.json").read_text()))
    by_reading = {(c.text, c.reading) for c in claims}
    assert all((text_, reading) in by_reading for text_, _ in by_reading for reading in ("discounted gain", "success rate"))
    row = next(c for c in claims if c.text == "Fig. 10: every transfer method beats no transfer on average (c_40)")
    assert row.low <= row.estimate <= row.high and row.targets == 2 and "crossed bootstrap over 2 targets" in row.rule


def test_the_rliable_measures_can_be_left_out(tmp_path):
    run = reproduce(tiny_config(experiments=("10",)), tmp_path, jobs=1, progress=False)
    text = write_report(run, tmp_path, rliable=False).read_text(encoding="utf-8")
    assert "rliable measures" not in text and "## Claims of the paper" in text
    assert "fig10_rliable" not in json.loads((tmp_path / "summary.json").read_text())
