"""One AbsProb-PI-multiple iteration over all source tasks in one compiled call, and a whole
paper-rule run in one.

The per-task path (``evaluate_matrix`` then ``absprob_pi.gradient`` for each task) goes back to
Python once per task for LAPACK's banded LU. Here every task's layout is laid end to end
(:class:`TaskBatch`) and one numba call fills each task's system and band, factorises it and
solves for V and C (planning.bandlu's compiled LU where it gives LAPACK's bits on this
machine, LAPACK's ``dgbtrf`` and two ``dgbtrs`` through planning.lapack otherwise) and adds the
task's gradient to Σ_j G_j, in task order. It runs the same loops (planning.kernels) in the
same order, so every number is the same to the last bit (tests/planning/test_batch.py). In
:meth:`TaskBatch.evaluate` W = b0ᵀV stays a NumPy dot in Python; :func:`paper_rule_run`, the
paper rule's whole loop in one call, takes it from bandlu.ddot, which repeats that dot where
bandlu.dot_matches_numpy() says so. Tasks the layout gives to SuperLU (large buildings) get
their system from the compiled call and their solve from ``splu`` as before; then a second
compiled call adds all gradients.
"""

from __future__ import annotations

import sys
from typing import Sequence, TextIO

import numpy as np
from numba import njit

from ..errors import interrupted
from ..tasks.compiled import CompiledTask
from . import bandlu, kernels, lapack
from .evaluation import Evaluation, layout, solve_sparse
from .packs import BatchArrays, PaperRule, Solver, TaskPart


_CALLED: set[str] = set()  # the kernels this process has called


def _notice_once(kernel) -> None:
    """The first call of ``kernel`` in this process: the first-use notice if numba is about to
    compile it rather than load it (a set, not the dispatcher's signatures property at every
    call, which costs 0.1 ms)."""
    if kernel.__name__ not in _CALLED:
        _CALLED.add(kernel.__name__)
        if not kernel.signatures:
            first_use_notice()


