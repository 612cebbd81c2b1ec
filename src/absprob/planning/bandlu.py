"""The banded LU and its two solves, compiled, with LAPACK's numbers and without its zeros.

The planner factorises I - γT_π of every task once per iteration. LAPACK's ``dgbtrf`` does
kl·(kl+ku) multiply-adds per column whatever the values, but after reverse Cuthill-McKee
the factors of a grid map are sparse inside their band (about 10 % non-zero on fv2006), and
at this size the BLAS calls' overhead weighs as much as their arithmetic. This module does
the same factorisation and solves (``dgbtf2``, which ``dgbtrf`` runs when the band is
narrow, and ``dgbtrs`` with one right-hand side), skipping every product with an exact zero,
which changes no number: a multiply-add with a zero factor leaves its sum as it was.

Every other operation is done as the BLAS that scipy's LAPACK calls does it, so the results
are LAPACK's to the last bit, not merely close. The BLAS kernels of OpenBLAS on x86-64 with
AVX2 (the ``Haswell``/``Zen`` kernels) do their axpy and dot products with fused
multiply-adds in blocks of 16 and plain ones after the last block, sum the dot product's
16 lanes in a fixed tree, and the transposed matrix-vector product in four plain lanes with a
fused remainder. Another BLAS, or another processor's kernels, may round differently, so
this path is only taken where it has been checked on this machine: :func:`matches_lapack`
factorises and solves a set of test bands both ways once per process (dense bands, which
reach every block and remainder path, and sparse ones like a map's) and compares the bits.
Where anything differs, or the band is too wide for ``dgbtf2`` (LAPACK then factorises in
blocks), the planner calls LAPACK itself (planning.batch).
"""

from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from ..support.memo import memoize
from . import lapack

DGBTF2_KU_MAX = 64
"""LAPACK's block size for dgbtrf is 1 (so it runs dgbtf2, unblocked) when ku <= 64 (ilaenv)."""
DGBTF2_KL_BELOW = 32
"""... and with ku > 64 its block size is 32, unblocked again when kl < 32."""


def unblocked(kl: int, ku: int) -> bool:
    """Whether LAPACK's dgbtrf factorises a band of these widths unblocked (dgbtf2)."""
    return ku <= DGBTF2_KU_MAX or kl < DGBTF2_KL_BELOW


@intrinsic
def _fma(typingctx, a, b, c):
    """a·b + c rounded once (LLVM's fma: the processor's instruction where it has one)."""
    signature = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, sig, args):
        double = ir.DoubleType()
        function = builder.module.declare_intrinsic("llvm.fma", [double], ir.FunctionType(double, [double] * 3))
        return builder.call(function, args)

    return signature, codegen


@njit(cache=True)
def _lane_sum(lanes):
    """The 16 lanes of OpenBLAS's AVX2 ddot summed in its order: each register's halves, then
    the registers pairwise, then the two halves of the last."""
    return (((lanes[0] + lanes[2]) + (lanes[4] + lanes[6])) + ((lanes[8] + lanes[10]) + (lanes[12] + lanes[14]))) \
        + (((lanes[1] + lanes[3]) + (lanes[5] + lanes[7])) + ((lanes[9] + lanes[11]) + (lanes[13] + lanes[15])))


def applies(kl: int, ku: int) -> bool:
    """Whether a band of these widths is factorised here rather than by LAPACK: unblocked in
    LAPACK and LAPACK's bits reproduced on this machine."""
    return unblocked(kl, ku) and matches_lapack()


