"""The navigation text map format (docs/map-format.md): parser, validator and NavMap.

A map is a block of grid lines plus goal lines. The parser collects every problem of a file
before raising one MapError, so that a user fixes a broken map in one pass, and a NavMap that
exists is known to be usable: closed, with proper doors, every goal reachable from every cell.
"""

from __future__ import annotations

import os
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np

from ...support.checks import cut, shown
from ...support.files import control_characters, invisible_characters, is_control, is_invisible, name_problem, split_lines
from ..base import DELTAS, MOVES, Cell, read_map_text, shipped_files
from ..formats import (
    NAVIGATION_DIRECTIVES, NAVIGATION_GOAL_ROLES, NAVIGATION_WALL, TERRAIN_NOT_NAVIGATION, looks_like_terrain,
)
from ...errors import Location, MapError, ParameterError, Problem

WALL, ROOM, CORRIDOR, DOOR = NAVIGATION_WALL, ".", ":", "d"
GRID_CHARS = "#-.:d"  # '-' is a wall drawn differently; kind() reports it as '#'
_GRID_SET = frozenset(GRID_CHARS)
GOAL_ROLES, DIRECTIVES = NAVIGATION_GOAL_ROLES, NAVIGATION_DIRECTIVES
_IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]*")
_INTEGER = re.compile(r"[+-]?[0-9]+")
MAX_COORDINATE_DIGITS = 9  # a map of 10^9 rows would not fit in memory; longer numbers are not read
_WORD = {WALL: "wall", ROOM: "room", CORRIDOR: "corridor", DOOR: "door"}
_SIDE = {k: f"a {w}" for k, w in _WORD.items()} | {"outside": "outside the grid"}
_CHARACTERS = "(walls are # or -, rooms ., corridors :, doors d)"
NOT_A_MAP = ("not a navigation map: its first grid line is mostly characters outside # - . : d, and it is no "
             "directive (name, source, target); none of its content is shown")
MAX_PROBLEMS = 50
"""A map's error lists at most this many problems, then says how many more there are."""


def _grid_like(row: str) -> bool:
    """At least half of the row's characters are the grid's: a map with typos, not another file."""
    return 2 * sum(ch in _GRID_SET for ch in row) >= len(row)


@dataclass(frozen=True)
class Goal:
    """A named goal cell; the role says which task set it serves (sources build the library)."""

    name: str
    row: int
    col: int
    role: str = "goal"  # "source" | "target" | "goal"
    line: int = 0  # 1-based line of its directive, so later errors can point at it; 0 if built in code

    @property
    def cell(self) -> Cell:
        return (self.row, self.col)


@dataclass(frozen=True)
class Door:
    """A passage, not a state: a move into it from one approach cell lands on the other."""

    name: str  # "d1", "d2", ... in row-major order of door cells: the relational constants
    cell: Cell
    approach: tuple[Cell, Cell]  # the two free neighbours, in (N, S) or (W, E) order

    def other(self, cell: Cell) -> Cell:
        """The approach cell across the door from ``cell`` (one of the two approach cells)."""
        return self.approach[1] if cell == self.approach[0] else self.approach[0]


@dataclass(frozen=True)
class Place:
    """A maximal 4-connected set of room cells (a room) or of corridor cells (a corridor)."""

    kind: str  # "room" | "corridor"
    index: int  # rooms numbered 0.. in row-major order of their first cell; corridors separately
    cells: tuple[Cell, ...]  # row-major


