"""MiniGrid layouts as objects maps: the grid after ``reset(seed=SEED)`` and the mission.

Every cell is read as it is: walls, lava, the goal tile, doors with their state, keys, balls
and boxes with their colours (a box's contents as an object inside it), the agent's cell and
direction. The mission becomes a goal named ``mission`` by the environment's class (the
mission strings are generated from templates the class fixes):

* reach a goal tile: DoorKey, LockedRoom, FourRooms, MultiRoom, Empty, LavaGap, Crossing, DistShift;
* open ``env.door``: Unlock;
* carry ``env.obj``: UnlockPickup, BlockedUnlockPickup, KeyCorridor, the ObstructedMaze ids.

Any other class (Fetch ends an episode on a wrong pickup, GoToDoor and GoToObject need the
``done`` action, PutNear a placement) is refused in one line naming its mission. ``minigrid``
is an optional dependency (``absprob[minigrid]``), imported when a function here is called.
"""

from __future__ import annotations

from typing import Any

from ...errors import AbsprobError, MapError, ParameterError
from .problem import Goal, ObjectsMap, Thing, parse_map, to_text

INSTALL = "MiniGrid is not installed: install it with pip install 'absprob[minigrid]'"
REACH = ("DoorKeyEnv", "LockedRoomEnv", "FourRoomsEnv", "MultiRoomEnv", "EmptyEnv", "LavaGapEnv", "CrossingEnv",
         "DistShiftEnv")
OPEN = ("UnlockEnv",)
CARRY = ("UnlockPickupEnv", "BlockedUnlockPickupEnv", "KeyCorridorEnv", "ObstructedMazeEnv", "ObstructedMaze_1Dlhb",
         "ObstructedMaze_Full", "ObstructedMaze_Full_V1", "ObstructedMaze_1Dlhb_V1")
MAX_SEED = 99  # the project's MiniGrid seeds are 0-99


class MissingExtra(AbsprobError, ImportError):
    """MiniGrid is needed and not installed (the message says how to install it)."""


def make_minigrid(env_id: str) -> Any:
    """The raw MiniGrid environment of ``env_id`` (its wrappers removed)."""
    try:  # the optional extra minigrid, imported only when a MiniGrid layout is asked for
        # gymnasium with it: its registry is MiniGrid's ids once minigrid is imported
        import gymnasium as gym
        import minigrid  # noqa: F401  (registers MiniGrid's ids)
        from minigrid.minigrid_env import MiniGridEnv
    except ImportError:
        raise MissingExtra(INSTALL) from None
    if not isinstance(env_id, str) or env_id not in gym.registry:
        raise ParameterError(f"ENV_ID {env_id!r} is not a registered Gymnasium id")
    env = gym.make(env_id).unwrapped
    if not isinstance(env, MiniGridEnv):
        raise ParameterError(f"ENV_ID {env_id!r} is not a MiniGrid environment (it makes {type(env).__name__})")
    return env


def mission_goal(env: Any, env_id: str, things: list[Any]) -> Goal:
    """The goal named ``mission``, by the environment's class (module docstring)."""
    kind = type(env).__name__
    if kind in REACH:
        return Goal("mission", "reach")
    if kind in OPEN or kind in CARRY:
        wanted = env.door if kind in OPEN else env.obj
        found = [i for i, obj in enumerate(things) if obj is wanted]
        if len(found) == 1:
            return Goal("mission", "open" if kind in OPEN else "carry", found[0])
    raise ParameterError(f"{env_id} ({kind}): its mission {str(env.mission)[:200]!r} is not mapped onto an objects goal "
                         f"(mapped: reach the goal tile, open the door, pick up the named object; docs/domains.md)")


def from_minigrid(env_id: str, seed: int) -> ObjectsMap:
    """The objects map of ``env_id`` after ``reset(seed=seed)``, its mission the goal ``mission``."""
    if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= MAX_SEED:
        raise ParameterError(f"seed = {seed!r} must be an integer in 0..{MAX_SEED}")
    env = make_minigrid(env_id)
    env.reset(seed=seed)
    return read_minigrid(env, f"{env_id}-seed{seed}")


