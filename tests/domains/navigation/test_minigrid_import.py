"""The MiniGrid import rule (docs/minigrid.md): hand-made grids with known answers, every
multi-room generator of the installed MiniGrid, and the message without the extra."""

from __future__ import annotations

import contextlib
import io
import sys
from collections import Counter

import numpy as np
import pytest

from absprob.cli import main
from absprob.domains.navigation import parse_map
from absprob.domains.navigation.minigrid import (
    INSTALL, Changes, Layout, MissingExtra, convert, import_rule, map_file, map_text,
)
from absprob.errors import MapError, ParameterError

# 3.1 is a door at a dead end (not a door), 4.2 a gap, 5.6-5.7 a pocket behind a door that
# the start cannot reach
HAND = Layout(rows=("#########",
                    "#...#...#",
                    "#...d...#",
                    "#d..#...#",
                    "##.######",
                    "#....#.d#",
                    "#########"), start=(1, 1), goal=(5, 4), source="hand", seed=0)
HAND_GRID = ["#########",
             "#...#...#",
             "#...d...#",
             "#...#...#",
             "##d######",
             "#....####",
             "#########"]

# a hallway of 3 cells with 3 doors between two one-column rooms and a bottom room
HALLWAY = Layout(rows=("#######",
                       "#.#.#.#",
                       "#.d.d.#",
                       "#.#.#.#",
                       "###d###",
                       "#.....#",
                       "#######"), start=(5, 1), goal=(5, 5), source="hall", seed=3)


def test_hand_made_grid_gives_the_worked_out_map():
    grid, goals = convert(HAND)
    assert grid == HAND_GRID
    assert goals == [("G", (5, 4))]
    navmap = parse_map(map_text(HAND))
    assert [len(p.cells) for p in navmap.rooms] == [9, 9, 4]
    assert [d.cell for d in navmap.doors] == [(2, 4), (4, 2)]
    assert navmap.corridors == ()


def test_targets_are_the_seeded_draw_over_the_room_cells_in_row_major_order():
    _, goals = convert(HAND, targets=3)
    pool = [(r, c) for r, row in enumerate(HAND_GRID) for c, ch in enumerate(row) if ch == "." and (r, c) != (5, 4)]
    assert len(pool) == 21
    drawn = sorted(np.random.default_rng(0).choice(21, size=3, replace=False).tolist())
    assert goals[1:] == [(f"T{k + 1}", pool[i]) for k, i in enumerate(drawn)]
    assert convert(HAND, targets=3) == convert(HAND, targets=3)
    with pytest.raises(ParameterError, match="--targets 22 is more than the 21 room cells of hand"):
        convert(HAND, targets=22)


def test_hallway_rule_makes_only_the_hallway_a_corridor():
    plain, _ = convert(HALLWAY)
    assert ":" not in "".join(plain)
    grid, _ = convert(HALLWAY, corridors=True)
    assert [(r, c) for r, row in enumerate(grid) for c, ch in enumerate(row) if ch == ":"] == [(1, 3), (2, 3), (3, 3)]
    navmap = parse_map(map_text(HALLWAY, targets=2, corridors=True))
    assert len(navmap.corridors) == 1 and len(navmap.rooms) == 3


def test_the_rule_counts_what_it_changed_on_the_hand_made_grid():
    # HAND: 3.1 a door at a dead end (rule 3), 4.2 a gap (rule 4), 5.6 and 5.7 out of reach (rule 2)
    assert import_rule(HAND).changes == Changes(doors_freed=1, gaps=1, unreachable=2)
    text, changes = map_file(HAND)
    said = "1 door became a free cell; 1 gap became a door; 2 unreachable cells became walls"
    assert str(changes) == said
    assert text.splitlines()[:3] == ["; hand, reset seed 0, imported by absprob map import minigrid (docs/minigrid.md)",
                                     "; targets 0, corridors off", f"; changed by the import: {said}"]
    # the objects read_layout counted are carried through and said first, in the rule's order
    objects = Layout(HAND.rows, HAND.start, HAND.goal, "hand", 0, Changes(keys=2, balls=1, boxes=1, others=3,
                                                                          locked_doors=1, lava=12))
    assert str(map_file(objects)[1]) == ("dropped 2 keys, 1 ball, 1 box, 3 other objects; unlocked 1 locked door; "
                                         "12 lava cells became walls; " + said)
    assert map_file(objects)[0].replace("dropped 2 keys, 1 ball, 1 box, 3 other objects; unlocked 1 locked door; "
                                        "12 lava cells became walls; ", "") == text
    assert convert(objects) == convert(HAND)  # the counts change nothing of the map


