"""Rounds of jobs on the back-end, each topped up with jobs that wait for nothing.

The planning advances in rounds: the own policies, the cross-evaluation, then LG's unions,
each round a batch of jobs whose results the next one needs. A round ends when its longest job
does, so a round of few jobs leaves workers idle. :class:`Rounds` fills them: it holds the
*fillers*, jobs whose inputs exist (the generalized policies, and every learning cell whose
policies are planned), and adds to each round, longest first, as many as bring its work to
``n_jobs`` times its longest job. A filler's result goes to its own callback, which may add
fillers of its own (a planned policy makes its cells ready); :meth:`Rounds.drain` runs what is
left once no round needs to wait. A job's result does not depend on when it runs (cells and
plans are seeded by what they are), so the order changes the time, never a number.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Iterable, Iterator, Sequence

import joblib


@dataclass(frozen=True)
class Filler:
    """A job that waits for nothing (a joblib delayed call), its cost in the unit of the
    rounds' own jobs, and what receives its result."""

    cost: float
    call: Any
    done: Callable[[Any], None] = lambda result: None


def _tagged(tag: int, function: Callable, args: tuple, kwargs: dict) -> tuple[int, Any]:
    """A call's result with the tag that tells a round's own jobs from its fillers."""
    return tag, function(*args, **kwargs)


class Rounds:
    """Runs rounds of jobs on ``run`` (the runner's dispatcher: ``run(calls, desc, total,
    progress)`` yields results as they finish) with ``n_jobs`` workers, topped up with fillers."""

    def __init__(self, run: Callable, n_jobs: int = 1) -> None:
        self.run = run
        self.n_jobs = max(1, n_jobs)
        self.pending: list[Filler] = []

    def add(self, fillers: Iterable[Filler]) -> None:
        """Fillers to run in the coming rounds (the costliest first; equal costs in the order given)."""
        self.pending.extend(fillers)
        self.pending.sort(key=lambda f: -f.cost)

    def __call__(self, calls: Sequence[tuple[float, Any]], last: bool = False) -> Iterator[Any]:
        """Run ``calls`` ((cost, delayed call)) with fillers (all of them when ``last``) and
        yield the calls' results as they finish; every filler's result goes to its callback
        before this returns. The caller must exhaust the iterator. A round of no calls runs
        nothing unless ``last``."""
        if not calls and not last:
            return
        fillers = take_fillers(calls, self.pending, self.n_jobs, last=last)
        jobs = [(cost, joblib.delayed(_tagged)(i, *call)) for i, (cost, call) in enumerate(calls)]
        jobs += [(f.cost, joblib.delayed(_tagged)(-1 - i, *f.call)) for i, f in enumerate(fillers)]
        jobs.sort(key=lambda job: -job[0])  # the longest first: a round ends when its last job does
        for tag, result in self.run([call for _, call in jobs], desc=None, total=None, progress=False):
            if tag >= 0:
                yield result
            else:
                fillers[-1 - tag].done(result)

    def drain(self) -> None:
        """Run every filler, and those their results add, until none is left."""
        while self.pending:
            for _ in self([], last=True):
                pass


def take_fillers(calls: Sequence[tuple[float, Any]], pending: list[Filler], n_jobs: int, last: bool) -> list[Filler]:
    """Take fillers from ``pending`` (longest first) for a round of ``calls`` until its work
    reaches ``n_jobs`` × its longest job (every worker then has about as much as the longest
    one), or all of them when ``last``; returns them."""
    if last:
        taken = list(pending)
        pending.clear()
        return taken
    room = n_jobs * max(cost for cost, _ in calls) - sum(cost for cost, _ in calls)
    taken = []
    k = 0
    while k < len(pending) and room > 0:
        if pending[k].cost <= room:
            room -= pending[k].cost
            taken.append(pending.pop(k))
        else:
            k += 1
    return taken
