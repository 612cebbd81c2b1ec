"""MiniGrid layouts as navigation maps (docs/minigrid.md): the import rule.

The rule works on a plain grid of characters (:class:`Layout`), so it is tested without
MiniGrid; only :func:`read_layout` and :func:`make_minigrid` touch a MiniGrid environment,
and they import ``minigrid`` (the optional extra ``absprob[minigrid]``) when called.

1. Walls and lava are walls; doors (open, closed or locked) are door candidates; every other
   cell (empty, floor, goal, key, ball, box) is free.
2. Cells the agent cannot reach from its start cell (doors passable) become walls, and so do
   the cells of the grid's border (a door there, as in GoToDoor, leads nowhere).
3. A door candidate is a door when its free neighbours are on opposite sides and walls are on
   the other two; otherwise it is a free cell.
4. A *gap* becomes a door: a free cell, not the goal, with walls on two opposite sides and
   free cells on the other two, neither of which has walls on both of those two sides (the wall
   is one cell thick; a one-cell-wide hallway keeps its cells).
5. Each 4-connected region of free cells is a room. With ``corridors``, a *hallway* is a
   corridor instead: a region without the goal that has at least 3 doors and whose bounding
   box is at least 3 times as long as it is wide.
6. Goals: MiniGrid's goal tile is target ``G``; ``targets`` more, ``T1``..``TK``, are the room
   cells (not ``G``) at the indices ``numpy.random.default_rng(seed).choice(n, K,
   replace=False)`` of the room cells in row-major order, named in row-major order.

What the import changed is counted (:class:`Changes`: the objects by :func:`read_layout`, the
cells by :func:`import_rule`) and said in the map file's comments (and by ``absprob map import``). A map file without any
goal is refused (:func:`map_file`): it holds no navigation task. :func:`convert` alone does
not refuse it, as a caller that draws its own goals on the rooms (the population study) needs
the grid of a layout without a goal tile.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...support.checks import check_range, cut
from ...errors import AbsprobError, MapError, ParameterError
from ..base import DELTAS
from .mapfile import NavMap, parse_map

Cell = tuple[int, int]
WALL, FREE, DOOR = "#", ".", "d"
HALLWAY_DOORS = 3  # a hallway has at least this many doors
HALLWAY_ASPECT = 3  # and a bounding box at least this many times as long as wide
MISSION_SHOWN = 300  # characters of a mission a refusal shows at most (BabyAI's run past 80)
INSTALL = "MiniGrid is not installed: install it with pip install 'absprob[minigrid]'"


class MissingExtra(AbsprobError, ImportError):
    """An optional extra the call needs is not installed (the message says how to install it)."""


@dataclass(frozen=True)
class Changes:
    """What the import changed of MiniGrid's grid, in cells or objects: the first six are counted
    by :func:`read_layout` on the whole grid (rule 1), the last four by :func:`import_rule`."""

    keys: int = 0  # dropped: free cells (the navigation task carries nothing)
    balls: int = 0
    boxes: int = 0
    others: int = 0  # any other object that is neither wall, lava, door, floor nor the first goal tile
    locked_doors: int = 0  # unlocked: door candidates as the others are
    lava: int = 0  # lava cells: walls
    doors_freed: int = 0  # rule 3: door candidates that became free cells
    gaps: int = 0  # rule 4: free cells that became doors
    unreachable: int = 0  # rule 2: free cells and doors the start cannot reach, walls now
    border: int = 0  # rule 2: free cells and doors of the grid's border (reachable), walls now

    def __str__(self) -> str:
        """One line, e.g. ``dropped 1 key, 1 ball; unlocked 1 locked door; 12 lava cells became
        walls``; empty when nothing changed."""
        dropped = [_count(n, one, many) for n, one, many in ((self.keys, "key", "keys"), (self.balls, "ball", "balls"),
                                                             (self.boxes, "box", "boxes"),
                                                             (self.others, "other object", "other objects")) if n]
        parts = [f"dropped {', '.join(dropped)}"] if dropped else []
        if self.locked_doors:
            parts.append(f"unlocked {_count(self.locked_doors, 'locked door', 'locked doors')}")
        for n, what, became in ((self.lava, "lava cell", "wall"), (self.doors_freed, "door", "free cell"),
                                (self.gaps, "gap", "door"), (self.unreachable, "unreachable cell", "wall"),
                                (self.border, "border cell", "wall")):
            if n:
                parts.append(f"{_count(n, what, what + 's')} became {'a ' + became if n == 1 else became + 's'}")
        return "; ".join(parts)


@dataclass(frozen=True)
class Layout:
    """A MiniGrid grid read as characters: ``#`` wall or lava, ``d`` door, ``.`` any other
    cell; the agent's start cell and MiniGrid's goal tile as (row, col); what reading the
    objects as characters changed; MiniGrid's mission string (None for a layout made by hand)."""

    rows: tuple[str, ...]
    start: Cell
    goal: Cell | None
    source: str = "minigrid"  # what the layout came from (the map's comment and name)
    seed: int = 0
    changes: Changes = Changes()
    mission: str | None = None