def test_a_door_of_the_border_is_counted_and_nothing_changed_says_nothing():
    door_out = Layout(rows=("##d##", "#...#", "#####"), start=(1, 1), goal=(1, 3), source="out", seed=0)
    assert convert(door_out)[0] == ["#####", "#...#", "#####"]
    assert str(import_rule(door_out).changes) == "1 border cell became a wall"
    plain = Layout(rows=("#####", "#...#", "#...#", "#####"), start=(1, 1), goal=(2, 3), source="plain", seed=0)
    text, changes = map_file(plain)
    assert changes == Changes() and str(changes) == ""
    assert [line for line in text.splitlines() if line.startswith(";")] == [
        "; plain, reset seed 0, imported by absprob map import minigrid (docs/minigrid.md)",
        "; targets 0, corridors off"]


def test_a_map_without_any_goal_is_refused_naming_the_mission():
    goalless = Layout(HAND.rows, HAND.start, None, "hand", 4, mission="pick up the ball")
    with pytest.raises(ParameterError) as refused:
        map_text(goalless)
    assert str(refused.value) == ("hand (seed 4) has no goal tile: its mission is 'pick up the ball'; the navigation "
                                  "domain class needs a goal tile to reach, or targets drawn on the rooms with "
                                  "--targets K (docs/minigrid.md)")
    # drawn targets make it a task; the grid alone (the population study's use) is never refused
    assert [g.name for g in parse_map(map_text(goalless, targets=2)).goals] == ["T1", "T2"]
    assert convert(goalless) == (HAND_GRID, [])
    # a goal tile the start cannot reach (5.6, in the pocket) is no goal either
    pocket = Layout(HAND.rows, HAND.start, (5, 6), "hand", 0)
    with pytest.raises(ParameterError, match=r"^hand \(seed 0\) has no goal tile the agent's start can reach; the "
                                             r"navigation domain class needs a goal tile"):
        map_text(pocket)


def test_a_layout_the_rule_cannot_make_valid_is_refused_with_the_checkers_problem():
    alone = Layout(rows=("###", "#.#", "###"), start=(1, 1), goal=(1, 1), source="cell", seed=2)
    with pytest.raises(MapError, match=r"^<cell-seed2>: the import rule made an invalid map of cell \(seed 2\): "
                                       r"goal G at \(1, 1\) is the only free cell"):
        map_text(alone)


def test_without_the_extra_one_line_says_how_to_install(monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "minigrid", None)  # import minigrid now raises ImportError
    from absprob.domains.navigation.minigrid import require_minigrid

    with pytest.raises(MissingExtra, match=r"pip install 'absprob\[minigrid\]'"):
        require_minigrid()
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        code = main(["map", "import", "minigrid", "MiniGrid-FourRooms-v0", "--out", str(tmp_path / "fr.map")])
    assert code == 1
    assert err.getvalue() == f"absprob map: error: {INSTALL}\n"
    assert not (tmp_path / "fr.map").exists()


# every generator of MiniGrid 3.2 with more than one room (BabyAI's and WFC's aside; of
# MultiRoom-N4-S5 the current v1, v0 being deprecated)
GENERATORS = ["MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N2-S4-v0", "MiniGrid-MultiRoom-N4-S5-v1", "MiniGrid-MultiRoom-N6-v0", "MiniGrid-LockedRoom-v0",
              "MiniGrid-KeyCorridorS3R1-v0", "MiniGrid-KeyCorridorS3R2-v0", "MiniGrid-KeyCorridorS3R3-v0",
              "MiniGrid-KeyCorridorS4R3-v0", "MiniGrid-KeyCorridorS5R3-v0", "MiniGrid-KeyCorridorS6R3-v0",
              "MiniGrid-Playground-v0", "MiniGrid-DoorKey-16x16-v0", "MiniGrid-Unlock-v0",
              "MiniGrid-UnlockPickup-v0", "MiniGrid-BlockedUnlockPickup-v0", "MiniGrid-ObstructedMaze-Full-v1",
              "MiniGrid-SimpleCrossingS11N5-v0", "MiniGrid-LavaCrossingS11N5-v0", "MiniGrid-MemoryS7-v0",
              "MiniGrid-RedBlueDoors-8x8-v0", "MiniGrid-GoToDoor-8x8-v0"]