@njit(cache=True)
def factor(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count):
    """dgbtf2 on ``band`` (LAPACK's band storage, column-major, ldab = 2kl+ku+1; overwritten by
    the factors; the fill rows zero on entry) with 1-based pivots in ``piv``. Also records
    where the factors are non-zero, for the solves: the positions (0-based, in column order)
    of the non-zero multipliers of column j in ``l_pos[j*kl:]`` (``l_count[j]`` of them), and
    of the non-zero entries above the diagonal of U's column i, counted from the first row a
    length-min(i, kl+ku) segment ending at the diagonal starts at, in ``u_pos[i*(kl+ku):]``.
    Returns 0, or j+1 for the first zero pivot (LAPACK's info)."""
    kv = ku + kl
    ju = 0
    for i in range(n):
        u_count[i] = 0
    for j in range(n):
        km = min(kl, n - 1 - j)
        base = kv + ldab * j  # the diagonal of column j
        jp = 0  # idamax: the first of the largest magnitudes
        largest = abs(band[base])
        for i in range(1, km + 1):
            if abs(band[base + i]) > largest:
                largest = abs(band[base + i])
                jp = i
        piv[j] = jp + j + 1
        if band[base + jp] == 0.0:
            return j + 1
        ju = max(ju, min(j + ku + jp, n - 1))
        step = ldab - 1  # from row j of column j+c to row j of column j+c+1
        if jp != 0:  # dswap of rows j and j+jp over columns j..ju
            for c in range(ju - j + 1):
                a, b = base + jp + c * step, base + c * step
                band[a], band[b] = band[b], band[a]
        l_count[j] = 0
        if km > 0:
            r = 1.0 / band[base]  # dscal by the pivot's reciprocal
            for i in range(1, km + 1):
                band[base + i] = band[base + i] * r
                if band[base + i] != 0.0:
                    l_pos[j * kl + l_count[j]] = i - 1
                    l_count[j] += 1
        blocked = km & -16  # dger = an axpy per column: fused in blocks of 16, plain after
        for c in range(1, ju - j + 1):
            top = base + c * step  # row j of column j+c, final now: recorded where non-zero
            d = -band[top]
            if d == 0.0:
                continue
            i = j + c
            u_pos[i * kv + u_count[i]] = j - (i - min(i, kv))
            u_count[i] += 1
            for q in range(l_count[j]):
                at = l_pos[j * kl + q]
                if at < blocked:
                    band[top + 1 + at] = _fma(d, band[base + 1 + at], band[top + 1 + at])
                else:
                    band[top + 1 + at] = band[top + 1 + at] + d * band[base + 1 + at]
    return 0


@njit(cache=True)
def solve(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count, b):
    """dgbtrs with TRANS = 'N' and one right-hand side ``b`` (solved in place): L's forward
    pass (a dger per column), then U's backward pass (dtbsv: an axpy per column)."""
    kd = ku + kl
    k = kl + ku
    if kl > 0:
        for j in range(n - 1):
            lm = min(kl, n - 1 - j)
            p = piv[j] - 1
            if p != j:
                b[p], b[j] = b[j], b[p]
            y0 = -b[j]
            blocked = lm & -16
            col = kd + 1 + ldab * j
            for q in range(l_count[j]):
                i = l_pos[j * kl + q]
                if i < blocked:
                    b[j + 1 + i] = _fma(y0, band[col + i], b[j + 1 + i])
                else:
                    b[j + 1 + i] = b[j + 1 + i] + y0 * band[col + i]
    for i in range(n - 1, -1, -1):
        b[i] = b[i] / band[k + ldab * i]
        length = min(i, k)
        if length > 0:
            da = -b[i]
            blocked = length & -16
            first, column = i - length, k - length + ldab * i
            for q in range(u_count[i]):
                p = u_pos[i * k + q]
                if p < blocked:
                    b[first + p] = _fma(da, band[column + p], b[first + p])
                else:
                    b[first + p] = b[first + p] + da * band[column + p]


