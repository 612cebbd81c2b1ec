"""The sweep of the paper's experiments (docs/experiments.md) split into cells, the unit of work, storage and resumption.

A cell is (experiment, method, n, ordering, target, block): one block of executions of one
method on one target task with the knowledge of the first n sources of one ordering. Its seed
comes from ``np.random.SeedSequence`` fed with the root seed and a digest of the cell's
identity (never Python's ``hash``, which changes between processes), so a cell gives the same
numbers alone, in any order and on any number of workers. The source orderings are seeded the
same way.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...support.seeds import derived_seed
from ...support.checks import BYTES_PER_EPISODE, ITERATION_SECONDS, STEP_SECONDS, check_memory, check_work
from .config import ReproductionConfig
from ..kinds import Experiment, Grid, stem
from ...domains import domain_record


@dataclass(frozen=True, order=True)
class Cell:
    """One block of learning executions; ``executions`` of them, each of ``episodes``."""

    experiment: str
    method: str
    n: int
    ordering: int
    target: str
    block: int
    executions: int
    episodes: int

    @property
    def identity(self) -> str:
        return f"{stem(self.experiment)}/{self.method}/n{self.n}/o{self.ordering}/{self.target}/b{self.block}"



def cell_seed(config: ReproductionConfig, cell: Cell) -> int:
    return derived_seed(config.seed, cell.identity)


def orderings(config: ReproductionConfig) -> list[tuple[str, ...]]:
    """The random orderings of the source tasks, each a permutation of ``knowledge.sources``."""
    sources = config.knowledge.sources
    out = []
    for k in range(config.knowledge.orderings):
        rng = np.random.default_rng(derived_seed(config.seed, f"ordering/{k}"))
        out.append(tuple(sources[i] for i in rng.permutation(len(sources))))
    return out


def split_executions(executions: int, orderings: int, block: int) -> list[tuple[int, int, int]]:
    """(ordering, block index, count): the executions spread evenly over the orderings (the
    first ones get one more when it does not divide), each share cut into blocks."""
    out = []
    for o in range(orderings):
        share = executions // orderings + (o < executions % orderings)
        for b, start in enumerate(range(0, share, block)):
            out.append((o, b, min(block, share - start)))
    return out


def experiment_cells(config: ReproductionConfig, experiment: str) -> list[Cell]:
    """Every cell of one learning experiment (10, 11, 12 or a user's)."""
    grid = config.experiment_named(experiment).grid(config.learning.episodes)
    if grid is None:
        raise ValueError(f"experiment {experiment!r} has no learning cells")
    split = split_executions(grid.executions, config.knowledge.orderings, config.block)
    return [
        Cell(experiment, method, n, o, target, b, count, grid.episodes)
        for method in grid.methods
        for n in grid.ns
        for target in grid.targets
        for o, b, count in split
    ]


def learning_grids(config: ReproductionConfig) -> list[tuple[Experiment, Grid]]:
    """The experiments run that learn, each with its grid of cells."""
    return [(e, grid) for e in config.named() if (grid := e.grid(config.learning.episodes)) is not None]


def check_maps(config: ReproductionConfig) -> None:
    """Read every map the run will read (those of the experiments it runs that learn, and the
    knowledge's when one of their methods reuses knowledge or the sizes are asked for), so that
    one that is missing or malformed is refused (its error names the file) before the run makes
    its folder or plans anything."""
    grids = [g for _, g in learning_grids(config)]
    refs = [g.map for g in grids]
    if "sizes" in config.experiments or any(config.method(m).uses_knowledge for g in grids for m in g.methods):
        refs.append(config.knowledge.map)
    record = domain_record(config.domain)
    for ref in dict.fromkeys(refs):
        record.load(ref)


def all_cells(config: ReproductionConfig) -> list[Cell]:
    return [c for e, _ in learning_grids(config) for c in experiment_cells(config, e.name)]


def needed_knowledge(config: ReproductionConfig) -> set[int]:
    """The n values whose generalized policies some cell uses."""
    return {cell.n for cell in all_cells(config) if config.method(cell.method).needs_generalized}


def needed_groupings(config: ReproductionConfig) -> set[tuple[str, int]]:
    """The (LG method, n) whose libraries of generalized policies some cell uses."""
    return {(cell.method, cell.n) for cell in all_cells(config) if config.method(cell.method).needs_grouping}


def work_line(config: ReproductionConfig) -> str:
    """The scale and the size of the learning work of ``config``, in one line printed before a
    run starts (cells already stored are counted too: they are read back, not computed)."""
    cells = all_cells(config)
    executions = sum(c.executions for c in cells)
    episodes = sum(c.executions * c.episodes for c in cells)
    return (f"scale {config.scale}, experiments {', '.join(config.experiments)}: {len(cells):,} cells, "
            f"{executions:,} learning executions, {episodes:,} episodes in all")


# -- what a run implies, counted before any cell is made ------------------------------------------


def implied_work(config: ReproductionConfig) -> tuple[int, int, str]:
    """(learning steps, planning iterations x tasks, the largest experiment's product as text)
    at most: every episode runs its whole horizon, every AbsProb-PI its iteration cap (the
    grouping's trial merges aside). Counted from the configuration, never enumerated, so a
    configuration of 10^12 episodes costs nothing to check."""
    horizon, k = config.learning.horizon, config.knowledge
    steps, largest, biggest = 0, "", -1
    ns_planned: set[int] = set()
    plans_per_n = 0
    for e, g in learning_grids(config):
        work = len(g.methods) * len(g.ns) * len(g.targets) * g.executions * g.episodes * horizon
        steps += work
        if work > biggest:
            biggest, largest = work, (f"{e.stem}: {len(g.methods)} methods x {len(g.ns)} n x {len(g.targets)} targets x "
                                      f"{g.executions} executions x {g.episodes} episodes x horizon {horizon}")
        grouped = sum(1 for m in g.methods if config.method(m).needs_generalized or config.method(m).needs_grouping)
        if grouped:
            ns_planned.update(g.ns)
            plans_per_n = max(plans_per_n, grouped)
    own = len(k.sources) * (k.own_iterations or k.max_iterations)
    iterations = own + k.orderings * sum(ns_planned) * k.max_iterations * plans_per_n
    return steps, iterations, largest


def check_run(config: ReproductionConfig, what: str, allow_long: bool = False, workers: int = 1) -> None:
    """Refuse, before any work, a run whose arrays exceed the machine's memory or whose work
    (at checks.STEP_SECONDS and ITERATION_SECONDS) exceeds an hour over ``workers``, unless
    ``allow_long``; and first a map that cannot be read (:func:`check_maps`)."""
    check_maps(config)
    steps, iterations, largest = implied_work(config)
    cells, longest = 0, 0
    for _, g in learning_grids(config):
        q, r = divmod(g.executions, config.knowledge.orderings)  # as split_executions, counted
        blocks = r * -(-(q + 1) // config.block) + (config.knowledge.orderings - r) * -(-q // config.block)
        cells += len(g.methods) * len(g.ns) * len(g.targets) * blocks
        longest = max(longest, g.episodes)
    # each cell keeps two curves of its episodes and its choice probabilities (float32, at most
    # one column per source and π_l); each worker learns a block of executions and records
    # their choice probabilities (float64)
    options = len(config.knowledge.sources) + 1
    check_memory(cells * longest * (16 + 4 * options) + workers * config.block * longest * (BYTES_PER_EPISODE + 8 * options),
                 f"{what} ({cells} cells of up to {longest} episodes)")
    seconds = steps * STEP_SECONDS + iterations * ITERATION_SECONDS
    check_work(seconds, f"{what} ({largest}; {iterations:.3g} planning iterations x tasks)"
               if largest else f"{what} ({iterations:.3g} planning iterations x tasks)", allow_long, workers)
