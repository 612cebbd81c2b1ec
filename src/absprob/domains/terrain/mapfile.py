"""The terrain text map format (docs/tutorial.md): a small maze of terrain cells and thin walls.

The grid is drawn like an ASCII maze, border included. With H rows and W columns of cells it
has 2H+1 lines of 2W+1 characters; cell (r, c) sits at line 2r+1, column 2c+1 (0-based)::

    ; task 1: the sandy path is the shorter one
    +-+-+-+
    |d s R|
    + + + +
    |g g r|
    +-+-+-+

Cells are ``d`` dirt, ``s`` sand, ``g`` grass, ``r`` rocks; the goal is the one rocks cell
written upper case, ``R``. Between two cells a space is an opening and ``-`` (between rows) or
``|`` (between columns) a thin wall; the border is all walls; every corner is ``+``. ``;``
starts a comment. The agent always starts in the top-left cell.

The parser collects every problem of a file before raising one MapError, so that a
TerrainMap that exists is usable: rectangular, closed, one goal on rocks, reachable from the
start.
"""

from __future__ import annotations

import os
from collections import deque
from dataclasses import dataclass
from pathlib import Path

from ...support.files import control_characters, invisible_characters, split_lines
from ..base import DELTAS, Cell, read_map_text, shipped_files
from ..formats import (
    NAVIGATION_NOT_TERRAIN, TERRAIN_COLUMN_WALL, TERRAIN_CORNER, TERRAIN_ROW_WALL, looks_like_navigation,
)
from ...errors import Location, MapError, Problem

TERRAINS = {"d": "dirt", "s": "sand", "g": "grass", "r": "rocks"}
GOAL = "R"
CORNER, ROW_WALL, COLUMN_WALL, OPEN = TERRAIN_CORNER, TERRAIN_ROW_WALL, TERRAIN_COLUMN_WALL, " "
START: Cell = (0, 0)
_GRID_SET = frozenset(CORNER + ROW_WALL + COLUMN_WALL + OPEN + GOAL + "".join(TERRAINS) + "DSG")
NOT_A_MAP = ("not a terrain map: its first grid line is mostly characters outside + - | and the cells d s g r R; "
             "none of its content is shown")


def _grid_like(line: str) -> bool:
    """At least half of the line's characters are the grid's: a map with typos, not another file."""
    return 2 * sum(ch in _GRID_SET for ch in line) >= len(line)


@dataclass(frozen=True)
class TerrainMap:
    """A validated terrain grid: the terrain of every cell, its thin walls and the goal."""

    name: str
    path: str  # file path, or "<string>"
    grid: tuple[str, ...]  # the drawn lines, exactly as validated
    height: int  # rows of cells
    width: int  # columns of cells
    goal: Cell

    @property
    def cells(self) -> tuple[Cell, ...]:
        """Every cell, row-major: the ground states."""
        return tuple((r, c) for r in range(self.height) for c in range(self.width))

    @property
    def start(self) -> Cell:
        return START

    def terrain(self, cell: Cell) -> str:
        """The terrain predicate of a cell: dirt, sand, grass or rocks."""
        return TERRAINS[self.grid[2 * cell[0] + 1][2 * cell[1] + 1].lower()]

    def wall(self, cell: Cell, move: int) -> bool:
        """Is there a wall (thin wall or border) on that side of the cell?"""
        dr, dc = DELTAS[move]
        return self.grid[2 * cell[0] + 1 + dr][2 * cell[1] + 1 + dc] != OPEN

    def neighbours(self, cell: Cell) -> list[tuple[int, Cell]]:
        """(move, landing cell) for all four moves; a move into a wall lands where it started."""
        out = []
        for move, (dr, dc) in enumerate(DELTAS):
            out.append((move, cell if self.wall(cell, move) else (cell[0] + dr, cell[1] + dc)))
        return out

    def draw(self) -> str:
        return "\n".join(self.grid)


