"""Random goal placements (``[placement] seed``): our goal cells are one hand-placed sample, so
the verdicts are also measured on placements drawn at random.

Two rules (``[placement] rule``). ``rooms``, the default, keeps the shipped set's spread over the rooms: every room receives as many goals as
it holds in the shipped map, and the goals of one room (in the file's order, so S1 stays in
S1's room) take distinct cells drawn uniformly among that room's cells. Goals of different
rooms cannot meet, so every goal keeps its own cell. ``cells`` also varies which rooms hold
goals: the goals (in the file's order) take distinct cells drawn uniformly among all the cells
of all the rooms, so a room holds a goal with a chance that grows with its size and may hold
none or several. Under either rule the draw depends only on the placement
seed and the map's name (a digest, never Python's ``hash``), so it is the same in every
process. A placed map is the same layout with new goal directives of the same names and roles,
written as a map file; the map hash in every store key then covers the placement.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np

from ...support import files
from ...domains.navigation import Goal, NavMap, load_map
from ...errors import ParameterError, ResultsError
from .cells import derived_seed
from .config import ReproductionConfig

MAP_FIELDS = ("knowledge", "fig10", "fig11", "fig12")
"""The tables with a map of the paper's configuration (a user's experiments have one each too)."""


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


def apply_placement(config: ReproductionConfig, folder: str | Path) -> ReproductionConfig:
    """``config`` itself without a placement seed; otherwise a copy whose maps are placed map
    files written under ``folder/maps`` (absolute paths)."""
    seed, rule = config.placement.seed, config.placement.rule
    if seed is None:
        return config
    folder = Path(folder) / "maps"
    files.make_folder(folder, ResultsError, "the placed maps' folder")
    paths: dict[str, str] = {}
    changes = {}
    declared = {d.name: d for d in config.experiment}
    for key in (*MAP_FIELDS, *(name for name, d in declared.items() if hasattr(d.record, "map"))):
        section = declared[key].record if key in declared else getattr(config, key)
        if section.map not in paths:
            navmap = load_map(section.map)
            suffix = "" if rule == "rooms" else f"-{rule}"
            path = files.inside(folder, folder / f"{navmap.name}-placement{seed}{suffix}.map")
            text = placed_map_text(navmap, seed, rule)
            if not os.path.lexists(path) or files.read_text(path, what="the placed map") != text:
                files.atomic_write(path, text)
            paths[section.map] = str(path.resolve())
        placed = dataclasses.replace(section, map=paths[section.map])
        if key in declared:
            declared[key] = dataclasses.replace(declared[key], record=placed)
        else:
            changes[key] = placed
    return config.replace(**changes, **({"experiment": tuple(declared.values())} if declared else {}))