@dataclass(frozen=True)
class NavMap:
    """A validated map: the ground states (``cells``), their places, the doors and the goals."""

    name: str
    path: str  # file path, or "<string>"
    grid: tuple[str, ...]  # the rows, exactly as validated
    height: int
    width: int
    cells: tuple[Cell, ...]  # free (room and corridor) cells, row-major: the ground states
    places: tuple[Place, ...]  # rooms first, then corridors
    doors: tuple[Door, ...]
    goals: tuple[Goal, ...]
    named: bool = field(default=False, compare=False)
    """Whether the text has a ``name`` line (else ``name`` is the fallback given to the parser)."""
    _place_at: dict = field(init=False, repr=False, compare=False)
    _door_at: dict = field(init=False, repr=False, compare=False)
    _moves: dict = field(init=False, repr=False, compare=False)
    _doors_from: dict = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        # lookups built once: the domain class asks them for every cell of every task
        place_at = {c: p for p in self.places for c in p.cells}
        door_at = {d.cell: d for d in self.doors}
        object.__setattr__(self, "_place_at", place_at)
        object.__setattr__(self, "_door_at", door_at)
        object.__setattr__(self, "_moves", {c: _moves(self.grid, door_at, c) for c in self.cells})
        doors_from: dict[Cell, list[Door]] = {}
        for d in self.doors:  # indexed by approach cell, so compile stays linear in the map size
            for c in dict.fromkeys(d.approach):
                doors_from.setdefault(c, []).append(d)
        object.__setattr__(self, "_doors_from", {c: tuple(ds) for c, ds in doors_from.items()})

    def kind(self, cell: Cell) -> str:
        """The cell's character: '#' (wall, also for '-'), '.', ':' or 'd'."""
        r, c = cell
        if not (0 <= r < self.height and 0 <= c < self.width):
            size = f"{self.height} rows x {self.width} columns"
            raise ParameterError(f"cell {cell} is outside map {self.name} ({size})")
        return _kind(self.grid, cell)

    def is_free(self, cell: Cell) -> bool:
        """True for room and corridor cells (the ground states), False elsewhere, even off the grid."""
        return cell in self._place_at

    def is_room(self, cell: Cell) -> bool:
        return self.is_free(cell) and self._place_at[cell].kind == "room"

    def place_of(self, cell: Cell) -> Place:
        if cell not in self._place_at:
            raise ParameterError(f"cell {cell} of map {self.name} is not a room or corridor cell")
        return self._place_at[cell]

    def door_at(self, cell: Cell) -> Door | None:
        return self._door_at.get(cell)

    def doors_approached_from(self, cell: Cell) -> tuple[Door, ...]:
        """The doors of which ``cell`` is an approach cell (seeAdjRoom / seeDoor need them)."""
        return self._doors_from.get(cell, ())

    def neighbours(self, cell: Cell) -> list[tuple[int, Cell]]:
        """The moves out of a free cell: (direction index into MOVES, landing cell); a move
        into a door lands on the door's far approach cell; walls give no move."""
        if cell not in self._moves:
            raise ParameterError(f"cell {cell} of map {self.name} is not a room or corridor cell")
        return list(self._moves[cell])

    @property
    def rooms(self) -> tuple[Place, ...]:
        return tuple(p for p in self.places if p.kind == "room")

    @property
    def corridors(self) -> tuple[Place, ...]:
        return tuple(p for p in self.places if p.kind == "corridor")

    def goal(self, name: str) -> Goal:
        for g in self.goals:
            if g.name == name:
                return g
        known = ", ".join(g.name for g in self.goals) or "none"
        raise ParameterError(f"unknown goal {shown(name)} on map {self.name}; its goals are {known}")

    def goals_by_role(self, role: str) -> tuple[Goal, ...]:
        if role not in GOAL_ROLES:
            raise ParameterError(f"unknown goal role {shown(role)}; the roles are {', '.join(GOAL_ROLES)}")
        return tuple(g for g in self.goals if g.role == role)


def _kind(grid: tuple[str, ...] | list[str], cell: Cell) -> str:
    r, c = cell
    if not (0 <= r < len(grid) and 0 <= c < len(grid[r])):
        return "outside"
    ch = grid[r][c]
    return WALL if ch == "-" else ch


def _moves(grid, door_at: dict[Cell, Door], cell: Cell) -> tuple[tuple[int, Cell], ...]:
    moves = []
    for move, n in enumerate(_around(cell)):
        k = _kind(grid, n)
        if k in (ROOM, CORRIDOR):
            moves.append((move, n))
        elif k == DOOR and n in door_at and cell in door_at[n].approach:
            moves.append((move, door_at[n].other(cell)))
    return tuple(moves)


def _is_directive(line: str) -> bool:
    """Directive or grid line: a known directive word, else a line of grid characters is grid,
    else an identifier-like first word makes an (unknown) directive, else a broken grid row."""
    first = re.split(r"[\s;]", line.strip(), maxsplit=1)[0]
    if first in DIRECTIVES:
        return True
    if set(line.rstrip()) <= _GRID_SET:
        return False
    return _IDENTIFIER.fullmatch(first) is not None


