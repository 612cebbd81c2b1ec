"""The terrain domain class and its map format: shipped maps, atoms, dynamics, every error."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from absprob.domains import domain_class
from absprob.domains.terrain import (
    TERRAIN,
    cell_atoms,
    ground_model,
    load_terrain,
    parse_terrain,
    shipped_terrain_maps,
)
from absprob.errors import BackgroundKnowledgeError, MapError, ParameterError
from absprob.relational import Atom
from absprob.relational.domain_class import abstract_actions_of
from absprob.tasks.compiled import AbstractRegistry, Task, compile_model, compile_task

GAMMA = 0.95
N, E, S, W = range(4)
TASK1 = """\
; a comment line
+-+-+-+
|d s R|   ; a comment after the grid line
+ +-+ +
|g g r|
+-+-+-+
"""


def problems(text: str) -> list[str]:
    """The problem lines of the MapError that parsing ``text`` (as file t.map) must raise."""
    with pytest.raises(MapError) as info:
        parse_terrain(text, path="t.map")
    return [str(p) for p in info.value.problems]


def shortest_path(tmap) -> int:
    """Breadth-first distance from the start to the goal, read off the drawn grid directly."""
    grid = tmap.grid
    seen, queue = {(0, 0): 0}, deque([(0, 0)])
    while queue:
        r, c = queue.popleft()
        for dr, dc in ((-1, 0), (0, 1), (1, 0), (0, -1)):
            if grid[2 * r + 1 + dr][2 * c + 1 + dc] == " " and (r + dr, c + dc) not in seen:
                seen[(r + dr, c + dc)] = seen[(r, c)] + 1
                queue.append((r + dr, c + dc))
    return seen[tmap.goal]


# -- shipped maps ----------------------------------------------------------------------------


def test_shipped_maps_are_the_four_tasks_of_the_example():
    assert list(shipped_terrain_maps()) == ["task1", "task2", "task3", "task4"]


@pytest.mark.parametrize("name", ["task1", "task2"])
def test_source_tasks_have_six_cells_of_all_four_terrains(name):
    tmap = load_terrain(name)
    assert len(tmap.cells) == 6
    assert {tmap.terrain(c) for c in tmap.cells} == {"dirt", "sand", "grass", "rocks"}


@pytest.mark.parametrize("name", ["task1", "task2", "task3", "task4"])
def test_agent_starts_on_dirt_top_left_and_the_goal_is_rocks(name):
    tmap = load_terrain(name)
    assert tmap.start == (0, 0) and tmap.terrain((0, 0)) == "dirt"
    assert tmap.terrain(tmap.goal) == "rocks"


@pytest.mark.parametrize("name, steps", [("task1", 2), ("task2", 3), ("task3", 3), ("task4", 4)])
def test_shortest_paths(name, steps):
    assert shortest_path(load_terrain(name)) == steps


def test_task2_sand_is_a_dead_end():
    """From the sand cells of task 2 the only way out is back west onto dirt."""
    tmap = load_terrain("task2")
    assert tmap.neighbours((0, 1)) == [(N, (0, 1)), (E, (0, 2)), (S, (0, 1)), (W, (0, 0))]
    assert tmap.neighbours((0, 2)) == [(N, (0, 2)), (E, (0, 2)), (S, (0, 2)), (W, (0, 1))]


# -- the domain class ------------------------------------------------------------------------


def test_domain_class_lookup_by_name():
    assert domain_class("terrain") is TERRAIN
    assert TERRAIN.abstract_actions == ("north", "east", "south", "west")
    assert TERRAIN.moves == ("N", "E", "S", "W")


def test_a_ground_state_is_one_terrain_atom_and_abstracts_to_the_terrain():
    tmap = load_terrain("task1")
    atoms, actions = cell_atoms(tmap, (0, 1))
    assert atoms == frozenset({Atom("sand", ("c_0_1",))})
    assert [(str(a), m) for a, m in actions] == [("north", 0), ("east", 1), ("south", 2), ("west", 3)]
    assert str(TERRAIN.abstract(atoms)) == "sand(X0)"
    assert TERRAIN.abstract(atoms) == TERRAIN.abstract(cell_atoms(load_terrain("task3"), (0, 2))[0])


@pytest.mark.parametrize("terrain", ["dirt", "sand", "grass", "rocks"])
def test_every_abstract_action_is_available_in_every_abstract_state(terrain):
    sigma = TERRAIN.parse_abstract(f"{terrain}(X0)")
    assert abstract_actions_of(TERRAIN, sigma.key) == ("north", "east", "south", "west")


def test_background_knowledge_rejects_two_terrains_and_undeclared_actions():
    with pytest.raises(BackgroundKnowledgeError, match=r"one terrain: expected exactly one atom of dirt/sand/grass/rocks, found 2"):
        TERRAIN.check(frozenset({Atom("sand", ("c",)), Atom("grass", ("c",))}), [Atom("north")], "#0")
    with pytest.raises(BackgroundKnowledgeError, match=r"action jump has no precondition"):
        TERRAIN.check(frozenset({Atom("sand", ("c",))}), [Atom("jump")], "#0")


def test_compiled_task1_has_four_abstract_states_and_hand_checked_arrays():
    registry = AbstractRegistry(TERRAIN)
    task = compile_model(ground_model("task1"), GAMMA, registry=registry)
    assert sorted(str(registry.state(i)) for i in range(len(registry))) == [
        "dirt(X0)", "grass(X0)", "rocks(X0)", "sand(X0)"]
    assert task.labels == ((0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2))
    np.testing.assert_array_equal(task.b0, [1, 0, 0, 0, 0, 0])
    np.testing.assert_array_equal(task.R, [0, 0, 1, 0, 0, 0])
    assert task.avail.all() and task.terminal.tolist() == [False, False, True, False, False, False]
    T = task.T.toarray().reshape(6, 4, 6)
    landing = {(s, m): int(np.flatnonzero(T[s, m])[0]) for s in range(6) for m in range(4) if s != 2}
    # start (0,0): N and W are border, E to sand (0,1), S to grass (1,0)
    assert [landing[0, m] for m in range(4)] == [0, 1, 3, 0]
    # sand (0,1): a thin wall below it
    assert [landing[1, m] for m in range(4)] == [1, 2, 1, 0]
    # rocks (1,2): north onto the goal
    assert [landing[5, m] for m in range(4)] == [2, 5, 5, 4]
    assert not T[2].any(), "the goal is absorbing: no transition leaves it"
    assert np.allclose(T[[0, 1, 3, 4, 5]].sum(axis=2), 1.0)


def test_success_probability_option():
    model = ground_model("task1", success=0.8)
    assert model.outcomes[0][E] == ((1, 0.8), (0, pytest.approx(0.2)))
    assert model.outcomes[0][N] == ((0, 1.0),), "a move into a wall stays put with certainty"
    with pytest.raises(ParameterError, match=r"success probability = 0.0 is out of range: it must lie in \(0.0, 1.0\]"):
        ground_model("task1", success=0.0)


def test_task_dispatch_and_goal_names(tmp_path):
    task = compile_task(Task("task2", "goal", domain_class="terrain"))
    assert task.name == "task2:goal" and task.domain_class is TERRAIN
    path = tmp_path / "mine.map"
    path.write_text(TASK1)
    mine = compile_task(Task(str(path), "goal", domain_class="terrain"))
    # a terrain file has no name line: its task goes by the file's path (unique per file)
    assert mine.name == f"{tmp_path / 'mine'}:goal" and mine.n_states == 6
    assert ground_model("task2", None).goals == ground_model("task2", "R").goals == (5,)
    with pytest.raises(ParameterError, match=r"goal 'T1' is not a goal of terrain map task2 .*named 'goal'"):
        ground_model("task2", "T1")


def test_load_errors_name_the_file(tmp_path):
    with pytest.raises(MapError, match=r"nowhere\.map: no such terrain map file or shipped terrain map name: nowhere\.map \(shipped terrain maps: task1, task2, task3, task4\)"):
        load_terrain("nowhere.map")
    bad = tmp_path / "bad.map"
    bad.write_bytes(b"\xff\xfe\x00")
    with pytest.raises(MapError, match=r"bad\.map:1:1: the terrain map file is not UTF-8 text: byte 0xff"):
        load_terrain(bad)


# -- the map format --------------------------------------------------------------------------


def test_comments_and_surrounding_blank_lines_are_ignored():
    tmap = parse_terrain("\n\n" + TASK1 + "\n; trailing\n", path="t.map", name="t")
    assert tmap.grid == ("+-+-+-+", "|d s R|", "+ +-+ +", "|g g r|", "+-+-+-+")
    assert (tmap.height, tmap.width, tmap.goal, tmap.name) == (2, 3, (0, 2), "t")


def test_bad_cell_wall_and_corner_characters():
    text = "+-+-+\n|d x|\n+ * +\n|g|R|\n+-+-#\n"
    assert problems(text) == [
        "t.map:2:4: bad cell character 'x' (cells are d dirt, s sand, g grass, r rocks, R the goal)",
        "t.map:3:3: bad corner character '*' (every corner is '+')",
        "t.map:5:5: bad corner character '#' (every corner is '+')",
    ]
    assert problems("+-+-+\n|d-R|\n+-+-+\n") == ["t.map:2:3: bad wall character '-' (here '|' or ' ')"]


def test_open_border():
    assert problems("+-+ +\n|d R|\n+-+-+\n") == ["t.map:1:4: the border must be a wall (here '-')"]
    assert problems("+-+-+\n d R|\n+-+-+\n") == ["t.map:2:1: the border must be a wall (here '|')"]


def test_ragged_and_wrong_sized_grids():
    assert problems("+-+-+\n|d R|\n+-+-+-+\n") == [
        "t.map:3:8: ragged grid: this line has 7 characters, the first grid line has 5"]
    assert problems("+-+-+\n|d R|\n") == [
        "t.map:2:1: the grid has 2 lines; it must have 2H+1 (a wall line above, below and between cell rows)"]
    assert problems("+-+-\n|d R\n+-+-\n") == [
        "t.map:1:4: grid lines have 4 characters; they must have 2W+1 (walls left, right and between cell columns)"]
    assert problems("+-+-+\n|d R|\n\n+-+-+\n") == [
        "t.map:4:1: the grid must be one block of lines, but line 3 is blank"]


def test_no_grid_means_no_start():
    assert problems("; only a comment\n\n") == ["t.map: the file has no grid (the start cell is missing)"]


def test_goal_rules():
    assert problems("+-+-+\n|d r|\n+-+-+\n") == ["t.map:1:1: the grid has no goal: mark one rocks cell as 'R'"]
    assert problems("+-+-+-+\n|d R R|\n+-+-+-+\n") == [
        "t.map:2:6: a second goal 'R': a terrain map has exactly one goal"]
    assert problems("+-+-+\n|d S|\n+-+-+\n") == [
        "t.map:2:4: goal mark 'S' on sand: the goal must be a rocks cell ('R')",
        "t.map:1:1: the grid has no goal: mark one rocks cell as 'R'",
    ]
    assert problems("+-+-+\n|R d|\n+-+-+\n") == [
        "t.map:2:2: the goal is the start cell (the top-left cell): the task would be an empty episode"]
    assert problems("+-+-+\n|d|R|\n+-+-+\n") == [
        "t.map:2:4: the goal at cell (0, 1) cannot be reached from the start cell (0, 0) (walls cut it off)"]


def test_all_problems_of_a_file_are_reported_at_once():
    assert problems("+-+-+\n|x y|\n+*+-+\n") == [
        "t.map:2:2: bad cell character 'x' (cells are d dirt, s sand, g grass, r rocks, R the goal)",
        "t.map:2:4: bad cell character 'y' (cells are d dirt, s sand, g grass, r rocks, R the goal)",
        "t.map:3:2: bad wall character '*' (here '-')",
        "t.map:1:1: the grid has no goal: mark one rocks cell as 'R'",
    ]


@st.composite
def grids(draw):
    h, w = draw(st.integers(1, 4)), draw(st.integers(2, 4))
    cells = [[draw(st.sampled_from("dsgr")) for _ in range(w)] for _ in range(h)]
    cells[h - 1][w - 1] = "R"
    lines = []
    for r in range(h):
        lines.append("+" + "+".join("-" if r == 0 else draw(st.sampled_from("- ")) for _ in range(w)) + "+")
        lines.append("|" + "".join(cells[r][c] + ("|" if c == w - 1 else draw(st.sampled_from("| "))) for c in range(w)))
    lines.append("+" + "+".join("-" for _ in range(w)) + "+")
    return "\n".join(lines)


@settings(max_examples=60, deadline=None)
@given(grids())
def test_random_grids_parse_or_fail_only_on_reachability(text):
    """Moves are symmetric (a wall blocks both sides) and compiled rows are distributions."""
    try:
        tmap = parse_terrain(text, path="r.map")
    except MapError as exc:
        assert [p.message.split(" cannot be reached")[0] for p in exc.problems] == [
            f"the goal at cell {parse_goal(text)}"]
        return
    for cell in tmap.cells:
        for move, landing in tmap.neighbours(cell):
            if landing != cell:
                assert (move + 2) % 4 in [m for m, back in tmap.neighbours(landing) if back == cell]
    task = compile_model(ground_model(tmap), GAMMA, registry=AbstractRegistry(TERRAIN))
    sums = np.asarray(task.T.sum(axis=1)).reshape(task.n_states, 4)
    np.testing.assert_allclose(sums[~task.terminal], 1.0)
    assert not sums[task.terminal].any()


def parse_goal(text: str) -> tuple[int, int]:
    lines = text.split("\n")
    return (len(lines) // 2 - 1, len(lines[0]) // 2 - 1)


def test_no_break_and_zero_width_characters_are_refused():
    assert problems(TASK1.replace("|d s R|", "|d\u00a0s R|")) == [
        "t.map:3:3: blank U+00A0 (NO-BREAK SPACE): only spaces and tabs separate words"]
    assert problems(TASK1.replace("+-+-+-+\n|d", "+-+-+-+\u3000\n|d")) == [
        "t.map:2:8: blank U+3000 (IDEOGRAPHIC SPACE): only spaces and tabs separate words"]
    assert problems(TASK1.replace("|g g r|", "|g g r|\u200b")) == [
        "t.map:5:8: invisible character U+200B (ZERO WIDTH SPACE): only spaces and tabs separate words"]
    assert parse_terrain(TASK1.replace("a comment", "a\u00a0comment")).goal == (0, 2)


def test_a_navigation_map_is_named_as_one_in_one_line():
    from absprob.domains.navigation import shipped_maps

    text = shipped_maps()["fv2006"].read_text()
    first = next(n for n, line in enumerate(text.splitlines(), 1) if line.strip() and not line.startswith(";"))
    assert problems(text) == [f"t.map:{first}:1: this is a navigation map (walls #, rooms ., corridors :, doors d; "
                              "docs/map-format.md), not a terrain map (docs/tutorial.md)"]
    assert len(problems("+-+-+\n|d R|\n+-+-+\ngoal G 0 1\n")) == 1  # a goal directive alone tells it


@pytest.mark.parametrize("text", [
    "AWS_SECRET=abcdefghijklmnop\nPASSWORD=hunter2\n",
    "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n" * 500,
])
def test_a_file_that_is_no_terrain_map_is_refused_in_one_line_without_its_content(text):
    from absprob.domains.terrain.mapfile import NOT_A_MAP

    [line] = problems(text)
    assert line == f"t.map:1:1: {NOT_A_MAP}"
    assert not any(secret in line for secret in ("AWS", "abcdef", "hunter2", "root", "bash"))


def test_a_line_of_another_file_inside_a_terrain_grid_is_reported_without_its_content():
    text = "+-+-+\n|d R|\nQWXYZ\n|s s|\n+-+-+\n"  # a line of the grid's width, of no grid
    lines = problems(text)
    assert "t.map:3:1: not a grid line: mostly characters outside + - | and the cells d s g r R; not shown" in lines
    assert not any(ch in line for line in lines for ch in "QWXYZ")
