"""The arrays the learning kernels read: one task's dynamics and a policy set on that task.

Everything a kernel samples from is laid out as cumulative probabilities once here (rows
end at exactly 1.0), so the kernels and the plain-Python reference search the very same
numbers and make the very same draws.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from ..errors import AbsprobError, ParameterError
from ..support.memo import per_object
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask


class TaskArrays(NamedTuple):
    """A task for learning, one of the packs the kernels take (a named tuple: compiled code
    reads its fields by name). ``moves[moves_ptr[s]:moves_ptr[s+1]]`` are the available moves
    of s; row ``s*M + m`` of (``T_ptr``, ``T_next``, ``T_cum``) is the outcome distribution of
    move m in s; ``b0_cum`` draws the start state."""

    n_states: int
    """S: ground states."""
    n_moves: int
    """M: moves (ground actions)."""
    R: np.ndarray
    """float [S]: the reward of arriving in each state."""
    terminal: np.ndarray
    """bool [S]: the goal states, where an episode ends."""
    b0_cum: np.ndarray
    """float [S]: the cumulative start distribution b0."""
    moves_ptr: np.ndarray
    """int [S+1]: where each state's available moves start in ``moves``."""
    moves: np.ndarray
    """int: the available moves of every state, state by state in move order."""
    T_ptr: np.ndarray
    """int [S*M+1]: where each (state, move) row of outcomes starts in ``T_next`` and ``T_cum``."""
    T_next: np.ndarray
    """int: the next state of each outcome."""
    T_cum: np.ndarray
    """float: each row's cumulative outcome probabilities."""


class CompiledPolicies(NamedTuple):
    """π_1..π_m on one task, the policies' pack of the kernels: ``probabilities[k, e]`` =
    π_k(ξ(s), alpha_id[e]) for every entry e of A_α(s) (see :class:`~absprob.tasks.CompiledTask`),
    and its per-state cumulative ``cumulative[k, e]`` used by grounding."""

    probabilities: np.ndarray
    """float [m, E]: π_k of each entry."""
    cumulative: np.ndarray
    """float [m, E]: per state, the cumulative of ``probabilities`` (what grounding draws from)."""
    alpha_ptr: np.ndarray
    """int [S+1]: where each state's entries (its abstract actions) start."""
    ground_ptr: np.ndarray
    """int [E+1]: where each entry's ground moves start in ``ground_move``."""
    ground_move: np.ndarray
    """int: the moves that ground each entry, entry by entry."""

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
