"""The objects domain class: its vocabulary and the ground model of a task (docs/domains.md).

The ground states are the world states (:mod:`.dynamics`) reachable from MiniGrid's start by
breadth-first search, plus two sinks: ``goal`` (the mission is done: the agent stepped onto a
goal tile, or carries the object, or the door is open) and ``lava``. b0 is the start. Each
state offers the primitive moves that change it (a move MiniGrid would leave without effect
is not offered), each under one action atom; approach(X) adds the first move of a shortest
path towards facing X (standing on it, for a goal tile).
"""

from __future__ import annotations

from collections import deque
from typing import Hashable

from ...errors import AbsprobError, MapError
from ...relational import ActionsDeclared, Atom, DomainClass, Precondition
from ...support.memo import per_object
from ..base import GroundModel
from .dynamics import ACTIONS, CARRIED, DROP, FORWARD, GOAL, LAVA, LEFT, LOCKED, OPEN, RIGHT, Layout, World, step
from .problem import Goal, ObjectsMap

TYPES = ("key", "ball", "box", "door", "goal")
DOOR_STATES = ("open", "closed", "locked")
RELATIONS = ("carrying", "target", "matchesCarried", "opensLocked", "ahead", "reachable")
NULLARY = ("handsFree", "aheadFree", "lavaAhead", "inLava", "done")
ACTION_PREDICATES = ("approach", "pickup", "drop", "toggle", "forward", "left", "right")

OBJECTS = DomainClass(
    name="objects",
    state_predicates=TYPES + DOOR_STATES + RELATIONS + NULLARY,
    action_predicates=ACTION_PREDICATES,
    moves=ACTIONS,
    arities=(1,) * len(TYPES + DOOR_STATES + RELATIONS) + (0,) * len(NULLARY),
    background=(
        ActionsDeclared(ACTION_PREDICATES),
        Precondition.parse("approach(X) <- reachable(X)"),
        Precondition.parse("pickup(X) <- ahead(X) & handsFree"),
        Precondition.parse("drop(X) <- carrying(X) & aheadFree"),
        Precondition.parse("toggle(X) <- ahead(X)"),
        Precondition.parse("forward <-"),
        Precondition.parse("left <-"),
        Precondition.parse("right <-"),
    ),
)

UNREACHED = 1 << 30
MAX_STATES = 2_000_000
"""The most world states a task may have (a MapError past it: the compiled arrays would not fit a laptop)."""


class _Atoms:
    """Atom objects shared by every state of a map (a state holds references, not copies)."""

    def __init__(self) -> None:
        self._cache: dict[tuple[str, str], Atom] = {}

    def __call__(self, predicate: str, name: str = "") -> Atom:
        key = (predicate, name)
        found = self._cache.get(key)
        if found is None:
            found = self._cache[key] = Atom(predicate, (name,) if name else ())
        return found


def ground_model(problem: ObjectsMap, goal: str | Goal) -> GroundModel:
    """The ground RMDP of (map, mission): deterministic, R = 1 on the goal sink, b0 the start."""
    g = problem.goal(goal) if isinstance(goal, str) else goal
    layout = _layout(problem)
    worlds, outcomes = reachable_worlds(layout, g)
    labels: list[Hashable] = list(worlds)
    index: dict[Hashable, int] = {w: i for i, w in enumerate(worlds)}
    for sink in (GOAL, LAVA):
        if any(sink in row for row in outcomes):
            index[sink] = len(labels)
            labels.append(sink)
    if GOAL not in index:
        raise MapError(f"objects map {problem.name}: goal {g.name} ({g.condition}) cannot be reached from the start",
                       problem.name)
    atom = _Atoms()
    states, actions = [], []
    rows: list[tuple[tuple[tuple[int, float], ...], ...]] = []
    per_world: dict[tuple, _WorldView] = {}
    for w, moves in zip(worlds, outcomes):
        view = per_world.get((w.doors, w.places))
        if view is None:
            view = per_world[(w.doors, w.places)] = _WorldView(layout, w, g, atom)
        state, acts = view.state(w, moves)
        states.append(state)
        actions.append(acts)
        rows.append(tuple(((index[t], 1.0),) if t is not None else () for t in moves))
    states.append(frozenset({atom("done")}))  # the goal sink: absorbing, no action
    actions.append(())
    rows.append(((),) * len(ACTIONS))
    if LAVA in index:  # the lava sink: MiniGrid's episode ends; here it loops, worth 0 (docs/decisions.md)
        states.append(frozenset({atom("inLava")}))
        actions.append(((atom("left"), LEFT), (atom("right"), RIGHT)))
        here = ((index[LAVA], 1.0),)
        rows.append((here, here) + ((),) * (len(ACTIONS) - 2))
    b0 = [0.0] * len(labels)
    b0[0] = 1.0
    return GroundModel(domain_class=OBJECTS, name=f"{problem.name}:{g.name}", labels=tuple(labels),
                       state_atoms=tuple(states), actions=tuple(actions), outcomes=tuple(rows),
                       goals=(index[GOAL],), b0=tuple(b0))


