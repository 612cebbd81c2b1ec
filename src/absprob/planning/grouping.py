"""A library of generalized policies (the paper's proposed future work, §VII;
the choices are in docs/decisions.md).

"Instead of ignoring some policies or generalizing all of them in one single policy, one could
use a measure to decide which solutions should be combined and which should not." Here:

* the measure is the cross-evaluation matrix ``M[i, j] = W_i(π_j) / W_i(π_i)`` of the sources'
  own policies (eq. 3, the quantity the library builder of Fig. 2 already weighs), made
  symmetric, ``(M[i, j] + M[j, i]) / 2``: how well each of two tasks is served by the other's
  policy. Two groups are as close as the mean of this over their pairs (average linkage);
* groups are merged agglomeratively, closest first (ties: the pair with the smallest task
  indices), and each final group gets one AbsProb-PI-multiple policy of its tasks;
* how many groups: a fixed k (``groups=k``; k larger than the number of tasks gives one group
  per task), or ``"auto"``: a merge is made only if the policy planned for the merged group
  keeps at least ``share`` (default 0.8) of every member's own value W_i(π_i); candidate
  pairs are tried closest first and the grouping stops when no pair can merge;
* the merge test's plan: LG's rule (the runs' and ``absprob library --generalized``'s) plans
  each candidate union on a budget of its own, at most :data:`TEST_ITERATIONS` updates
  (:func:`merge_test_config`), and then each final group of several tasks again with
  ``config`` for its policy, so a grouping's policies are full plans whatever the budget.
  :func:`group_sources` takes the tests' configuration as ``test_config``; without it each
  test is the candidate union's full plan, which is then also the group's policy (the rule
  before the budget, an option: ``group_test_iterations = 0``).

Everything is deterministic (the planner is, and every tie is broken by index).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable, Generator, Sequence

import numpy as np

from ..support.checks import check_range
from ..errors import ParameterError
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask
from .absprob_pi import AbsProbPIConfig, PlanningResult, absprob_pi_multiple
from .evaluation import evaluate
from .library import plan_own_policies

AUTO = "auto"
SHARE = 0.8
"""The auto rule: a merged group's policy keeps at least this share of each member's own value."""
TEST_ITERATIONS = 150
"""LG's rule: a merge test plans its union with at most this many updates (then each final
group is planned in full). Chosen by a criterion declared before the measurement, on
development maps only (benchmarks/lg_test_budget.py, docs/decisions.md)."""
FULL_TESTS = 0
"""The budget that means none: each merge test is the union's full plan (the rule before the budget)."""


@dataclass(frozen=True, eq=False)
class GroupedLibrary:
    """One generalized policy per group of source tasks (groups in order of their first task)."""

    policies: tuple[AbstractPolicy, ...]
    groups: tuple[tuple[str, ...], ...]
    cross: np.ndarray
    """M[i, j] = W_i(π_j) / W_i(π_i) over the source tasks in the given order."""
    rule: str

    def __len__(self) -> int:
        return len(self.policies)


def cross_evaluation(tasks: Sequence[CompiledTask], own: Sequence[AbstractPolicy]) -> np.ndarray:
    """M[i, j] = W_i(π_j) / W_i(π_i): task i's value under task j's own policy, relative."""
    W = cross_values(tasks, own)
    return W / np.diag(W)[:, None]


def check_groups(groups: object) -> int | str:
    """An integer >= 1 or "auto"; anything else is refused."""
    if groups == AUTO:
        return AUTO
    if isinstance(groups, bool) or not isinstance(groups, (int, np.integer)) or groups < 1:
        raise ParameterError(f"groups = {groups!r} must be an integer >= 1 or 'auto'")
    return int(groups)


def test_budget(test_iterations: int, max_iterations: int) -> int | None:
    """The iteration cap of LG's merge tests, or None when each test is the union's full plan:
    ``test_iterations`` is :data:`FULL_TESTS`, or at least ``max_iterations`` (the test's plan
    would then be the full one, and planning the final groups again would change nothing)."""
    return None if test_iterations == FULL_TESTS or test_iterations >= max_iterations else test_iterations


def merge_test_config(config: AbsProbPIConfig, test_iterations: int = TEST_ITERATIONS) -> AbsProbPIConfig | None:
    """The ``test_config`` of :func:`group_sources` for a budget of ``test_iterations`` updates
    (default LG's rule), None when each test is the full plan (:func:`test_budget`)."""
    budget = test_budget(test_iterations, config.max_iterations)
    return None if budget is None else dataclasses.replace(config, max_iterations=budget)