class TaskBatch:
    """The layouts of several tasks end to end, with each task's offsets into them."""

    def __init__(self, tasks: Sequence[CompiledTask]):
        self.tasks = list(tasks)
        lays = [layout(t) for t in self.tasks]
        self.arrays = BatchArrays.of(self.tasks, lays)
        """What the compiled loops read of the tasks."""
        self.sparse = [j for j, lay in enumerate(lays) if not lay.banded]
        self.compiled_lu = np.array([lay.banded and bandlu.applies(lay.kl, lay.ku) for lay in lays], dtype=bool)
        """Per task: factorised by planning.bandlu (LAPACK's numbers, checked on this machine) or by LAPACK."""
        self.workspace = bandlu.workspace(max([t.n_states for t in self.tasks] + [1]),
                                          max([lay.kl for lay in lays] + [0]), max([lay.ku for lay in lays] + [0]))
        """Where bandlu.factor records the factors' non-zeros (sized for the largest task)."""
        self._fused: tuple[list[Evaluation], np.ndarray, np.ndarray] | None = None

    @property
    def solver(self) -> Solver:
        """How the compiled loops factorise: LAPACK's routines, ``compiled_lu`` and ``workspace``."""
        return Solver(lapack.DGBTRF, lapack.DGBTRS, self.compiled_lu, self.workspace, lapack.CHECK_SIGNALS)

    def evaluate(self, matrix: np.ndarray, epsilon: float | None = None) -> list[Evaluation]:
        """V, C, W of the policy matrix on every task; with ``epsilon``, Σ_j G_j and the
        occupancy at this policy as well, kept for :meth:`gradient` of these evaluations."""
        n_sigma, n_alpha = matrix.shape
        _notice_once(iteration)
        fuse = epsilon is not None and not self.sparse
        state_ptr, pattern_ptr = self.arrays.state_ptr, self.arrays.pattern_ptr
        V, C = np.empty(state_ptr[-1]), np.empty(state_ptr[-1])
        data = np.empty(pattern_ptr[-1])
        G, occupancy = np.zeros(n_sigma * n_alpha), np.zeros(n_sigma)
        info = iteration(matrix, self.arrays, self.solver, 0.0 if epsilon is None else epsilon, fuse,
                         V, C, data, G, occupancy)
        if info != 0:  # cannot happen for γ < 1 (the matrix is diagonally dominant)
            raise ArithmeticError(f"I - γ T_π is singular (LAPACK dgbtrf info = {info})")
        for j in self.sparse:
            a, b = state_ptr[j], state_ptr[j + 1]
            V[a:b], C[a:b] = solve_sparse(self.tasks[j], data[pattern_ptr[j]:pattern_ptr[j + 1]])
        evaluations = self._split(V, C)
        if epsilon is not None:
            if not fuse:
                G, occupancy = self._gradient(matrix, V, C, epsilon)
            self._fused = (evaluations, G.reshape(n_sigma, n_alpha), occupancy)
        return evaluations

    def fused_loop(self) -> bool:
        """Whether a whole paper-rule run can be one compiled call (paper_rule_run): every task
        banded (no SuperLU solve from Python) and NumPy's dot repeated to the bit here."""
        return not self.sparse and bandlu.dot_matches_numpy()

    def paper_rule(self, pi: np.ndarray, epsilon: float, mask: np.ndarray, soft: np.ndarray, acting: np.ndarray,
                   reverse: bool, max_iterations: int, tolerance: float, patience: int) -> tuple:
        """:func:`paper_rule_run` on these tasks (``pi`` updated in place)."""
        _notice_once(paper_rule_run)
        rule = PaperRule(float(epsilon), mask, soft, np.asarray(acting, dtype=np.int64), bool(reverse),
                         int(max_iterations), float(tolerance), int(patience))
        try:
            return paper_rule_run(pi, self.arrays, self.solver, rule)
        except SystemError as e:  # Ctrl-C: the loop stopped at its next iteration with the interrupt pending
            if interrupted(e):
                raise KeyboardInterrupt from None
            raise

    def gradient(self, matrix: np.ndarray, evaluations: list[Evaluation], epsilon: float) -> tuple[np.ndarray, np.ndarray]:
        """Σ_j G_j [n_sigma, n_alpha] and Σ_j occupancy_j at ``matrix``, whose evaluations
        these are (see absprob_pi.gradient); from :meth:`evaluate` when it computed them."""
        if self._fused is not None and self._fused[0] is evaluations:
            return self._fused[1], self._fused[2]
        G, occupancy = self._gradient(matrix, np.concatenate([e.V for e in evaluations]),
                                      np.concatenate([e.C for e in evaluations]), epsilon)
        return G.reshape(matrix.shape), occupancy

    def _gradient(self, matrix: np.ndarray, V: np.ndarray, C: np.ndarray, epsilon: float) -> tuple[np.ndarray, np.ndarray]:
        G, occupancy = np.zeros(matrix.size), np.zeros(matrix.shape[0])
        gradients(matrix, self.arrays, epsilon, V, C, G, occupancy)
        return G, occupancy

    def _split(self, V: np.ndarray, C: np.ndarray) -> list[Evaluation]:
        out = []
        state_ptr = self.arrays.state_ptr
        for task, a, b in zip(self.tasks, state_ptr[:-1], state_ptr[1:]):
            V_j, C_j = V[a:b].copy(), C[a:b].copy()  # own arrays, as the per-task path returns
            out.append(Evaluation(V=V_j, C=C_j, W=float(task.b0 @ V_j)))
        return out


INTERRUPTED = 2
"""paper_rule_run's stop code when Ctrl-C stopped it (its KeyboardInterrupt is raised as it returns)."""
NOTICE = "compiling the planner's kernels (first use, about 30 s; numba caches them on disk for later runs)"


