"""Random goal placements: the rule (same rooms, same counts, distinct cells, same names),
determinism across processes, and the placed configuration."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

from absprob.domains.navigation import load_map, parse_map
from absprob.errors import ParameterError
from absprob.experiments.run.config import PlacementConfig
from absprob.domains.navigation.placement import place_goals, placed_map_text
from absprob.experiments.run.placement import apply_placement

from ..conftest import tiny_config

SRC = str(Path(__file__).resolve().parents[3] / "src")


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
            "from absprob.domains.navigation.placement import place_goals; "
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


@pytest.mark.parametrize("name", ["../ESCAPED", "../../ESCAPED", "/tmp/ESCAPED"])
def test_a_placed_map_never_leaves_the_run_folder(tmp_path, monkeypatch, name):
    # the map parser refuses such names; this guard holds even for a map built in Python
    import absprob.domains.navigation.record as navigation  # the record's placement hook reads the map
    from absprob.support import files

    shipped = load_map("fv2006")
    monkeypatch.setattr(navigation, "load_map", lambda _: dataclasses.replace(shipped, name=name))
    run = tmp_path / "run"
    before = sorted(p.name for p in tmp_path.iterdir())
    with pytest.raises(files.WriteError, match=f"refusing to write .*ESCAPED-placement3.map: it is outside the output folder {run / 'maps'}"):
        apply_placement(tiny_config().replace(placement=PlacementConfig(seed=3)), run)
    assert sorted(p.name for p in tmp_path.iterdir()) == before + ["run"]
    assert sorted(p.name for p in run.iterdir()) == ["maps"] and not any((run / "maps").iterdir())
    assert not Path("/tmp/ESCAPED-placement3.map").exists()


def test_reproduce_refuses_a_map_named_out_of_its_folder(tmp_path, capsys):
    from absprob.cli import main
    from absprob.domains.navigation.mapfile import shipped_maps
    from absprob.experiments.run.config import save_config

    text = shipped_maps()["fv2006"].read_text(encoding="utf-8")
    for name in ("../ESCAPED", "/abs"):
        (tmp_path / "m.map").write_text(text.replace("name fv2006", f"name {name}"))
        config = tiny_config(experiments=("10",))
        config = config.replace(knowledge=dataclasses.replace(config.knowledge, map=str(tmp_path / "m.map")),
                                fig10=dataclasses.replace(config.fig10, map=str(tmp_path / "m.map")),
                                placement=PlacementConfig(seed=1))
        save_config(config, tmp_path / "c.toml")
        out = tmp_path / "RUN"
        assert main(["reproduce", "--config", str(tmp_path / "c.toml"), "--out", str(out), "--no-progress"]) == 1
        err = capsys.readouterr().err
        line = next(n for n, t in enumerate(text.splitlines(), 1) if t.startswith("name "))
        assert err.startswith(f"absprob reproduce: error: {tmp_path / 'm.map'}:{line}:6: map name {name!r} is not a safe file name")
        assert err.count("\n") == 1
        assert sorted(p.name for p in tmp_path.iterdir()) in (["RUN", "c.toml", "m.map"], ["c.toml", "m.map"])
        assert not (out / "maps").exists()


@pytest.mark.parametrize("name", ["fv2006", "newdomain"])
def test_cells_rule_varies_which_rooms_hold_goals(name):
    shipped = load_map(name)
    placements = [place_goals(shipped, seed, "cells") for seed in range(1, 31)]
    for placed in placements:
        assert [(g.name, g.role) for g in placed] == [(g.name, g.role) for g in shipped.goals]
        assert len({g.cell for g in placed}) == len(placed)
        assert all(shipped.is_room(g.cell) for g in placed)
    counts = {frozenset(_rooms(shipped, placed).items()) for placed in placements}
    assert len(counts) == 30  # the goals per room (and role) differ from placement to placement
    assert all(c != frozenset(_rooms(shipped, shipped.goals).items()) for c in counts)
    assert place_goals(shipped, 3, "cells") == place_goals(shipped, 3, "cells")  # seeded
    assert place_goals(shipped, 3) == place_goals(shipped, 3, "rooms")  # the default rule unchanged


def test_cells_rule_map_and_configuration(tmp_path):
    config = tiny_config().replace(placement=PlacementConfig(seed=2, rule="cells"))
    placed = apply_placement(config, tmp_path)
    assert sorted(p.name for p in (tmp_path / "maps").iterdir()) == ["fv2006-placement2-cells.map",
                                                                      "newdomain-placement2-cells.map"]
    assert load_map(placed.fig10.map).goal("T1").cell == \
        {g.name: g for g in place_goals(load_map("fv2006"), 2, "cells")}["T1"].cell
    assert "rule" not in tiny_config().replace(placement=PlacementConfig(seed=2)).to_dict()["placement"]
    assert config.to_dict()["placement"] == {"seed": 2, "rule": "cells"}
    with pytest.raises(ParameterError, match="placement.rule = 'everywhere' is not one of 'rooms', 'cells'"):
        tiny_config().replace(placement=PlacementConfig(seed=2, rule="everywhere"))