def parse_map(text: str, path: str = "<string>", name: str | None = None) -> NavMap:
    """Parse and validate a map; raise one MapError listing every problem found.

    ``name`` is the display name used when the text has no ``name`` directive ("map" if None).
    """
    checked = _validate(text, path, name)
    places = _places(checked.layout)
    return NavMap(
        name=checked.name,
        path=path,
        grid=checked.rows,
        height=len(checked.rows),
        width=len(checked.rows[0]),
        cells=tuple(sorted(c for p in places for c in p.cells)),
        places=places,
        doors=checked.layout.doors,
        goals=checked.goals,
        named=checked.named,
    )


@dataclass(frozen=True)
class MapCheck:
    """What ``map check`` reports of a valid map, found without building the NavMap."""

    name: str
    states: int
    rooms: int
    corridors: int
    doors: int
    goals: int


def check_map(name_or_path: str | os.PathLike) -> MapCheck:
    """Validate a map (shipped name or file) in time linear in its size; MapError if invalid."""
    text, path = read_map_text(name_or_path, shipped_maps(), "map")
    checked = _validate(text, str(path), path.stem)
    layout = checked.layout
    return MapCheck(checked.name, layout.states, layout.n_rooms, layout.n_corridors, len(layout.doors),
                    len(checked.goals))


@dataclass(frozen=True)
class _Layout:
    """The places and the doors. Large maps keep the places as label arrays (0 = not a cell of
    that kind, k = place k-1; ``room_cells`` None); small ones as lists of row-major cells
    (``room`` None), found without numpy or SciPy, whose import costs more than the check."""

    room: np.ndarray | None
    n_rooms: int
    corridor: np.ndarray | None
    n_corridors: int
    doors: tuple[Door, ...]
    states: int  # room and corridor cells
    room_cells: list[list[Cell]] | None = None
    corridor_cells: list[list[Cell]] | None = None


@dataclass(frozen=True)
class _Checked:
    name: str
    rows: tuple[str, ...]
    goals: tuple[Goal, ...]
    layout: _Layout
    named: bool = False


def _validate(text: str, path: str, name: str | None) -> _Checked:
    problems: list[Problem] = []

    def report(line: int, column: int, message: str) -> None:
        problems.append(Problem(Location(path, line, column), message))

    blocks: list[tuple[int, list[str]]] = []  # (first line, rows) of each block of grid lines
    directives: list[tuple[int, str]] = []
    previous_was_grid = False
    invisible: set[int] = set()  # lines with a blank or invisible character outside comments
    for number, raw in enumerate(split_lines(text), 1):
        for column, what in ([] if raw.isprintable() else control_characters(raw)):
            report(number, column, f"{what}: lines end with \\n or \\r\\n, and no other control character may appear")
        for column, what in ([] if raw.isascii() else invisible_characters(raw.split(";", 1)[0])):
            report(number, column, what)
            invisible.add(number)
        stripped = raw.strip()
        is_grid = bool(stripped) and not stripped.startswith(";") and not _is_directive(raw)
        if is_grid and previous_was_grid:
            blocks[-1][1].append(raw.rstrip())
        elif is_grid:
            blocks.append((number, [raw.rstrip()]))
        elif stripped and not stripped.startswith(";"):
            directives.append((number, raw))
        previous_was_grid = is_grid
    for start, _ in blocks[1:]:
        report(start, 1, "a second grid block starts here (the grid must be one block of lines)")
    first_line, rows = blocks[0] if blocks else (0, [])

    display_name, name_line = name, 0
    goals: list[Goal] = []
    columns: dict[int, int] = {}  # line of a goal directive -> column of its ROW field
    first_of_name: dict[str, Goal] = {}
    known = False  # a directive of the format among them (else no map: see below)
    for number, raw in directives:
        words = [(m.group(), m.start() + 1) for m in re.finditer(r"\S+", raw.split(";", 1)[0])]
        word, col = words[0]
        known = known or word in DIRECTIVES
        if word == "name":
            if len(words) != 2:
                report(number, col, f"expected 'name NAME', got {len(words) - 1} words after 'name'")
            elif name_line:
                report(number, col, f"the map name is set twice (first at line {name_line})")
            else:
                display_name, name_line = words[1][0], number
                if number not in invisible and (why := name_problem(display_name)):
                    report(number, words[1][1], f"map {why}")
        elif word in GOAL_ROLES:
            goal = _parse_goal(number, words, report)
            if goal is None:
                continue
            if goal.name in first_of_name:
                first = first_of_name[goal.name].line
                report(number, words[1][1], f"goal {cut(goal.name)} is defined twice (first at line {first})")
            first_of_name.setdefault(goal.name, goal)
            goals.append(goal)
            columns[number] = words[2][1]
        else:
            quoted = shown(word) if len(word) <= 12 else f"{shown(word[:8])}... ({len(word)} characters)"
            report(number, col, f"unknown directive {quoted} (the directives are {', '.join(DIRECTIVES)})")

    if looks_like_terrain(rows):  # one line, not a problem for every '+' and '|'
        raise MapError(Problem(Location(path, first_line, 1), TERRAIN_NOT_NAVIGATION), path)
    if (rows and not _grid_like(rows[0])) or (not rows and directives and not known):
        # another file named as a map: refused without quoting it
        raise MapError(Problem(Location(path, first_line or directives[0][0], 1), NOT_A_MAP), path)
    layout: _Layout | None = None
    if not rows:
        problems.append(Problem(Location(path), "the file has no grid"))
    elif _check_characters(rows, first_line, report) and len(blocks) == 1:
        layout = _check_geometry(rows, first_line, goals, columns, report)

    if problems:
        problems.sort(key=lambda p: (p.where.line, p.where.column))
        if len(problems) > MAX_PROBLEMS:  # a bounded message, whatever the file holds
            more = len(problems) - MAX_PROBLEMS
            problems = problems[:MAX_PROBLEMS] + [Problem(Location(path), f"and {more} more problems, not listed")]
        raise MapError(problems, path)
    assert layout is not None
    return _Checked(display_name or "map", tuple(rows), tuple(goals), layout, bool(name_line))


