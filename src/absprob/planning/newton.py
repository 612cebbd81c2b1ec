"""The second-order step of AbsProb-PI-multiple's ``step = "line-search"`` rule: a
Levenberg-Marquardt (trust-region Newton) move on the ε-soft product of simplices, searched
along its damping τ with every point evaluated exactly.

Write π(σ) = ε/k + (1 - ε) μ(σ) with μ(σ) a distribution over A_ab(σ). On the directions
d with Σ_α d(σ, α) = 0 the derivative of Σ_j W_j in μ is G·d (G of absprob_pi's docstring),
and its second derivative is (1 - ε)² dᵀ H d with the exact Hessian in π,

    H(x, y) = γ² Σ_j [Y_x · M Z_y + Y_y · M Z_x],   M = (I - γT_π)^-1,

x = (σ, α): Z_x(s) = q_{s,α} on the acting states of σ (the column T_x V of the docstring's
q), Y_x(s') = Σ_{s ∈ S_σ} C(s) T_{s,α}(s'), T_{s,α} the row of the grounded abstract action.
Only the abstract states still undecided enter (two or more α with μ above FREE_MASS or
with G > 0; the others put all of μ(σ) on their one candidate), and only H's sum-zero part
Nᵀ H N is formed (N: an orthonormal basis of each σ's sum-zero directions), at one solve per
column of N and task (SuperLU one column at a time, or LAPACK's banded solve on small bands).

The step maximises the model G·d + ½ dᵀ((1-ε)²H - τD)d, D = occupancy of σ, over d with
μ + d on the simplices: solved on the face of μ's support by a Cholesky factorisation,
dropping the coordinates pushed below zero and solving again (a primal active-set step).
τ = shift + τ_rel · max|diag(D^-1/2 Nᵀ H N D^-1/2)|, the shift (found by doubling until
the Cholesky factorisation exists) making the model concave where Σ_j W_j is not. Large τ
is a short occupancy-scaled gradient step, small τ is Newton's step, whose local
convergence is quadratic. The accepted point must raise Σ_j W_j; τ_rel shrinks x10 after a
step the model predicted well (gain / predicted gain > 0.75), grows x4 after a poor one
(< 0.25) and x10 after a refused one, the usual trust-region ratio test, and is carried from
one iteration to the next.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np
import scipy.sparse as sp
from numba import njit

from ..support.memo import memoize, per_object
from ..tasks.compiled import CompiledTask
from .evaluation import Evaluation, move_probabilities_unchecked, solve_columns, layout

FREE_MASS = 1e-6  # an α stays in the step's face while μ(σ, α) > this or G(σ, α) > 0
MAX_TRIALS = 12  # τ_rel grows x10 per refused trial: after 12, the step is ~1e-12 of a gradient step
TAU_REL_START, TAU_REL_MIN = 1.0, 1e-12
SHRINK, GROW, REFUSE = 10.0, 4.0, 10.0  # τ_rel after a good (ratio > 0.75), poor (< 0.25), refused step

@per_object
def entry_transitions(task: CompiledTask) -> sp.csr_matrix:
    """T_{s,α}(s') per entry e = (s, α): the mean over A_α(s) of the ground rows of T (once per task)."""
    lay = layout(task)
    n_ground = len(lay.ground_entry)
    mean = sp.csr_matrix((1.0 / lay.entry_size[lay.ground_entry], (lay.ground_entry, np.arange(n_ground))),
                         shape=(len(task.alpha_id), n_ground))
    return (mean @ task.T[lay.ground_flat]).tocsr()


def hessian(task: CompiledTask, matrix: np.ndarray, evaluation: Evaluation, variables: np.ndarray,
            basis: sp.spmatrix | None = None) -> np.ndarray:
    """∂²W/∂π(x)∂π(y) of one task over the variables x = (σ, α) with ``variables[σ, α]`` >= 0
    (their indices; -1 elsewhere), at the policy ``matrix`` whose evaluation is given; with a
    ``basis`` B [variables x c], Bᵀ H B (one solve per column of B instead of per variable)."""
    lay = layout(task)
    rows = entry_transitions(task)
    s = lay.entry_state
    var = variables[task.sigma[s], task.alpha_id]
    keep = (var >= 0) & ~task.terminal[s]
    n = int(variables.max()) + 1
    q = rows @ evaluation.V
    Z = sp.csr_matrix((q[keep], (s[keep], var[keep])), shape=(task.n_states, n)).toarray()
    Y = sp.csr_matrix((evaluation.C[s[keep]], (var[keep], np.flatnonzero(keep))), shape=(n, len(s))) @ rows
    if basis is not None:
        Z, Y = np.asarray(Z @ basis), (basis.T @ Y).tocsr()
    P = move_probabilities_unchecked(task, matrix[task.sigma[s], task.alpha_id])
    YMZ = np.asarray(Y @ solve_columns(task, P, Z))
    return task.gamma ** 2 * (YMZ + YMZ.T)


@njit(cache=True)
def cholesky_solve(A: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, bool]:
    """x with A x = b by Cholesky's A = L Lᵀ, and False (x = 0) when A is not positive definite.
    Plain loops on one thread: LAPACK's threaded potrf measured 5-50x slower than this at the
    step's sizes (100-300) on two loaded cores."""
    n = A.shape[0]
    L = np.zeros((n, n))
    for j in range(n):
        s = A[j, j]
        for k in range(j):
            s -= L[j, k] * L[j, k]
        if not s > 0.0:
            return np.zeros(n), False
        L[j, j] = np.sqrt(s)
        for i in range(j + 1, n):
            t = A[i, j]
            for k in range(j):
                t -= L[i, k] * L[j, k]
            L[i, j] = t / L[j, j]
    y = np.empty(n)
    for i in range(n):
        t = b[i]
        for k in range(i):
            t -= L[i, k] * y[k]
        y[i] = t / L[i, i]
    x = np.empty(n)
    for i in range(n - 1, -1, -1):
        t = y[i]
        for k in range(i + 1, n):
            t -= L[k, i] * x[k]
        x[i] = t / L[i, i]
    return x, True


@memoize(maxsize=64)  # f is a count of abstract actions: a handful of values
def _sum_zero_basis(f: int) -> np.ndarray:
    """An orthonormal basis (f x f-1) of the vectors of R^f summing to zero."""
    u = np.linalg.svd(np.eye(f) - 1.0 / f)[0]
    return u[:, : f - 1]


@dataclass(eq=False)
class _Face:
    """The step's coordinates on one face: the block-diagonal basis N of each σ's sum-zero
    directions (sparse), √D per column, the reduced Hessian D^-1/2 Nᵀ H N D^-1/2 and the
    largest |entry| of its diagonal (τ's scale)."""

    N: sp.csr_matrix
    root: np.ndarray
    reduced: np.ndarray
    norm: float


def _basis(F: np.ndarray, group: np.ndarray) -> tuple[sp.csr_matrix, np.ndarray]:
    """The orthonormal sum-zero basis of every group's coordinates in F (sparse, len(F) x c)
    and the group of each column."""
    idx = np.flatnonzero(F)
    starts = np.flatnonzero(np.r_[True, group[idx][1:] != group[idx][:-1]]) if len(idx) else np.zeros(0, int)
    sizes = np.diff(np.r_[starts, len(idx)])
    r, c, v, of = [np.zeros(0, int)], [np.zeros(0, int)], [np.zeros(0)], [np.zeros(0, int)]
    col = 0
    for a, f in zip(starts, sizes):
        if f < 2:
            continue
        r.append(np.repeat(idx[a:a + f], f - 1))
        c.append(np.tile(np.arange(col, col + f - 1), f))
        v.append(_sum_zero_basis(int(f)).ravel())
        of.append(np.full(f - 1, group[idx[a]]))
        col += f - 1
    N = sp.csr_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))), shape=(len(F), col))
    return N, np.concatenate(of)