def _reachable(rows: tuple[str, ...], start: tuple[int, int]) -> set[tuple[int, int]]:
    """Breadth-first over every cell that is not a wall (independent of the importer's walk)."""
    seen, frontier = {start}, [start]
    while frontier:
        nxt = []
        for r, c in frontier:
            for n in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
                if 0 <= n[0] < len(rows) and 0 <= n[1] < len(rows[0]) and rows[n[0]][n[1]] != "#" and n not in seen:
                    seen.add(n)
                    nxt.append(n)
        frontier = nxt
    return seen


@pytest.mark.parametrize("env_id", GENERATORS)
def test_every_generator_gives_a_valid_deterministic_map_with_its_walls(env_id, tmp_path):
    pytest.importorskip("minigrid")
    from absprob.domains.navigation.minigrid import import_minigrid, make_minigrid, read_layout

    env = make_minigrid(env_id)
    for seed in (0, 1):
        layout = read_layout(env, seed)
        text = import_minigrid(env, seed, targets=2, corridors=seed == 1)
        assert import_minigrid(env_id, seed, targets=2, corridors=seed == 1) == text  # a fresh env, same map
        path = tmp_path / f"{seed}.map"
        path.write_text(text)
        out = io.StringIO()
        with contextlib.redirect_stdout(out):
            assert main(["map", "check", str(path)]) == 0, out.getvalue()
        grid = parse_map(text).grid
        reach = _reachable(layout.rows, layout.start)
        h, w = len(grid), len(grid[0])
        for r in range(h):
            for c in range(w):
                minigrid_wall = layout.rows[r][c] == "#"
                walled = minigrid_wall or (r, c) not in reach or r in (0, h - 1) or c in (0, w - 1)
                assert (grid[r][c] == "#") == walled, (env_id, seed, (r, c))


def test_the_command_writes_a_map_that_map_check_accepts(tmp_path):
    pytest.importorskip("minigrid")
    out = io.StringIO()
    path = tmp_path / "fr.map"
    with contextlib.redirect_stdout(out):
        assert main(["map", "import", "minigrid", "MiniGrid-FourRooms-v0", "--seed", "0", "--targets", "4",
                     "--out", str(path)]) == 0
        assert main(["map", "check", str(path)]) == 0
    assert out.getvalue().splitlines() == [f"{path}: MiniGrid-FourRooms-v0 seed 0 (256 states, 4 rooms, 0 corridors, 4 doors, 5 goals); "
                                           "4 gaps became doors",
                                           f"{path}: ok (256 states, 4 rooms, 0 corridors, 4 doors, 5 goals)"]
    navmap = parse_map(path.read_text())
    assert navmap.name == "MiniGrid-FourRooms-v0-seed0"
    assert [g.name for g in navmap.goals] == ["G", "T1", "T2", "T3", "T4"]


def test_bad_ids_and_values_are_one_line_errors(tmp_path):
    pytest.importorskip("minigrid")
    for argv, message in (
        (["MiniGrid-Nope-v0"], "ENV_ID 'MiniGrid-Nope-v0' is not a registered Gymnasium id"),
        (["CartPole-v1"], "ENV_ID 'CartPole-v1' is not a MiniGrid environment (its entry point is in gymnasium.envs.classic_control.cartpole)"),
        (["MiniGrid-FourRooms-v0", "--seed", "-1"], "--seed = -1 is out of range"),
        (["MiniGrid-FourRooms-v0", "--targets", "-2"], "--targets = -2 is out of range"),
    ):
        err = io.StringIO()
        with contextlib.redirect_stderr(err):
            assert main(["map", "import", "minigrid", *argv, "--out", str(tmp_path / "x.map")]) == 1
        assert err.getvalue().startswith("absprob map: error: ") and message in err.getvalue()
        assert err.getvalue().count("\n") == 1