@dataclass(frozen=True)
class Imported:
    """A layout through the import rule: the map's grid rows, its target goals (name, cell) and
    everything the import changed (the layout's object counts and the rule's cell counts)."""

    rows: tuple[str, ...]
    goals: tuple[tuple[str, Cell], ...]
    changes: Changes


def require_minigrid() -> Any:
    """The ``minigrid`` module, or MissingExtra with the one-line install hint."""
    try:
        import minigrid  # optional: the extra absprob[minigrid]
    except ImportError:
        raise MissingExtra(INSTALL) from None
    return minigrid


def make_minigrid(env_id: str, **kwargs: Any) -> Any:
    """``gym.make(env_id)`` of a MiniGrid environment (its own wrappers removed: the raw env)."""
    require_minigrid()
    # optional: MiniGrid (absprob[minigrid]), after require_minigrid's hint
    import gymnasium as gym
    from minigrid.minigrid_env import MiniGridEnv

    if not isinstance(env_id, str) or env_id not in gym.registry:
        known = sorted(e for e in gym.registry if e.startswith("MiniGrid-"))
        raise ParameterError(f"ENV_ID {env_id!r} is not a registered Gymnasium id (MiniGrid's are "
                             f"{', '.join(known[:4])}, ...; {len(known)} in all)")
    entry = gym.registry[env_id].entry_point
    module = entry.partition(":")[0] if isinstance(entry, str) else getattr(entry, "__module__", "")
    if not module.startswith("minigrid"):  # another package's id: not made (its import may need anything)
        raise ParameterError(f"ENV_ID {env_id!r} is not a MiniGrid environment (its entry point is in {cut(module)})")
    try:
        env = gym.make(env_id, **kwargs).unwrapped
    except Exception as e:  # a MiniGrid id that needs more than MiniGrid (the WFC ids), or refuses the arguments
        raise ParameterError(f"ENV_ID {env_id!r} could not be made: {type(e).__name__}: {cut(str(e))}") from None
    if not isinstance(env, MiniGridEnv):
        raise ParameterError(f"ENV_ID {env_id!r} is not a MiniGrid environment (it makes {type(env).__name__})")
    return env


def read_layout(env: Any, seed: int) -> Layout:
    """Reset the MiniGrid env with ``seed`` and read its grid (MiniGrid's (x, y) is (col, row)),
    counting the objects rule 1 changes; a reset that fails is a ParameterError in one line."""
    check_range("seed", seed, 0, 2**32 - 1, integer=True)
    source = getattr(getattr(env, "spec", None), "id", None) or type(env).__name__
    try:
        env.reset(seed=int(seed))
    except Exception as e:  # a generator that cannot draw its layout (MiniGrid 3.2.0's WFC ids miss their pattern files)
        raise ParameterError(f"{source} could not be reset with seed {seed}: {type(e).__name__}: {cut(str(e), 200)}") from e
    grid, goal = env.grid, None
    counts = dict.fromkeys(("key", "ball", "box", "others", "locked", "lava"), 0)
    rows = []
    for y in range(grid.height):
        row = []
        for x in range(grid.width):
            obj = grid.get(x, y)
            kind = None if obj is None else obj.type
            row.append(WALL if kind in ("wall", "lava") else DOOR if kind == "door" else FREE)
            if kind == "goal" and goal is None:
                goal = (y, x)
            elif kind in ("key", "ball", "box", "lava"):
                counts[kind] += 1
            elif kind == "door":
                counts["locked"] += bool(obj.is_locked)
            elif kind not in (None, "wall", "floor"):
                counts["others"] += 1
        rows.append("".join(row))
    x, y = (int(v) for v in env.agent_pos)
    changes = Changes(keys=counts["key"], balls=counts["ball"], boxes=counts["box"], others=counts["others"],
                      locked_doors=counts["locked"], lava=counts["lava"])
    mission = getattr(env, "mission", None)
    return Layout(tuple(rows), (y, x), goal, source, int(seed), changes, None if mission is None else str(mission))


