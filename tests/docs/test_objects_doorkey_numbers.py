"""docs/objects/README.md against the data benchmarks/objects_doorkey.py wrote
(docs/objects/doorkey-8x8.json): the table is the episodes', its intervals are Wilson's worked out
by hand, the navigation row is docs/minigrid/start-success.json's, and every number of the prose
is a listed phrase checked against the data (tests/docs/prose.py)."""

from __future__ import annotations

import importlib.util
import json
import math
import sys
from pathlib import Path

import pytest

from .prose import CONST, problems

ROOT = Path(__file__).resolve().parents[2]
DATA = json.loads((ROOT / "docs" / "objects" / "doorkey-8x8.json").read_text(encoding="utf-8"))
DOC = (ROOT / "docs" / "objects" / "README.md").read_text(encoding="utf-8")
START = json.loads((ROOT / "docs" / "minigrid" / "start-success.json").read_text(encoding="utf-8"))
ROWS = {r["method"]: r for r in DATA["table"]}


def _wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    p = k / n
    centre, half = p + z * z / (2 * n), z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return (centre - half) / (1 + z * z / n), (centre + half) / (1 + z * z / n)


def _benchmark():
    spec = importlib.util.spec_from_file_location("objects_doorkey", ROOT / "benchmarks" / "objects_doorkey.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _line(row: dict) -> str:
    exact = "" if row["exact"] is None else f"{row['exact']:.3f}"
    cells = [row["method"], f"{row['successes']}/{row['episodes']}", f"{row['rate']:.2f}",
             f"{row['wilson_low']:.2f}-{row['wilson_high']:.2f}", exact, f"{row['mean_return']:.3f}"]
    return " ".join(["|", " | ".join(cells), "|"]).replace("|  |", "| |")


def test_statsmodels_wilson_is_the_formula():
    wilson = _benchmark().wilson
    for k, n in ((0, 50), (1, 50), (37, 50), (50, 50), (3, 7)):
        assert wilson(k, n) == pytest.approx(_wilson(k, n), abs=1e-12)


def test_the_table_is_its_episodes():
    assert DATA["seeds"] == list(range(50)) and max(DATA["seeds"]) < 100
    assert all(not s.startswith(DATA["target"]) and int(s.rsplit(":", 1)[1]) < 100 for s in DATA["sources"])
    for method, row in ROWS.items():
        runs = DATA["episodes"][method]
        assert [e["seed"] for e in runs] == DATA["seeds"]
        k = sum(e["success"] for e in runs)
        assert (row["successes"], row["episodes"]) == (k, len(runs))
        assert (row["wilson_low"], row["wilson_high"]) == pytest.approx(_wilson(k, len(runs)), abs=1e-12)
        assert row["mean_return"] == pytest.approx(sum(e["return"] for e in runs) / len(runs))
        assert all(e["minigrid_steps"] <= DATA["max_steps"] for e in runs)
        assert all(e["return"] > 0 for e in runs if e["success"])
        assert _line(row) in DOC


def test_the_navigation_row_is_minigrid_starts():
    committed = [e for e in START["episodes"] if e["env"] == DATA["target"] and e["method"] == "fv2006 generalized"]
    rerun = DATA["episodes"]["navigation fv2006 generalized"]
    assert [(e["seed"], e["success"], e["return"]) for e in committed] == [(e["seed"], e["success"], e["return"])
                                                                          for e in rerun]


def test_done_when_holds_with_intervals():
    ours = ROWS["objects generalized"]
    for other in ("uniform random (7 MiniGrid actions)", "uniform random (6 class actions)",
                  "navigation fv2006 generalized"):
        assert ours["wilson_low"] > ROWS[other]["wilson_high"], other


def test_the_prose_numbers():
    body = DOC[DOC.index("**Setting.**"):]
    body = body[:body.index("| method |")] + body[body.index("\n\n", body.index("| optimal |")):]
    quotes = [
        ("layout seed 0-49", [CONST(0), CONST(49)]),
        ("its step limit of 640 steps", [DATA["max_steps"]]),
        ("on 30 source tasks, DoorKey-5x5, DoorKey-6x6 and Unlock at MiniGrid seeds 0-9 each",
         [len(DATA["sources"]), CONST(0), CONST(9)]),
        ("Its table holds 71 abstract states", [DATA["policy_abstract_states"]]),
        ("every ground state of the 50 layouts", [len(DATA["seeds"])]),
        ("`uniform random (7 MiniGrid actions)`", [CONST(7)]),
        ("`uniform random (6 class actions)`", [CONST(6)]),
        ("MiniGrid's actions 0-5", [CONST(0), CONST(5)]),
        ("on fv2006's 20 sources", [CONST(20)]),
        ("Wilson's 95 % score interval over the 50 episodes", [CONST(95), len(DATA["seeds"])]),
        ("for 640 steps", [DATA["max_steps"]]),
        ("averaged over the 50 layouts", [len(DATA["seeds"])]),
        ("The run took 56 s on one core (8 s planning)", [DATA["seconds"], DATA["planning_seconds"]]),
    ]
    assert min(DATA["coverage"]) == 1.0  # "cover every ground state"
    assert problems(body, quotes) == []
