"""A problem of the objects class: a MiniGrid-like grid with objects and a mission (docs/domains.md).

The text format is a character grid plus one line per object and one per goal::

    name doorkey-2room
    grid
    #######
    #>.#..#
    #..D..#
    #k.#.G#
    #######
    object k key yellow
    object D door yellow locked
    goal mission reach

``#`` wall, ``.`` floor, ``G`` the goal tile, ``V`` lava, ``> v < ^`` the agent's start on a
floor cell facing east, south, west, north (MiniGrid's directions 0-3). Any other letter is an
object that an ``object LETTER TYPE COLOUR [open|closed|locked] [contains LETTER]`` line
describes: a key, ball or box on the grid, a door in a wall, or an object that is on no cell
and lies in the box whose ``contains`` names it. Goal lines name the conditions a task may
choose: ``reach`` (stand on a goal tile), ``carry LETTER``, ``open LETTER`` (a door).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from ...errors import Location, MapError, Problem as FileProblem
from ..base import shipped_files

Cell = tuple[int, int]
"""(row, column); MiniGrid's (x, y) is (column, row)."""
TYPES = ("key", "ball", "box", "door")
PORTABLE = ("key", "ball", "box")
COLOURS = ("red", "green", "blue", "purple", "yellow", "grey")  # MiniGrid's COLOR_NAMES
DOOR_STATES = ("open", "closed", "locked")
DIRECTIONS = ">v<^"  # MiniGrid's agent_dir 0-3
DELTAS: tuple[Cell, ...] = ((0, 1), (1, 0), (0, -1), (-1, 0))
"""The (row, column) step of MiniGrid's directions 0 (east), 1 (south), 2 (west), 3 (north)."""
RESERVED = "#.GV" + DIRECTIONS
CONDITIONS = ("reach", "carry", "open")
KEYWORDS = ("name", "grid", "object", "goal")
LETTERS = "".join(ch for ch in "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ" if ch not in RESERVED)


@dataclass(frozen=True)
class Thing:
    """A key, ball, box or door: its constant (``key1``), colour, cell (None: inside a box),
    the door's state and the object a box holds (an index into ``ObjectsMap.things``)."""

    name: str
    type: str
    colour: str
    cell: Cell | None
    state: str = ""
    contains: int | None = None


@dataclass(frozen=True)
class Goal:
    """A mission: ``reach`` a goal tile, ``carry`` thing ``target``, or ``open`` door ``target``."""

    name: str
    condition: str
    target: int | None = None


@dataclass(frozen=True, eq=False)
class ObjectsMap:
    """The static grid (walls, lava, goal tiles), the things, the agent's start and the goals."""

    name: str
    grid: tuple[str, ...]
    things: tuple[Thing, ...]
    start: Cell
    direction: int
    goals: tuple[Goal, ...]

    @property
    def height(self) -> int:
        return len(self.grid)

    @property
    def width(self) -> int:
        return len(self.grid[0])

    def goal(self, name: str) -> Goal:
        return next(g for g in self.goals if g.name == name)


def shipped_maps() -> dict[str, Path]:
    return shipped_files("absprob.domains.objects")


def _error(path: str, line: int, message: str) -> MapError:
    return MapError(FileProblem(Location(path, line), message), path)


def parse_map(text: str, path: str = "<input>") -> ObjectsMap:
    """Read the text format of the module docstring; every error names the file and line."""
    name = Path(path).stem
    grid: list[str] = []
    grid_lines: list[int] = []
    objects: dict[str, tuple[int, list[str]]] = {}
    goal_lines: list[tuple[int, list[str]]] = []
    in_grid = False
    for number, raw in enumerate(text.splitlines(), 1):
        line = raw.split(";")[0].rstrip()
        words = line.split()
        if in_grid and len(words) == 1 and words[0] not in KEYWORDS:
            grid.append(words[0])
            grid_lines.append(number)
            continue
        in_grid = False
        if not words:
            continue
        if words[0] == "name" and len(words) == 2:
            name = words[1]
        elif words == ["grid"]:
            if grid:
                raise _error(path, number, "a second grid: a map has one")
            in_grid = True
        elif words[0] == "object":
            if len(words) < 4 or len(words[1]) != 1 or not words[1].isalpha() or words[1] in RESERVED:
                raise _error(path, number, f"expected 'object LETTER TYPE COLOUR [STATE] [contains LETTER]' with a letter "
                                           f"other than {' '.join(RESERVED)}, got {line.strip()!r}")
            if words[1] in objects:
                raise _error(path, number, f"object {words[1]} is described twice (first on line {objects[words[1]][0]})")
            objects[words[1]] = (number, words[2:])
        elif words[0] == "goal":
            goal_lines.append((number, words[1:]))
        else:
            raise _error(path, number, f"expected a name, grid, object or goal line, got {line.strip()!r}")
    if not grid:
        raise _error(path, 0, "no grid: a 'grid' line followed by the rows of the map is needed")
    return _build(path, name, grid, grid_lines, objects, goal_lines)