def _face(F: np.ndarray, group: np.ndarray, scale: np.ndarray, H: np.ndarray) -> _Face:
    N, of = _basis(F, group)
    roots = np.sqrt(scale[np.searchsorted(group, of)]) if len(of) else np.zeros(0)
    if not len(of):
        return _Face(N, roots, np.zeros((0, 0)), 0.0)
    reduced = np.asarray((N.T @ (N.T @ H).T)) / roots[:, None] / roots[None, :]  # Nᵀ H N, H symmetric
    reduced = 0.5 * (reduced + reduced.T)
    return _Face(N, roots, reduced, float(np.abs(np.diag(reduced)).max()))


def newton_step(g: np.ndarray, H: np.ndarray, mu: np.ndarray, group: np.ndarray, scale: np.ndarray, tau_rel: float,
                faces: dict[bytes, _Face]) -> np.ndarray:
    """The step d maximising g·d + ½ dᵀ(H - τD)d with μ + d >= 0 and Σ d = 0 within each
    group (variables sorted by group), by dropping the coordinates pushed below zero and
    solving again on the smaller face. τ = shift + τ_rel·max|diag(D^-1/2 Nᵀ H N D^-1/2)|, the
    shift (found by doubling) making H - τD negative definite on the face. ``faces`` caches
    each face's reduced Hessian across τ."""
    F = np.ones(len(g), dtype=bool)
    order = np.lexsort((-g, group))  # within each group, the largest g first
    while True:
        key = F.tobytes()
        if key not in faces:
            faces[key] = _face(F, group, scale, H)
        face = faces[key]
        # a particular step: the dropped coordinates to zero, their mass onto the best one left
        d0 = np.where(F, 0.0, -mu)
        kept = order[F[order]]
        first = kept[np.r_[True, group[kept][1:] != group[kept][:-1]]]
        d0[first] += np.bincount(group, -d0, minlength=group.max() + 1)[group[first]]
        d = d0
        if len(face.root):
            b = (face.N.T @ (g + H @ d0)) / face.root
            norm = max(face.norm, 1e-8 * np.abs(b).max(), 1e-300)
            # τ = (a shift making H - τD negative definite on the face, within a factor 2 of the
            # least) + τ_rel·norm; the shift is 0 where the model is concave already
            shift = 0.0
            w, definite = cholesky_solve(tau_rel * norm * np.eye(len(b)) - face.reduced, b)
            while not definite:
                if not np.isfinite(shift):
                    raise ArithmeticError("the Hessian of Σ_j W_j is not finite: no damped Newton step")
                shift = 2.0 * shift if shift else tau_rel * norm
                w, definite = cholesky_solve((shift + tau_rel * norm) * np.eye(len(b)) - face.reduced, b)
            d = d0 + face.N @ (w / face.root)
        below = F & (mu + d < 0.0)
        if not below.any():
            return d
        F &= ~below


