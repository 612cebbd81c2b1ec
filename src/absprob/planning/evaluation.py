"""Exact evaluation of a policy on a compiled task (paper eqs. 1-3; docs/planning.md).

A stochastic abstract policy acts on a task through its grounding: draw α ~ π(ξ(s), ·), then
a ground action uniformly from A_α(s). Folding the grounding into one probability per
primitive move gives T_π, and then

    V_π = (I - γ T_π)^-1 R,    C_π = b0ᵀ (I - γ T_π)^-1,    W = b0ᵀ V_π.

Both come from one LU factorisation (V by a solve, C by the transposed solve). The sparsity
pattern of I - γ T_π never changes for a task, so it is laid out once (:func:`layout`) and
only its values are refilled for each policy: this is what keeps AbsProb-PI-multiple fast.
Ordered by reverse Cuthill-McKee the matrix of a grid map is banded (half-bandwidth ~20 on
fv2006), and LAPACK's banded LU (partial pivoting) is three times faster than SuperLU's
sparse LU at this size. The solver is chosen per task by cost, once, from the structure
alone (so the choice, and every number computed, is the same on every run and machine):
banded LU does about S·kl·(kl+ku) multiply-adds, sparse LU about as many as its factors hold
non-zeros, times a per-entry cost that measured about BANDED_PER_SPARSE times a banded
multiply-add's on generated buildings of 300-10,000 cells (benchmarks/bench_evaluation.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import scipy.sparse as sp
from scipy.linalg import lapack
from scipy.sparse.csgraph import reverse_cuthill_mckee
from scipy.sparse.linalg import splu

from ..errors import ParameterError
from ..support.memo import per_object
from ..tasks.compiled import ROW_TOLERANCE, CompiledTask
from . import kernels
from ..tasks.policies import AbstractPolicy
from . import bandlu
from .packs import TaskPart

BANDED_PER_SPARSE = 700.0  # banded LU when S·kl·(kl+ku) <= this × non-zeros of splu's factors
BANDED_COLUMNS_MAX = 40_000  # many-column solves by dgbtrs up to this band size (fv2006: 17,446), else splu


@dataclass(frozen=True)
class Evaluation:
    """V_π per ground state, C_π (expected discounted visits from b0) and W = b0ᵀ V_π."""

    V: np.ndarray
    C: np.ndarray
    W: float


@dataclass(frozen=True, eq=False)
class TaskLayout:
    """Index arrays of one task that every evaluation reuses.

    ``entry_state[e]`` is the state of entry e, ``ground_entry[g]`` the entry of ground action
    g, ``ground_flat[g]`` its row ``s*M + m`` in T, ``entry_size[e]`` = |A_α(s)|. The matrix
    I - γ T_π is held in CSC form with a fixed pattern: ``pattern_of_T[k]`` is the pattern slot
    of the k-th stored value of T (in COO order) and ``diagonal`` the slots of the diagonal.
    """

    entry_state: np.ndarray
    ground_entry: np.ndarray
    ground_flat: np.ndarray
    entry_size: np.ndarray
    t_row: np.ndarray
    t_value: np.ndarray
    pattern_of_T: np.ndarray
    diagonal: np.ndarray
    indices: np.ndarray
    indptr: np.ndarray
    order: np.ndarray
    band_row: np.ndarray
    band_col: np.ndarray
    kl: int
    ku: int
    banded: bool
    entry_sigma: np.ndarray
    """ξ of each entry's state (the policy row an entry reads)."""
    actions_of: np.ndarray
    """|A_ab(s)| per state: its number of entries."""
    R_ordered: np.ndarray
    b0_ordered: np.ndarray
    """R and b0 in the solver's (reverse Cuthill-McKee) order."""

    @property
    def n_pattern(self) -> int:
        return len(self.indices)


@per_object
def layout(task: CompiledTask) -> TaskLayout:
    """The index arrays of a task, built once per task."""
    return _build_layout(task)


@per_object
def task_part(task: CompiledTask) -> TaskPart:
    """The task's arrays as planning.kernels read them, gathered once per task."""
    return TaskPart.of(task, layout(task))