def _parse_goal(number: int, words: list[tuple[str, int]], report) -> Goal | None:
    role, col = words[0]
    if len(words) != 4:
        report(number, col, f"expected '{role} NAME ROW COL', got {len(words) - 1} words after '{role}'")
        return None
    (goal_name, name_col), *coordinates = words[1:]
    ok = True
    if not _IDENTIFIER.fullmatch(goal_name):
        report(number, name_col, f"goal name {shown(goal_name)} must be a letter followed by letters, digits or '_'")
        ok = False
    for (value, value_col), what in zip(coordinates, ("ROW", "COL")):
        if not _INTEGER.fullmatch(value):
            report(number, value_col, f"{what} of goal {cut(goal_name)} must be a whole number, got {shown(value)}")
            ok = False
        elif len(value.lstrip("+-")) > MAX_COORDINATE_DIGITS:
            report(number, value_col, f"{what} of goal {cut(goal_name)} has {len(value.lstrip('+-'))} digits, "
                                      f"beyond the size of any map (at most {MAX_COORDINATE_DIGITS})")
            ok = False
    if not ok:
        return None
    return Goal(goal_name, int(coordinates[0][0]), int(coordinates[1][0]), role, number)


def _check_characters(rows: list[str], first_line: int, report) -> bool:
    """Ragged rows and unknown characters; the geometry checks only make sense without them."""
    ok, width = True, len(rows[0])
    for r, row in enumerate(rows):
        if len(row) == width and set(row) <= _GRID_SET:
            continue
        if len(row) != width:
            ok = False
            message = f"row has {len(row)} columns, the first row has {width}"
            report(first_line + r, min(len(row), width) + 1, message)
        if not _grid_like(row):  # another file's text: said without quoting it
            ok = False
            report(first_line + r, 1, "not a grid line: mostly characters outside # - . : d; not shown")
            continue
        for c, ch in enumerate(row):
            if ch not in GRID_CHARS:
                ok = False  # control and invisible characters too: reported with their line, not again here
                if not is_control(ch) and not is_invisible(ch):
                    report(first_line + r, c + 1, f"unknown character {ch!r} {_CHARACTERS}")
    return ok