def test_a_hand_made_minigrid_grid_reads_and_converts_as_worked_out():
    pytest.importorskip("minigrid")
    from minigrid.core.grid import Grid
    from minigrid.core.mission import MissionSpace
    from minigrid.core.world_object import Door, Goal, Key, Lava, Wall
    from minigrid.minigrid_env import MiniGridEnv

    from absprob.domains.navigation.minigrid import import_minigrid, read_layout

    class Hand(MiniGridEnv):
        def __init__(self):
            super().__init__(mission_space=MissionSpace(mission_func=lambda: "go"), width=9, height=6, max_steps=20)

        def _gen_grid(self, width, height):
            self.grid = Grid(width, height)
            self.grid.wall_rect(0, 0, width, height)
            self.grid.vert_wall(4, 0)
            self.grid.set(4, 1, Door("red", is_locked=True))  # locked, between two free cells: a door
            self.grid.set(4, 3, Door("blue", is_open=True))  # open, with a wall west of it: a free cell
            self.grid.horz_wall(5, 2, 3)
            self.grid.set(6, 2, None)  # a gap in a one-cell-thick wall: a door
            self.grid.set(2, 2, Lava())  # lava is a wall, so (row 1, col 2) is a gap too
            for x, y in ((1, 3), (2, 3), (3, 3), (3, 4)):
                self.grid.set(x, y, Wall())
            self.grid.set(1, 4, Key("red"))  # in a pocket the start cannot reach: walled
            self.put_obj(Goal(), 7, 4)
            self.agent_pos, self.agent_dir = (1, 1), 0
            self.mission = "go"

    layout = read_layout(Hand(), 0)
    assert layout.rows == ("#########",
                           "#...d...#",
                           "#.#.##.##",
                           "####d...#",
                           "#..##...#",
                           "#########")
    assert (layout.start, layout.goal) == ((1, 1), (4, 7))
    navmap = parse_map(import_minigrid(Hand(), 0))
    assert navmap.grid == ("#########",
                           "#.d.d...#",
                           "#.#.##d##",
                           "####....#",
                           "#####...#",
                           "#########")
    assert [d.cell for d in navmap.doors] == [(1, 2), (1, 4), (2, 6)]
    assert sorted(len(p.cells) for p in navmap.rooms) == [2, 2, 3, 7]
    assert [(g.name, g.cell) for g in navmap.goals] == [("G", (4, 7))]


def test_the_counts_docs_minigrid_md_prints():
    pytest.importorskip("minigrid")
    from absprob.domains.navigation.minigrid import import_navmap
    from absprob.envs.minigrid import MiniGridNavigationEnv

    navmap = import_navmap("MiniGrid-LockedRoom-v0", seed=0, corridors=True)
    assert (len(navmap.rooms), len(navmap.corridors), len(navmap.doors)) == (6, 1, 6)
    assert navmap.name == "MiniGrid-LockedRoom-v0-seed0-corridors"
    assert MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0", layout_seed=0).task.n_states == 8


def _grid_objects(env) -> Counter:
    """The objects of MiniGrid's grid as it stands, by type, and its locked doors, counted over
    MiniGrid's own list of cells (not read_layout's walk of them)."""
    kinds = Counter(obj.type for obj in env.grid.grid if obj is not None)
    kinds["locked door"] = sum(obj.type == "door" and obj.is_locked for obj in env.grid.grid if obj is not None)
    return kinds


def _expected_changes(env, layout: Layout, grid: tuple[str, ...]) -> Changes:
    """What the import of ``layout`` (read from ``env``) into ``grid`` (corridors off) changed,
    worked out apart from the importer: objects from MiniGrid's grid, cells from comparing the
    layout with the map cell by cell and a walk of its own from the start."""
    kinds = _grid_objects(env)
    others = sum(n for kind, n in kinds.items() if kind not in ("wall", "floor", "door", "goal", "lava", "key", "ball",
                                                                "box", "locked door"))
    reach = _reachable(layout.rows, layout.start)
    h, w = len(grid), len(grid[0])
    cells = [(r, c) for r in range(h) for c in range(w)]
    border = {(r, c) for r, c in cells if r in (0, h - 1) or c in (0, w - 1)}
    was, now = (lambda cell: layout.rows[cell[0]][cell[1]]), (lambda cell: grid[cell[0]][cell[1]])
    return Changes(keys=kinds["key"], balls=kinds["ball"], boxes=kinds["box"], others=others + max(kinds["goal"] - 1, 0),
                   locked_doors=kinds["locked door"], lava=kinds["lava"],
                   doors_freed=sum(was(x) == "d" and now(x) == "." for x in cells),
                   gaps=sum(was(x) == "." and now(x) == "d" for x in cells),
                   unreachable=sum(was(x) != "#" and x not in reach for x in cells),
                   border=sum(was(x) != "#" and x in reach for x in border))


