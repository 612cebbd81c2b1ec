"""The navigation domain class (paper §VI-A; docs/map-format.md): atoms, actions and dynamics of a map.

Every room or corridor cell carries its own marker ``m_<row>_<col>``; doors are constants
``d1, d2, ...``. A door is a passage, not a state: moving into it from one approach cell lands
on the other. Positions are compared with the Manhattan distance to the goal cell.
"""

from __future__ import annotations

from typing import Iterator

from ...support.checks import check_range
from ...support.memo import per_object
from ...relational import ActionsDeclared, Atom, DomainClass, EachObjectHasOne, ExactlyOne, Precondition
from ..base import DELTAS, MOVES, GroundModel
from .mapfile import Goal, NavMap

Cell = tuple[int, int]

LOCATION = ("inRoom", "inCorridor")
OBSERVATION = ("seeEmptySpace", "seeAdjRoom", "seeAdjCorridor", "seeDoor")
POSITION = ("closeGoal", "farGoal")
NEAR_GOAL_DISTANCE = 5  # nearGoal holds when dist(c, g) < 5

# (action stem, observation predicate it needs); the paper lists doors, rooms, corridors, empty space
_ACTIONS = (
    ("goToDoor", "seeDoor"),
    ("goToRoom", "seeAdjRoom"),
    ("goToCorridor", "seeAdjCorridor"),
    ("goToEmpty", "seeEmptySpace"),
)
ACTION_PREDICATES = tuple(f"{stem}{s}Goal" for stem, _ in _ACTIONS for s in ("App", "Away"))

NAVIGATION = DomainClass(
    name="navigation",
    state_predicates=LOCATION + OBSERVATION + POSITION + ("nearGoal",),
    action_predicates=ACTION_PREDICATES,
    moves=MOVES,
    arities=(1,) * (len(LOCATION + OBSERVATION + POSITION)) + (0,),
    background=(
        ExactlyOne(LOCATION, name="one location"),
        EachObjectHasOne(OBSERVATION, POSITION),
        ActionsDeclared(ACTION_PREDICATES),
        *(
            Precondition.parse(f"{stem}{s}Goal(X) <- {obs}(X) & {pos}(X)")
            for stem, obs in _ACTIONS
            for s, pos in (("App", "closeGoal"), ("Away", "farGoal"))
        ),
    ),
)


def marker(cell: Cell) -> str:
    return f"m_{cell[0]}_{cell[1]}"


def _dist(a: Cell, b: Cell) -> int:
    return abs(a[0] - b[0]) + abs(a[1] - b[1])


def cell_atoms(navmap: NavMap, cell: Cell, goal: Cell) -> tuple[frozenset[Atom], tuple[tuple[Atom, int], ...]]:
    """The ground state of the agent in ``cell`` for goal cell ``goal``, and its action atoms
    with the primitive move (index into MOVES) each one means."""
    here = _dist(cell, goal)
    place = navmap.place_of(cell)
    atoms: set[Atom] = {Atom("inRoom" if place.kind == "room" else "inCorridor", (marker(cell),))}
    actions: list[tuple[Atom, int]] = []
    for predicate, obj, position, stem, move in observations(navmap, cell):
        close = _dist(position, goal) < here  # ties count as far
        atoms.add(Atom(predicate, (obj,)))
        atoms.add(Atom("closeGoal" if close else "farGoal", (obj,)))
        actions.append((Atom(f"{stem}{'App' if close else 'Away'}Goal", (obj,)), move))
    if here < NEAR_GOAL_DISTANCE:
        atoms.add(Atom("nearGoal"))
    return frozenset(atoms), tuple(actions)