# Grids of at most this many cells (rows x columns) are checked in pure Python unless SciPy is
# already imported, larger ones with numpy and SciPy: both are linear in the map's size and find
# the same problems and places (tested), but importing scipy.ndimage and scipy.sparse takes longer
# (0.2-0.5 s) than the pure-Python check of this many cells (about 2 µs a cell, 4-10 times the arrays').
SMALL_GRID = 100_000
GEOMETRY = "auto"  # or "python", "arrays": one check whatever the size (the tests compare them)


def _check_geometry(rows, first_line, goals, columns, report) -> _Layout:
    """Border, doors, room/corridor contacts, goal cells, and the reachability of every goal,
    in time linear in the map's size."""
    if GEOMETRY == "auto":
        small = len(rows) * len(rows[0]) <= SMALL_GRID
        python = small and not ("scipy.ndimage" in sys.modules and "scipy.sparse.csgraph" in sys.modules)
    else:
        python = GEOMETRY == "python"
    if python:
        return _check_geometry_small(rows, first_line, goals, columns, report)
    return _check_geometry_arrays(rows, first_line, goals, columns, report)


def _add_door(rows, cell: Cell, doors: list[Door], at) -> bool:
    """Append the door at ``cell`` to ``doors`` (named in the order found) if it joins two room
    or corridor cells on opposite sides with walls on the other two; else report it, False."""
    sides = [_kind(rows, n) for n in _around(cell)]
    for a, b, c, d in ((0, 2, 1, 3), (3, 1, 0, 2)):  # free N-S with walls E, W; or free W-E
        if sides[a] in (ROOM, CORRIDOR) and sides[b] in (ROOM, CORRIDOR) and sides[c] == sides[d] == WALL:
            doors.append(Door(f"d{len(doors) + 1}", cell, (_around(cell)[a], _around(cell)[b])))
            return True
    found = ", ".join(f"{m} is {_SIDE[k]}" for m, k in zip(MOVES, sides))
    at(cell, f"door at {_fmt(cell)} must join two room or corridor cells on opposite sides "
             f"(N and S, or W and E) with walls on the other two sides; here {found}")
    return False


def _check_geometry_small(rows, first_line, goals, columns, report) -> _Layout:
    """_check_geometry_arrays in pure Python: the same problems in the same order."""

    def at(cell: Cell, message: str) -> None:
        report(first_line + cell[0], cell[1] + 1, message)

    _check_border_small(rows, at)
    doors, bad_doors = _doors_small(rows, at)
    _check_contacts_small(rows, at)
    rooms, corridors = _places_small(rows)
    if not rooms and not corridors:
        report(first_line, 1, "the map has no room or corridor cell: there is nowhere for the agent to be")
    placed = _check_goal_cells(rows, goals, columns, report)
    n_free = sum(len(p) for p in rooms) + sum(len(p) for p in corridors)
    if not bad_doors:  # with a broken door the reachability verdict would only repeat it
        _check_reachable_small(rows, doors, placed, n_free, columns, report)
    return _Layout(None, len(rooms), None, len(corridors), tuple(doors), n_free, rooms, corridors)


def _check_border_small(rows, at) -> None:
    """Every border cell a wall, reported row-major."""
    height, width = len(rows), len(rows[0])
    walls = (WALL, "-")
    for r in range(height):
        row = rows[r]
        for c in (range(width) if r in (0, height - 1) else (0, width - 1) if width > 1 else (0,)):
            if row[c] not in walls:
                at((r, c), f"the map is not closed by walls: border cell is {row[c]!r}")


def _doors_small(rows, at) -> tuple[list[Door], bool]:
    """The doors, named in row-major order (:func:`_add_door`), and whether any was reported."""
    doors: list[Door] = []
    bad_doors = False
    for r, row in enumerate(rows):
        c = row.find(DOOR)
        while c >= 0:
            if not _add_door(rows, (r, c), doors, at):
                bad_doors = True
            c = row.find(DOOR, c + 1)
    return doors, bad_doors