def test_door_key_and_lava_crossing_report_what_minigrid_drew():
    pytest.importorskip("minigrid")
    from absprob.domains.navigation.minigrid import make_minigrid, read_layout

    env = make_minigrid("MiniGrid-DoorKey-8x8-v0")
    layout = read_layout(env, 0)
    assert (_grid_objects(env)["key"], _grid_objects(env)["locked door"]) == (1, 1)
    text, changes = map_file(layout)
    assert changes == Changes(keys=1, locked_doors=1)  # the door sits in its wall: a door, no gap, nothing cut off
    assert "; changed by the import: dropped 1 key; unlocked 1 locked door" in text.splitlines()
    assert parse_map(text).doors[0].cell == next((y, x) for x in range(8) for y in range(8)
                                                 if getattr(env.grid.get(x, y), "is_locked", False))

    env = make_minigrid("MiniGrid-LavaCrossingS9N1-v0")
    layout = read_layout(env, 0)
    lava = [(y, x) for x in range(9) for y in range(9) if getattr(env.grid.get(x, y), "type", None) == "lava"]
    assert lava == [(2, c) for c in range(2, 8)]  # one river across row 2, its crossing at (2, 1)
    text, changes = map_file(layout)
    assert changes == Changes(lava=6, gaps=1)
    assert str(changes) == "6 lava cells became walls; 1 gap became a door"
    assert [d.cell for d in parse_map(text).doors] == [(2, 1)]


def test_a_reset_that_fails_is_refused_in_one_line():
    pytest.importorskip("minigrid")
    from minigrid.core.mission import MissionSpace
    from minigrid.minigrid_env import MiniGridEnv

    from absprob.domains.navigation.minigrid import import_minigrid, read_layout

    class Broken(MiniGridEnv):  # as MiniGrid 3.2.0's WFC ids are with their extra installed: no pattern file
        def __init__(self):
            super().__init__(mission_space=MissionSpace(mission_func=lambda: "go"), width=5, height=5, max_steps=5)

        def _gen_grid(self, width, height):
            raise FileNotFoundError("No such file or directory: 'patterns/SimpleMaze.png'\n(a second line)")

    with pytest.raises(ParameterError) as refused:
        read_layout(Broken(), 3)
    assert str(refused.value) == ("Broken could not be reset with seed 3: FileNotFoundError: No such file or "
                                  "directory: 'patterns/SimpleMaze.png'\\n(a second line)")
    with pytest.raises(ParameterError, match="^Broken could not be reset with seed 0"):
        import_minigrid(Broken(), 0)


def test_every_registered_gymnasium_id_imports_or_is_refused_in_one_line():
    """Over the whole registry (Gymnasium's own ids, MiniGrid's, the WFC ones that need an
    extra): a MiniGrid layout with a goal becomes a map whose reported changes are those counted
    here apart from the importer; a layout without a goal tile is refused naming its mission;
    anything else is one ParameterError line (another package's id is never made: its import
    may need anything)."""
    pytest.importorskip("minigrid")
    import warnings

    import gymnasium as gym

    from absprob.domains.navigation.minigrid import import_minigrid, make_minigrid, read_layout
    from absprob.errors import AbsprobError

    made = refused = goalless = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for env_id in sorted(gym.registry):
            try:
                text = import_minigrid(env_id, 0)
            except AbsprobError as e:
                assert "\n" not in str(e), (env_id, str(e))
                refused += 1
                if "has no goal tile" in str(e):
                    env = make_minigrid(env_id)
                    env.reset(seed=0)
                    assert _grid_objects(env)["goal"] == 0, env_id
                    assert str(e) == (f"{env_id} (seed 0) has no goal tile: its mission is {env.mission!r}; the "
                                      "navigation domain class needs a goal tile to reach, or targets drawn on the "
                                      "rooms with --targets K (docs/minigrid.md)"), env_id
                    goalless += 1
                continue
            assert env_id.startswith(("MiniGrid-", "BabyAI-")) and parse_map(text).grid, env_id  # a valid map
            env = make_minigrid(env_id)
            layout = read_layout(env, 0)
            assert _grid_objects(env)["goal"] >= 1, env_id
            expected = _expected_changes(env, layout, parse_map(text).grid)
            assert map_file(layout)[1] == expected, env_id
            said = [line for line in text.splitlines() if line.startswith("; changed by the import: ")]
            assert said == ([f"; changed by the import: {expected}"] if expected != Changes() else []), env_id
            made += 1
    assert made >= 10 and refused >= 10
    assert goalless >= 41  # KeyCorridor, ObstructedMaze, Playground, Unlock, ... and BabyAI's fetching tasks
