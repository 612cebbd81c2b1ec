"""``absprob map show`` and ``absprob map check`` through absprob.cli.main."""

from __future__ import annotations

import contextlib
import io
import re

import pytest

from absprob.cli import main
from absprob.domains.navigation import NAVIGATION, cell_atoms, load_map

HOUSE = """\
; house.map: two rooms and a corridor
name house

###########
#....#....#
#....d....#
#....#....#
###d####d##
#:::::::::#
###########

source S1 1 1   ; west room, corner
target T1 3 8   ; east room
"""

# docs/map-format.md, "What a report looks like": eight problems
BROKEN = """\
name house
###########
#....#....#
#....d:...#
#....#....#
###d#######
#:::::::::.
###########
source S1 1 1
target T1 3 5
target T2 1 1
target T3 9 1
"""


def _problems(path: str) -> list[str]:
    return [
        f"{path}:3:7: room cell (1, 6) touches corridor cell (2, 6) with no door between them",
        f"{path}:4:8: room cell (2, 7) touches corridor cell (2, 6) with no door between them",
        f"{path}:5:7: room cell (3, 6) touches corridor cell (2, 6) with no door between them",
        f"{path}:7:11: the map is not closed by walls: border cell is '.'",
        f"{path}:7:11: room cell (5, 10) touches corridor cell (5, 9) with no door between them",
        f"{path}:10:11: goal T1 at (3, 5) is on a wall cell '#'; goals must be room cells '.'",
        f"{path}:11:11: goal T2 is on the same cell as goal S1 (line 9)",
        f"{path}:12:11: goal T3 at (9, 1) is outside the grid (7 rows x 11 columns: rows 0-6, columns 0-10)",
    ]


@pytest.fixture()
def house(tmp_path):
    path = tmp_path / "house.map"
    path.write_text(HOUSE)
    return str(path)


@pytest.fixture()
def broken(tmp_path):
    path = tmp_path / "broken.map"
    path.write_text(BROKEN)
    return str(path)


@pytest.fixture(scope="module")
def fv_show(tmp_path_factory) -> tuple[int, str, str]:
    """One run of the slow show for several tests (a module fixture cannot use capsys)."""
    png = tmp_path_factory.mktemp("png") / "fv.png"
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(["map", "show", "fv2006", "--png", str(png), "--cell-pixels", "5"])
    return status, out.getvalue(), str(png)


def _distinct_abstract_states(navmap, existential: bool) -> int:
    """Independent of the registry and the compiler: abstract every cell's atoms directly."""
    keys = set()
    for goal in navmap.goals:
        for cell in navmap.cells:
            atoms, _ = cell_atoms(navmap, cell, goal.cell)
            keys.add(NAVIGATION.abstract(atoms, existential).key)
    return len(keys)


def test_show_fv2006_counts(fv_show):
    status, out, _ = fv_show
    assert status == 0
    for label, value in [("ground states", "286"), ("rooms", "15"), ("corridors", "1"), ("doors", "15"),
                         ("goals", "35 (20 source, 15 target)")]:
        assert re.search(rf"^{label}:\s+{re.escape(value)}$", out, re.M), label
    identity = int(re.search(r"object identity:\s+(\d+)", out).group(1))
    existential = int(re.search(r"existential:\s+(\d+)", out).group(1))
    assert identity == _distinct_abstract_states(load_map("fv2006"), False)
    assert existential < identity  # collapsing repeated patterns can only merge states


def test_show_marks_every_goal_and_lists_it(fv_show):
    _, out, _ = fv_show
    navmap = load_map("fv2006")
    lines = out.splitlines()
    start = lines.index(navmap.grid[0])
    grid = lines[start:start + navmap.height]
    for g in navmap.goals:
        assert grid[g.row][g.col] == {"source": "S", "target": "T"}[g.role], g.name
        room = navmap.place_of(g.cell).index
        assert re.search(rf"^\s+[ST]\s+{g.name}\s+{g.role}\s+\({g.row}, {g.col}\)\s+room {room}$", out, re.M)
    unmarked = [row for row in grid if "S" not in row and "T" not in row]
    assert all(row in navmap.grid for row in unmarked)


def test_show_writes_the_png(fv_show):
    from matplotlib import image as mpimg

    _, out, png = fv_show
    assert f"picture written to {png}" in out
    assert mpimg.imread(png).shape[:2] == (21 * 5, 24 * 5)