def _check_contacts_small(rows, at) -> None:
    """No room cell next to a corridor cell (they meet only through a door), row-major and in
    the order of the moves."""
    height, width = len(rows), len(rows[0])
    for r, row in enumerate(rows):
        if ROOM not in row:
            continue
        for c, ch in enumerate(row):
            if ch != ROOM:
                continue
            for dr, dc in DELTAS:
                nr, nc = r + dr, c + dc
                if 0 <= nr < height and 0 <= nc < width and rows[nr][nc] == CORRIDOR:
                    at((r, c), f"room cell {_fmt((r, c))} touches corridor cell {_fmt((nr, nc))} with no door "
                               "between them")


def _places_small(rows) -> tuple[list[list[Cell]], list[list[Cell]]]:
    """The rooms and the corridors: 4-connected components of one kind, each a row-major list
    of cells, numbered in row-major order of their first cell."""
    width = len(rows[0])
    flat = "".join(rows)
    size = len(flat)
    label = [0] * size  # k + 1 for a cell of place k of its kind
    groups: dict[str, list[list[Cell]]] = {ROOM: [], CORRIDOR: []}
    for start, ch in enumerate(flat):
        if label[start] or ch not in groups:
            continue
        members = groups[ch]
        number = len(members) + 1
        label[start] = number
        stack = [start]
        place: list[int] = []
        while stack:
            i = stack.pop()
            place.append(i)
            for j in _grid_neighbours(i, width, size):
                if not label[j] and flat[j] == ch:
                    label[j] = number
                    stack.append(j)
        place.sort()
        members.append([divmod(i, width) for i in place])
    return groups[ROOM], groups[CORRIDOR]


def _check_reachable_small(rows, doors: list[Door], goals: list[Goal], n_free: int, columns, report) -> None:
    """_check_reachable in pure Python: every free cell must reach every goal."""
    width = len(rows[0])
    component, count = _free_components(rows, doors)
    for g in goals:
        if n_free == 1:
            report(g.line, columns[g.line], f"goal {cut(g.name)} at {_fmt(g.cell)} is the only free cell: "
                   "an episode starts on another cell, so there is nowhere to start")
            continue
        mine = component[g.row * width + g.col]
        if count > 1:
            lost = [i for i, k in enumerate(component) if k >= 0 and k != mine]
            if lost:
                _report_lost(g, lost, width, columns, report)


def _free_components(rows, doors: list[Door]) -> tuple[list[int], int]:
    """The components of the free cells, linked by free neighbours (of either kind) and by
    doors: per flat index its component (-1 off the free cells), and how many there are."""
    width = len(rows[0])
    flat = "".join(rows)
    size = len(flat)
    across: dict[int, list[int]] = {}
    for d in doors:
        i, j = d.approach[0][0] * width + d.approach[0][1], d.approach[1][0] * width + d.approach[1][1]
        across.setdefault(i, []).append(j)
        across.setdefault(j, []).append(i)
    component = [-1] * size
    count = 0
    for start, ch in enumerate(flat):
        if component[start] >= 0 or ch not in (ROOM, CORRIDOR):
            continue
        component[start] = count
        stack = [start]
        while stack:
            i = stack.pop()
            for j in (*_grid_neighbours(i, width, size), *across.get(i, ())):
                if component[j] < 0 and flat[j] in (ROOM, CORRIDOR):
                    component[j] = count
                    stack.append(j)
        count += 1
    return component, count


def _grid_neighbours(i: int, width: int, size: int) -> list[int]:
    """The N, E, W, S neighbours of flat index ``i`` that are on the grid."""
    out = []
    if i >= width:
        out.append(i - width)
    c = i % width
    if c + 1 < width:
        out.append(i + 1)
    if c:
        out.append(i - 1)
    if i + width < size:
        out.append(i + width)
    return out


def _report_lost(g: Goal, lost, width: int, columns, report) -> None:
    shown = ", ".join(_fmt(divmod(int(i), width)) for i in lost[:3])
    cells_text = f"{len(lost)} cell{'s' if len(lost) > 1 else ''}, e.g. {shown}"
    report(g.line, columns[g.line], f"goal {cut(g.name)} at {_fmt(g.cell)} cannot be reached from {cells_text}")


