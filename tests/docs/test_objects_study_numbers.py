"""docs/objects/OBJECTS.md against the data benchmarks/objects_study.py wrote
(docs/objects/study.json): the page is the script's rendering of the data and the reading, each
family's summary is its layouts summarised again, the seeds keep to the declared rule (0-99,
targets apart from sources), and every number of "What it shows" is the data's
(tests/docs/prose.py)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from .prose import problems

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "docs" / "objects"
DOC = (FOLDER / "OBJECTS.md").read_text(encoding="utf-8")
READING = (FOLDER / "study-reading.md").read_text(encoding="utf-8")
DATA = json.loads((FOLDER / "study.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def study():
    pytest.importorskip("minigrid")
    spec = importlib.util.spec_from_file_location("objects_study", ROOT / "benchmarks" / "objects_study.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_the_page_is_the_scripts_rendering_of_the_data(study):
    assert not DATA["quick"]
    assert study.tables(DATA) in DOC
    assert study.refused_table(DATA) in DOC
    assert study.render(DATA, READING) == DOC


def test_each_familys_summary_is_its_layouts_summarised(study):
    for family, rows in DATA["per_layout"].items():
        assert json.loads(json.dumps(study.summarise(rows))) == DATA["families"][family], family


def test_the_run_is_the_one_declared(study):
    s = DATA["settings"]
    assert s["targets"] == study.TARGETS and s["episodes"] == study.EPISODES and s["executions"] == study.EXECUTIONS
    assert s["sources"] == [[e, list(seeds)] for e, seeds in study.SOURCES]
    assert s["counted_only"] == study.COUNTED_ONLY
    for family, rows in DATA["per_layout"].items():
        assert [r["seed"] for r in rows] == study.TARGET_SEEDS[:study.TARGETS[family]] == s["target_seeds"][family]
        for r in rows:
            for method in study.LEARNERS:
                assert all(len(r["learning"][method][k]) == study.EXECUTIONS for k in ("c_10", "c_K", "success"))
    refused = {r["family"]: r for r in DATA["refused"]}
    assert list(refused) == list(study.COUNTED_ONLY)
    assert all(r["seed"] == study.TARGET_SEEDS[0] and r["reason"] == study.COUNTED_ONLY[f] for f, r in refused.items())
    locked, blocked = refused["MiniGrid-LockedRoom-v0"], refused["MiniGrid-BlockedUnlockPickup-v0"]
    assert locked["more_than"] and locked["ground_states"] == study.MAX_STATES
    assert not blocked["more_than"] and f"{blocked['ground_states']:,}" in study.BUDGET_RULE


def test_no_seed_from_100_on_and_targets_apart_from_sources():
    sources = {int(name.rsplit(":", 1)[1]) for name in DATA["knowledge"]["sources"]}
    targets = {r["seed"] for rows in DATA["per_layout"].values() for r in rows} | {r["seed"] for r in DATA["refused"]}
    assert max(sources | targets) < 100 and min(sources | targets) >= 0
    assert not sources & targets
    assert DATA["settings"]["target_seed_rule"] in DOC


def test_the_reading_quotes_the_data():
    quotes: list[tuple[str, list[float]]] = []  # filled in with the reading
    assert problems(READING, quotes) == []
