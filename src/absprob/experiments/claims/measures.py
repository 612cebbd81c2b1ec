"""Per-execution values of a run, nested as the inference wants them: per target, one array
per library ordering, one value per execution.

A quantity is ``"final"`` (the whole run: c_K, or the share of all episodes that reached the
goal) or the index of a declared window of episodes (each execution's mean gain, or share of
successes, over the window; the window [1, k] of the gain is exactly c_k). Both readings of
the paper's "rewards" come from the same cells: ``GAIN`` and ``SUCCESS``.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any, Sequence

import numpy as np

from ...errors import ResultsError
from .record import GAIN, SUCCESS
from ..run.cells import derived_seed
from ..run.config import NO_TRANSFER
from ..kinds import stem
from ..run.store import CellResult

FINAL = "final"
Quantity = str | int


def values(result: CellResult, reading: str, quantity: Quantity) -> np.ndarray:
    """One value per execution of the cell."""
    if quantity == FINAL:
        return result.final if reading == GAIN else result.success
    return (result.window_gain if reading == GAIN else result.window_success)[:, int(quantity)]


class Measures:
    """The cells of one run, indexed by (experiment, method, n, target), each a list of its
    cells' (ordering, result) in cell order."""

    def __init__(self, results: dict[Any, CellResult]):
        self.cells: dict[tuple[str, str, int, str], list[tuple[int, CellResult]]] = defaultdict(list)
        for cell, result in sorted(results.items()):
            self.cells[(cell.experiment, cell.method, cell.n, cell.target)].append((cell.ordering, result))
        self.windows: dict[str, tuple[tuple[int, int], ...]] = {}
        for (experiment, *_), parts in self.cells.items():
            for _, result in parts:
                windows = tuple(map(tuple, result.windows.tolist()))
                if self.windows.setdefault(experiment, windows) != windows:
                    raise ResultsError(f"the cells of {stem(experiment)} were kept for different windows of episodes "
                                       f"({list(self.windows[experiment])} and {list(windows)}): run the experiment "
                                       "again to learn them with the configuration's windows")

    def window(self, experiment: str, first: int, last: int | None = None) -> int | None:
        """The index of the experiment's window starting at ``first`` (and ending at ``last``)."""
        for i, (a, b) in enumerate(self.windows.get(experiment, ())):
            if a == first and (last is None or b == last):
                return i
        return None

    def nested(self, experiment: str, method: str, n: int, targets: Sequence[str], reading: str,
               quantity: Quantity, split: int | None = None, half: int = 0) -> dict[str, list[np.ndarray]]:
        """target -> per ordering the executions' values. No transfer uses no ordering: its
        executions form one array per target. With a ``split`` seed, only ``half`` (0 or 1) of
        every array's executions (see :func:`halves`)."""
        out: dict[str, list[np.ndarray]] = {}
        for t in targets:
            parts = self.cells.get((experiment, method, n, t))
            if not parts:
                raise ResultsError(f"no cells of {stem(experiment)}/{method}/n{n}/{t} in the run")
            by_ordering: dict[int, list[np.ndarray]] = defaultdict(list)
            for o, r in parts:
                by_ordering[0 if method == NO_TRANSFER else o].append(values(r, reading, quantity))
            arrays = {o: np.concatenate(v) for o, v in sorted(by_ordering.items())}
            out[t] = list(arrays.values()) if split is None else [
                halves(a, np.random.default_rng(derived_seed(split, f"{stem(experiment)}/{method}/n{n}/{t}/o{o}")))[half]
                for o, a in arrays.items()]
        return out


def halves(values: np.ndarray, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """The executions split in two halves by a permutation drawn from ``rng`` (the first half
    one execution shorter when their number is odd), each kept in execution order: the
    split-half rule of Fig. 11 seeds ``rng`` from the [evaluation] seed and the array's cell
    identity, so a half is the same whichever claim asks for it."""
    order = rng.permutation(len(values))
    cut = len(values) // 2
    return values[np.sort(order[:cut])], values[np.sort(order[cut:])]


def ordering_halves(orderings: int, seed: int, experiment: str) -> tuple[list[int], list[int]]:
    """The orderings (their positions, 0..orderings-1) split in two halves by a permutation seeded
    from ``seed`` and the experiment's name (the first half one shorter when their number is
    odd), each in index order: the selecting and the testing half of a source-count experiment
    over many targets, the same for every method, n, target, reading and claim, so that a choice
    made on the first half is tested on orderings, and so on libraries, it never saw."""
    order = np.random.default_rng(derived_seed(seed, f"{stem(experiment)}/orderings")).permutation(orderings)
    cut = orderings // 2
    return sorted(int(o) for o in order[:cut]), sorted(int(o) for o in order[cut:])


__all__ = ["FINAL", "GAIN", "SUCCESS", "Measures", "halves", "ordering_halves", "values"]
