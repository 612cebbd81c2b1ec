"""docs/experiments.md's account of docs/sensitivity and docs/population computed again under LG's rule is what the
comparison files give (benchmarks/compare_studies.py), and those files describe the committed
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


def test_the_populations_account_is_its_comparison_file():
    data = json.loads((ROOT / "docs" / "runtime" / "population-regeneration-2026-12-25.json").read_text(encoding="utf-8"))
    committed = ROOT / "docs" / "population" / "population.json"
    assert hashlib.sha256(committed.read_bytes()).hexdigest() == data["sha256"]
    assert data["population_same"]
    before, after, (moved,) = data["before"], data["after"], data["moved"]
    assert set(moved["differ"]) <= {"means", "gaps"}  # of LG alone: checked below against the prose's words
    words = {1: "one", 2: "two", 3: "three"}
    for phrase in (f"{after['seconds']:.0f} s ({after['seconds'] / 60:.0f} minutes) for the 30 buildings",
                   f"load average {after['load'][0]:.1f} at the start and {after['load'][1]:.1f} at the end",
                   f"full-plan tests, {before['seconds']:.0f} s at load {before['load'][0]:.1f}-{before['load'][1]:.1f}",
                   f"except LG's on one map, building {moved['map']} (its LG c_2000 {moved['lg_c_2000_before']:.4f} "
                   f"then, {moved['lg_c_2000_after']:.4f} now)",
                   f"planning took {after['planning_seconds']:.0f} s against {before['planning_seconds']:.0f} s",
                   f"of the population's {data['maps']} maps {words[len(data['moved'])]} moved, in LG's numbers only"):
        assert phrase in DOC, phrase


def test_only_lgs_numbers_moved_on_the_population_map_that_moved():
    data = json.loads((ROOT / "docs" / "runtime" / "population-regeneration-2026-12-25.json").read_text(encoding="utf-8"))
    study = json.loads((ROOT / "docs" / "population" / "population.json").read_text(encoding="utf-8"))
    (moved,) = data["moved"]
    entry = next(b for b in study["buildings"] if b["label"] == moved["map"])
    assert entry["means"]["c_2000"]["LG"] == moved["lg_c_2000_after"]
    assert moved["leaves"] and all(".LG" in leaf for leaf in moved["leaves"]), moved["leaves"]
