"""The terrain domain class (paper §IV-C; docs/tutorial.md): the illustrative example's grid world.

A ground state is the agent's cell, described by one atom, its terrain about the cell's own
constant (``sand(c_0_1)``); so the abstract state is exactly the terrain (``sand(X0)``) and
there are four of them. There is no action abstraction: the abstract actions are the ground
moves, as 0-arity action atoms ``north``, ``east``, ``south``, ``west``, always available.
A move into a thin wall or off the grid leaves the agent where it was.

Decisions (the paper does not say): moves succeed with probability ``success`` (default 1,
deterministic; otherwise the agent stays); b0 is 1 on the start cell (the paper: "the initial
state is always the top-left one").
"""

from __future__ import annotations

import os

from ...support.checks import check_range
from ...errors import ParameterError
from ...relational import ActionsDeclared, Atom, DomainClass, ExactlyOne, Precondition
from ..base import MOVES, GroundModel
from .mapfile import Cell, TerrainMap, load_terrain

TERRAIN_PREDICATES = ("dirt", "sand", "grass", "rocks")
ACTION_PREDICATES = ("north", "east", "south", "west")  # one per move of MOVES, same order
GOAL_NAMES = ("goal", "R")  # how a Task names the map's (only) goal

TERRAIN = DomainClass(
    name="terrain",
    state_predicates=TERRAIN_PREDICATES,
    action_predicates=ACTION_PREDICATES,
    moves=MOVES,
    arities=(1,) * len(TERRAIN_PREDICATES),
    background=(
        ExactlyOne(TERRAIN_PREDICATES, name="one terrain"),
        ActionsDeclared(ACTION_PREDICATES),
        *(Precondition.parse(f"{a} <- ") for a in ACTION_PREDICATES),
    ),
)

_ACTIONS = tuple((Atom(a), m) for m, a in enumerate(ACTION_PREDICATES))


def constant(cell: Cell) -> str:
    return f"c_{cell[0]}_{cell[1]}"


def cell_atoms(tmap: TerrainMap, cell: Cell) -> tuple[frozenset[Atom], tuple[tuple[Atom, int], ...]]:
    """The ground state of the agent in ``cell`` and its action atoms with their moves."""
    return frozenset({Atom(tmap.terrain(cell), (constant(cell),))}), _ACTIONS


def ground_model(
    terrain_map: TerrainMap | str | os.PathLike, goal: str | None = None, success: float = 1.0
) -> GroundModel:
    """The ground RMDP of a terrain task: R = 1 at the goal, which is absorbing; b0 = 1 on the
    start cell. ``goal`` None or "goal" names the map's goal (a map has exactly one)."""
    check_range("success probability", success, 0.0, 1.0, low_open=True)
    tmap = terrain_map if isinstance(terrain_map, TerrainMap) else load_terrain(terrain_map)
    if goal is not None and goal not in GOAL_NAMES:
        raise ParameterError(
            f"goal {goal!r} is not a goal of terrain map {tmap.name} ({tmap.path}): a terrain map "
            f"has one goal, the cell marked R, named 'goal'"
        )
    index = {c: i for i, c in enumerate(tmap.cells)}
    states, actions, outcomes = [], [], []
    for cell in tmap.cells:
        atoms, acts = cell_atoms(tmap, cell)
        states.append(atoms)
        actions.append(acts)
        per_move: list[tuple[tuple[int, float], ...]] = [() for _ in MOVES]
        if cell != tmap.goal:
            s = index[cell]
            for move, landing in tmap.neighbours(cell):
                t = index[landing]
                per_move[move] = ((t, success), (s, 1.0 - success)) if success < 1.0 and t != s else ((t, 1.0),)
        outcomes.append(tuple(per_move))
    b0 = [0.0] * len(index)
    b0[index[tmap.start]] = 1.0
    return GroundModel(
        domain_class=TERRAIN,
        name=f"{tmap.name}:goal",
        labels=tmap.cells,
        state_atoms=tuple(states),
        actions=tuple(actions),
        outcomes=tuple(outcomes),
        goals=(index[tmap.goal],),
        b0=tuple(b0),
    )