def _check_geometry_arrays(rows, first_line, goals, columns, report) -> _Layout:
    """Border, doors, room/corridor contacts, goal cells, and the reachability of every goal;
    array operations throughout, so the time is linear in the map's size."""
    # numpy and SciPy for large maps only: a small map is checked without them, so the map commands start fast
    import numpy as np
    from scipy import ndimage

    height, width = len(rows), len(rows[0])
    grid = np.frombuffer("".join(rows).encode("ascii"), dtype=np.uint8).reshape(height, width)
    wall = (grid == ord(WALL)) | (grid == ord("-"))
    room, corridor, door = grid == ord(ROOM), grid == ord(CORRIDOR), grid == ord(DOOR)

    def at(cell: Cell, message: str) -> None:
        report(first_line + cell[0], cell[1] + 1, message)

    border = np.zeros_like(wall)
    border[[0, -1], :] = border[:, [0, -1]] = True
    for r, c in np.argwhere(border & ~wall).tolist():
        at((r, c), f"the map is not closed by walls: border cell is {rows[r][c]!r}")
    doors: list[Door] = []
    bad_doors = False
    for r0, c0 in np.argwhere(door).tolist():
        if not _add_door(rows, (r0, c0), doors, at):
            bad_doors = True
    contacts = []
    for move, (dr, dc) in enumerate(DELTAS):
        for r, c in np.argwhere(room & _shifted(corridor, dr, dc)).tolist():
            contacts.append((r, c, move))
    for r, c, move in sorted(contacts):
        n = (r + DELTAS[move][0], c + DELTAS[move][1])
        at((r, c), f"room cell {_fmt((r, c))} touches corridor cell {_fmt(n)} with no door between them")

    four = ndimage.generate_binary_structure(2, 1)
    room_labels, n_rooms = ndimage.label(room, structure=four)
    corridor_labels, n_corridors = ndimage.label(corridor, structure=four)
    if not n_rooms + n_corridors:
        report(first_line, 1, "the map has no room or corridor cell: there is nowhere for the agent to be")
    placed = _check_goal_cells(rows, goals, columns, report)
    if not bad_doors:  # with a broken door the reachability verdict would only repeat it
        _check_reachable(room | corridor, doors, placed, columns, report)
    states = int(np.count_nonzero(room_labels) + np.count_nonzero(corridor_labels))
    return _Layout(room_labels, int(n_rooms), corridor_labels, int(n_corridors), tuple(doors), states)


def _shifted(mask: np.ndarray, dr: int, dc: int) -> np.ndarray:
    """out[r, c] = mask[r + dr, c + dc] (False off the grid)."""
    # numpy and SciPy for large maps only: a small map is checked without them, so the map commands start fast
    import numpy as np

    out = np.zeros_like(mask)
    h, w = mask.shape
    out[max(0, -dr):h - max(0, dr), max(0, -dc):w - max(0, dc)] = mask[max(0, dr):h - max(0, -dr), max(0, dc):w - max(0, -dc)]
    return out


def _check_goal_cells(rows, goals: list[Goal], columns, report) -> list[Goal]:
    """Each goal on its own room cell; returns the goals that are."""
    height, width = len(rows), len(rows[0])
    first_on_cell: dict[Cell, Goal] = {}
    for g in goals:
        where = (g.line, columns[g.line])
        if not (0 <= g.row < height and 0 <= g.col < width):
            report(*where, f"goal {cut(g.name)} at {_fmt(g.cell)} is outside the grid ({height} rows x {width} "
                           f"columns: rows 0-{height - 1}, columns 0-{width - 1})")
        elif (k := _kind(rows, g.cell)) != ROOM:
            report(*where, f"goal {cut(g.name)} at {_fmt(g.cell)} is on a {_WORD[k]} cell "
                           f"{rows[g.row][g.col]!r}; goals must be room cells '.'")
        elif g.cell in first_on_cell:
            other = first_on_cell[g.cell]
            report(*where, f"goal {cut(g.name)} is on the same cell as goal {other.name} (line {other.line})")
        else:
            first_on_cell[g.cell] = g
    return list(first_on_cell.values())