def group_sources(
    tasks: Sequence[CompiledTask],
    groups: int | str = AUTO,
    config: AbsProbPIConfig = AbsProbPIConfig(),
    own_policies: Sequence[AbstractPolicy] | None = None,
    share: float = SHARE,
    planner: Callable[[list[CompiledTask], AbsProbPIConfig], PlanningResult] = absprob_pi_multiple,
    rank: Sequence[int] | None = None,
    test_config: AbsProbPIConfig | None = None,
) -> GroupedLibrary:
    """Group the source tasks and plan one generalized policy per group (see the module).

    ``planner`` is AbsProb-PI-multiple unless a caller passes a cached version of it. A group
    is planned with its tasks in the order of ``rank`` (one number per task; default: the
    given order), so callers that group several orderings of one set of sources can pass each
    source's place in one run-wide order and plan every union once, whatever ordering asks.
    ``test_config``: the configuration of the merge tests' plans (LG's rule:
    :func:`merge_test_config`; default ``config``: a test's plan is the group's policy); the
    final groups are then planned with ``config``."""
    groups = check_groups(groups)
    check_range("share", share, 0.0, 1.0)
    tasks = list(tasks)
    if not tasks:
        raise ParameterError("group_sources needs at least one source task, got an empty task list")
    own = list(own_policies) if own_policies is not None else plan_own_policies(tasks, config=config)
    if len(own) != len(tasks):
        raise ParameterError(f"own_policies has {len(own)} policies for {len(tasks)} source tasks")
    if rank is not None and len(rank) != len(tasks):
        raise ParameterError(f"rank has {len(rank)} places for {len(tasks)} source tasks")
    W = cross_values(tasks, own)
    steps = merge_steps(W, groups, share, rank, finals=test_config is None)
    planned: dict[tuple[int, ...], PlanningResult] = {}
    try:
        group = next(steps)
        while True:
            if group not in planned:
                planned[group] = planner([tasks[i] for i in group], config if test_config is None else test_config)
            group = steps.send(planned[group].W)
    except StopIteration as stop:
        members: list[tuple[int, ...]] = stop.value
    if test_config is not None:  # the tests' plans were for the tests only
        planned = {g: planner([tasks[i] for i in g], config) for g in final_groups(members, rank)}
    return grouped_library([tasks[i].name for i in range(len(tasks))], members, own,
                           {g: r.policy for g, r in planned.items()}, W, groups, share, rank)


def cross_values(tasks: Sequence[CompiledTask], own: Sequence[AbstractPolicy]) -> np.ndarray:
    """W[i, j] = W_i(π_j): task i's value under task j's own policy (eq. 3)."""
    return np.array([[evaluate(t, p).W for p in own] for t in tasks])


def merge_steps(W: np.ndarray, groups: int | str, share: float, rank: Sequence[int] | None = None,
                finals: bool = True) -> Generator[tuple[int, ...], tuple[float, ...], list[tuple[int, ...]]]:
    """The agglomerative grouping over W[i, j] = W_i(π_j) (see the module) as a generator: it
    yields each group it needs planned (task indices in planning order, see ``rank``), is sent
    that plan's W per task in the same order, and returns the final groups (sorted index
    tuples, sorted). With ``finals`` it yields every final group of several tasks last (their
    policies), so a caller may plan the yielded groups of many groupings at once; without, it
    yields the merge tests' unions only and the caller plans :func:`final_groups` itself."""
    cross = W / np.diag(W)[:, None]
    closeness = (cross + cross.T) / 2.0
    W_own = np.diag(W)

    linkages: dict[tuple[tuple[int, ...], tuple[int, ...]], float] = {}

    def linkage(a: tuple[int, ...], b: tuple[int, ...]) -> float:
        """_linkage of two groups, once per pair (a merge changes only the pairs of its union)."""
        found = linkages.get((a, b))
        if found is None:
            found = linkages[(a, b)] = _linkage(closeness, a, b)
        return found

    members: list[tuple[int, ...]] = [(i,) for i in range(len(W))]
    refused: set[tuple[int, ...]] = set()
    limit = 1 if groups == AUTO else int(groups)
    while len(members) > limit:
        pairs = sorted(
            ((a, b) for a in range(len(members)) for b in range(a + 1, len(members))),
            key=lambda ab: (-linkage(members[ab[0]], members[ab[1]]), members[ab[0]], members[ab[1]]),
        )
        merged = None
        for a, b in pairs:
            union = tuple(sorted(members[a] + members[b]))
            if groups != AUTO:
                merged = (a, b, union)
                break
            if union in refused:
                continue
            planned = planning_order(union, rank)
            W_union = yield planned
            if all(W_union[k] >= share * W_own[i] for k, i in enumerate(planned)):
                merged = (a, b, union)
                break
            refused.add(union)
        if merged is None:
            break
        a, b, union = merged
        members = [m for k, m in enumerate(members) if k not in (a, b)] + [union]
    members.sort()
    if finals:
        for group in final_groups(members, rank):
            yield group
    return members


