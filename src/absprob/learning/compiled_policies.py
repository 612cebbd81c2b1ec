"""The arrays the learning kernels read: one task's dynamics and a policy set on that task.

Everything a kernel samples from is laid out as cumulative probabilities once here (rows
end at exactly 1.0), so the kernels and the plain-Python reference search the very same
numbers and make the very same draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import AbsprobError, ParameterError
from ..support.memo import per_object
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask


@dataclass(frozen=True, eq=False)
class TaskArrays:
    """A task for learning. ``moves[moves_ptr[s]:moves_ptr[s+1]]`` are the available moves of
    s; row ``s*M + m`` of (``T_ptr``, ``T_next``, ``T_cum``) is the outcome distribution of
    move m in s; ``b0_cum`` draws the start state."""

    n_states: int
    n_moves: int
    R: np.ndarray
    terminal: np.ndarray
    b0_cum: np.ndarray
    moves_ptr: np.ndarray
    moves: np.ndarray
    T_ptr: np.ndarray
    T_next: np.ndarray
    T_cum: np.ndarray


@dataclass(frozen=True, eq=False)
class CompiledPolicies:
    """π_1..π_m on one task: ``probabilities[k, e]`` = π_k(ξ(s), alpha_id[e]) for every entry
    e of A_α(s) (see :class:`~absprob.tasks.CompiledTask`), and its per-state cumulative
    ``cumulative[k, e]`` used by grounding."""

    probabilities: np.ndarray
    cumulative: np.ndarray
    alpha_ptr: np.ndarray
    ground_ptr: np.ndarray
    ground_move: np.ndarray

    @property
    def m(self) -> int:
        return self.probabilities.shape[0]


@per_object
def task_arrays(task: CompiledTask) -> TaskArrays:
    """Lay a compiled task out for the kernels (once per task: the kernels only read the
    arrays); every non-goal state must have a move."""
    return _task_arrays(task)


def _task_arrays(task: CompiledTask) -> TaskArrays:
    S, M = task.n_states, task.n_moves
    terminal = np.ascontiguousarray(task.terminal, dtype=np.bool_)
    stuck = np.flatnonzero(~terminal & ~task.avail.any(axis=1))
    if stuck.size:
        raise AbsprobError(f"task {task.name}: state {task.labels[stuck[0]]} is not a goal but has no available move")
    moves_ptr = np.zeros(S + 1, dtype=np.int64)
    moves_ptr[1:] = np.cumsum(task.avail.sum(axis=1))
    moves = np.nonzero(task.avail)[1].astype(np.int64)  # row-major: per state, in move order
    T = task.T.tocsr()
    T.sort_indices()
    return TaskArrays(
        n_states=S,
        n_moves=M,
        R=np.ascontiguousarray(task.R, dtype=np.float64),
        terminal=terminal,
        b0_cum=_cumulative(np.asarray(task.b0, dtype=np.float64), np.array([0, S])),
        moves_ptr=moves_ptr,
        moves=moves,
        T_ptr=T.indptr.astype(np.int64),
        T_next=T.indices.astype(np.int64),
        T_cum=_cumulative(T.data.astype(np.float64), T.indptr),
    )


def compile_policies(policies: list[AbstractPolicy], task: CompiledTask) -> CompiledPolicies:
    """π_k(ξ(s), α) per entry of the task for each policy; policies must be of its domain class."""
    return assemble([policy_rows(policy, task, k) for k, policy in enumerate(policies)], task)


def policy_rows(policy: AbstractPolicy, task: CompiledTask, index: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """One policy's row of :class:`CompiledPolicies` on the task: its probabilities over the
    task's entries and their per-state cumulative (checked; ``index`` names it in an error)."""
    check_policy(policy, task, index)
    probabilities = np.ascontiguousarray(policy.entry_probabilities(task), dtype=np.float64)
    running = np.concatenate([[0.0], np.cumsum(probabilities)])
    sums = running[task.alpha_ptr[1:]] - running[task.alpha_ptr[:-1]]
    has_entries = np.diff(task.alpha_ptr) > 0
    bad = np.flatnonzero(has_entries & (np.abs(sums - 1.0) > 1e-6))
    if bad.size:
        s = int(bad[0])
        raise ParameterError(
            f"policy {index}: probabilities over A_ab of {task.abstract_state(s)} (state {task.labels[s]} of "
            f"task {task.name}) sum to {sums[s]:.9g}, not 1"
        )
    return probabilities, _cumulative(probabilities, task.alpha_ptr)


def assemble(rows: list[tuple[np.ndarray, np.ndarray]], task: CompiledTask) -> CompiledPolicies:
    """The CompiledPolicies of the rows :func:`policy_rows` gave on this task, in order."""
    E = len(task.alpha_id)
    probabilities = np.array([p for p, _ in rows]) if rows else np.zeros((0, E))
    cumulative = np.array([c for _, c in rows]) if rows else probabilities
    return CompiledPolicies(
        probabilities=probabilities,
        cumulative=np.ascontiguousarray(cumulative),
        alpha_ptr=task.alpha_ptr.astype(np.int64),
        ground_ptr=task.ground_ptr.astype(np.int64),
        ground_move=task.ground_move.astype(np.int64),
    )


def check_policy(policy: AbstractPolicy, task: CompiledTask, index: int = 0) -> None:
    """A clear error when policy number ``index`` cannot guide the task."""
    if policy.domain_class.name != task.domain_class.name:
        raise ParameterError(
            f"policy {index} is of domain class {policy.domain_class.name!r}, "
            f"but task {task.name} is of domain class {task.domain_class.name!r}"
        )
    if policy.existential != task.registry.existential:
        raise ParameterError(
            f"policy {index} uses existential={policy.existential} abstraction, "
            f"but task {task.name} was compiled with existential={task.registry.existential}"
        )


def _cumulative(p: np.ndarray, ptr: np.ndarray) -> np.ndarray:
    """Per-segment cumulative sums (segment i is ``p[ptr[i]:ptr[i+1]]``) normalised to end at
    exactly 1.0 from the segment's last positive entry on, so that a zero-probability entry is
    never drawn. Summed position by position across all segments at once (segments are short)."""
    p = np.asarray(p, dtype=np.float64)
    ptr = np.asarray(ptr, dtype=np.int64)
    lengths = np.diff(ptr)
    out = np.zeros(len(p))
    last = np.full(len(lengths), -1)
    for j in range(int(lengths.max(initial=0))):
        segs = np.flatnonzero(lengths > j)
        at = ptr[segs] + j
        out[at] = p[at] + (out[at - 1] if j else 0.0)
        positive = p[at] > 0
        last[segs[positive]] = at[positive]
    seg_of = np.repeat(np.arange(len(lengths)), lengths)
    total = out[np.maximum(ptr[1:] - 1, 0)] if len(p) else np.zeros(len(lengths))
    usable = (lengths > 0) & (total > 0)
    out = np.divide(out, total[seg_of], out=np.zeros(len(p)), where=usable[seg_of])
    out[usable[seg_of] & (np.arange(len(p)) >= last[seg_of])] = 1.0
    return out