def read_minigrid(env: Any, name: str) -> ObjectsMap:
    """The objects map of a MiniGrid environment as it is now (just reset), named ``name``; its
    mission the goal ``mission``. What :func:`from_minigrid` and the MiniGrid environment of the
    class (:mod:`absprob.envs.minigrid_objects`) read a layout with."""
    grid = env.grid
    things_of: list[Any] = []
    cells: list[tuple[int, int] | None] = []
    rows = []
    for y in range(grid.height):
        row = []
        for x in range(grid.width):
            obj = grid.get(x, y)
            kind = getattr(obj, "type", None)
            if obj is None:
                row.append(".")
            elif kind in ("wall", "goal", "lava"):
                row.append({"wall": "#", "goal": "G", "lava": "V"}[kind])
            elif kind in ("door", "key", "ball", "box"):
                row.append(".")
                things_of.append(obj)
                cells.append((y, x))
            else:
                raise MapError(f"{name}: cell ({y}, {x}) holds a {kind}, which the objects class does not "
                               "model (it models walls, lava, goal tiles, doors, keys, balls and boxes)", name)
        rows.append("".join(row))
    rows = _unreached_as_walls(rows, (int(env.agent_pos[1]), int(env.agent_pos[0])))
    for i in range(len(things_of)):  # a box's contents: objects on no cell, after the ones on the grid
        inner = getattr(things_of[i], "contains", None)
        if inner is not None:
            things_of.append(inner)
            cells.append(None)
    if env.carrying is not None:
        raise MapError(f"{name}: the agent starts carrying a {env.carrying.type}", name)
    goal = mission_goal(env, name, things_of)
    counts: dict[str, int] = {}
    things = []
    for obj, cell in zip(things_of, cells):
        counts[obj.type] = counts.get(obj.type, 0) + 1
        state = ("open" if obj.is_open else "locked" if obj.is_locked else "closed") if obj.type == "door" else ""
        inner = getattr(obj, "contains", None)
        contains = next(i for i, o in enumerate(things_of) if o is inner) if inner is not None else None
        things.append(Thing(f"{obj.type}{counts[obj.type]}", obj.type, obj.color, cell, state, contains))
    x, y = (int(v) for v in env.agent_pos)
    problem = ObjectsMap(name, tuple(rows), tuple(things), (y, x), int(env.agent_dir), (goal,))
    return parse_map(to_text(problem), problem.name)  # the text format's checks, on MiniGrid's grid


def _unreached_as_walls(rows: list[str], start: tuple[int, int]) -> list[str]:
    """Cells no path from the start reaches, whatever is open or moved, as walls (MultiRoom's
    grid is empty outside its rooms): no move the agent makes can tell the two apart."""
    seen, stack = {start}, [start]
    while stack:
        r, c = stack.pop()
        for n in ((r + 1, c), (r - 1, c), (r, c + 1), (r, c - 1)):
            if 0 <= n[0] < len(rows) and 0 <= n[1] < len(rows[0]) and n not in seen and rows[n[0]][n[1]] != "#":
                seen.add(n)
                stack.append(n)
    return ["".join(ch if (r, c) in seen else "#" for c, ch in enumerate(row)) for r, row in enumerate(rows)]


def import_map(env_id: str, seed: int) -> tuple[str, str]:
    """(map file text, one line of what the import read and changed) of ``env_id``'s layout
    after ``reset(seed=seed)``: what ``absprob map import minigrid ID --domain objects`` writes.
    The file's comment names the id, the seed and MiniGrid's mission."""
    problem = from_minigrid(env_id, seed)
    env = make_minigrid(env_id)
    env.reset(seed=seed)
    open_cells = sum(1 for obj in env.grid.grid if obj is None or obj.type != "wall")
    walled = open_cells - sum(row.count(".") + row.count("G") + row.count("V") for row in problem.grid)
    counts: dict[str, int] = {}
    for thing in problem.things:
        counts[thing.type] = counts.get(thing.type, 0) + 1
    plural = {"key": "keys", "ball": "balls", "box": "boxes", "door": "doors"}
    things = ", ".join(f"{n} {kind if n == 1 else plural[kind]}" for kind, n in counts.items()) or "no objects"
    goal = problem.goal("mission")
    wanted = "a goal tile" if goal.target is None else problem.things[goal.target].name
    said = (f"{problem.height} x {problem.width} grid, {things}, goal mission: {goal.condition} {wanted} "
            f"(MiniGrid's mission {str(env.mission)!r})")
    if walled:
        said += f"; {walled} unreachable cell{'s' if walled != 1 else ''} became walls"
    comment = f"MiniGrid {env_id} seed {seed}, objects class: {said}"
    return to_text(problem, comment), said


def from_reference(ref: str) -> ObjectsMap:
    """``minigrid:ENV_ID:SEED`` as a map."""
    _, _, rest = ref.partition(":")
    env_id, _, seed = rest.rpartition(":")
    if not env_id or not seed.isdigit():
        raise ParameterError(f"{ref!r}: a MiniGrid reference is minigrid:ENV_ID:SEED, e.g. minigrid:MiniGrid-DoorKey-5x5-v0:0")
    return from_minigrid(env_id, int(seed))