def test_show_user_map_counts_by_hand(house, capsys):
    assert main(["map", "show", house]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^ground states:\s+33$", out, re.M) and re.search(r"^doors:\s+3$", out, re.M)
    assert re.search(r"^goals:\s+2 \(1 source, 1 target\)$", out, re.M)
    navmap = load_map(house)
    for existential, reading in ((False, "object identity"), (True, "existential")):
        count = int(re.search(rf"{reading}:\s+(\d+)", out).group(1))
        assert count == _distinct_abstract_states(navmap, existential)


def test_show_map_without_goals(tmp_path, capsys):
    path = tmp_path / "bare.map"
    path.write_text("#####\n#...#\n#####\n")
    assert main(["map", "show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "goals: none" in out and "abstract states: not counted" in out


def test_show_missing_file(capsys):
    assert main(["map", "show", "no_such_dir/nothing.map"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("absprob map: error: no_such_dir/nothing.map: no such map file or shipped map name")


def test_show_bad_cell_pixels(capsys):
    assert main(["map", "show", "fv2006", "--png", "x.png", "--cell-pixels", "2"]) == 1
    assert "--cell-pixels = 2 is out of range: it must lie in [3, 1000]" in capsys.readouterr().err


def test_check_good_file(house, capsys):
    assert main(["map", "check", house]) == 0
    assert capsys.readouterr().out == f"{house}: ok (33 states, 2 rooms, 1 corridor, 3 doors, 2 goals)\n"


def test_check_bad_file_lists_every_problem(broken, capsys):
    assert main(["map", "check", broken]) == 1
    lines = capsys.readouterr().out.splitlines()
    assert lines == [f"{broken}: 8 problems"] + _problems(broken)


def test_check_several_files(house, broken, capsys):
    assert main(["map", "check", house, broken, "nothing.map"]) == 1
    out = capsys.readouterr().out
    assert f"{house}: ok (" in out
    assert all(p in out for p in _problems(broken))
    assert "nothing.map: 1 problem\nnothing.map: no such map file or shipped map name: nothing.map" in out
    assert out.endswith("1 of 3 maps ok\n")


def test_map_needs_an_action(capsys):
    with pytest.raises(SystemExit) as exit_:
        main(["map"])
    assert exit_.value.code == 2


@pytest.mark.parametrize("action", ["show", "check"])
def test_a_terrain_map_is_named_as_one_in_one_line(action, capsys):
    from absprob.domains.terrain import shipped_terrain_maps

    path = str(shipped_terrain_maps()["task1"])
    assert main(["map", action, path]) == 1
    out, err = capsys.readouterr()
    problems = [line for line in (out + err).splitlines() if re.search(re.escape(path) + r":\d", line)]
    assert len(problems) == 1
    assert f"{path}:4:1: this is a terrain map" in problems[0] and "not a navigation map" in problems[0]


def test_learn_on_a_terrain_map_says_so(capsys):
    from absprob.domains.terrain import shipped_terrain_maps

    path = str(shipped_terrain_maps()["task2"])
    assert main(["learn", "--map", path, "--goal", "T1"]) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "this is a terrain map" in err


def _counts_by_every_ground_model(navmap):
    """map show's counts the plain way: every task's ground model, every state checked and
    abstracted under both readings."""
    from absprob.domains.navigation import ground_model

    keys: dict[bool, dict[str, set]] = {False: {}, True: {}}
    for goal in navmap.goals:
        model = ground_model(navmap, goal)
        for atoms, acts in zip(model.state_atoms, model.actions):
            NAVIGATION.check(atoms, [a for a, _ in acts], model.name)
            for existential, by_role in keys.items():
                by_role.setdefault(goal.role, set()).add(NAVIGATION.abstract(atoms, existential).key)
    return {e: (len(set().union(*by_role.values())), {r: len(k) for r, k in by_role.items()})
            for e, by_role in keys.items()}


@pytest.mark.parametrize("name", ["fv2006", "newdomain", "building"])
def test_counts_equal_those_of_every_ground_model(name, tmp_path):
    from absprob.commands.map import abstract_state_counts
    from absprob.domains.navigation.generate import building

    if name == "building":
        (tmp_path / "b.map").write_text(building(1500, seed=5, sources=6, targets=4))
        name = str(tmp_path / "b.map")
    navmap = load_map(name)
    assert abstract_state_counts(navmap) == _counts_by_every_ground_model(navmap)


def test_show_with_a_thousand_goals_takes_seconds(tmp_path, capsys):
    import time

    from absprob.domains.navigation.generate import building

    path = tmp_path / "many.map"
    path.write_text(building(5000, seed=1, sources=500, targets=500))
    start = time.perf_counter()
    assert main(["map", "show", str(path)]) == 0
    assert time.perf_counter() - start < 20  # counted without a ground model per goal (those take about 80 s)
    assert "goals:           1000 (500 source, 500 target)" in capsys.readouterr().out


def _import(tmp_path, *argv: str) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main(["map", "import", "minigrid", *argv, "--out", str(tmp_path / "x.map")])
    return code, out.getvalue(), err.getvalue()


def test_the_import_line_names_what_the_import_dropped_or_changed(tmp_path):
    pytest.importorskip("minigrid")
    path = tmp_path / "x.map"
    assert _import(tmp_path, "MiniGrid-DoorKey-8x8-v0") == (
        0, f"{path}: MiniGrid-DoorKey-8x8-v0 seed 0 (30 states, 2 rooms, 0 corridors, 1 door, 1 goal); "
           "dropped 1 key; unlocked 1 locked door\n", "")
    assert "; changed by the import: dropped 1 key; unlocked 1 locked door\n" in path.read_text()
    assert _import(tmp_path, "MiniGrid-LavaCrossingS9N1-v0")[1].endswith(
        "(42 states, 2 rooms, 0 corridors, 1 door, 1 goal); 6 lava cells became walls; 1 gap became a door\n")
    # nothing changed, nothing said: the line and the comments are as without the report
    assert _import(tmp_path, "MiniGrid-Empty-8x8-v0") == (
        0, f"{path}: MiniGrid-Empty-8x8-v0 seed 0 (36 states, 1 room, 0 corridors, 0 doors, 1 goal)\n", "")
    assert "changed by the import" not in path.read_text()


def test_a_layout_without_a_goal_is_refused_in_one_line_unless_targets_are_drawn(tmp_path):
    pytest.importorskip("minigrid")
    assert _import(tmp_path, "MiniGrid-KeyCorridorS3R1-v0") == (
        1, "", "absprob map: error: MiniGrid-KeyCorridorS3R1-v0 (seed 0) has no goal tile: its mission is "
               "'pick up the purple ball'; the navigation domain class needs a goal tile to reach, or targets "
               "drawn on the rooms with --targets K (docs/minigrid.md)\n")
    assert not (tmp_path / "x.map").exists()
    code, out, err = _import(tmp_path, "MiniGrid-KeyCorridorS3R1-v0", "--targets", "2")
    assert (code, err) == (0, "") and out.endswith("2 goals); dropped 1 key, 1 ball; unlocked 1 locked door\n")
