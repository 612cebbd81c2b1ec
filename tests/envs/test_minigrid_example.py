"""The committed MiniGrid learning curves (docs/minigrid/) agree with their summary and with
the numbers docs/minigrid.md quotes."""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "docs" / "minigrid"
EARLY, LATE, EPISODES, SEEDS = 50, 100, 500, 5  # the example's Config


def _rows(name: str) -> list[dict]:
    with open(DATA / name, newline="") as f:
        return list(csv.DictReader(f))


def test_curves_hold_every_episode_of_every_run():
    runs: dict[tuple, list[int]] = defaultdict(list)
    for row in _rows("curves.csv"):
        runs[(row["env"], row["method"], row["seed"])].append(int(row["episode"]))
        assert 0.0 <= float(row["return"]) < 1.0 and int(row["minigrid_steps"]) >= 1
    assert len(runs) == 2 * 2 * SEEDS
    assert all(episodes == list(range(1, EPISODES + 1)) for episodes in runs.values())


def test_summary_and_docs_are_recomputed_from_the_curves():
    returns: dict[tuple, list[float]] = defaultdict(list)
    for row in _rows("curves.csv"):
        returns[(row["env"], row["method"], int(row["seed"]))].append(float(row["return"]))
    summary = _rows("summary.csv")
    assert len(summary) == 4
    doc = (ROOT / "docs" / "minigrid.md").read_text(encoding="utf-8")
    for row in summary:
        per_seed = [np.array(returns[(row["env"], row["method"], s)]) for s in range(SEEDS)]
        early = np.mean([r[:EARLY].mean() for r in per_seed])
        late = [r[-LATE:].mean() for r in per_seed]
        expected = [f"{early:.3f}", f"{np.mean(late):.3f}", f"{min(late):.3f}", f"{max(late):.3f}"]
        assert list(row.values())[3:] == expected
        assert f"| {row['env']} | {row['method']} | {SEEDS} | " + " | ".join(expected) + " |" in doc


def test_the_curves_setting_is_still_reproduced():
    """The example's first Q-learning episodes on FourRooms seed 0 come out as committed: the
    uniform start on the fixed layout (``start="uniform"``) is the setting of the curves."""
    pytest.importorskip("minigrid")
    import importlib.util

    spec = importlib.util.spec_from_file_location("minigrid_transfer", ROOT / "examples" / "minigrid_transfer.py")
    example = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = example  # its dataclass looks the module up
    spec.loader.exec_module(example)
    episodes = 30
    got = example.run("MiniGrid-FourRooms-v0", 0, [], example.Config(episodes=episodes))
    committed = [(float(r["return"]), int(r["minigrid_steps"])) for r in _rows("curves.csv")
                 if r["env"] == "MiniGrid-FourRooms-v0" and r["method"] == "Q-learning" and r["seed"] == "0"]
    assert [(f"{ret:.6f}", steps) for ret, steps in got] == [(f"{ret:.6f}", steps) for ret, steps in committed[:episodes]]
