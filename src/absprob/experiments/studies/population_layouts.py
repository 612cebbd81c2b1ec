"""The population's second family: layouts of MiniGrid's public generators, imported as
navigation maps (``absprob map import minigrid``'s rule, docs/minigrid.md).

The rule, declared before any run. The family's 30 layouts come from the generators of
:data:`MINIGRID_GENERATORS` in that order and those counts (FourRooms 6, MultiRoom-N6 9,
LockedRoom 6, KeyCorridorS6R3 6, Playground 3: the generators of MiniGrid 3.2.0 whose layouts
import into several rooms joined by doors with room for the 30 goals and more). Left out:
MultiRoom-N4-S5 (v1 has 18-33 room cells, so 30 goals would fill nearly every room cell; v0 is
deprecated), KeyCorridor's smaller sizes, DoorKey, Unlock and the crossings (one or two rooms or
fewer than 30 room cells), ObstructedMaze (its rooms are Playground's grid of nine). Each generator's MiniGrid seeds are the permutation of 0..99
``default_rng(derived_seed(seed, "population/minigrid/<id>")).permutation(100)`` taken in
order: its i-th layout is the i-th seed of that list whose imported map has at least
``sources + targets`` room cells (a seed that has fewer is passed over, the next one taken).
Seeds from 100 on are never drawn: that range is held out. The map is the import with the
hallway rule (``corridors=True``, so LockedRoom's and KeyCorridor's middle column is a
corridor, as the buildings' are) and without MiniGrid's own goal; its goals are drawn as
``generate.building`` draws a building's: ``sources + targets`` distinct room cells (row-major
order) chosen uniformly without replacement by ``default_rng(derived_seed(seed,
"population/minigrid/goals/<label>"))``, the first ``sources`` named S1.. (role source), the
others T1.. (role target). Layout k is ``maps/mNN.map``, named ``population-mNN``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ...domains.navigation.minigrid import convert, make_minigrid, read_layout
from ...errors import ParameterError
from ..run.cells import derived_seed

MINIGRID_GENERATORS: tuple[tuple[str, int], ...] = (
    ("MiniGrid-FourRooms-v0", 6),
    ("MiniGrid-MultiRoom-N6-v0", 9),
    ("MiniGrid-LockedRoom-v0", 6),
    ("MiniGrid-KeyCorridorS6R3-v0", 6),
    ("MiniGrid-Playground-v0", 3),
)
"""(generator, how many layouts) of the MiniGrid family, in the order of the labels m01.."""
SEEDS = 100
"""MiniGrid seeds are drawn from 0..SEEDS - 1 only; the seeds from SEEDS on stay unused."""
ROOM = "."


@dataclass(frozen=True)
class LayoutSpec:
    """Layout k of the MiniGrid family: its label (``mNN``), map name, generator and MiniGrid seed."""

    label: str
    name: str
    generator: str
    seed: int


def seed_order(root: int, generator: str) -> list[int]:
    """The generator's MiniGrid seeds in the order the rule takes them: a permutation of 0..99."""
    rng = np.random.default_rng(derived_seed(root, f"population/minigrid/{generator}"))
    return [int(s) for s in rng.permutation(SEEDS)]


def room_grid(generator: str, seed: int, env=None) -> list[str]:
    """The imported map's grid rows of one MiniGrid layout (hallway rule on, no goals)."""
    env = make_minigrid(generator) if env is None else env
    return convert(read_layout(env, seed), 0, corridors=True)[0]


def room_cells(rows: Sequence[str]) -> list[tuple[int, int]]:
    return [(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == ROOM]


def layout_specs(root: int, generators: Sequence[tuple[str, int]], goals: int) -> list[LayoutSpec]:
    """The family's layouts by the rule of the module docstring; ``goals`` room cells at least."""
    count = sum(n for _, n in generators)
    width = max(2, len(str(count)))
    specs: list[LayoutSpec] = []
    for generator, n in generators:
        env = make_minigrid(generator)
        taken = 0
        for seed in seed_order(root, generator):
            if taken == n:
                break
            if len(room_cells(room_grid(generator, seed, env))) >= goals:
                label = f"m{len(specs) + 1:0{width}d}"
                specs.append(LayoutSpec(label, f"population-{label}", generator, seed))
                taken += 1
        if taken < n:
            raise ParameterError(f"{generator}: only {taken} of its seeds 0-{SEEDS - 1} give {goals} room cells; "
                                 f"the MiniGrid family asks {n}")
    return specs


def layout_text(spec: LayoutSpec, root: int, sources: int, targets: int) -> str:
    """The map file of one layout: a comment naming the rule, the imported grid, the drawn goals."""
    rows = room_grid(spec.generator, spec.seed)
    cells = room_cells(rows)
    rng = np.random.default_rng(derived_seed(root, f"population/minigrid/goals/{spec.label}"))
    picks = [cells[int(i)] for i in rng.choice(len(cells), size=sources + targets, replace=False)]
    lines = [f"; layout {spec.label} of the population study (absprob.experiments.studies.population_layouts): "
             f"{spec.generator} reset seed {spec.seed},",
             "; imported by absprob map import minigrid's rule with corridors (docs/minigrid.md); "
             f"{sources} sources and {targets} targets on distinct room cells drawn uniformly", "",
             f"name {spec.name}", "", *rows, ""]
    lines += [f"source S{i + 1} {r} {c}" for i, (r, c) in enumerate(picks[:sources])]
    lines += [f"target T{i + 1} {r} {c}" for i, (r, c) in enumerate(picks[sources:])]
    return "\n".join(lines) + "\n"


__all__ = ["MINIGRID_GENERATORS", "LayoutSpec", "layout_specs", "layout_text", "seed_order"]
