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
from dataclasses import fields
import os
from pathlib import Path


from ...support import files
from ...domains import domain_record
from ...errors import ParameterError, ResultsError
from .config import ReproductionConfig
from ..kinds import KINDS, PAPER

MAP_FIELDS = ("knowledge", *(table for table, kind, _ in PAPER.values() if "map" in {f.name for f in fields(KINDS[kind].record)}))
"""The tables with a map of the paper's configuration (a user's experiments have one each too)."""


def apply_placement(config: ReproductionConfig, folder: str | Path) -> ReproductionConfig:
    """``config`` itself without a placement seed; otherwise a copy whose maps are placed map
    files written under ``folder/maps`` (absolute paths, for the jobs: the keys and the report
    name them by label and content, see maps.py, so a folder moved elsewhere finds its own)."""
    seed, rule = config.placement.seed, config.placement.rule
    if seed is None:
        return config
    place = domain_record(config.domain).place_goals
    if place is None:  # refused when the configuration was checked
        raise ParameterError(f"placement.seed: the domain class {config.domain!r} has no goal placement")
    folder = Path(folder) / "maps"
    files.make_folder(folder, ResultsError, "the placed maps' folder")
    paths: dict[str, str] = {}
    changes = {}
    declared = {d.name: d for d in config.experiment}
    for key in (*MAP_FIELDS, *(name for name, d in declared.items() if hasattr(d.record, "map"))):
        section = declared[key].record if key in declared else getattr(config, key)
        if section.map not in paths:
            name, text = place(section.map, seed, rule)
            path = files.inside(folder, folder / name)
            if not os.path.lexists(path) or files.read_text(path, what="the placed map") != text:
                files.atomic_write(path, text)
            paths[section.map] = str(path.resolve())
        placed = dataclasses.replace(section, map=paths[section.map])
        if key in declared:
            declared[key] = dataclasses.replace(declared[key], record=placed)
        else:
            changes[key] = placed
    return config.replace(**changes, **({"experiment": tuple(declared.values())} if declared else {}))
