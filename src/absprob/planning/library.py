"""The policy-library builder (paper Fig. 2, "PRPL"; docs/planning.md), after Fernández & Veloso's PLPR.

A source task's own policy enters the library only when no policy already in it does well
enough on that task: W_max < δ · W_i(π_i). So δ = 0 keeps only the first policy and δ = 1
keeps every policy that beats the library on its own task. (The paper's sentence reads the
inequality the other way round; this form matches its statements about δ = 0 and δ = 1.)
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

from ..support.checks import check_range
from ..errors import ParameterError
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask
from .absprob_pi import AbsProbPIConfig, absprob_pi
from .evaluation import evaluate

Planner = Callable[[CompiledTask, AbsProbPIConfig], object]


@dataclass(frozen=True)
class LibraryEntry:
    """What happened to one source task: W_i(π_i) of its own policy, W_max of the library
    on it before the decision (None for the first task) and whether π_i entered."""

    name: str
    W_own: float
    W_max: float | None
    entered: bool


@dataclass(frozen=True, eq=False)
class LibraryResult:
    """The library L (in the order the policies entered) and one entry per source task."""

    policies: tuple[AbstractPolicy, ...]
    entries: tuple[LibraryEntry, ...]
    delta: float

    def __len__(self) -> int:
        return len(self.policies)


def plan_own_policies(
    tasks: Sequence[CompiledTask], planner: Planner = absprob_pi, config: AbsProbPIConfig = AbsProbPIConfig()
) -> list[AbstractPolicy]:
    """π_i = planner(task i) for every source task; plan once, then build several libraries."""
    return [_policy_of(planner(task, config)) for task in tasks]


def build_library(
    tasks: Sequence[CompiledTask],
    delta: float,
    planner: Planner = absprob_pi,
    config: AbsProbPIConfig = AbsProbPIConfig(),
    own_policies: Sequence[AbstractPolicy] | None = None,
) -> LibraryResult:
    """Build a policy library over the source tasks in the given order (paper Fig. 2).

    ``own_policies`` (π_i of every task, e.g. from :func:`plan_own_policies`) skips the
    planning, so the libraries for several δ share one planning per task."""
    check_range("delta", delta, 0.0, 1.0)
    tasks = list(tasks)
    if not tasks:
        raise ParameterError("build_library needs at least one source task, got an empty task list")
    if own_policies is not None and len(own_policies) != len(tasks):
        raise ParameterError(f"own_policies has {len(own_policies)} policies for {len(tasks)} source tasks")
    own: list[AbstractPolicy | None] = list(own_policies) if own_policies is not None else [None] * len(tasks)

    def policy(i: int) -> AbstractPolicy:
        found = own[i]
        if found is None:  # π_i ← AbsProb-PI(task i)   (any abstract planner may be plugged in)
            found = own[i] = _policy_of(planner(tasks[i], config))
        return found

    entries = _decide([t.name for t in tasks], delta, lambda i, j: evaluate(tasks[i], policy(j)).W)
    return LibraryResult(tuple(policy(i) for i, e in enumerate(entries) if e.entered), entries, float(delta))


def library_entries(names: Sequence[str], values: Sequence[Sequence[float]], delta: float) -> tuple[LibraryEntry, ...]:
    """The entries :func:`build_library` gives for the tasks ``names`` in this order, from
    ``values[i][j]`` = W_i(π_j) of task i under task j's own policy (eq. 3) (the same numbers
    to the bit when the values are ``evaluate``'s)."""
    check_range("delta", delta, 0.0, 1.0)
    if not names:
        raise ParameterError("library_entries needs at least one source task, got an empty task list")
    if len(values) != len(names) or any(len(row) != len(names) for row in values):
        raise ParameterError(f"values must be {len(names)} x {len(names)} (W_i(π_j) of the {len(names)} tasks)")
    return _decide(list(names), delta, lambda i, j: float(values[i][j]))


def _decide(names: list[str], delta: float, value: Callable[[int, int], float]) -> tuple[LibraryEntry, ...]:
    """Fig. 2's loop over the tasks in order; ``value(i, j)`` = W_i(π_j)."""
    library: list[int] = []  # L ← [] (the tasks whose own policy entered, in order)
    entries: list[LibraryEntry] = []
    for i, name in enumerate(names):  # for each source task i in the given order
        W_own = value(i, i)
        if not library:  # if L is empty: append π_i
            library.append(i)
            entries.append(LibraryEntry(name, W_own, None, True))
            continue
        W_max = max(value(i, j) for j in library)  # max_{π ∈ L} W_i(π), eq. 3
        entered = W_max < delta * W_own  # if W_max < δ · W_i(π_i): append π_i
        if entered:
            library.append(i)
        entries.append(LibraryEntry(name, W_own, W_max, entered))
    return tuple(entries)


def _policy_of(result: object) -> AbstractPolicy:
    """A planner may return a PlanningResult or an AbstractPolicy."""
    policy = getattr(result, "policy", result)
    if not isinstance(policy, AbstractPolicy):
        raise ParameterError(f"the planner returned {type(result).__name__}, not an AbstractPolicy or PlanningResult")
    return policy
