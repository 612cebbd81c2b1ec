"""The map format: the shipped maps against docs/map-format.md, and every validation rule's message."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from absprob.domains.navigation import load_map, parse_map, shipped_maps
from absprob.domains.base import DELTAS, MOVES
from absprob.domains.navigation.mapfile import Goal
from absprob.errors import FileFormatError, MapError, ParameterError

# the paper's maps (docs/map-format.md), 0-based (row, column), inclusive rectangles (rows x columns)
FV_ROOMS = [
    (1, 3, 1, 5), (1, 3, 7, 11), (1, 3, 13, 16), (1, 3, 18, 22), (5, 8, 1, 3),
    (5, 7, 20, 22), (8, 9, 8, 15), (9, 12, 20, 22), (10, 12, 1, 3), (11, 12, 8, 10),
    (11, 12, 12, 15), (17, 19, 1, 4), (17, 19, 6, 11), (17, 19, 13, 16), (17, 19, 18, 22),
]
FV_CORRIDOR = [(5, 6, 5, 18), (7, 13, 5, 6), (7, 13, 17, 18), (14, 15, 1, 22)]
FV_DOORS = [
    (2, 17), (4, 5), (4, 9), (4, 13), (6, 19), (7, 10), (8, 4), (11, 4), (12, 16),
    (13, 9), (13, 21), (16, 2), (16, 7), (16, 15), (18, 17),
]


def rectangle(r0: int, r1: int, c0: int, c1: int) -> set[tuple[int, int]]:
    return {(r, c) for r in range(r0, r1 + 1) for c in range(c0, c1 + 1)}


@pytest.fixture(scope="module")
def fv():
    return load_map("fv2006")


@pytest.fixture(scope="module")
def new():
    return load_map("newdomain")


def problems(text: str) -> list[str]:
    """The problem lines of the MapError that parsing ``text`` (as file t.map) must raise."""
    with pytest.raises(MapError) as info:
        parse_map(text, path="t.map")
    lines = str(info.value).split("\n")
    assert lines == [str(p) for p in info.value.problems]
    return lines


# a valid little map: a room of 4 cells, a door at (2, 3), a corridor of 4 cells
SMALL = "#######\n#..#::#\n#..d::#\n#######\n"


# --- the shipped maps ----------------------------------------------------------------------

def test_shipped_maps_are_the_two_files():
    maps = shipped_maps()
    assert sorted(maps) == ["fv2006", "newdomain"]
    assert all(p.is_file() and p.suffix == ".map" for p in maps.values())


def test_fv2006_sizes(fv):
    assert (fv.name, fv.height, fv.width) == ("fv2006", 21, 24)
    assert len(fv.cells) == 286
    assert list(fv.cells) == sorted(fv.cells)
    assert len(fv.rooms) == 15 and len(fv.corridors) == 1 and len(fv.doors) == 15
    assert len(fv.corridors[0].cells) == 100


def test_fv2006_rooms_and_corridor_are_the_spec_rectangles(fv):
    assert [set(room.cells) for room in fv.rooms] == [rectangle(*r) for r in FV_ROOMS]  # row-major order
    assert [room.index for room in fv.rooms] == list(range(15))
    assert set(fv.corridors[0].cells) == set().union(*(rectangle(*r) for r in FV_CORRIDOR))
    assert set(fv.cells) == set().union(*(rectangle(*r) for r in FV_ROOMS + FV_CORRIDOR))
    assert fv.places == fv.rooms + fv.corridors


def test_fv2006_doors_are_the_spec_cells(fv):
    assert [d.cell for d in fv.doors] == sorted(FV_DOORS)
    assert [d.name for d in fv.doors] == [f"d{i}" for i in range(1, 16)]
    assert fv.door_at((2, 17)).approach == ((2, 16), (2, 18))  # W, E
    assert fv.door_at((4, 5)).approach == ((3, 5), (5, 5))  # N, S
    assert fv.door_at((2, 16)) is None
    for d in fv.doors:
        assert fv.kind(d.cell) == "d"
        assert all(fv.is_free(c) for c in d.approach)


def test_fv2006_goals_are_distinct_room_cells_in_every_room(fv):
    sources, targets = fv.goals_by_role("source"), fv.goals_by_role("target")
    assert [g.name for g in sources] == [f"S{i}" for i in range(1, 21)]
    assert [g.name for g in targets] == [f"T{i}" for i in range(1, 16)]
    assert fv.goals == sources + targets and fv.goals_by_role("goal") == ()
    cells = [g.cell for g in fv.goals]
    assert len(set(cells)) == 35
    assert all(fv.is_room(c) for c in cells)
    approach = {c for d in fv.doors for c in d.approach}
    assert not approach & set(cells)
    rooms_of = {role: {fv.place_of(g.cell).index for g in fv.goals_by_role(role)} for role in ("source", "target")}
    assert rooms_of["source"] | rooms_of["target"] == set(range(15))
    assert len(rooms_of["source"] & rooms_of["target"]) >= 5
    assert all(g.line > 0 for g in fv.goals)


def test_fv2006_moves_cross_doors(fv):
    # from (3, 5): N inside the room, S through door (4, 5) into the corridor, W; E is a wall
    assert fv.neighbours((3, 5)) == [(0, (2, 5)), (2, (5, 5)), (3, (3, 4))]
    assert (1, (2, 18)) in fv.neighbours((2, 16))
    assert (3, (2, 16)) in fv.neighbours((2, 18))
    for d in fv.doors:
        a, b = d.approach
        move = MOVES.index("S") if a[0] != b[0] else MOVES.index("E")
        assert (move, b) in fv.neighbours(a)
        assert ((move + 2) % 4, a) in fv.neighbours(b)
    assert fv.neighbours((1, 1)) == [(1, (1, 2)), (2, (2, 1))]


def test_directions(fv):
    assert MOVES == ("N", "E", "S", "W")
    assert DELTAS == ((-1, 0), (0, 1), (1, 0), (0, -1))


def test_lookups_reject_bad_cells_and_goals(fv):
    assert fv.kind((0, 0)) == "#" and fv.kind((1, 1)) == "." and fv.kind((5, 5)) == ":"
    with pytest.raises(ParameterError, match=r"cell \(0, 0\) of map fv2006 is not a room or corridor cell"):
        fv.place_of((0, 0))
    with pytest.raises(ParameterError, match=r"outside map fv2006 \(21 rows x 24 columns\)"):
        fv.kind((21, 0))
    with pytest.raises(ParameterError) as info:
        fv.goal("X9")
    assert str(info.value).startswith("unknown goal 'X9' on map fv2006; its goals are S1, S2, S3, ")
    assert str(info.value).endswith(", T14, T15")
    assert fv.goal("T3") == Goal("T3", 3, 15, "target", fv.goal("T3").line)
    assert not fv.is_free((-1, 0)) and fv.door_at((99, 99)) is None


def test_newdomain_validates_and_is_larger(new, fv):
    assert new.name == "newdomain"
    targets = new.goals_by_role("target")
    assert [g.name for g in targets] == [f"T{i}" for i in range(1, 11)] and new.goals == targets
    assert len({new.place_of(g.cell) for g in targets}) == 10
    assert all(new.is_room(g.cell) for g in targets)
    assert new.height > fv.height and new.width > fv.width and len(new.cells) > len(fv.cells)
    assert len(new.rooms) > len(fv.rooms) and len(new.corridors) >= 2
    kinds = {tuple(sorted(new.place_of(c).kind for c in d.approach)) for d in new.doors}
    assert kinds == {("room", "room"), ("corridor", "room"), ("corridor", "corridor")}


def test_loading_a_copy_gives_the_same_map(tmp_path, fv):
    text = shipped_maps()["fv2006"].read_text()
    copy = tmp_path / "copy.map"
    copy.write_text(text)
    loaded = load_map(copy)
    assert loaded.path == str(copy)
    assert dataclasses.replace(loaded, path=fv.path) == fv
    assert dataclasses.replace(parse_map(text), path=fv.path) == fv
    assert load_map(str(copy)) == loaded


def test_display_name_defaults(tmp_path):
    assert parse_map(SMALL).name == "map"
    assert parse_map(SMALL, name="given").name == "given"
    assert parse_map("name house ; a comment\n" + SMALL, name="given").name == "house"
    path = tmp_path / "cellar.map"
    path.write_text(SMALL)
    assert load_map(path).name == "cellar"


def test_small_map_structure():
    m = parse_map("; a comment\n\n" + SMALL + "\n  goal G 1 1 ; trailing\nsource S 2 2\n")
    assert m.path == "<string>"
    assert m.grid == tuple(SMALL.split())
    assert [p.kind for p in m.places] == ["room", "corridor"]
    assert m.doors[0].name == "d1" and m.doors[0].approach == ((2, 2), (2, 4))
    assert m.goals == (Goal("G", 1, 1, "goal", 8), Goal("S", 2, 2, "source", 9))
    assert m.neighbours((2, 2)) == [(0, (1, 2)), (1, (2, 4)), (3, (2, 1))]


def test_dash_walls_crlf_and_trailing_spaces():
    m = parse_map("-------   \r\n|..#::#\r\n".replace("|", "-") + "-..d::-\r\n-------\r\ngoal G 1 1\r\n")
    assert m.grid[0] == "-------" and m.kind((0, 0)) == "#" and len(m.cells) == 8


# --- one test per validation rule -----------------------------------------------------------

def test_ragged_row():
    assert problems("#######\n#..#::#\n#..d::##\n#######\n") == [
        "t.map:3:8: row has 8 columns, the first row has 7"
    ]
    assert problems("#######\n#..#::#\n#..d:\n#######\n") == ["t.map:3:6: row has 5 columns, the first row has 7"]


HINT = " (walls are # or -, rooms ., corridors :, doors d)"


def test_unknown_character():
    assert problems("#######\n#.x#::#\n#..d::#\n#######\n") == [f"t.map:2:3: unknown character 'x'{HINT}"]
    assert problems("#######\n#. #::#\n#..d::#\n#######\n") == [f"t.map:2:3: unknown character ' '{HINT}"]
    assert problems(" ######\n#..#::#\n") == [f"t.map:1:1: unknown character ' '{HINT}"]


def test_not_closed_by_walls():
    assert problems("#######\n...#::#\n#..d::#\n#######\n") == [
        "t.map:2:1: the map is not closed by walls: border cell is '.'"
    ]
    assert problems("#######\n#..#:::\n#..d::#\n###-#:#\n") == [
        "t.map:2:7: the map is not closed by walls: border cell is ':'",
        "t.map:4:6: the map is not closed by walls: border cell is ':'",
    ]


def test_door_needs_two_opposite_free_sides_and_two_walls():
    assert problems("#######\n#.....#\n#..d..#\n#.....#\n#######\n") == [
        "t.map:3:4: door at (2, 3) must join two room or corridor cells on opposite sides "
        "(N and S, or W and E) with walls on the other two sides; "
        "here N is a room, E is a room, S is a room, W is a room"
    ]
    assert problems("#####\n#..d#\n#####\n") == [
        "t.map:2:4: door at (1, 3) must join two room or corridor cells on opposite sides "
        "(N and S, or W and E) with walls on the other two sides; "
        "here N is a wall, E is a wall, S is a wall, W is a room"
    ]
    assert problems("#######\n#..dd:#\n#######\n")[0].endswith(
        "here N is a wall, E is a door, S is a wall, W is a room"
    )


def test_room_touching_corridor():
    assert problems("######\n#..::#\n######\n") == [
        "t.map:2:3: room cell (1, 2) touches corridor cell (1, 3) with no door between them"
    ]


def test_goal_outside_the_grid():
    assert problems(SMALL + "goal G  9 1\n") == [
        "t.map:5:9: goal G at (9, 1) is outside the grid (4 rows x 7 columns: rows 0-3, columns 0-6)"
    ]
    assert problems(SMALL + "goal G -1 1\n") == [
        "t.map:5:8: goal G at (-1, 1) is outside the grid (4 rows x 7 columns: rows 0-3, columns 0-6)"
    ]


def test_goal_on_a_cell_that_is_not_a_room():
    assert problems(SMALL + "goal G 0 0\n") == [
        "t.map:5:8: goal G at (0, 0) is on a wall cell '#'; goals must be room cells '.'"
    ]
    assert problems(SMALL + "target T1 2 3\n") == [
        "t.map:5:11: goal T1 at (2, 3) is on a door cell 'd'; goals must be room cells '.'"
    ]
    assert problems(SMALL + "source S1 1 4\n") == [
        "t.map:5:11: goal S1 at (1, 4) is on a corridor cell ':'; goals must be room cells '.'"
    ]


def test_goal_names_are_unique():
    assert problems(SMALL + "goal G 1 1\n; comment\nsource G 2 2\n") == [
        "t.map:7:8: goal G is defined twice (first at line 5)"
    ]
    assert problems(SMALL + "goal G 1 1\ngoal G 1 2\ngoal G 2 1\n") == [
        "t.map:6:6: goal G is defined twice (first at line 5)",
        "t.map:7:6: goal G is defined twice (first at line 5)",
    ]


def test_goals_are_on_distinct_cells():
    assert problems(SMALL + "source S2 1 1\ntarget T3 1 1\n") == [
        "t.map:6:11: goal T3 is on the same cell as goal S2 (line 5)"
    ]


def test_every_goal_reachable_from_every_cell():
    assert problems("#######\n#..#..#\n#######\ngoal G 1 1\n") == [
        "t.map:4:8: goal G at (1, 1) cannot be reached from 2 cells, e.g. (1, 4), (1, 5)"
    ]
    assert problems("##########\n#..#.#..:#\n##########\ngoal G 1 1\n") == [
        "t.map:2:8: room cell (1, 7) touches corridor cell (1, 8) with no door between them",
        "t.map:4:8: goal G at (1, 1) cannot be reached from 4 cells, e.g. (1, 4), (1, 6), (1, 7)",
    ]
    assert problems("######\n#..#.#\n######\nsource A 1 4\n") == [
        "t.map:4:10: goal A at (1, 4) cannot be reached from 2 cells, e.g. (1, 1), (1, 2)"
    ]
    assert problems("#####\n#.#.#\n#####\ngoal G 1 1\n") == [
        "t.map:4:8: goal G at (1, 1) cannot be reached from 1 cell, e.g. (1, 3)"
    ]


def test_grid_is_one_block():
    assert problems(SMALL + "\n#######\n") == [
        "t.map:6:1: a second grid block starts here (the grid must be one block of lines)"
    ]
    assert problems("#######\n#..#::#\n; a comment\n#..d::#\n#######\n") == [
        "t.map:4:1: a second grid block starts here (the grid must be one block of lines)"
    ]
    assert problems(SMALL + "goal G 1 1\n#######\n\n#######\n") == [
        "t.map:6:1: a second grid block starts here (the grid must be one block of lines)",
        "t.map:8:1: a second grid block starts here (the grid must be one block of lines)",
    ]


def test_directive_errors():
    known = "(the directives are source, target, goal, name)"
    expected = "t.map:5:1: expected 'goal NAME ROW COL', got {} words after 'goal'"
    assert problems(SMALL + "goal;G 1 1\n") == [expected.format(0)]
    assert problems(SMALL + "  start G 1 1\n") == [f"t.map:5:3: unknown directive 'start' {known}"]
    assert problems(SMALL + "wall\n") == [f"t.map:5:1: unknown directive 'wall' {known}"]
    assert problems(SMALL + "goal G 1 ; no column\n") == [expected.format(2)]
    assert problems(SMALL + "target T 1 x\n") == ["t.map:5:12: COL of goal T must be a whole number, got 'x'"]
    assert problems(SMALL + "source 1S 1.5 1\n") == [
        "t.map:5:8: goal name '1S' must be a letter followed by letters, digits or '_'",
        "t.map:5:11: ROW of goal 1S must be a whole number, got '1.5'",
    ]
    assert problems("name a b\n" + SMALL) == ["t.map:1:1: expected 'name NAME', got 2 words after 'name'"]
    assert problems("name a\n" + SMALL + "name b\n") == ["t.map:6:1: the map name is set twice (first at line 1)"]


def test_all_problems_of_a_file_are_reported_at_once():
    # character problems stop the geometry checks, but not the directive checks
    assert problems("#######\n#..#::#\n#.?d::#\n#######\ngoal G 1 1\ngoal G 1 2\nfoo 1\n") == [
        f"t.map:3:3: unknown character '?'{HINT}",
        "t.map:6:6: goal G is defined twice (first at line 5)",
        "t.map:7:1: unknown directive 'foo' (the directives are source, target, goal, name)",
    ]
    # with a clean grid, every geometry rule runs
    text = "##########\n#..#.::#.#\n#..d...#.#\n####.#####\n" + "".join(
        f"goal {name} {cell}\n" for name, cell in [("A", "0 0"), ("B", "1 1"), ("C", "1 1"), ("D", "9 9")]
    )
    assert problems(text) == [
        "t.map:2:5: room cell (1, 4) touches corridor cell (1, 5) with no door between them",
        "t.map:3:6: room cell (2, 5) touches corridor cell (1, 5) with no door between them",
        "t.map:3:7: room cell (2, 6) touches corridor cell (1, 6) with no door between them",
        "t.map:4:5: the map is not closed by walls: border cell is '.'",
        "t.map:5:8: goal A at (0, 0) is on a wall cell '#'; goals must be room cells '.'",
        "t.map:6:8: goal B at (1, 1) cannot be reached from 2 cells, e.g. (1, 8), (2, 8)",
        "t.map:7:8: goal C is on the same cell as goal B (line 6)",
        "t.map:8:8: goal D at (9, 9) is outside the grid (4 rows x 10 columns: rows 0-3, columns 0-9)",
    ]


def test_no_grid():
    assert problems("") == ["t.map: the file has no grid"]
    assert problems("; only a comment\n\ngoal G 1 1\n") == ["t.map: the file has no grid"]
    with pytest.raises(MapError, match=r"^<string>: the file has no grid$"):
        parse_map("   \n")


def test_no_free_cell():
    assert problems("; all walls\n###\n#-#\n###\n") == [
        "t.map:2:1: the map has no room or corridor cell: there is nowhere for the agent to be"
    ]


def test_empty_file(tmp_path):
    path = tmp_path / "empty.map"
    path.write_text("")
    with pytest.raises(MapError) as info:
        load_map(path)
    assert str(info.value) == f"{path}: the file has no grid"


def test_missing_file(tmp_path):
    missing = tmp_path / "nowhere.map"
    with pytest.raises(MapError) as info:
        load_map(missing)
    assert str(info.value) == (
        f"{missing}: no such map file or shipped map name: {missing} (shipped maps: fv2006, newdomain)"
    )
    with pytest.raises(MapError, match=r"no such map file or shipped map name: fv2007 \(shipped maps: "):
        load_map("fv2007")
    with pytest.raises(MapError, match="cannot read the map file: it is a folder"):
        load_map(tmp_path)  # a folder is not a map file


def test_map_error_is_a_file_format_value_error():
    with pytest.raises(ValueError) as info:
        parse_map("#x#\n", path="t.map")
    assert isinstance(info.value, FileFormatError)
    assert [(p.where.path, p.where.line, p.where.column) for p in info.value.problems] == [("t.map", 1, 2)]


def test_non_utf8_file(tmp_path):
    path = tmp_path / "latin.map"
    path.write_bytes(b"#\xe9#\n")
    with pytest.raises(MapError, match=r"latin\.map:1:2: the map file is not UTF-8 text: byte 0xe9"):
        load_map(Path(path))


@settings(max_examples=300, deadline=None)
@given(st.text(alphabet="#-.:d \n;x", max_size=80) | st.lists(st.sampled_from(
    ["#####", "#...#", "#.d.#", "#:::#", "#.#.#", "", "; c", "goal G 1 1", "source S 2 3", "target T 9 9",
     "name n", "goal G", "foo 1"]), max_size=8).map("\n".join))
def test_any_text_either_parses_or_raises_map_error(text):
    try:
        m = parse_map(text, path="t.map")
    except MapError as err:
        assert err.problems and all(str(p).startswith("t.map") for p in err.problems)
    else:
        assert m.height >= 3 and all(len(row) == m.width for row in m.grid)
        assert all(m.is_room(g.cell) for g in m.goals)


@given(st.integers(3, 12), st.integers(3, 12), st.data())
def test_any_closed_room_parses(height, width, data):
    assume((height - 2) * (width - 2) > 1)  # a goal needs another cell to start from
    grid = ["#" * width] + ["#" + "." * (width - 2) + "#"] * (height - 2) + ["#" * width]
    r, c = data.draw(st.integers(1, height - 2)), data.draw(st.integers(1, width - 2))
    m = parse_map("\n".join(grid) + f"\ngoal G {r} {c}\n")
    assert len(m.cells) == (height - 2) * (width - 2) and len(m.rooms) == 1 and m.corridors == ()
    assert m.goal("G").cell == (r, c)
    assert sum(len(m.neighbours(cell)) for cell in m.cells) == 2 * (
        (height - 2) * (width - 3) + (height - 3) * (width - 2)
    )


def test_the_map_name_is_a_safe_file_name():
    # a map's name names the files a run writes for it (placed maps): never a path
    rule = ("is not a safe file name ({}): use at most 64 ASCII letters, digits, '_', '-' or '.', "
            "not starting with '.' or '-'")
    assert problems("name ../ESCAPED\n" + SMALL) == ["t.map:1:6: map name '../ESCAPED' " + rule.format("it contains a path separator")]
    assert problems("name /abs\n" + SMALL) == ["t.map:1:6: map name '/abs' " + rule.format("it contains a path separator")]
    assert problems("name .hidden\n" + SMALL) == ["t.map:1:6: map name '.hidden' " + rule.format("it starts with '.'")]
    assert problems("name x*y\n" + SMALL) == ["t.map:1:6: map name 'x*y' " + rule.format("it contains '*' (U+002A)")]
    assert parse_map("name house-2.v1_b ; a comment\n" + SMALL).name == "house-2.v1_b"


@pytest.mark.parametrize(("text", "expected"), [
    ("name\u00a0house\n" + SMALL, ["t.map:1:5: blank U+00A0 (NO-BREAK SPACE): only spaces and tabs separate words"]),
    (SMALL + "goal\u3000G 1 1\n", ["t.map:5:5: blank U+3000 (IDEOGRAPHIC SPACE): only spaces and tabs separate words"]),
    ("name ho\u200buse\n" + SMALL,
     ["t.map:1:8: invisible character U+200B (ZERO WIDTH SPACE): only spaces and tabs separate words"]),
    (SMALL.replace("::#\n", "::#\u00a0\n", 1),  # after a grid row, where stripping the line would drop it unseen
     ["t.map:2:8: blank U+00A0 (NO-BREAK SPACE): only spaces and tabs separate words"]),
])
def test_no_break_and_zero_width_characters_are_refused(text, expected):
    assert problems(text) == expected


def test_no_break_spaces_in_comments_are_kept():
    assert parse_map("; a comment\u00a0with\u3000blanks\nname house\n" + SMALL + "goal G 1 1 ;\u200b\n").name == "house"


@pytest.mark.parametrize("text", [
    "AWS_SECRET=abcdefghijklmnop\nPASSWORD=hunter2\n",
    "root:x:0:0:root:/root:/bin/bash\ndaemon:x:1:1:daemon:/usr/sbin:/usr/sbin/nologin\n" * 500,
    "; a comment first\n\nexport TOKEN=s3cr3t-value\n",
])
def test_a_file_that_is_no_map_is_refused_in_one_line_without_its_content(text):
    from absprob.domains.navigation.mapfile import NOT_A_MAP

    [line] = problems(text)
    assert line.endswith(NOT_A_MAP) and line.startswith("t.map:")
    assert not any(secret in line for secret in ("AWS", "abcdef", "hunter2", "root", "bash", "TOKEN", "s3cr3t"))


def test_a_maps_error_lists_at_most_fifty_problems():
    from absprob.domains.navigation.mapfile import MAX_PROBLEMS

    row = "#" + "." * 20 + "x" + "#"  # mostly the grid's characters: a map with typos, reported one by one
    text = "#" * 23 + "\n" + "\n".join([row] * 70) + "\n" + "#" * 23 + "\n"
    lines = problems(text)
    assert MAX_PROBLEMS == 50 and len(lines) == 51
    assert all("unknown character 'x'" in line for line in lines[:50])
    assert lines[50] == "t.map: and 20 more problems, not listed"


def test_an_unknown_directive_quotes_at_most_a_few_characters():
    text = "#######\n#..#::#\n#..d::#\n#######\nAKIAIOSFODNN7EXAMPLE 1 2\n"
    [line] = problems(text)
    assert "unknown directive 'AKIAIOSF'... (20 characters)" in line and "EXAMPLE" not in line


def test_a_line_of_another_file_after_a_grid_line_is_reported_without_its_content():
    # the first line passes for a grid row; the lines after it are no grid's and are not quoted
    text = "#######\nAWS_SECRET=abcdefghijklmnop\n#######\n"
    lines = problems(text)
    assert lines[0] == "t.map:2:1: not a grid line: mostly characters outside # - . : d; not shown"
    assert not any(secret in line for line in lines for secret in ("AWS", "abcdef", "SECRET"))