def _build(path: str, name: str, grid: list[str], grid_lines: list[int], objects: dict, goal_lines: list) -> ObjectsMap:
    width = len(grid[0])
    start: Cell | None = None
    direction = 0
    placed: dict[str, Cell] = {}
    for r, (row, number) in enumerate(zip(grid, grid_lines)):
        if len(row) != width:
            raise _error(path, number, f"row {r} has {len(row)} cells, the first row {width}: rows must be equally long")
        for c, ch in enumerate(row):
            border = r in (0, len(grid) - 1) or c in (0, width - 1)
            if border and ch != "#":
                raise _error(path, number, f"cell ({r}, {c}) on the border is {ch!r}: the border must be walls '#'")
            if ch in DIRECTIONS:
                if start is not None:
                    raise _error(path, number, f"a second agent start at ({r}, {c}) (the first at {start})")
                start, direction = (r, c), DIRECTIONS.index(ch)
            elif ch not in RESERVED:
                if not ch.isalpha():
                    raise _error(path, number, f"cell ({r}, {c}) holds {ch!r}: a cell is one of {RESERVED} or an object's letter")
                if ch not in objects:
                    raise _error(path, number, f"cell ({r}, {c}) holds {ch!r}, which no 'object {ch} ...' line describes")
                if ch in placed:
                    raise _error(path, number, f"object {ch} is on two cells, {placed[ch]} and ({r}, {c})")
                placed[ch] = (r, c)
    if start is None:
        raise _error(path, grid_lines[0], "no agent start: one of > v < ^ must mark it")
    letters = sorted(objects, key=lambda k: objects[k][0])
    index = {k: i for i, k in enumerate(letters)}
    counts: dict[str, int] = {}
    things, inside = [], {}
    for k in letters:
        number, words = objects[k]
        kind, colour, rest = words[0], words[1], words[2:]
        if kind not in TYPES:
            raise _error(path, number, f"object {k} has type {kind!r}; the types are {', '.join(TYPES)}")
        if colour not in COLOURS:
            raise _error(path, number, f"object {k} has colour {colour!r}; the colours are {', '.join(COLOURS)}")
        state, contains = "", None
        if kind == "door":
            if not rest or rest[0] not in DOOR_STATES or len(rest) > 1:
                raise _error(path, number, f"door {k} needs one state of {', '.join(DOOR_STATES)}, got {' '.join(rest) or 'none'}")
            state = rest[0]
            if k not in placed:
                raise _error(path, number, f"door {k} is on no cell of the grid")
        elif rest:
            if kind != "box" or len(rest) != 2 or rest[0] != "contains" or rest[1] not in objects or rest[1] == k:
                raise _error(path, number, f"object {k}: only a box takes more, as 'contains LETTER' naming another "
                                           f"object, got {' '.join(rest)!r}")
            contains = index[rest[1]]
            if rest[1] in placed or rest[1] in inside or objects[rest[1]][1][0] == "door":
                raise _error(path, number, f"box {k} contains {rest[1]}, which is on a cell, a door or in another box")
            inside[rest[1]] = k
        counts[kind] = counts.get(kind, 0) + 1
        things.append(Thing(f"{kind}{counts[kind]}", kind, colour, placed.get(k), state, contains))
    for k in letters:
        if k not in placed and k not in inside:
            raise _error(path, objects[k][0], f"object {k} is on no cell and in no box")
    goals, names = [], set()
    for number, words in goal_lines:
        if len(words) < 2 or words[1] not in CONDITIONS or len(words) != (2 if words[1] == "reach" else 3):
            raise _error(path, number, "expected 'goal NAME reach', 'goal NAME carry LETTER' or 'goal NAME open LETTER', "
                                       f"got {'goal ' + ' '.join(words)!r}")
        if words[0] in names:
            raise _error(path, number, f"goal {words[0]} is named twice")
        names.add(words[0])
        target = None
        if words[1] == "reach" and not any("G" in row for row in grid):
            raise _error(path, number, f"goal {words[0]}: reach needs a goal tile G on the grid")
        if words[1] != "reach":
            k = words[2]
            wanted = ("door",) if words[1] == "open" else PORTABLE
            if k not in index or things[index[k]].type not in wanted:
                raise _error(path, number, f"goal {words[0]}: {words[1]} names {k!r}, which is no "
                                           f"{' or '.join(wanted)} of the map")
            target = index[k]
        goals.append(Goal(words[0], words[1], target))
    if not goals:
        raise _error(path, 0, "no goal line: a map needs at least one ('goal mission reach')")
    static = tuple("".join(ch if ch in "#GV" else "." for ch in row) for row in grid)
    return ObjectsMap(name, static, tuple(things), start, direction, tuple(goals))


def to_text(problem: ObjectsMap, comment: str = "") -> str:
    """The map in the text format (``parse_map(to_text(m))`` is ``m`` again)."""
    if len(problem.things) > len(LETTERS):
        raise _error(problem.name, 0, f"{len(problem.things)} objects: the text format has {len(LETTERS)} letters")
    letters = LETTERS[:len(problem.things)]
    rows = [list(row) for row in problem.grid]
    for ch, thing in zip(letters, problem.things):
        if thing.cell is not None:
            rows[thing.cell[0]][thing.cell[1]] = ch
    rows[problem.start[0]][problem.start[1]] = DIRECTIONS[problem.direction]
    lines = [f"; {line}" for line in comment.splitlines()] + [f"name {problem.name}", "grid", *("".join(r) for r in rows)]
    for ch, thing in zip(letters, problem.things):
        extra = [thing.state] if thing.state else []
        if thing.contains is not None:
            extra += ["contains", letters[thing.contains]]
        lines.append(" ".join(["object", ch, thing.type, thing.colour, *extra]))
    for goal in problem.goals:
        lines.append(" ".join(["goal", goal.name, goal.condition] + ([letters[goal.target]] if goal.target is not None else [])))
    return "\n".join(lines) + "\n"