def observations(navmap: NavMap, cell: Cell) -> Iterator[tuple[str, str, Cell, str, int]]:
    """What the agent in ``cell`` sees, goal aside, in order: (predicate, object, the object's
    position, the stem of its action, the move) per observation."""
    place = navmap.place_of(cell)
    for move, (dr, dc) in enumerate(DELTAS):
        n = (cell[0] + dr, cell[1] + dc)
        door = navmap.door_at(n)
        if door is not None:
            if cell not in door.approach:
                continue
            x = door.approach[1] if door.approach[0] == cell else door.approach[0]
            kind = navmap.place_of(x).kind
            stem, predicate = ("goToRoom", "seeAdjRoom") if kind == "room" else ("goToCorridor", "seeAdjCorridor")
            yield predicate, marker(x), x, stem, move
        elif navmap.is_free(n) and navmap.place_of(n) is place:
            yield "seeEmptySpace", marker(n), n, "goToEmpty", move
            for far_door in navmap.doors_approached_from(n):
                if cell not in far_door.approach:
                    yield "seeDoor", far_door.name, far_door.cell, "goToDoor", move


def ground_model(navmap: NavMap, goal: str | Goal, success: float = 0.95) -> GroundModel:
    """The ground RMDP of the task (map, goal): each move succeeds with ``success``, else the
    agent stays; R = 1 at the goal, which is absorbing; b0 uniform over the other cells."""
    check_range("success probability", success, 0.0, 1.0, low_open=True)
    g = navmap.goal(goal) if isinstance(goal, str) else goal
    goal_cell = (g.row, g.col)
    layout = _layout(navmap)
    gr, gc = goal_cell
    states, actions = [], []
    near = Atom("nearGoal")
    for cell, location, seen in layout.cells:  # cell_atoms, from the map's goal-independent part
        here = abs(cell[0] - gr) + abs(cell[1] - gc)
        atoms = {location}
        acts = []
        for observed, (pr, pc), close_atom, far_atom, app, away, move in seen:
            atoms.add(observed)
            if abs(pr - gr) + abs(pc - gc) < here:  # ties count as far
                atoms.add(close_atom)
                acts.append((app, move))
            else:
                atoms.add(far_atom)
                acts.append((away, move))
        if here < NEAR_GOAL_DISTANCE:
            atoms.add(near)
        states.append(frozenset(atoms))
        actions.append(tuple(acts))
    s = layout.index[goal_cell]
    outcomes = list(_outcomes(navmap, layout, success))
    outcomes[s] = tuple(() for _ in MOVES)  # the goal is absorbing
    return GroundModel(
        domain_class=NAVIGATION,
        name=f"{navmap.name}:{g.name}",
        labels=navmap.cells,
        state_atoms=tuple(states),
        actions=tuple(actions),
        outcomes=tuple(outcomes),
        goals=(s,),
    )


class _Layout:
    """The goal-independent part of every cell's atoms, built once per map: the location atom,
    and for each observation (in observations' order, as cell_atoms) the observed atom, the object's
    position, its closeGoal and farGoal atoms, the approaching and moving-away actions and the move."""

    def __init__(self, navmap: NavMap):
        self.index = {c: i for i, c in enumerate(navmap.cells)}
        self.cells = []
        self.outcomes: dict[float, tuple] = {}
        for cell in navmap.cells:
            place = navmap.place_of(cell)
            seen = tuple((Atom(predicate, (obj,)), position, Atom("closeGoal", (obj,)), Atom("farGoal", (obj,)),
                          Atom(f"{stem}AppGoal", (obj,)), Atom(f"{stem}AwayGoal", (obj,)), move)
                         for predicate, obj, position, stem, move in observations(navmap, cell))
            location = Atom("inRoom" if place.kind == "room" else "inCorridor", (marker(cell),))
            self.cells.append((cell, location, seen))


@per_object
def _layout(navmap: NavMap) -> _Layout:
    """The per-map part of the model, built once per map and reused for each of its tasks."""
    return _Layout(navmap)


def _outcomes(navmap: NavMap, layout: _Layout, success: float) -> tuple:
    """outcomes[s][m] of every cell as if none were the goal (the goal's row is emptied per task)."""
    out = layout.outcomes.get(success)
    if out is None:
        index, rows = layout.index, []
        for cell in navmap.cells:
            per_move: list[tuple[tuple[int, float], ...]] = [() for _ in MOVES]
            s = index[cell]
            for move, landing in navmap.neighbours(cell):
                t = index[landing]
                per_move[move] = ((t, success), (s, 1.0 - success)) if success < 1.0 else ((t, 1.0),)
            rows.append(tuple(per_move))
        out = layout.outcomes.setdefault(success, tuple(rows))
    return out