def parse_terrain(text: str, path: str = "<string>", name: str | None = None) -> TerrainMap:
    """Parse and validate a terrain map; raise one MapError listing every problem found."""
    problems: list[Problem] = []

    def report(line: int, column: int, message: str) -> None:
        problems.append(Problem(Location(path, line, column), message))

    numbered: list[tuple[int, str]] = []  # (1-based line number, text without comment and trailing blanks)
    for number, raw in enumerate(split_lines(text), start=1):
        for column, what in control_characters(raw):
            report(number, column, f"{what}: lines end with \\n or \\r\\n, and no other control character may appear")
        line = raw.split(";", 1)[0].rstrip()
        for column, what in ([] if raw.isascii() else invisible_characters(raw.split(";", 1)[0])):
            report(number, column, what)
        if line.strip():
            numbered.append((number, line))
    if problems:  # control characters: the rest would only repeat them
        raise MapError(problems, path)
    if not numbered:
        raise MapError(Problem(Location(path), "the file has no grid (the start cell is missing)"), path)
    first = numbered[0][0]
    for k, (number, _) in enumerate(numbered):
        if number != first + k:
            report(number, 1, f"the grid must be one block of lines, but line {first + k} is blank")
            break
    lines = [line for _, line in numbered]
    if looks_like_navigation(lines):
        raise MapError(Problem(Location(path, first, 1), NAVIGATION_NOT_TERRAIN), path)
    if not _grid_like(lines[0]):  # another file named as a map: refused without quoting it
        raise MapError(Problem(Location(path, first, 1), NOT_A_MAP), path)
    width = len(lines[0])
    for number, line in numbered[1:]:
        if len(line) != width:
            report(number, len(line) + 1, f"ragged grid: this line has {len(line)} characters, the first grid line has {width}")
    if len(lines) % 2 == 0 or len(lines) < 3:
        report(numbered[-1][0], 1, f"the grid has {len(lines)} lines; it must have 2H+1 (a wall line above, below and between cell rows)")
    if width % 2 == 0 or width < 3:
        report(first, width, f"grid lines have {width} characters; they must have 2W+1 (walls left, right and between cell columns)")
    if problems:
        raise MapError(problems, path)

    goals = _check_characters(numbered, report)
    height, cols = len(lines) // 2, width // 2
    if not goals:
        report(first, 1, f"the grid has no goal: mark one rocks cell as {GOAL!r}")
    elif len(goals) > 1:
        for goal_line, column in goals[1:]:
            report(goal_line, column, f"a second goal {GOAL!r}: a terrain map has exactly one goal")
    if problems:
        raise MapError(problems, path)
    (gl, gc) = goals[0]
    goal = ((gl - first - 1) // 2, (gc - 2) // 2)
    grid = tuple(lines)
    tmap = TerrainMap(name or "<string>", path, grid, height, cols, goal)
    if goal == START:
        report(gl, gc, "the goal is the start cell (the top-left cell): the task would be an empty episode")
    elif goal not in _reachable(tmap):
        report(gl, gc, f"the goal at cell {goal} cannot be reached from the start cell {START} (walls cut it off)")
    if problems:
        raise MapError(problems, path)
    return tmap


def _check_characters(numbered: list[tuple[int, str]], report) -> list[tuple[int, int]]:
    """Report every character out of place; return the (line, column) of every goal mark."""
    goals = []
    last_row, last_col = len(numbered) - 1, len(numbered[0][1]) - 1
    for i, (number, line) in enumerate(numbered):
        if not _grid_like(line):  # another file's text: said without quoting it
            report(number, 1, "not a grid line: mostly characters outside + - | and the cells d s g r R; not shown")
            continue
        for j, ch in enumerate(line):
            border = i in (0, last_row) or j in (0, last_col)
            if i % 2 and j % 2:
                if ch == GOAL:
                    goals.append((number, j + 1))
                elif ch in ("D", "S", "G"):
                    report(number, j + 1, f"goal mark {ch!r} on {TERRAINS[ch.lower()]}: the goal must be a rocks cell ({GOAL!r})")
                elif ch not in TERRAINS:
                    report(number, j + 1, f"bad cell character {ch!r} (cells are d dirt, s sand, g grass, r rocks, R the goal)")
            elif not i % 2 and not j % 2:
                if ch != CORNER:
                    report(number, j + 1, f"bad corner character {ch!r} (every corner is {CORNER!r})")
            else:
                wall = ROW_WALL if not i % 2 else COLUMN_WALL
                allowed = (wall,) if border else (wall, OPEN)
                if ch not in allowed:
                    what = "the border must be a wall" if border and ch == OPEN else f"bad wall character {ch!r}"
                    shown = " or ".join(repr(a) for a in allowed)
                    report(number, j + 1, f"{what} (here {shown})")
    return goals


def _reachable(tmap: TerrainMap) -> set[Cell]:
    seen, queue = {START}, deque([START])
    while queue:
        cell = queue.popleft()
        for _, n in tmap.neighbours(cell):
            if n not in seen:
                seen.add(n)
                queue.append(n)
    return seen


def shipped_terrain_maps() -> dict[str, Path]:
    """The maps shipped in the package's maps/ folder, by name (the file stem)."""
    return shipped_files(__package__)


def load_terrain(name_or_path: str | os.PathLike) -> TerrainMap:
    """Load a shipped map by name ("task1" .. "task4") or any terrain map file by path; a
    shipped name wins over a file of the same name in the working directory."""
    text, path = read_map_text(name_or_path, shipped_terrain_maps(), "terrain map")
    return parse_terrain(text, str(path), name=path.stem)
