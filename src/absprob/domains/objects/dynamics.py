"""MiniGrid's dynamics on an objects map, as a pure function of a world state (docs/domains.md).

A world state is ``(cell, direction, doors, places)``: the agent's cell index (row * width +
column), MiniGrid's direction (0 east, 1 south, 2 west, 3 north), each door's state (0 open,
1 closed, 2 locked, doors in the map's order) and each thing's place (a cell index, or
CARRIED, HIDDEN in a box, GONE: a box toggled open). :func:`step` follows
``MiniGridEnv.step`` of minigrid 3.2 (``minigrid/minigrid_env.py``) and the objects' ``toggle``
(``minigrid/core/world_object.py``); tests/domains/objects replays MiniGrid against it.
"""

from __future__ import annotations

from typing import NamedTuple

from .problem import DELTAS, ObjectsMap

ACTIONS = ("left", "right", "forward", "pickup", "drop", "toggle")
"""MiniGrid's actions 0-5, the primitive moves of the class (``done``, 6, is not one)."""
LEFT, RIGHT, FORWARD, PICKUP, DROP, TOGGLE = range(6)
OPEN, CLOSED, LOCKED = 0, 1, 2
CARRIED, HIDDEN, GONE = -1, -2, -3
GOAL, LAVA = "goal", "lava"
"""Events of a step: the agent stepped onto a goal tile or into lava (MiniGrid's episode ends)."""


class World(NamedTuple):
    cell: int
    direction: int
    doors: tuple[int, ...]
    places: tuple[int, ...]


class Layout:
    """The static part of a map as flat per-cell tables, built once per map."""

    def __init__(self, problem: ObjectsMap):
        self.problem = problem
        W = self.width = problem.width
        self.n_cells = problem.width * problem.height
        flat = "".join(problem.grid)
        self.wall = [ch == "#" for ch in flat]
        self.lava = [ch == "V" for ch in flat]
        self.goal_cells = [i for i, ch in enumerate(flat) if ch == "G"]
        self.is_goal = [ch == "G" for ch in flat]
        self.step = [r * W + c for r, c in DELTAS]
        self.things = problem.things
        self.doors = tuple(i for i, t in enumerate(problem.things) if t.type == "door")
        self.door_slot = {t: k for k, t in enumerate(self.doors)}
        self.portable = [t.type != "door" for t in problem.things]

    def start(self) -> World:
        p = self.problem
        state = {"open": OPEN, "closed": CLOSED, "locked": LOCKED}
        places = tuple(HIDDEN if t.cell is None else t.cell[0] * self.width + t.cell[1] for t in p.things)
        return World(p.start[0] * self.width + p.start[1], p.direction,
                      tuple(state[p.things[i].state] for i in self.doors), places)

    def occupants(self, world: World) -> dict[int, int]:
        """cell index -> the thing on it (doors included)."""
        return {place: i for i, place in enumerate(world.places) if place >= 0}

    def carried(self, world: World) -> int | None:
        for i, place in enumerate(world.places):
            if place == CARRIED:
                return i
        return None


def step(layout: Layout, world: World, action: int) -> tuple[World, str | None]:
    """The world after MiniGrid's ``action`` and the event that ends the episode, if any."""
    cell, d, doors, places = world
    if action == LEFT:
        return World(cell, (d - 1) % 4, doors, places), None
    if action == RIGHT:
        return World(cell, (d + 1) % 4, doors, places), None
    front = cell + layout.step[d]
    occupant = layout.occupants(world).get(front)
    things = layout.things
    if action == FORWARD:
        if layout.wall[front]:
            return world, None
        if occupant is not None and (layout.portable[occupant] or doors[layout.door_slot[occupant]] != OPEN):
            return world, None
        event = GOAL if layout.is_goal[front] else LAVA if layout.lava[front] else None
        return World(front, d, doors, places), event
    carried = layout.carried(world)
    if action == PICKUP:
        if occupant is None or not layout.portable[occupant] or carried is not None:
            return world, None
        return World(cell, d, doors, _set(places, occupant, CARRIED)), None
    if action == DROP:
        empty = not (layout.wall[front] or layout.is_goal[front] or layout.lava[front]) and occupant is None
        if carried is None or not empty:
            return world, None
        return World(cell, d, doors, _set(places, carried, front)), None
    if action == TOGGLE:
        if occupant is None:
            return world, None
        thing = things[occupant]
        if thing.type == "door":
            k = layout.door_slot[occupant]
            if doors[k] == LOCKED:
                key = things[carried] if carried is not None else None
                if key is None or key.type != "key" or key.colour != thing.colour:
                    return world, None
                return World(cell, d, _set(doors, k, OPEN), places), None
            return World(cell, d, _set(doors, k, CLOSED if doors[k] == OPEN else OPEN), places), None
        if thing.type == "box":  # MiniGrid replaces the box by its contents (nothing, if empty)
            places = _set(places, occupant, GONE)
            if thing.contains is not None:
                places = _set(places, thing.contains, front)
            return World(cell, d, doors, places), None
        return world, None
    raise ValueError(f"unknown action {action} (MiniGrid's are 0-5: {', '.join(ACTIONS)})")


def _set(values: tuple[int, ...], i: int, value: int) -> tuple[int, ...]:
    return values[:i] + (value,) + values[i + 1:]