def final_groups(members: Sequence[tuple[int, ...]], rank: Sequence[int] | None = None) -> list[tuple[int, ...]]:
    """The groups of several tasks among ``members``, each in planning order (see ``rank``)."""
    return [planning_order(g, rank) for g in members if len(g) > 1]


def planning_order(group: tuple[int, ...], rank: Sequence[int] | None = None) -> tuple[int, ...]:
    """A group's tasks in the order they are planned: by ``rank`` (default: their indices), ties by index."""
    return tuple(sorted(group)) if rank is None else tuple(sorted(group, key=lambda i: (rank[i], i)))


def grouped_library(names: Sequence[str], members: Sequence[tuple[int, ...]], own: Sequence[AbstractPolicy],
                    plans: dict[tuple[int, ...], AbstractPolicy], W: np.ndarray, groups: int | str, share: float,
                    rank: Sequence[int] | None = None) -> GroupedLibrary:
    """The GroupedLibrary of :func:`merge_steps`' final groups, ``plans`` holding the policy of
    every group of several tasks (keyed by its planning order)."""
    policies = [own[g[0]] if len(g) == 1 else plans[planning_order(g, rank)] for g in members]
    rule = f"auto (share {share:g})" if groups == AUTO else f"{groups} groups"
    return GroupedLibrary(tuple(policies), tuple(tuple(names[i] for i in g) for g in members),
                          W / np.diag(W)[:, None], rule)


class GroupPlans:
    """AbsProb-PI-multiple of groups of sources, each planned once and remembered: pass an
    instance as ``planner`` to :func:`group_sources` (the groupings of several n and
    orderings try many of the same unions).

    A union is asked for with its tasks in the order of the ordering that asks, and the planner
    adds the tasks' gradients and values in that order, so two orders may differ in the last
    bits (and, at a near tie of argmax, in a move). The key is therefore the order up to a swap
    of the first two tasks, the one reordering that changes no number: Σ_j starts from zero, so
    (0 + x₁) + x₂ = (0 + x₂) + x₁ exactly. Every pair of sources is planned once whatever asks
    for it; a result for the swapped order is the remembered one with W and the policy's
    ``source_tasks`` in the asking order, equal to the bit to planning in that order."""

    def __init__(self, planner: Callable[[list[CompiledTask], AbsProbPIConfig], PlanningResult] = absprob_pi_multiple):
        self.planner = planner
        self.planned = 0
        """How many groups were planned (the others were remembered)."""
        self._results: dict[tuple, PlanningResult] = {}

    def __call__(self, tasks: Sequence[CompiledTask], config: AbsProbPIConfig) -> PlanningResult:
        tasks = list(tasks)
        exact = (tuple(tasks), config)
        found = self._results.get(exact)
        if found is None:
            swapped = (tuple(tasks[1::-1] + tasks[2:]), config)
            other = self._results.get(swapped)
            if other is None:
                self.planned += 1
                found = self.planner(tasks, config)
            else:
                found = _swap_first_two(other)
            self._results[exact] = found
        return found


def _swap_first_two(result: PlanningResult) -> PlanningResult:
    """The result of planning with the first two tasks swapped (see GroupPlans)."""
    p = result.policy
    metadata = dict(p.metadata)
    names = list(metadata["source_tasks"])
    metadata["source_tasks"] = names[1::-1] + names[2:]
    policy = AbstractPolicy(p.domain_class, p.table, p.existential, metadata, p.fallback, p.existential_table)
    return dataclasses.replace(result, policy=policy, W=result.W[1::-1] + result.W[2:])


def _linkage(closeness: np.ndarray, a: tuple[int, ...], b: tuple[int, ...]) -> float:
    return float(closeness[np.ix_(a, b)].mean())
