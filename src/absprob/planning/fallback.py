"""What planning keeps for the fallback of unseen abstract states, and how much a task needs it.

:func:`with_fallback` gives a planned policy a fallback (:mod:`absprob.tasks.fallback`) and what the
"existential" one looks up: for every existential reading of the seen abstract states, the
mean of their distributions weighted by their discounted occupancy Σ_j Σ_{s ∈ S_σ} C_j(s) on
the source tasks (the visits the planning itself weighed them by); readings the tasks never
visit get the plain mean.

:func:`coverage` says how much of a task the policy never saw: how many of the task's abstract
states, and which share of the policy's own discounted visits fall in them.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..tasks.fallback import existential_key
from ..tasks.fallback_names import check_fallback
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask
from .evaluation import evaluate


def occupancy(policy: AbstractPolicy, tasks: Sequence[CompiledTask]) -> dict[tuple, float]:
    """Σ_j Σ_{s ∈ S_σ, s not a goal} C_j(s) per abstract-state key, under the policy."""
    out: dict[tuple, float] = {}
    for task in tasks:
        C = evaluate(task, policy).C
        per_sigma = np.bincount(task.sigma, np.where(task.terminal, 0.0, C), minlength=len(task.registry))
        for sid in np.unique(task.sigma):
            key = task.registry.state(int(sid)).key
            out[key] = out.get(key, 0.0) + float(per_sigma[sid])
    return out


def existential_table(policy: AbstractPolicy, tasks: Sequence[CompiledTask]) -> dict[tuple, np.ndarray]:
    """π per existential reading: the occupancy-weighted mean over the seen σ that share it."""
    if policy.existential:  # its keys already are existential readings
        return {}
    weight = occupancy(policy, tasks)
    sums: dict[tuple, np.ndarray] = {}
    plain: dict[tuple, list[np.ndarray]] = {}
    for key in sorted(policy.table, key=str):
        p = policy.table[key]
        e = existential_key(policy.domain_class, key)
        sums[e] = sums.get(e, np.zeros_like(p)) + weight.get(key, 0.0) * p
        plain.setdefault(e, []).append(p)
    out = {}
    for e, total in sums.items():
        mass = total.sum()
        out[e] = total / mass if mass > 0 else np.mean(plain[e], axis=0)
    return out


def with_fallback(policy: AbstractPolicy, tasks: Sequence[CompiledTask], fallback: str) -> AbstractPolicy:
    """The policy with ``fallback`` and, unless it is "uniform", the existential table built
    from the source tasks it was planned on (kept in the file, so any fallback can be chosen
    later with the file alone)."""
    check_fallback(fallback)
    if fallback == "uniform":
        return policy.with_fallback("uniform")
    table = existential_table(policy, tasks)
    return AbstractPolicy(policy.domain_class, policy.table, policy.existential, dict(policy.metadata), fallback, table)


@dataclass(frozen=True)
class Coverage:
    """How much of a task a policy never saw: where its fallback decides (docs/transfer.md)."""

    task: str
    abstract_states: int
    """Distinct abstract states of the task's non-goal states."""
    unseen: int
    """Of those, how many are not in the policy's table."""
    unseen_visits: float
    """Share of the policy's discounted visits (C_π from b0, as it acts with its fallback) in them."""
    fallback: str
    backed_off: int
    """Unseen abstract states the fallback found a distribution for (the rest are uniform)."""

    def __str__(self) -> str:
        text = (f"{self.unseen} of {self.abstract_states} abstract states of {self.task} unseen by the policy "
                f"({100 * self.unseen_visits:.0f} % of its discounted visits); fallback: {self.fallback}")
        if self.fallback != "uniform" and self.unseen:
            text += f" ({self.backed_off} backed off, {self.unseen - self.backed_off} uniform)"
        return text


def unseen_states(policy: AbstractPolicy, task: CompiledTask) -> np.ndarray:
    """bool per ground state: its abstract state is not in the policy's table (goals: False)."""
    seen = np.array([task.registry.state(i).key in policy.table for i in range(len(task.registry))])
    return ~seen[task.sigma] & ~task.terminal


def coverage(policy: AbstractPolicy, task: CompiledTask) -> Coverage:
    """The coverage of one task by one policy."""
    acting = ~task.terminal
    sids = np.unique(task.sigma[acting])
    lookup = policy.fallback_lookup()
    unseen = [int(s) for s in sids if task.registry.state(int(s)).key not in policy.table]
    how = [lookup.resolve(task.registry.state(s).key)[1] for s in unseen]
    C = evaluate(task, policy).C
    mask = unseen_states(policy, task)
    total = C[acting].sum()
    share = float(C[mask].sum() / total) if total > 0 else 0.0
    return Coverage(task.name, len(sids), len(unseen), share, policy.fallback, sum(h != "uniform" for h in how))