@njit(cache=True)
def solve_transposed(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count, b):
    """dgbtrs with TRANS = 'T' and one right-hand side ``b`` (in place): Uᵀ's forward pass
    (dtbsv: a ddot per row), then Lᵀ's backward pass (a dgemv 'T' per column)."""
    k = kl + ku
    lanes = np.empty(16)
    for i in range(n):
        length = min(i, k)
        if length > 0:
            blocked = length & -16
            first, column = i - length, k - length + ldab * i
            dot = 0.0
            q, count = 0, u_count[i]
            if blocked > 0:  # 16 lanes of fused multiply-adds, then summed as a fixed tree
                for lane in range(16):
                    lanes[lane] = 0.0
                while q < count and u_pos[i * k + q] < blocked:
                    p = u_pos[i * k + q]
                    lanes[p & 15] = _fma(band[column + p], b[first + p], lanes[p & 15])
                    q += 1
                dot = _lane_sum(lanes)
            while q < count:  # after the last block: plain multiply-adds in order
                p = u_pos[i * k + q]
                dot = dot + b[first + p] * band[column + p]
                q += 1
            b[i] = b[i] - dot
        b[i] = b[i] / band[k + ldab * i]
    if kl > 0:
        kd = ku + kl
        for j in range(n - 2, -1, -1):
            lm = min(kl, n - 1 - j)
            col = kd + 1 + ldab * j
            rest = lm & 3
            four = lm - rest
            y = b[j]
            if four > 0:  # four plain lanes, summed (0 + 2) + (1 + 3)
                s0, s1, s2, s3 = 0.0, 0.0, 0.0, 0.0
                for q in range(l_count[j]):
                    i = l_pos[j * kl + q]
                    if i >= four:
                        break
                    product = b[j + 1 + i] * band[col + i]
                    lane = i & 3
                    if lane == 0:
                        s0 = s0 + product
                    elif lane == 1:
                        s1 = s1 + product
                    elif lane == 2:
                        s2 = s2 + product
                    else:
                        s3 = s3 + product
                y = y + ((s0 + s2) + (s1 + s3)) * -1.0
            if rest == 1:  # the remainder, fused as the compiled C does it
                y = _fma(b[j + 1 + four], -band[col + four], y)
            elif rest == 2:
                y = y + _fma(b[j + 1 + four], -band[col + four], b[j + 2 + four] * -band[col + four + 1])
            elif rest == 3:
                y = y + _fma(b[j + 3 + four], -band[col + four + 2],
                             _fma(b[j + 1 + four], -band[col + four], b[j + 2 + four] * -band[col + four + 1]))
            b[j] = y
            p = piv[j] - 1
            if p != j:
                b[p], b[j] = b[j], b[p]


@njit(cache=True)
def workspace(n, kl, ku):
    """(l_pos, l_count, u_pos, u_count) for :func:`factor` of bands of at most n columns and these
    widths (callable from Python and from compiled code)."""
    return (np.empty(max(n * kl, 1), dtype=np.int64), np.empty(max(n, 1), dtype=np.int64),
            np.empty(max(n * (kl + ku), 1), dtype=np.int64), np.empty(max(n, 1), dtype=np.int64))


@njit(cache=True)
def _both_ways(band, n, kl, ku, ldab, x, y, dgbtrf, dgbtrs):
    """(LAPACK's factors, pivots, V-like and C-like solutions; then this module's) of one band."""
    theirs, mine = band.copy(), band.copy()
    piv_theirs, piv_mine = np.empty(n, dtype=np.int32), np.empty(n, dtype=np.int32)
    info_theirs = lapack.gbtrf(dgbtrf, theirs, n, kl, ku, ldab, piv_theirs)
    x_theirs, y_theirs = x.copy(), y.copy()
    if info_theirs == 0:
        lapack.gbtrs(dgbtrs, np.uint8(lapack.PLAIN), theirs, n, kl, ku, ldab, piv_theirs, x_theirs)
        lapack.gbtrs(dgbtrs, np.uint8(lapack.TRANSPOSED), theirs, n, kl, ku, ldab, piv_theirs, y_theirs)
    l_pos, l_count, u_pos, u_count = workspace(n, kl, ku)
    info_mine = factor(mine, n, kl, ku, ldab, piv_mine, l_pos, l_count, u_pos, u_count)
    x_mine, y_mine = x.copy(), y.copy()
    if info_mine == 0:
        solve(mine, n, kl, ku, ldab, piv_mine, l_pos, l_count, u_pos, u_count, x_mine)
        solve_transposed(mine, n, kl, ku, ldab, piv_mine, l_pos, l_count, u_pos, u_count, y_mine)
    return (info_theirs, theirs, piv_theirs, x_theirs, y_theirs), (info_mine, mine, piv_mine, x_mine, y_mine)