def import_rule(layout: Layout, targets: int = 0, corridors: bool = False) -> Imported:
    """The map's grid rows and target goals by the rule of the module docstring, and what it changed."""
    check_range("--targets", targets, 0, None, integer=True)
    rows = [list(r) for r in layout.rows]
    height, width = len(rows), len(rows[0]) if rows else 0
    if not height or any(len(r) != width for r in rows):
        raise ParameterError(f"layout of {layout.source} is not a rectangle of cells")
    inside = lambda c: 0 <= c[0] < height and 0 <= c[1] < width
    at = lambda c: rows[c[0]][c[1]] if inside(c) else WALL
    reached = _reach(rows, layout.start)
    unreachable = border = 0
    for r in range(height):
        for c in range(width):
            if (r, c) not in reached or r in (0, height - 1) or c in (0, width - 1):
                if rows[r][c] != WALL:
                    border += (r, c) in reached
                    unreachable += (r, c) not in reached
                rows[r][c] = WALL
                reached.discard((r, c))
    freed = 0
    for cell in sorted(c for c in reached if at(c) == DOOR):  # rule 3, on the doors as MiniGrid has them
        if not _passage(at, cell, lambda x: at(x) == FREE):
            rows[cell[0]][cell[1]] = FREE
            freed += 1
    gaps = [c for c in sorted(reached) if at(c) == FREE and c != layout.goal and _is_gap(at, c)]
    for r, c in gaps:  # rule 4, decided on the grid before any gap became a door
        rows[r][c] = DOOR
    room = [(r, c) for r in range(height) for c in range(width) if rows[r][c] == FREE]
    if corridors:
        for region in _regions(room):
            if layout.goal not in region and _is_hallway(rows, region):
                for r, c in region:
                    rows[r][c] = ":"
        room = [c for c in room if rows[c[0]][c[1]] == FREE]
    goals: list[tuple[str, Cell]] = [("G", layout.goal)] if layout.goal in reached else []
    pool = [c for c in room if c != layout.goal]
    if targets > len(pool):
        raise ParameterError(f"--targets {targets} is more than the {len(pool)} room cells of {layout.source} "
                             f"(seed {layout.seed}) that can take a target")
    drawn = sorted(np.random.default_rng(layout.seed).choice(len(pool), size=targets, replace=False).tolist())
    goals += [(f"T{k + 1}", pool[i]) for k, i in enumerate(drawn)]
    changes = replace(layout.changes, doors_freed=freed, gaps=len(gaps), unreachable=unreachable, border=border)
    return Imported(tuple("".join(r) for r in rows), tuple(goals), changes)


def convert(layout: Layout, targets: int = 0, corridors: bool = False) -> tuple[list[str], list[tuple[str, Cell]]]:
    """The map's grid rows and its target goals (:func:`import_rule` without what it changed)."""
    imported = import_rule(layout, targets, corridors)
    return list(imported.rows), list(imported.goals)


def map_name(layout: Layout, corridors: bool = False) -> str:
    """The map's ``name`` line: ``ENV_ID-seedN`` (``-corridors`` with the hallway rule), made a
    safe file name (other characters become ``_``; at most the last 64)."""
    stem = f"{layout.source}-seed{layout.seed}" + ("-corridors" if corridors else "")
    return re.sub(r"[^A-Za-z0-9_.-]", "_", stem)[-64:].lstrip(".-")


def no_goal(layout: Layout, needs: str) -> str:
    """The one-line refusal of a layout without a goal tile the start reaches, naming MiniGrid's
    mission (what the task asks instead) and what ``needs`` a goal."""
    what = "no goal tile" if layout.goal is None else "no goal tile the agent's start can reach"
    mission = "" if layout.mission is None else f": its mission is {cut(repr(layout.mission), MISSION_SHOWN)}"
    return f"{layout.source} (seed {layout.seed}) has {what}{mission}; {needs} (docs/minigrid.md)"


NEEDS_A_GOAL = "the navigation domain class needs a goal tile to reach, or targets drawn on the rooms with --targets K"


