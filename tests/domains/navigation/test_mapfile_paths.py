"""The two geometry checks of the map validator agree: pure Python (small grids, no numpy or
SciPy to import) and arrays (large grids) find the same problems in the same order, and the
same places, doors and counts."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from absprob.domains.navigation import mapfile, shipped_maps
from absprob.domains.navigation.generate import building
from absprob.errors import MapError


def outcome(text: str, monkeypatch, small: bool):
    """What parsing and checking ``text`` gives with one of the two geometry checks."""
    monkeypatch.setattr(mapfile, "GEOMETRY", "python" if small else "arrays")
    try:
        checked = mapfile._validate(text, "t.map", "t")
    except MapError as error:
        return [str(p) for p in error.problems]
    navmap = mapfile.parse_map(text, "t.map", "t")
    layout = checked.layout
    return (navmap.cells, navmap.places, navmap.doors, navmap.goals,
            (layout.states, layout.n_rooms, layout.n_corridors, layout.doors))


def assert_same(text: str, monkeypatch) -> object:
    small, arrays = outcome(text, monkeypatch, True), outcome(text, monkeypatch, False)
    assert small == arrays
    return small


def test_auto_checks_small_grids_in_python_unless_scipy_is_loaded(monkeypatch):
    calls = []
    monkeypatch.setattr(mapfile, "_check_geometry_small", lambda *a: calls.append("python"))
    monkeypatch.setattr(mapfile, "_check_geometry_arrays", lambda *a: calls.append("arrays"))
    import scipy.ndimage  # noqa: F401
    import scipy.sparse.csgraph  # noqa: F401

    mapfile._check_geometry(["###"] * 3, 1, [], {}, None)
    monkeypatch.delitem(__import__("sys").modules, "scipy.ndimage")
    mapfile._check_geometry(["###"] * 3, 1, [], {}, None)
    monkeypatch.setattr(mapfile, "SMALL_GRID", 8)
    mapfile._check_geometry(["###"] * 3, 1, [], {}, None)
    assert calls == ["arrays", "python", "arrays"]


@pytest.mark.parametrize("name", sorted(shipped_maps()))
def test_shipped_maps(name, monkeypatch):
    result = assert_same(shipped_maps()[name].read_text(), monkeypatch)
    assert isinstance(result, tuple)  # valid


@pytest.mark.parametrize("size", [300, 3000])
def test_generated_buildings(size, monkeypatch):
    assert isinstance(assert_same(building(size, seed=1, sources=5, targets=2), monkeypatch), tuple)


BROKEN = [
    "#####\n#..:#\n#####\ngoal G 1 1\n",  # room touches corridor
    "#####\n#.#.#\n#####\ngoal G 1 1\n",  # unreachable
    "#####\n#.d.#\n#####\ngoal G 1 1\ngoal H 1 3\n",  # door needs walls N and S: it has them
    "#.###\n#.d.#\n##.##\ngoal G 1 1\n",  # open border, bad door
    "###\n#.#\n###\ngoal G 1 1\n",  # the only free cell
    "#####\n#####\n#####\n",  # no free cell
    "#######\n#..#::#\n#..d::#\n#..#::#\n###d###\n#.....#\n#######\ngoal A 1 1\ngoal B 5 5\n",
    ".\n",
    "d\n",
    "#\n.\nd\n:\n",
]


@pytest.mark.parametrize("text", BROKEN)
def test_broken_maps(text, monkeypatch):
    assert_same(text, monkeypatch)


@settings(max_examples=300, deadline=None)
@given(st.integers(1, 9), st.integers(1, 9), st.data())
def test_any_grid(height, width, data):
    rows = data.draw(st.lists(st.text(alphabet="#-.:d", min_size=width, max_size=width), min_size=height,
                              max_size=height))
    goals = data.draw(st.lists(st.tuples(st.integers(-1, height), st.integers(-1, width)), max_size=3))
    text = "\n".join(rows + [f"goal G{k} {r} {c}" for k, (r, c) in enumerate(goals)]) + "\n"
    with pytest.MonkeyPatch.context() as monkeypatch:
        assert_same(text, monkeypatch)


@settings(max_examples=100, deadline=None)
@given(st.integers(3, 12), st.integers(3, 12), st.data())
def test_any_walled_grid(height, width, data):
    inner = data.draw(st.lists(st.text(alphabet="##.:d", min_size=width - 2, max_size=width - 2),
                               min_size=height - 2, max_size=height - 2))
    rows = ["#" * width] + [f"#{row}#" for row in inner] + ["#" * width]
    cells = [(r, c) for r in range(height) for c in range(width) if rows[r][c] == "."]
    goals = data.draw(st.lists(st.sampled_from(cells), max_size=3, unique=True)) if cells else []
    text = "\n".join(rows + [f"goal G{k} {r} {c}" for k, (r, c) in enumerate(goals)]) + "\n"
    with pytest.MonkeyPatch.context() as monkeypatch:
        assert_same(text, monkeypatch)


@pytest.mark.parametrize("control", ["\x80", "\x1b", "\r"])
def test_a_control_character_in_the_grid_is_one_problem_in_both_checks(monkeypatch, control):
    # the control character is reported with its line; the geometry checks (whose array path
    # reads the grid as ASCII) are not run on a grid holding one
    text = f"{control}###\n#..#\n#..#\n####\nsource G0 1 1\n"
    problems = assert_same(text, monkeypatch)
    assert isinstance(problems, list) and len(problems) == 1
    assert problems[0].startswith("t.map:1:1: control character U+")