@per_object
def _layout(problem: ObjectsMap) -> Layout:
    return Layout(problem)


def mission_done(layout: Layout, goal: Goal, world: World) -> bool:
    """The mission's condition on a world (a goal tile is reached by a step's event instead)."""
    if goal.target is None:
        return False
    if goal.condition == "carry":
        return world.places[goal.target] == CARRIED
    return world.doors[layout.door_slot[goal.target]] == OPEN


def reachable_worlds(layout: Layout, goal: Goal, limit: int = MAX_STATES) -> tuple[list[World], list[list[object]]]:
    """The worlds reachable from the start (breadth-first, in order of discovery) and, per
    world and action, where the action leads: a world, GOAL, LAVA, or None (no effect)."""
    start = layout.start()
    if mission_done(layout, goal, start):
        raise MapError(f"objects map {layout.problem.name}: goal {goal.name} holds at the start", layout.problem.name)
    seen = {start}
    worlds, outcomes = [start], []
    queue = deque([start])
    while queue:
        w = queue.popleft()
        row: list[object] = []
        for a in range(len(ACTIONS)):
            nxt, event = step(layout, w, a)
            if event is not None or mission_done(layout, goal, nxt):
                row.append(GOAL if event in (GOAL, None) else LAVA)
            elif nxt == w:
                row.append(None)
            else:
                if nxt not in seen:
                    if len(seen) >= limit:
                        raise MapError(f"objects map {layout.problem.name}: more than {limit:,} world states are reachable "
                                       "from the start (MAX_STATES)", layout.problem.name)
                    seen.add(nxt)
                    worlds.append(nxt)
                    queue.append(nxt)
                row.append(nxt)
        outcomes.append(row)
    return worlds, outcomes