def map_file(layout: Layout, targets: int = 0, corridors: bool = False,
             needs: str = NEEDS_A_GOAL) -> tuple[str, Changes]:
    """The map file of ``layout`` (docs/map-format.md), checked, and what the import changed. A
    map without goals (no goal tile, no ``targets``) is refused (:func:`no_goal`, saying what
    ``needs`` one): it holds no navigation task; a rule that produced an invalid map raises
    MapError with the problems found."""
    imported = import_rule(layout, targets, corridors)
    if not imported.goals:
        raise ParameterError(no_goal(layout, needs))
    name = map_name(layout, corridors)
    said = str(imported.changes)
    lines = [f"; {layout.source}, reset seed {layout.seed}, imported by absprob map import minigrid (docs/minigrid.md)",
             f"; targets {targets}, corridors {'on' if corridors else 'off'}",
             *([f"; changed by the import: {said}"] if said else []),
             f"name {name}", "", *imported.rows, ""]
    lines += [f"target {g} {r} {c}" for g, (r, c) in imported.goals]
    text = "\n".join(lines) + "\n"
    try:
        parse_map(text, f"<{name}>")
    except MapError as error:
        raise MapError(f"the import rule made an invalid map of {layout.source} (seed {layout.seed}): "
                       f"{error.problems[0].message}", f"<{name}>") from None
    return text, imported.changes


def map_text(layout: Layout, targets: int = 0, corridors: bool = False) -> str:
    """The map file of ``layout`` (:func:`map_file` without what the import changed)."""
    return map_file(layout, targets, corridors)[0]


def import_minigrid(env: Any, seed: int, targets: int = 0, corridors: bool = False) -> str:
    """The map file text of a MiniGrid env (an id such as ``MiniGrid-FourRooms-v0`` or an env
    instance) reset with ``seed``."""
    if isinstance(env, str):
        env = make_minigrid(env)
    return map_text(read_layout(env, seed), targets, corridors)


def import_navmap(env: Any, seed: int, targets: int = 0, corridors: bool = False) -> NavMap:
    """:func:`import_minigrid` parsed into a NavMap."""
    if isinstance(env, str):
        env = make_minigrid(env)
    layout = read_layout(env, seed)
    return parse_map(map_text(layout, targets, corridors), f"<{map_name(layout, corridors)}>")


def _count(n: int, one: str, many: str) -> str:
    return f"{n} {one if n == 1 else many}"


def _around(cell: Cell) -> list[Cell]:
    return [(cell[0] + dr, cell[1] + dc) for dr, dc in DELTAS]


def _passage(at, cell: Cell, free) -> bool:
    """Free (by ``free``) on two opposite sides, walls on the other two."""
    n, e, s, w = _around(cell)
    return ((free(n) and free(s) and at(e) == WALL and at(w) == WALL)
            or (free(e) and free(w) and at(n) == WALL and at(s) == WALL))


def _is_gap(at, cell: Cell) -> bool:
    """Rule 4: walls on two opposite sides, free cells on the other two that leave the wall."""
    n, e, s, w = _around(cell)
    for ahead, behind, side_a, side_b in ((n, s, e, w), (e, w, n, s)):
        if at(ahead) == FREE and at(behind) == FREE and at(side_a) == WALL and at(side_b) == WALL:
            return not any(at(_step(x, side_a, cell)) == WALL and at(_step(x, side_b, cell)) == WALL
                           for x in (ahead, behind))
    return False


def _step(cell: Cell, towards: Cell, origin: Cell) -> Cell:
    """``cell`` moved by the offset from ``origin`` to ``towards``."""
    return (cell[0] + towards[0] - origin[0], cell[1] + towards[1] - origin[1])


def _reach(rows: list[list[str]], start: Cell) -> set[Cell]:
    """The cells reachable from ``start`` through free cells and doors."""
    seen, todo = {start}, [start]
    while todo:
        for r, c in _around(todo.pop()):
            if 0 <= r < len(rows) and 0 <= c < len(rows[0]) and rows[r][c] != WALL and (r, c) not in seen:
                seen.add((r, c))
                todo.append((r, c))
    return seen


def _regions(cells: list[Cell]) -> list[list[Cell]]:
    """The 4-connected regions of ``cells``, each in row-major order."""
    left, out = set(cells), []
    for cell in cells:
        if cell not in left:
            continue
        left.discard(cell)
        region, todo = [cell], [cell]
        while todo:
            for n in _around(todo.pop()):
                if n in left:
                    left.discard(n)
                    region.append(n)
                    todo.append(n)
        out.append(sorted(region))
    return out


def _is_hallway(rows: list[list[str]], region: list[Cell]) -> bool:
    doors = {n for c in region for n in _around(c) if rows[n[0]][n[1]] == DOOR}
    rs, cs = [r for r, _ in region], [c for _, c in region]
    long, short = sorted((max(rs) - min(rs) + 1, max(cs) - min(cs) + 1), reverse=True)
    return len(doors) >= HALLWAY_DOORS and long >= HALLWAY_ASPECT * short
