"""LG's groupings of every (method, ordering, n) of a run, planned together on the workers.

Each grouping is :func:`absprob.planning.grouping.merge_steps`, a generator that yields the
unions it needs planned. All groupings of a run advance side by side, round by round: a
round plans, as one batch of jobs on the back-end, every union some grouping waits for and
no grouping has had planned yet, so a union is planned once per run whatever ordering, n or
experiment asks for it (unions are planned in the run's order of the sources, so that the
same set of sources is the same plan; docs/decisions.md). The cross-evaluation W_i(π_j) is
given once over all sources (the runner's, which also builds the libraries from it), each
grouping taking its prefix's rows and columns. The
rounds run on the runner's :class:`~.rounds.Rounds`, which tops each up with jobs that wait
for nothing (the generalized policies, the learning cells whose policies exist), so that
every worker stays busy while a round's last union is still being planned. Under LG's rule the
merge tests have a budget of their own (``[knowledge] group_test_iterations``): the unions are
planned for the tests only, and one last round plans every final group of several sources for
its policy. With ``group_test_iterations = 0`` each test is the union's full plan, which is then
the group's policy, and there is no last round.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Generator, Mapping, Sequence

import numpy as np
from tqdm import tqdm

from ...planning.grouping import merge_steps
from .rounds import Rounds

Names = tuple[str, ...]
Steps = Generator[tuple[int, ...], tuple[float, ...], list[tuple[int, ...]]]


@dataclass
class _Grouping:
    names: Names
    steps: Steps
    waiting: Names | None = None
    groups: list[Names] | None = None


def plan_groupings(sources: Sequence[str], wanted: dict[tuple[str, int, int], tuple[Names, int | str]], share: float,
                   union_call: Callable[[Names], Any], rows: Mapping[str, Sequence[float]], rounds: Rounds,
                   progress: bool = False, final_call: Callable[[Names], Any] | None = None,
                   ) -> dict[tuple[str, int, int], tuple[list[Names], list[Any]]]:
    """The groups and group policies of every grouping in ``wanted`` (key -> (its sources in
    its ordering's order, its group count or "auto")), planned by the jobs of ``union_call``
    (a union's sources -> a job returning (label, W per task, policy)); ``rows[i][j]`` is
    W_i(π_j) of source i under source j's own policy, j over ``sources``; each round of unions
    runs on ``rounds`` with its fillers. Returns per key (the groups, each
    a tuple of names in the ordering's order; the policies of the groups of several sources,
    None for a group of one). ``final_call`` (jobs like ``union_call``'s, labelled "final"):
    the unions' plans serve the merge tests only, and each final group's policy is its plan."""
    place = {s: i for i, s in enumerate(sources)}
    plans: dict[Names, tuple[tuple[float, ...], Any]] = {}
    finals: dict[Names, Any] = {}
    bar = tqdm(desc="LG unions", unit="plan", disable=not (progress and wanted), dynamic_ncols=True)

    def round_of(calls: list[tuple[float, Any]]) -> None:
        for result in rounds(calls):
            if result[0][0] == "union":
                plans[result[0][1]] = (tuple(result[1]), result[2])
                bar.update()
            else:
                finals[result[0][1]] = result[2]

    groupings: dict[tuple[str, int, int], _Grouping] = {}
    for key, (names, groups) in wanted.items():
        ix = [place[s] for s in names]
        W = np.array([[rows[s][j] for j in ix] for s in names])
        groupings[key] = _Grouping(names, merge_steps(W, groups, share, rank=ix, finals=final_call is None))
        _advance(groupings[key], plans, first=True)
    while True:
        needed = sorted({g.waiting for g in groupings.values() if g.waiting is not None and g.waiting not in plans},
                        key=lambda names: [place[s] for s in names])
        if not needed:
            break
        round_of([(len(names), union_call(names)) for names in needed])
        for g in groupings.values():
            _advance(g, plans)
    def planned_as(group: Names) -> Names:  # a group's sources in the run's order: its plan's key
        return tuple(sorted(group, key=place.__getitem__))

    if final_call is not None:
        last = {planned_as(group) for g in groupings.values() for group in g.groups or () if len(group) > 1}
        if last:
            round_of([(len(names), final_call(names)) for names in sorted(last, key=lambda ns: [place[s] for s in ns])])
    bar.close()
    policy_of = (lambda names: plans[names][1]) if final_call is None else finals.__getitem__
    out = {}
    for key, g in groupings.items():
        assert g.groups is not None
        policies = [None if len(group) == 1 else policy_of(planned_as(group)) for group in g.groups]
        out[key] = (g.groups, policies)
    return out


def _advance(g: _Grouping, plans: dict[Names, tuple[tuple[float, ...], Any]], first: bool = False) -> None:
    """Run the grouping until it waits for a union not planned yet, or ends."""
    try:
        if first:
            g.waiting = _names(g, next(g.steps))
        while g.waiting is not None and g.waiting in plans:
            g.waiting = _names(g, g.steps.send(plans[g.waiting][0]))
    except StopIteration as stop:
        g.waiting = None
        g.groups = [tuple(g.names[i] for i in group) for group in stop.value]


def _names(g: _Grouping, group: tuple[int, ...]) -> Names:
    return tuple(g.names[i] for i in group)