class _WorldView:
    """What the atoms of every pose in one world (doors and places fixed) share: each thing's
    own atoms, and the distances that approach(X) follows."""

    def __init__(self, layout: Layout, world: World, goal: Goal, atom: _Atoms):
        self.layout, self.atom = layout, atom
        things = layout.things
        self.occupant = layout.occupants(world)
        self.doors = world.doors
        self.carried = layout.carried(world)
        carried = things[self.carried] if self.carried is not None else None
        locked = {things[i].colour for i, k in layout.door_slot.items() if world.doors[k] == LOCKED}
        self.fixed: list[Atom] = []
        self.cells: list[tuple[str, int, bool]] = []  # (name, cell, whether standing on it reaches it)
        for i, t in enumerate(things):
            place = world.places[i]
            if place < 0 and place != CARRIED:
                continue  # in a box, or a box toggled open
            self.fixed.append(atom(t.type, t.name))
            if t.type == "door":
                state = world.doors[layout.door_slot[i]]
                self.fixed.append(atom(DOOR_STATES[state], t.name))
                if state == LOCKED and carried is not None and carried.type == "key" and carried.colour == t.colour:
                    self.fixed.append(atom("matchesCarried", t.name))
            elif t.type == "key" and place != CARRIED and t.colour in locked:
                self.fixed.append(atom("opensLocked", t.name))
            if place == CARRIED:
                self.fixed.append(atom("carrying", t.name))
            else:
                self.cells.append((t.name, place, False))
            if goal.target == i:
                self.fixed.append(atom("target", t.name))
        for n, cell in enumerate(layout.goal_cells, 1):
            name = f"goal{n}"
            self.fixed.append(atom("goal", name))
            if goal.condition == "reach":
                self.fixed.append(atom("target", name))
            self.cells.append((name, cell, True))
        if carried is None:
            self.fixed.append(atom("handsFree"))
        self.passable = [self._passable(c) for c in range(layout.n_cells)]
        self.distance = [self._distances(cell) for _, cell, _ in self.cells]

    def _passable(self, c: int) -> bool:
        """A cell a shortest path may cross: floor, or an open door (no lava, no goal tile)."""
        lay = self.layout
        if lay.wall[c] or lay.lava[c] or lay.is_goal[c]:
            return False
        occupant = self.occupant.get(c)
        return occupant is None or (not lay.portable[occupant] and self.doors[lay.door_slot[occupant]] == OPEN)

    def _distances(self, target: int) -> list[int]:
        """Moves from each pose (cell * 4 + direction) to facing ``target`` (backward BFS)."""
        lay, passable = self.layout, self.passable
        dist = [UNREACHED] * (lay.n_cells * 4)
        queue: deque[int] = deque()
        for d, delta in enumerate(lay.step):
            p = target - delta
            if 0 <= p < lay.n_cells and passable[p]:
                dist[p * 4 + d] = 0
                queue.append(p * 4 + d)
        while queue:
            pose = queue.popleft()
            p, d = divmod(pose, 4)
            nd = dist[pose] + 1
            for before in (p * 4 + (d + 1) % 4, p * 4 + (d - 1) % 4):  # left, right into pose
                if dist[before] > nd:
                    dist[before] = nd
                    queue.append(before)
            q = p - lay.step[d]  # forward into pose
            if 0 <= q < lay.n_cells and passable[q] and dist[q * 4 + d] > nd:
                dist[q * 4 + d] = nd
                queue.append(q * 4 + d)
        return dist

    def state(self, w: World, moves: list[object]) -> tuple[frozenset[Atom], tuple[tuple[Atom, int], ...]]:
        """The atoms of the agent's pose in this world and its action atoms with their moves."""
        lay, atom = self.layout, self.atom
        front = w.cell + lay.step[w.direction]
        atoms = list(self.fixed)
        acts: list[tuple[Atom, int]] = []
        ahead = self.occupant.get(front)
        ahead_name = lay.things[ahead].name if ahead is not None else None
        if ahead_name is not None:
            atoms.append(atom("ahead", ahead_name))
        elif lay.is_goal[front]:
            atoms.append(atom("ahead", f"goal{lay.goal_cells.index(front) + 1}"))
        elif lay.lava[front]:
            atoms.append(atom("lavaAhead"))
        elif not lay.wall[front]:
            atoms.append(atom("aheadFree"))
        pose = w.cell * 4 + w.direction
        for (name, _, stand), dist in zip(self.cells, self.distance):
            here = dist[pose]
            if here >= UNREACHED or (here == 0 and not stand):
                continue
            atoms.append(atom("reachable", name))
            acts.append((atom("approach", name), self._first_move(w, dist, here)))
        for m, target in enumerate(moves):
            if target is None:
                continue
            if m in (LEFT, RIGHT, FORWARD):
                acts.append((atom(ACTIONS[m]), m))
            elif m == DROP and self.carried is not None:
                acts.append((atom("drop", lay.things[self.carried].name), m))
            elif ahead_name is not None:  # pickup, toggle: the thing ahead
                acts.append((atom(ACTIONS[m], ahead_name), m))
            else:
                raise AbsprobError(f"move {ACTIONS[m]} has an effect in {w} but names no thing")
        return frozenset(atoms), tuple(acts)

    def _first_move(self, w: World, dist: list[int], here: int) -> int:
        """The first move of a shortest path: forward, else left, else right (ties in that order)."""
        if here == 0:
            return FORWARD  # facing a goal tile: stepping onto it
        lay = self.layout
        front = w.cell + lay.step[w.direction]
        if self.passable[front] and dist[front * 4 + w.direction] == here - 1:
            return FORWARD
        if dist[w.cell * 4 + (w.direction - 1) % 4] == here - 1:
            return LEFT
        return RIGHT