def _build_layout(task: CompiledTask) -> TaskLayout:
    S, M = task.n_states, task.n_moves
    entry_state = task.entry_state
    entry_size = np.diff(task.ground_ptr)
    ground_entry = np.repeat(np.arange(len(entry_size)), entry_size)
    ground_flat = entry_state[ground_entry] * M + task.ground_move
    coo = task.T.tocoo()
    t_row, t_col = coo.row.astype(np.int64), coo.col.astype(np.int64)
    state = t_row // M
    # column-major keys sort into CSC order; the diagonal is always in the pattern
    keys = np.concatenate([t_col * S + state, np.arange(S) * S + np.arange(S)])
    unique, slot = np.unique(keys, return_inverse=True)
    indices = (unique % S).astype(np.int32)
    indptr = np.concatenate([[0], np.cumsum(np.bincount(unique // S, minlength=S))]).astype(np.int32)
    rows, cols = unique % S, unique // S
    pattern = sp.csr_matrix((np.ones(len(unique)), (rows, cols)), shape=(S, S))
    order = reverse_cuthill_mckee((pattern + pattern.T).tocsr(), symmetric_mode=True).astype(np.int64)
    rank = np.empty(S, dtype=np.int64)
    rank[order] = np.arange(S)
    i, j = rank[rows], rank[cols]
    kl, ku = (int(max(0, (i - j).max(initial=0))), int(max(0, (j - i).max(initial=0))))
    banded = S * kl * (kl + ku) <= BANDED_PER_SPARSE * _sparse_factor_size(pattern)
    return TaskLayout(
        entry_state=entry_state,
        ground_entry=ground_entry,
        ground_flat=ground_flat,
        entry_size=entry_size,
        t_row=t_row,
        t_value=coo.data.astype(np.float64),
        pattern_of_T=slot[: len(t_row)],
        diagonal=slot[len(t_row):],
        indices=indices,
        indptr=indptr,
        order=order,
        band_row=kl + ku + i - j,
        band_col=j,
        kl=kl,
        ku=ku,
        banded=banded,
        entry_sigma=np.ascontiguousarray(task.sigma[entry_state]),
        actions_of=np.diff(task.alpha_ptr),
        R_ordered=np.ascontiguousarray(task.R[order], dtype=np.float64),
        b0_ordered=np.ascontiguousarray(task.b0[order], dtype=np.float64),
    )


def _sparse_factor_size(pattern: sp.csr_matrix) -> int:
    """Non-zeros of splu's L and U for this pattern, from one factorisation of a strictly
    diagonally dominant matrix with that pattern (pivots then stay on the diagonal, as they
    do for I - γ T_π; the fill depends only on the structure)."""
    values = pattern.tocsc().astype(np.float64)
    values.data[:] = -1.0
    dominant = values + sp.diags(np.asarray(abs(values).sum(axis=0)).ravel() + 1.0)
    lu = splu(dominant.tocsc())
    return int(lu.L.nnz + lu.U.nnz)


# -- from a policy to move probabilities ---------------------------------------------------------


def move_probabilities(task: CompiledTask, entry_probs: np.ndarray) -> np.ndarray:
    """P[s, m]: probability of primitive move m in s under the grounding,
    Σ_α π(σ, α) · count(m in A_α(s)) / |A_α(s)|; rows of terminal states are zero.

    ``entry_probs`` is π(ξ(s), alpha_id[e]) per entry (see AbstractPolicy.entry_probabilities)."""
    lay = layout(task)
    p = np.asarray(entry_probs, dtype=np.float64)
    if p.shape != (len(task.alpha_id),):
        raise ParameterError(
            f"entry probabilities for task {task.name} must have shape ({len(task.alpha_id)},) "
            f"(one per (state, abstract action) entry), got {p.shape}"
        )
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        e = int(np.flatnonzero(~np.isfinite(p) | (p < 0))[0])
        raise ParameterError(f"entry probability {p[e]} of entry {e} in task {task.name} must be finite and >= 0")
    sums = np.bincount(lay.entry_state, p, minlength=task.n_states)
    acting = ~task.terminal & (np.diff(task.alpha_ptr) > 0)
    bad = np.flatnonzero(acting & (np.abs(sums - 1.0) > ROW_TOLERANCE))
    if len(bad):
        s = int(bad[0])
        raise ParameterError(
            f"the abstract-action probabilities of state {task.labels[s]} of task {task.name} "
            f"(abstract state {task.abstract_state(s)}) sum to {sums[s]:.9g}, not 1: the policy puts "
            "mass on abstract actions that are not available there"
        )
    return move_probabilities_unchecked(task, p)


def move_probabilities_unchecked(task: CompiledTask, entry_probs: np.ndarray) -> np.ndarray:
    """:func:`move_probabilities` without its checks, for entry probabilities the planner
    built itself (the Newton step calls it on every iteration)."""
    lay = layout(task)
    weight = (entry_probs / lay.entry_size)[lay.ground_entry]
    P = np.bincount(lay.ground_flat, weight, minlength=task.n_states * task.n_moves)
    P = P.reshape(task.n_states, task.n_moves)
    P[task.terminal] = 0.0
    return P


# -- T_π and the linear solves -------------------------------------------------------------------


def policy_transition(task: CompiledTask, move_probs: np.ndarray) -> sp.csr_matrix:
    """T_π (S x S): T_π(s, s') = Σ_m P[s, m] T(s, m, s'); goal rows are zero."""
    P = task.check_move_probabilities(move_probs)
    S, M = task.n_states, task.n_moves
    mix = sp.csr_matrix((P.ravel(), np.arange(S * M), np.arange(0, S * M + 1, M)), shape=(S, S * M))
    return (mix @ task.T).tocsr()


def _system_values(task: CompiledTask, P: np.ndarray) -> np.ndarray:
    """The values of I - γ T_π in the task's fixed pattern (see TaskLayout)."""
    lay = layout(task)
    data = np.bincount(lay.pattern_of_T, P.ravel()[lay.t_row] * lay.t_value, minlength=lay.n_pattern) * -task.gamma
    data[lay.diagonal] += 1.0
    return data


def _evaluate(task: CompiledTask, P: np.ndarray, banded: bool | None = None) -> Evaluation:
    """V = (I - γT_π)^-1 R and C = b0ᵀ (I - γT_π)^-1 from one factorisation."""
    return _solve(task, _system_values(task, P), banded)


def evaluate_matrix(task: CompiledTask, matrix: np.ndarray) -> Evaluation:
    """V, C, W of a policy matrix π[σ, α] over registry ids (float64, C order): what
    ``_evaluate(task, move_probabilities_unchecked(task, entry probabilities))`` gives, to the last bit,
    with the grounding and the system filled in one compiled pass (the planner's inner step)."""
    return _solve(task, kernels.system_values(matrix, task_part(task)))


def _solve(task: CompiledTask, data: np.ndarray, banded: bool | None = None) -> Evaluation:
    lay = layout(task)
    if lay.banded if banded is None else banded:
        V, C = _solve_banded(lay, data)
    else:
        V, C = solve_sparse(task, data)
    return Evaluation(V=V, C=C, W=float(task.b0 @ V))


def solve_sparse(task: CompiledTask, data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """V and C by SuperLU's sparse LU of the matrix with these pattern values."""
    lay = layout(task)
    S = task.n_states
    lu = splu(sp.csc_matrix((data, lay.indices, lay.indptr), shape=(S, S)))
    return lu.solve(task.R), lu.solve(task.b0, trans="T")


def _band_lu(lay: TaskLayout, data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """LAPACK's banded LU (dgbtrf) of the matrix with these pattern values, in RCM order."""
    band = np.zeros((2 * lay.kl + lay.ku + 1, len(lay.order)), order="F")  # LAPACK's layout: no copy
    kernels.fill_band(data, lay.band_row, lay.band_col, band)
    lu, piv, info = lapack.dgbtrf(band, lay.kl, lay.ku, overwrite_ab=1)
    if info != 0:  # cannot happen for γ < 1 (the matrix is diagonally dominant)
        raise ArithmeticError(f"I - γ T_π is singular (LAPACK dgbtrf info = {info})")
    return lu, piv


def _solve_banded(lay: TaskLayout, data: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    kl, ku, order = lay.kl, lay.ku, lay.order
    lu, piv = _band_lu(lay, data)
    V, _ = lapack.dgbtrs(lu, kl, ku, lay.R_ordered, piv)
    C, _ = lapack.dgbtrs(lu, kl, ku, lay.b0_ordered, piv, trans=1)
    out_V, out_C = np.empty_like(V), np.empty_like(C)
    out_V[order], out_C[order] = V, C
    return out_V, out_C


def solve_columns(task: CompiledTask, P: np.ndarray, Z: np.ndarray) -> np.ndarray:
    """(I - γT_π)^-1 Z for a matrix Z [S, n] of right-hand sides (the planner's Hessian). LAPACK's
    banded solve takes them all at once on small bands; otherwise SuperLU takes them one column
    at a time, which needs no BLAS threads: on two loaded cores, many-column dgbtrs and SuperLU
    solves measured 3-25x slower than that loop on 1,000- and 3,000-cell buildings."""
    lay = layout(task)
    data = _system_values(task, P)
    kl, ku, order = lay.kl, lay.ku, lay.order
    if lay.banded and (2 * kl + ku + 1) * len(order) <= BANDED_COLUMNS_MAX:
        lu, piv = _band_lu(lay, data)
        X, _ = lapack.dgbtrs(lu, kl, ku, Z[order], piv)
        out = np.empty_like(X)
        out[order] = X
        return out
    S = task.n_states
    factor = splu(sp.csc_matrix((data, lay.indices, lay.indptr), shape=(S, S)))
    out = np.empty(Z.shape)
    for j in range(Z.shape[1]):
        out[:, j] = factor.solve(np.ascontiguousarray(Z[:, j]))
    return out


def evaluate_ground_policy(task: CompiledTask, move_probs: np.ndarray) -> Evaluation:
    """V, C and W of the ground policy given as move probabilities [S, M] (eqs. 1-3)."""
    return _evaluate(task, task.check_move_probabilities(move_probs))


def ground_values(task: CompiledTask, move_probs: np.ndarray) -> np.ndarray:
    """W of each ground policy move_probs[e] [N, S, M]: ``[evaluate_ground_policy(task, P).W for
    P in move_probs]`` to the last bit, checked at once and, on a banded task where
    planning.bandlu gives LAPACK's numbers, solved in one compiled call (learning keeps the W of
    every execution's greedy policy)."""
    P = np.asarray(move_probs, dtype=np.float64)
    S, M = task.n_states, task.n_moves
    if P.ndim != 3 or P.shape[1:] != (S, M):
        raise ParameterError(f"ground policies for task {task.name} must have shape (N, {S}, {M}), got {P.shape}")
    lay = layout(task)
    if not (lay.banded and bandlu.applies(lay.kl, lay.ku)) or not len(P):
        return np.array([evaluate_ground_policy(task, p).W for p in P])
    for p in _invalid_first(task, P):  # the first policy that fails a check raises its error
        task.check_move_probabilities(p)
    P = P.copy()
    P[:, task.terminal] = 0.0
    V = bandlu.ground_solutions(P.reshape(len(P), S * M), lay.t_row, lay.t_value, lay.pattern_of_T, lay.diagonal,
                                float(task.gamma), lay.n_pattern, lay.band_row, lay.band_col, S, lay.kl, lay.ku,
                                lay.order, lay.R_ordered)
    if np.isnan(V[:, 0]).any():
        raise ArithmeticError("I - γ T_π is singular (a zero pivot in the banded LU)")
    return np.array([float(task.b0 @ v) for v in V])


def _invalid_first(task: CompiledTask, P: np.ndarray) -> np.ndarray:
    """The policies of P [N, S, M] that CompiledTask.check_move_probabilities refuses (all checks at once)."""
    acting = ~task.terminal & task.avail.any(axis=1)
    bad = ~np.isfinite(P).all(axis=(1, 2)) | (P < 0).any(axis=(1, 2))
    bad |= ((P > 0) & ~task.avail[None] & ~task.terminal[None, :, None]).any(axis=(1, 2))
    with np.errstate(invalid="ignore"):
        bad |= (acting[None] & (np.abs(P.sum(axis=2) - 1.0) > ROW_TOLERANCE)).any(axis=1)
    return P[bad]


def entry_probabilities(task: CompiledTask, policy) -> np.ndarray:
    """π(ξ(s), alpha_id[e]) per entry, from an AbstractPolicy or a matrix over registry ids."""
    if isinstance(policy, AbstractPolicy):
        return policy.entry_probabilities(task)
    matrix = np.asarray(policy, dtype=np.float64)
    n_alpha = len(task.domain_class.abstract_actions)
    needed = int(task.sigma.max()) + 1 if task.n_states else 0
    if matrix.ndim != 2 or matrix.shape[1] != n_alpha or matrix.shape[0] < needed:
        raise ParameterError(
            f"a policy matrix for task {task.name} must have shape (>= {needed}, {n_alpha}) "
            f"(abstract states x abstract actions of {task.domain_class.name!r}), got {matrix.shape}"
        )
    return matrix[task.sigma[layout(task).entry_state], task.alpha_id]


def evaluate(task: CompiledTask, policy) -> Evaluation:
    """Exact V, C, W of an abstract policy (AbstractPolicy or matrix over registry ids)."""
    return _evaluate(task, move_probabilities(task, entry_probabilities(task, policy)))


def evaluate_many(tasks: Sequence[CompiledTask], policy) -> list[Evaluation]:
    """:func:`evaluate` on every task (the AbstractPolicy is turned into a matrix once)."""
    if isinstance(policy, AbstractPolicy) and tasks:
        registries = {id(t.registry): t.registry for t in tasks}
        needed = {key: np.unique(np.concatenate([t.sigma for t in tasks if id(t.registry) == key])) for key in registries}
        matrices = {key: policy.to_matrix(reg, needed[key]) for key, reg in registries.items()}
        return [evaluate(t, matrices[id(t.registry)]) for t in tasks]
    return [evaluate(t, policy) for t in tasks]


# -- the optimum W* (upper bound of every abstract policy) ---------------------------------------


def move_values(task: CompiledTask, V: np.ndarray) -> np.ndarray:
    """Q[s, m] = Σ_s' T(s, m, s') V(s') (undiscounted one-step look-ahead); -inf where m is
    unavailable or s is terminal."""
    Q = (task.T @ np.asarray(V, dtype=np.float64)).reshape(task.n_states, task.n_moves)
    return np.where(task.avail & ~task.terminal[:, None], Q, -np.inf)


def greedy_moves(task: CompiledTask, V: np.ndarray) -> np.ndarray:
    """The greedy move per state (ties: lowest move index); -1 for terminal states and states
    without moves."""
    V = np.asarray(V, dtype=np.float64)
    if V.shape != (task.n_states,):
        raise ParameterError(f"V for task {task.name} must have shape ({task.n_states},), got {V.shape}")
    Q = move_values(task, V)
    best = np.argmax(Q, axis=1)
    best[~np.isfinite(Q.max(axis=1))] = -1
    return best


def _value_iteration(task: CompiledTask, acting: np.ndarray, sweeps: int) -> tuple[np.ndarray, bool]:
    """V after up to ``sweeps`` sweeps of V <- R + γ max_m T_m V from V = R (goal rows R = 1,
    kept; a state without moves keeps 0), and whether it settled (a sweep left V unchanged to
    the last bit: a fixed point of the Bellman optimality operator, which for γ < 1 is V*);
    ``acting``: the non-terminal states with a move."""
    V = task.R.astype(np.float64)
    for _ in range(sweeps):
        best = move_values(task, V).max(axis=1)
        new = np.where(acting, task.gamma * np.where(np.isfinite(best), best, 0.0), V)
        if np.array_equal(new, V):
            return V, True
        V = new
    return V, False


def optimal_values(task: CompiledTask, tol: float = 1e-12, max_iterations: int = 1000,
                   warm_start: int = 0) -> tuple[np.ndarray, float]:
    """(V*, W*) by ground policy iteration over the available moves; every abstract policy
    has W <= W*. A move replaces the current one only if it is better by more than ``tol``,
    so the iteration cannot cycle on ties.

    The first policy takes each state's first available move. From there, states the policy
    never brings to the goal improve only once a neighbour's value is above 0, so the iteration
    may take a linear solve per step of the longest shortest path (on DoorKey-16x16 layouts a
    study's run was stopped with it unfinished).
    With ``warm_start`` = n > 0, up to n sweeps of value
    iteration come first: if a sweep leaves V unchanged to the last bit, V is the Bellman
    optimality operator's fixed point, V*, and is returned without a solve (a deterministic
    task settles in as many sweeps as its longest shortest path); else the policy iteration
    starts from their greedy policy. The default is the cold start."""
    if isinstance(warm_start, bool) or not isinstance(warm_start, (int, np.integer)) or warm_start < 0:
        raise ParameterError(f"warm_start must be a whole number of sweeps >= 0, got {warm_start!r}")
    S, M = task.n_states, task.n_moves
    current = np.argmax(task.avail, axis=1)
    acting = ~task.terminal & task.avail.any(axis=1)
    rows = np.flatnonzero(acting)
    if warm_start:
        V, settled = _value_iteration(task, acting, int(warm_start))
        if settled:
            return V, float(task.b0 @ V)
        current = np.where(acting, np.argmax(move_values(task, V), axis=1), current)
    for _ in range(max_iterations):
        P = np.zeros((S, M))
        P[rows, current[rows]] = 1.0
        V = _evaluate(task, P).V
        Q = move_values(task, V)
        best = np.argmax(Q, axis=1)
        improve = acting & (Q[np.arange(S), best] > Q[np.arange(S), current] + tol)
        if not improve.any():
            return V, float(task.b0 @ V)
        current = np.where(improve, best, current)
    raise ParameterError(f"policy iteration on task {task.name} did not settle in {max_iterations} iterations")