def test_bands(seed: int = 0) -> list[tuple[np.ndarray, int, int, int, np.ndarray, np.ndarray]]:
    """Bands to compare this module with LAPACK on: (band, n, kl, ku, x, y). Dense ones of
    several widths (every block, tail and remainder length of the kernels is reached) with
    pivoting, and sparse ones with a map's few non-zeros per column."""
    rng = np.random.default_rng(seed)
    out = []
    for n, kl, ku, density in ((60, 20, 20, 1.0), (50, 17, 35, 1.0), (40, 3, 5, 1.0), (90, 31, 18, 1.0),
                               (300, 20, 20, 0.15), (200, 12, 30, 0.1), (7, 1, 0, 1.0), (5, 0, 2, 1.0)):
        ldab = 2 * kl + ku + 1
        band = np.zeros(ldab * n)
        for j in range(n):
            for i in range(max(0, j - ku), min(n, j + kl + 1)):
                if i == j or rng.random() < density:
                    value = rng.standard_normal() * 10.0 ** rng.integers(-2, 3)
                    band[(kl + ku + i - j) + ldab * j] = value + (3.0 if i == j and density < 1 else 0.0)
        out.append((band, n, kl, ku, rng.standard_normal(n), rng.random(n)))
    return out


@memoize(maxsize=1)
def matches_lapack() -> bool:
    """Whether :func:`factor`, :func:`solve` and :func:`solve_transposed` give LAPACK's bits
    here on every band of :func:`test_bands` (checked once per process, in about a millisecond)."""
    for band, n, kl, ku, x, y in test_bands():
        theirs, mine = _both_ways(band, n, kl, ku, 2 * kl + ku + 1, x, y, lapack.DGBTRF, lapack.DGBTRS)
        if theirs[0] != mine[0] or not np.array_equal(theirs[2], mine[2]):
            return False
        if any(not np.array_equal(a.view(np.int64), b.view(np.int64)) for a, b in zip(theirs[1:2] + theirs[3:],
                                                                                       mine[1:2] + mine[3:])):
            return False
    return True


@njit(cache=True)
def ground_solutions(P, t_row, t_value, pattern_of_T, diagonal, gamma, n_pattern, band_row, band_col, n, kl, ku, order,
                     R_ordered):
    """V = (I - γT_P)^-1 R of each ground policy P[e] (flat move probabilities, goal rows zero)
    of one banded task, [len(P), n]: the system as evaluation._system_values fills it (the
    products added in the pattern's order from zero, then times -γ, then 1 on the diagonal),
    then :func:`factor` and :func:`solve`."""
    ldab = 2 * kl + ku + 1
    out = np.empty((P.shape[0], n))
    l_pos, l_count, u_pos, u_count = workspace(n, kl, ku)
    piv = np.empty(n, dtype=np.int32)
    factor_ = -gamma
    for e in range(P.shape[0]):
        data = np.zeros(n_pattern)
        for k in range(t_row.shape[0]):
            data[pattern_of_T[k]] += P[e, t_row[k]] * t_value[k]
        for k in range(n_pattern):
            data[k] = data[k] * factor_
        for k in range(diagonal.shape[0]):
            data[diagonal[k]] += 1.0
        band = np.zeros(ldab * n)
        for k in range(n_pattern):
            band[band_row[k] + ldab * band_col[k]] = data[k]
        if factor(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count) != 0:
            out[e, 0] = np.nan  # singular (cannot happen for γ < 1): the caller raises
            continue
        x = R_ordered.copy()
        solve(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count, x)
        for i in range(n):
            out[e, order[i]] = x[i]
    return out


@njit(cache=True)
def ddot(x, y):
    """x·y as OpenBLAS's AVX2 ddot sums it (what NumPy's ``x @ y`` of two float64 vectors
    calls): 16 lanes of fused multiply-adds over the blocks of 16, the fixed tree of the
    lanes, then plain multiply-adds; :func:`dot_matches_numpy` checks it here."""
    n = x.shape[0]
    blocked = n & -16
    dot = 0.0
    if blocked > 0:
        lanes = np.zeros(16)
        for p in range(blocked):
            lanes[p & 15] = _fma(x[p], y[p], lanes[p & 15])
        dot = _lane_sum(lanes)
    for p in range(blocked, n):
        dot = dot + y[p] * x[p]
    return dot


@memoize(maxsize=1)
def dot_matches_numpy() -> bool:
    """Whether :func:`ddot` gives NumPy's ``x @ y`` to the bit here, on vectors of every length
    to 70 and a few longer ones (checked once per process)."""
    rng = np.random.default_rng(0)
    for n in [*range(1, 70), 286, 1241]:
        for _ in range(3):
            x, y = rng.standard_normal(n) * 10.0 ** rng.integers(-3, 3, n), rng.random(n)
            if float(x @ y) != ddot(x, y) or float(y @ x) != ddot(y, x):
                return False
    return True