@dataclass(eq=False)
class TrustRegion:
    """The ``line-search`` move of AbsProb-PI-multiple (module docstring); τ_rel is carried
    from one iteration to the next."""

    tasks: Sequence[CompiledTask]
    mask: np.ndarray
    epsilon: float
    tau_rel: float = TAU_REL_START
    trials: list[int] = field(default_factory=list)
    """Evaluations each move spent (a diagnostic)."""
    _rank: np.ndarray | None = field(default=None, repr=False)

    def rank(self) -> np.ndarray:
        """Each abstract state's place among the registry's states sorted by their keys."""
        if self._rank is None or len(self._rank) != len(self.mask):
            registry = self.tasks[0].registry
            keys = [registry.state(i).key for i in range(len(self.mask))]
            self._rank = np.empty(len(keys), dtype=np.int64)
            self._rank[sorted(range(len(keys)), key=keys.__getitem__)] = np.arange(len(keys))
        return self._rank

    def move(self, pi: np.ndarray, evaluations: list[Evaluation], G: np.ndarray, occupancy: np.ndarray,
             visited: np.ndarray, evaluate_all: Callable[[np.ndarray], list[Evaluation]]
             ) -> tuple[np.ndarray, list[Evaluation], bool]:
        """(π', its evaluations, moved): the first trial point that raises Σ_j W_j, or π
        itself (moved = False) when MAX_TRIALS damped steps all fail to."""
        mask, eps = self.mask, self.epsilon
        k = mask.sum(axis=1, keepdims=True)
        floor = np.divide(eps * mask, k, out=np.zeros(mask.shape), where=k > 0)
        mu = np.where(mask, (pi - floor) / (1.0 - eps), 0.0)
        candidate = visited[:, None] & mask & ((mu > FREE_MASS) | (G > 0))
        n_candidates = candidate.sum(axis=1)
        free = candidate & (n_candidates >= 2)[:, None]
        single = visited & (n_candidates == 1)  # decided: all of μ(σ) onto its one candidate
        rows, cols = np.nonzero(free)
        # the variables in the order of the abstract states' keys, not of the registry's ids
        # (those follow the order tasks were compiled in): the same step in every process
        rank = self.rank()
        order = np.lexsort((cols, rank[rows]))
        rows, cols = rows[order], cols[order]
        group = rank[rows]
        variables = -np.ones(mask.shape, dtype=np.int64)
        variables[rows, cols] = np.arange(len(rows))
        # H on the sum-zero directions of the free coordinates, the only ones a step takes:
        # N Nᵀ H N Nᵀ, one solve per column of N (per free coordinate less one per σ)
        N, _ = _basis(np.ones(len(rows), dtype=bool), group)
        H = np.zeros((len(rows), len(rows)))
        if N.shape[1]:
            reduced = sum(hessian(task, pi, evaluation, variables, N) for task, evaluation in zip(self.tasks, evaluations))
            NH = np.asarray(N @ ((1.0 - eps) ** 2 * reduced))
            H = np.asarray(N @ NH.T)
            H = 0.5 * (H + H.T)
        g, scale = G[rows, cols], np.maximum(occupancy[rows], 1e-12 * occupancy.max())
        start = sum(e.W for e in evaluations)
        faces: dict[bytes, _Face] = {}
        for trial in range(MAX_TRIALS):
            target = mu.copy()
            if len(rows):
                target[rows, cols] += newton_step(g, H, mu[rows, cols], group, scale, self.tau_rel, faces)
            target[single] = candidate[single]
            target = np.where(mask, np.maximum(target, 0.0), 0.0)
            total = target.sum(axis=1, keepdims=True)
            target = np.divide(target, total, out=target, where=total > 0)
            step = np.where(visited[:, None], target - mu, 0.0)
            dz = step[rows, cols]
            predicted = math.fsum((G * step).ravel()) + 0.5 * float(dz @ H @ dz)
            new = pi.copy()
            new[visited] = (floor + (1.0 - eps) * target)[visited]
            trial_evaluations = evaluate_all(new)
            gain = sum(e.W for e in trial_evaluations) - start
            if gain > 0:
                ratio = gain / predicted if predicted > 0 else 0.0
                if ratio > 0.75:
                    self.tau_rel = max(self.tau_rel / SHRINK, TAU_REL_MIN)
                elif ratio < 0.25:
                    self.tau_rel *= GROW
                self.trials.append(trial + 1)
                return new, trial_evaluations, True
            self.tau_rel *= REFUSE
        self.trials.append(MAX_TRIALS)
        return pi, evaluations, False