def kernels_cached() -> bool:
    """True when numba's cache index of the iteration kernel lists a compiled version of this
    source (as learning.warmup.kernels_cached; numba's cache classes are not public API: if
    they change, say cached, so the notice is never shown wrongly)."""
    try:
        return bool(iteration._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - any change of numba's internals
        return True


def first_use_notice(stream: TextIO | None = None) -> bool:
    """Print :data:`NOTICE` (to stderr) when the kernels are about to be compiled, not loaded;
    returns whether it did."""
    if kernels_cached():
        return False
    print(NOTICE, file=sys.stderr if stream is None else stream, flush=True)
    return True


@njit(cache=True, inline="always")
def part_of(batch, j):
    """Task j's :class:`~absprob.planning.packs.TaskPart`: its slices of the batch's arrays."""
    e0, e1, g0, g1 = batch.entry_ptr[j], batch.entry_ptr[j + 1], batch.ground_ptr[j], batch.ground_ptr[j + 1]
    k0, k1, s0, s1 = batch.t_ptr[j], batch.t_ptr[j + 1], batch.state_ptr[j], batch.state_ptr[j + 1]
    r0, r1, z0, z1 = batch.indptr_ptr[j], batch.indptr_ptr[j + 1], batch.nnz_ptr[j], batch.nnz_ptr[j + 1]
    return TaskPart(
        n_moves=batch.n_moves[j], gamma=batch.gamma[j], n_pattern=batch.pattern_ptr[j + 1] - batch.pattern_ptr[j],
        entry_sigma=batch.entry_sigma[e0:e1], alpha_id=batch.alpha_id[e0:e1], entry_size=batch.entry_size[e0:e1],
        entry_state=batch.entry_state[e0:e1], ground_entry=batch.ground_entry[g0:g1],
        ground_flat=batch.ground_flat[g0:g1], terminal=batch.terminal[s0:s1], sigma=batch.sigma[s0:s1],
        actions_of=batch.actions_of[s0:s1], diagonal=batch.diagonal[s0:s1], t_row=batch.t_row[k0:k1],
        t_value=batch.t_value[k0:k1], pattern_of_T=batch.pattern_of_T[k0:k1], T_indptr=batch.T_indptr[r0:r1],
        T_indices=batch.T_indices[z0:z1], T_data=batch.T_data[z0:z1],
    )


@njit(cache=True)
def _add_gradient(matrix, batch, j, part, epsilon, V, C, G, occupancy):
    """G += G_j and occupancy += occupancy_j of task j, ``part`` its TaskPart (kernels.gradient)."""
    s0, s1 = batch.state_ptr[j], batch.state_ptr[j + 1]
    G_j, occupancy_j = kernels.gradient(V[s0:s1], C[s0:s1], matrix, part, epsilon)
    for k in range(G.shape[0]):
        G[k] += G_j[k]
    for k in range(occupancy.shape[0]):
        occupancy[k] += occupancy_j[k]


@njit(cache=True)
def iteration(matrix, batch, solver, epsilon, with_gradient, V, C, data, G, occupancy):
    """Every task's system; for the banded ones LU, V, C (and, with ``with_gradient``, G and
    occupancy added in task order); the others' systems into ``data`` for SuperLU. A task
    with ``solver.compiled_lu[j]`` is factorised and solved by planning.bandlu (the same
    numbers), the others by LAPACK. Returns 0, or the first non-zero info of dgbtrf."""
    # the packs' fields as locals, read once per call
    state_ptr, pattern_ptr, kl, ku = batch.state_ptr, batch.pattern_ptr, batch.kl, batch.ku
    band_row, band_col, order = batch.band_row, batch.band_col, batch.order
    l_pos, l_count, u_pos, u_count = solver.workspace
    plain, transposed = np.uint8(lapack.PLAIN), np.uint8(lapack.TRANSPOSED)
    for j in range(state_ptr.shape[0] - 1):
        s0, s1, p0, p1 = state_ptr[j], state_ptr[j + 1], pattern_ptr[j], pattern_ptr[j + 1]
        part = part_of(batch, j)
        values = kernels.system_values(matrix, part)
        if not batch.banded[j]:
            data[p0:p1] = values
            continue
        n, ldab = s1 - s0, 2 * kl[j] + ku[j] + 1
        band = np.zeros(ldab * n)  # LAPACK's band storage, column-major
        for k in range(p1 - p0):
            band[band_row[p0 + k] + ldab * band_col[p0 + k]] = values[k]
        piv = np.empty(n, dtype=np.int32)
        x, y = batch.R_ordered[s0:s1].copy(), batch.b0_ordered[s0:s1].copy()
        if solver.compiled_lu[j]:
            info = bandlu.factor(band, n, kl[j], ku[j], ldab, piv, l_pos, l_count, u_pos, u_count)
            if info != 0:
                return info
            bandlu.solve(band, n, kl[j], ku[j], ldab, piv, l_pos, l_count, u_pos, u_count, x)
            bandlu.solve_transposed(band, n, kl[j], ku[j], ldab, piv, l_pos, l_count, u_pos, u_count, y)
        else:
            info = lapack.gbtrf(solver.dgbtrf, band, n, kl[j], ku[j], ldab, piv)
            if info != 0:
                return info
            lapack.gbtrs(solver.dgbtrs, plain, band, n, kl[j], ku[j], ldab, piv, x)
            lapack.gbtrs(solver.dgbtrs, transposed, band, n, kl[j], ku[j], ldab, piv, y)
        for i in range(n):
            V[s0 + order[s0 + i]] = x[i]
            C[s0 + order[s0 + i]] = y[i]
        if with_gradient:
            _add_gradient(matrix, batch, j, part, epsilon, V, C, G, occupancy)
    return 0


@njit(cache=True)
def gradients(matrix, batch, epsilon, V, C, G, occupancy):
    """Σ_j G_j and Σ_j occupancy_j added in task order, from every task's V and C."""
    for j in range(batch.state_ptr.shape[0] - 1):
        _add_gradient(matrix, batch, j, part_of(batch, j), epsilon, V, C, G, occupancy)


@njit(cache=True)
def _total(b0, V, state_ptr, W):
    """W_j = b0_j·V_j per task (as NumPy's dot: bandlu.ddot) and Σ_j W_j added in task order
    from 0 (as Python's sum)."""
    total = 0.0
    for j in range(state_ptr.shape[0] - 1):
        W[j] = bandlu.ddot(b0[state_ptr[j]:state_ptr[j + 1]], V[state_ptr[j]:state_ptr[j + 1]])
        total = total + W[j]
    return total


@njit(cache=True)
def _ascent(G, occupancy, rule, alpha_star, target, visited):
    """α*(σ) = argmax of G over A_ab(σ) (the first of equals, or the last with ``rule.reverse``),
    the ε-greedy targets and the visited σ, as absprob_pi_multiple's ascent computes them."""
    mask, soft, acting = rule.mask, rule.soft, rule.acting
    keep = 1.0 - rule.epsilon
    n_sigma, n_alpha = mask.shape
    for r in range(n_sigma):
        best, where = -np.inf, 0
        if rule.reverse:
            where = n_alpha - 1
            for a in range(n_alpha - 1, -1, -1):
                score = G[r * n_alpha + a] if mask[r, a] else -np.inf
                if score > best:
                    best, where = score, a
        else:
            for a in range(n_alpha):
                score = G[r * n_alpha + a] if mask[r, a] else -np.inf
                if score > best:
                    best, where = score, a
        alpha_star[r] = where
        visited[r] = occupancy[r] > 0
        for a in range(n_alpha):
            target[r, a] = soft[r, a]
    for q in range(acting.shape[0]):
        r = acting[q]
        target[r, alpha_star[r]] += keep


@njit(cache=True)
def paper_rule_run(pi, batch, solver, rule):
    """AbsProb-PI-multiple under the paper's step rule, every iteration in this one call: the
    loop of absprob_pi_multiple (ρ(i) = 1/(1+i), the patience stop; no gap stop) on banded
    tasks, with the same operations in the same order, so the same numbers. ``pi`` (the
    uniform start) is updated in place. Returns (trace, iterations, stop code: 0 iterations, 1
    patience, 2 interrupted, or -info of a singular factorisation; W per task, G, α* and visited at the end)."""
    state_ptr = batch.state_ptr
    n_tasks = state_ptr.shape[0] - 1
    n_sigma, n_alpha = pi.shape
    V, C = np.empty(state_ptr[-1]), np.empty(state_ptr[-1])
    data = np.empty(batch.pattern_ptr[-1])
    G, occupancy = np.zeros(n_sigma * n_alpha), np.zeros(n_sigma)
    W = np.empty(n_tasks)
    trace = np.empty(rule.max_iterations + 1)
    alpha_star = np.empty(n_sigma, dtype=np.int64)
    target = np.empty((n_sigma, n_alpha))
    visited = np.zeros(n_sigma, dtype=np.bool_)
    info = iteration(pi, batch, solver, rule.epsilon, True, V, C, data, G, occupancy)
    if info != 0:
        return trace[:1], 0, -info, W, G, alpha_star, visited
    trace[0] = _total(batch.b0, V, state_ptr, W)
    best, since_best, i, stop = trace[0], 0, 0, 0
    _ascent(G, occupancy, rule, alpha_star, target, visited)
    while i < rule.max_iterations:
        rho = 1.0 / (1.0 + i)
        for r in range(n_sigma):
            if visited[r]:
                for a in range(n_alpha):
                    pi[r, a] = (1.0 - rho) * pi[r, a] + rho * target[r, a]
        G[:] = 0.0
        occupancy[:] = 0.0
        info = iteration(pi, batch, solver, rule.epsilon, True, V, C, data, G, occupancy)
        if info != 0:
            return trace[:i + 1], i, -info, W, G, alpha_star, visited
        i += 1
        trace[i] = _total(batch.b0, V, state_ptr, W)
        if lapack.signalled(solver.signals):  # Ctrl-C: KeyboardInterrupt is pending, raised as this returns
            stop = INTERRUPTED
            break
        _ascent(G, occupancy, rule, alpha_star, target, visited)
        if trace[i] > best + rule.tolerance:
            best, since_best = trace[i], 0
        else:
            since_best += 1
            if since_best >= rule.patience:
                stop = 1
                break
    return trace[:i + 1], i, stop, W, G, alpha_star, visited
