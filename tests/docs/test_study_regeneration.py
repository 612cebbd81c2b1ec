"""docs/experiments.md's account of docs/sensitivity computed again under LG's rule is what the
comparison file gives (benchmarks/compare_studies.py), and that file describes the committed
summaries (their sha256)."""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
COMPARISON = ROOT / "docs" / "runtime" / "sensitivity-regeneration-2026-12-25.json"
DOC = re.sub(r"\s+", " ", (ROOT / "docs" / "experiments.md").read_text(encoding="utf-8"))


def _comparison() -> dict:
    return json.loads(COMPARISON.read_text(encoding="utf-8"))


def test_the_comparison_is_of_the_committed_summaries():
    runs = _comparison()["runs"]
    committed = sorted(p.parent.name for p in (ROOT / "docs" / "sensitivity" / "runs").glob("*/summary.json"))
    assert sorted(r["run"] for r in runs) == committed
    for r in runs:
        path = ROOT / "docs" / "sensitivity" / "runs" / r["run"] / "summary.json"
        assert hashlib.sha256(path.read_bytes()).hexdigest() == r["sha256"], r["run"]
    study = json.loads((ROOT / "docs" / "sensitivity" / "sensitivity.json").read_text(encoding="utf-8"))
    assert study["seconds"] == _comparison()["after_seconds"]


def test_the_prose_names_the_runs_that_moved_and_only_in_lgs_numbers():
    data = _comparison()
    runs = data["runs"]
    differ = [r for r in runs if not r["same"]]
    # every difference is LG's: its figures' entries, the choice data (which holds LG's), its claims
    for r in differ:
        assert all(d.endswith(".LG") or d.endswith("_choice.methods") for d in r["differ"]), r
        assert all("LG" in c for c in r["claims_differ"]), r
    variants = [r["run"] for r in differ if not r["run"].startswith("placement-cells-")]
    placements = sorted(int(r["run"].rsplit("-", 1)[1]) for r in differ if r["run"].startswith("placement-cells-"))
    listed = (" and ".join(f"`{v}`" for v in variants) + " and placements " + ", ".join(map(str, placements[:-1]))
              + f" and {placements[-1]}")
    assert f"{len(runs) - len(differ)} of the {len(runs)} runs have every number bit for bit; the {len(differ)} others" \
           f" (the variants {listed})" in DOC
    moved = [(r["run"], m) for r in runs for m in r["verdicts_moved"]]
    assert len(moved) == 1
    run, m = moved[0]
    claim = m["claim"].split(": ", 1)[1]
    assert f"one verdict moved: placement {run.rsplit('-', 1)[1]}'s extra claim \"{claim}\" on the {m['reading']}, " \
           f"from {m['before']} to {m['after']}" in DOC


def test_the_run_times_in_the_prose_are_the_files():
    data = _comparison()
    p = data["placement_seconds"]
    for phrase in (f"{data['after_seconds']:,.1f} s on 2 cores shared with other work",
                   f"took {p['median']:.0f} s at the median, {p['min']:.0f}-{p['max']:.0f} s",
                   f"under the full-plan tests, took {data['before_seconds']:,.1f} s"):
        assert phrase in DOC, phrase
