"""Random goal placements: the rule (same rooms, same counts, distinct cells, same names),
determinism across processes, and the placed configuration."""

from __future__ import annotations

import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

from absprob.domains.navigation import load_map, parse_map
from absprob.experiments.config import PlacementConfig
from absprob.experiments.placement import apply_placement, place_goals, placed_map_text

from .conftest import tiny_config

SRC = str(Path(__file__).resolve().parents[2] / "src")


def _rooms(navmap, goals) -> Counter:
    return Counter((g.role, navmap.place_of(g.cell).index) for g in goals)


@pytest.mark.parametrize("name", ["fv2006", "newdomain"])
def test_each_room_keeps_its_goals_on_distinct_room_cells(name):
    shipped = load_map(name)
    placed = place_goals(shipped, 3)
    assert [(g.name, g.role) for g in placed] == [(g.name, g.role) for g in shipped.goals]
    assert len({g.cell for g in placed}) == len(placed)
    assert all(shipped.is_room(g.cell) for g in placed)
    # goal by goal: the same room as the shipped goal of that name
    assert [shipped.place_of(g.cell).index for g in placed] == [shipped.place_of(g.cell).index for g in shipped.goals]
    assert _rooms(shipped, placed) == _rooms(shipped, shipped.goals)
    assert [g.cell for g in placed] != [g.cell for g in shipped.goals]
    assert [g.cell for g in place_goals(shipped, 4)] != [g.cell for g in placed]


def test_placed_map_is_a_valid_map_of_the_same_layout():
    shipped = load_map("fv2006")
    placed = parse_map(placed_map_text(shipped, 5))
    assert placed.grid == shipped.grid and placed.name == "fv2006-placement5"
    def key(g):
        return (g.name, g.role, g.cell)

    assert [key(g) for g in placed.goals] == [key(g) for g in place_goals(shipped, 5)]


def test_same_goals_in_another_process():
    code = ("import json; from absprob.domains.navigation import load_map; "
            "from absprob.experiments.placement import place_goals; "
            "print(json.dumps([[g.name, g.row, g.col] for n in ('fv2006', 'newdomain') for g in place_goals(load_map(n), 11)]))")
    out = subprocess.run([sys.executable, "-c", code], env={"PYTHONPATH": SRC, "PYTHONHASHSEED": "123"},
                         capture_output=True, text=True, check=True).stdout
    here = [[g.name, g.row, g.col] for n in ("fv2006", "newdomain") for g in place_goals(load_map(n), 11)]
    assert json.loads(out) == here


def test_apply_placement_points_every_experiment_at_placed_maps(tmp_path):
    config = tiny_config()
    assert apply_placement(config, tmp_path) is config  # no seed: the shipped goals
    placed = apply_placement(config.replace(placement=PlacementConfig(seed=2)), tmp_path)
    assert placed.knowledge.map == placed.fig10.map == placed.fig11.map != placed.fig12.map
    assert sorted(p.name for p in (tmp_path / "maps").iterdir()) == ["fv2006-placement2.map", "newdomain-placement2.map"]
    assert load_map(placed.fig12.map).goal("T1").cell == place_goals(load_map("newdomain"), 2)[0].cell
    placed.check_goals()
