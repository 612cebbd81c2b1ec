"""Which policy PRQ-learning chooses, per episode: its choice probabilities pooled over cells.

A cell that reuses m policies keeps, per episode, the sum over its executions of the
probabilities of choosing each of them and π_l, Q-learning's own policy (the last column). Here
they are pooled over cells (targets, orderings, blocks), each execution weighing the same, into
three curves over the episodes: the probability of π_l, that of the cell's most chosen member
(:func:`most_chosen`: the reused policy of the largest summed probability over the cell's last
:data:`LAST` episodes) and that of the cell's other members; beside them the uniform level
1/(m+1), pooled the same way (m varies over the orderings for a library).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

LAST = 100
"""The last episodes of a cell that decide its most chosen member."""
QUOTED = (10, 100, 1000)
"""The episodes whose probabilities the report quotes (those up to K, and K itself)."""


def quoted_episodes(episodes: int) -> tuple[int, ...]:
    """The episodes of :data:`QUOTED` up to K, then K."""
    return tuple(sorted({k for k in QUOTED if k <= episodes} | {episodes}))


def most_chosen(choice: np.ndarray, last: int = LAST) -> int:
    """The index (0..m-1) of the reused policy whose probabilities, summed over the cell's
    executions and its last ``last`` episodes, are the largest (the first of equals); π_l, the
    last column, is not a member."""
    return int(np.argmax(choice[-last:, :-1].astype(np.float64).sum(axis=0)))


@dataclass(frozen=True)
class ChoiceCurves:
    """Per episode, the pooled probability of choosing π_l (``own``), the cell's most chosen
    member (``top``) and its other members (``others``); they add up to 1 per episode."""

    own: np.ndarray
    top: np.ndarray
    others: np.ndarray
    uniform: float
    """1/(m+1), pooled over the executions."""
    options: float
    """m+1, pooled over the executions."""
    cells: int
    executions: int

    def at(self, episode: int) -> dict[str, float]:
        """The three probabilities at episode k (1-based)."""
        return {"own": float(self.own[episode - 1]), "most_chosen": float(self.top[episode - 1]),
                "others": float(self.others[episode - 1])}


def pooled(cells: Sequence[tuple[int, np.ndarray]], last: int = LAST) -> ChoiceCurves:
    """The curves of cells given as (executions, choice), choice episodes x (m+1) summed over
    the cell's executions (each cell may reuse another m): sums over cells divided by the
    executions in all (the mean over cells when every cell holds as many executions)."""
    executions = sum(n for n, _ in cells)
    own, top, others = (np.zeros(len(cells[0][1])) for _ in range(3))
    uniform = options = 0.0
    for n, choice in cells:
        c = choice.astype(np.float64)
        best = most_chosen(c, last)
        own += c[:, -1]
        top += c[:, best]
        others += c[:, :-1].sum(axis=1) - c[:, best]
        uniform += n / c.shape[1]
        options += n * c.shape[1]
    return ChoiceCurves(own / executions, top / executions, others / executions, uniform / executions,
                        options / executions, len(cells), executions)
