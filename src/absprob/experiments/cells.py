"""The sweep of the paper's experiments (docs/experiments.md) split into cells, the unit of work, storage and resumption.

A cell is (experiment, method, n, ordering, target, block): one block of executions of one
method on one target task with the knowledge of the first n sources of one ordering. Its seed
comes from ``np.random.SeedSequence`` fed with the root seed and a digest of the cell's
identity (never Python's ``hash``, which changes between processes), so a cell gives the same
numbers alone, in any order and on any number of workers. The source orderings are seeded the
same way.
"""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

import numpy as np

from .config import NO_TRANSFER, ReproductionConfig, is_grouped

LEARNING_EXPERIMENTS = ("10", "11", "12")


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
        return f"fig{self.experiment}/{self.method}/n{self.n}/o{self.ordering}/{self.target}/b{self.block}"

    @property
    def uses_knowledge(self) -> bool:
        return self.method != NO_TRANSFER


def digest_words(text: str, words: int = 4) -> list[int]:
    """32-bit words of the SHA-256 of ``text``: stable entropy for SeedSequence."""
    raw = hashlib.sha256(text.encode("utf-8")).digest()
    return [int.from_bytes(raw[4 * i : 4 * i + 4], "little") for i in range(words)]


def derived_seed(root: int, identity: str) -> int:
    """A 63-bit seed that depends only on the root seed and the identity string."""
    sequence = np.random.SeedSequence(entropy=root, spawn_key=tuple(digest_words(identity)))
    return int(sequence.generate_state(1, np.uint64)[0] >> np.uint64(1))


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
    """Every cell of one learning experiment (10, 11 or 12)."""
    if experiment not in LEARNING_EXPERIMENTS:
        raise ValueError(f"experiment {experiment!r} has no learning cells")
    exp = getattr(config, f"fig{experiment}")
    if experiment == "11":
        ns, targets, episodes = exp.n_values, (exp.target,), exp.episodes
    else:
        ns, targets, episodes = (exp.n,), exp.targets, config.learning.episodes
    split = split_executions(exp.executions, config.knowledge.orderings, config.block)
    return [
        Cell(experiment, method, n, o, target, b, count, episodes)
        for method in exp.methods
        for n in ns
        for target in targets
        for o, b, count in split
    ]


def all_cells(config: ReproductionConfig) -> list[Cell]:
    return [c for e in LEARNING_EXPERIMENTS if e in config.experiments for c in experiment_cells(config, e)]


def needed_knowledge(config: ReproductionConfig) -> set[int]:
    """The n values whose generalized policies some cell uses."""
    ns = set()
    for cell in all_cells(config):
        if cell.method != NO_TRANSFER and not cell.method.startswith("L"):
            ns.add(cell.n)
    return ns


def needed_groupings(config: ReproductionConfig) -> set[tuple[str, int]]:
    """The (LG method, n) whose libraries of generalized policies some cell uses."""
    return {(cell.method, cell.n) for cell in all_cells(config) if is_grouped(cell.method)}


def work_line(config: ReproductionConfig) -> str:
    """The scale and the size of the learning work of ``config``, in one line printed before a
    run starts (cells already stored are counted too: they are read back, not computed)."""
    cells = all_cells(config)
    executions = sum(c.executions for c in cells)
    episodes = sum(c.executions * c.episodes for c in cells)
    return (f"scale {config.scale}, experiments {', '.join(config.experiments)}: {len(cells):,} cells, "
            f"{executions:,} learning executions, {episodes:,} episodes in all")