def _check_reachable(free: np.ndarray, doors: list[Door], goals: list[Goal], columns, report) -> None:
    """Every free cell must reach every goal, or some task has states with no way to the goal.
    Moves between free cells and through doors go both ways, so the cells a goal is reached
    from are its connected component."""
    # numpy and SciPy for large maps only: a small map is checked without them, so the map commands start fast
    import numpy as np
    from scipy import sparse
    from scipy.sparse import csgraph

    height, width = free.shape
    index = np.full(free.shape, -1, dtype=np.int64)
    cells = np.flatnonzero(free)  # row-major
    index.flat[cells] = np.arange(len(cells))
    pairs = [np.stack([index[:, :-1][free[:, :-1] & free[:, 1:]], index[:, 1:][free[:, :-1] & free[:, 1:]]]),
             np.stack([index[:-1, :][free[:-1, :] & free[1:, :]], index[1:, :][free[:-1, :] & free[1:, :]]]),
             np.array([[index[d.approach[0]] for d in doors], [index[d.approach[1]] for d in doors]], dtype=np.int64)
             .reshape(2, -1)]
    edges = np.concatenate(pairs, axis=1)
    graph = sparse.coo_matrix((np.ones(edges.shape[1]), (edges[0], edges[1])), shape=(len(cells), len(cells)))
    _, component = csgraph.connected_components(graph, directed=False)
    for g in goals:
        if len(cells) == 1:
            report(g.line, columns[g.line], f"goal {cut(g.name)} at {_fmt(g.cell)} is the only free cell: "
                   "an episode starts on another cell, so there is nowhere to start")
            continue
        lost = cells[component != component[index[g.cell]]]
        if len(lost):
            _report_lost(g, lost, width, columns, report)


def _places(layout: _Layout) -> tuple[Place, ...]:
    """The rooms (numbered in row-major order of their first cell), then the corridors."""
    if layout.room_cells is not None and layout.corridor_cells is not None:
        return tuple(Place(kind, i, tuple(cells)) for kind, groups in (("room", layout.room_cells),
                     ("corridor", layout.corridor_cells)) for i, cells in enumerate(groups))
    # numpy and SciPy for large maps only: a small map is checked without them, so the map commands start fast
    import numpy as np

    out: list[Place] = []
    for kind, labels, count in (("room", layout.room, layout.n_rooms), ("corridor", layout.corridor, layout.n_corridors)):
        if count == 0:
            continue
        assert labels is not None
        flat = np.flatnonzero(labels)
        order = np.argsort(labels.flat[flat], kind="stable")
        groups = np.split(flat[order], np.cumsum(np.bincount(labels.flat[flat], minlength=count + 1)[1:])[:-1])
        # ndimage numbers labels in row-major order of their first cell, as the places are numbered
        width = labels.shape[1]
        for i, members in enumerate(groups):
            rows, cols = np.divmod(members, width)
            out.append(Place(kind, i, tuple(zip(rows.tolist(), cols.tolist()))))
    return tuple(out)


def _around(cell: Cell) -> list[Cell]:
    return [(cell[0] + dr, cell[1] + dc) for dr, dc in DELTAS]


def _fmt(cell: Cell) -> str:
    return f"({cell[0]}, {cell[1]})"


def shipped_maps() -> dict[str, Path]:
    """The maps shipped in the package's maps/ folder, by name (the file stem)."""
    return shipped_files(__package__)


@dataclass(frozen=True)
class MapSize:
    """A map's size read off its text without parsing it (so before any memory is spent on
    it): room and corridor cells, and goals by role. An estimate: a broken map may count
    wrong, and parsing it later reports why."""

    path: str
    cells: int
    goals: dict[str, int]


def map_size(name_or_path: str | os.PathLike) -> MapSize:
    """Count the cells and goals of a map (shipped name or file) in one pass over its lines."""
    text, path = read_map_text(name_or_path, shipped_maps(), "map")
    cells, goals = 0, dict.fromkeys(GOAL_ROLES, 0)
    for line in split_lines(text):
        line = line.split(";", 1)[0]
        first = line.split(None, 1)[0] if line.strip() else ""
        if first in goals:
            goals[first] += 1
        elif first not in DIRECTIVES:
            cells += line.count(ROOM) + line.count(CORRIDOR)
    return MapSize(str(path), cells, goals)


def load_map(name_or_path: str | os.PathLike) -> NavMap:
    """Load a shipped map by name ("fv2006", "newdomain") or any map file by path; a shipped
    name wins over a file of the same name in the working directory."""
    text, path = read_map_text(name_or_path, shipped_maps(), "map")
    return parse_map(text, str(path), name=path.stem)
