"""Goals of a navigation map placed at random (``[placement] seed``), under two rules.

``rooms`` keeps the shipped set's spread over the rooms: every room receives as many goals as it
holds in the shipped map, and the goals of one room (in the file's order) take distinct cells
drawn uniformly among that room's cells. ``cells`` also varies which rooms hold goals: the goals
take distinct cells drawn uniformly among all the cells of all the rooms. The draw depends only
on the placement seed and the map's name.
"""

from __future__ import annotations

import numpy as np

from ...errors import ParameterError
from ...support.seeds import derived_seed
from .mapfile import Goal, NavMap


RULE_TEXT = {"rooms": "each room keeps its number of goals, drawn uniformly",
             "cells": "every goal on a distinct cell drawn uniformly among all room cells"}


def place_goals(navmap: NavMap, seed: int, rule: str = "rooms") -> tuple[Goal, ...]:
    """The goals of ``navmap`` (same names, roles and order) moved to random cells: of their own
    rooms (``rooms``), or of any room (``cells``)."""
    if rule == "cells":
        return _place_anywhere(navmap, seed)
    rng = np.random.default_rng(derived_seed(seed, f"placement/{navmap.name}"))
    by_room: dict[int, list[Goal]] = {}
    for goal in navmap.goals:
        place = navmap.place_of(goal.cell)
        if place.kind != "room":
            raise ParameterError(f"goal {goal.name} of map {navmap.name} is not in a room: it cannot be placed")
        by_room.setdefault(place.index, []).append(goal)
    moved: dict[str, Goal] = {}
    for room in navmap.rooms:  # rooms in index order, so the draws come in a fixed order
        goals = by_room.get(room.index, [])
        if not goals:
            continue
        picks = rng.choice(len(room.cells), size=len(goals), replace=False)
        for goal, i in zip(goals, picks):
            row, col = room.cells[int(i)]
            moved[goal.name] = Goal(goal.name, row, col, goal.role)
    return tuple(moved[g.name] for g in navmap.goals)


def _place_anywhere(navmap: NavMap, seed: int) -> tuple[Goal, ...]:
    """Distinct cells drawn uniformly among the cells of all rooms (rooms in index order)."""
    rng = np.random.default_rng(derived_seed(seed, f"placement-cells/{navmap.name}"))
    cells = [cell for room in navmap.rooms for cell in room.cells]
    if len(navmap.goals) > len(cells):
        raise ParameterError(f"map {navmap.name} has {len(navmap.goals)} goals but {len(cells)} room cells")
    picks = rng.choice(len(cells), size=len(navmap.goals), replace=False)
    return tuple(Goal(g.name, *cells[int(i)], g.role) for g, i in zip(navmap.goals, picks))


def placed_map_text(navmap: NavMap, seed: int, rule: str = "rooms") -> str:
    """The map file of ``navmap`` with its goals placed by ``seed`` under ``rule``."""
    goals = place_goals(navmap, seed, rule)
    suffix = "" if rule == "rooms" else f"-{rule}"
    head = (["; (absprob.experiments.placement: each room keeps its number of goals, drawn uniformly",
             "; among its cells, all distinct)"] if rule == "rooms" else
            [f"; (absprob.experiments.placement, rule {rule}: {RULE_TEXT[rule]})"])
    lines = [f"; {navmap.name} with its goals placed at random by [placement] seed = {seed}", *head, "",
             f"name {navmap.name}-placement{seed}{suffix}", "", *navmap.grid, ""]
    lines += [f"{g.role} {g.name} {g.row} {g.col}" for g in goals]
    return "\n".join(lines) + "\n"
