"""Per-execution random streams: xoshiro256** (Blackman & Vigna), usable inside numba.

Each execution owns one 4-word state seeded from ``np.random.SeedSequence(seed).spawn(n)``,
so its draws never depend on which thread runs it or how many executions run beside it.
The same generator exists as plain Python (:class:`Xoshiro`) so that the reference
implementation makes exactly the draws the kernels make.

Draw rules shared by kernels and reference: a double is ``(x >> 11) * 2**-53`` in [0, 1);
choosing among n > 1 things draws one double, choosing among one thing draws nothing; a
standard normal draws two doubles (Box-Muller, the cosine branch only).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

MASK = (1 << 64) - 1
TO_DOUBLE = 1.0 / (1 << 53)


def seed_states(seed: int, n: int) -> np.ndarray:
    """uint64 [n, 4]: independent xoshiro256** states, one per execution."""
    states = np.empty((n, 4), dtype=np.uint64)
    for i, child in enumerate(np.random.SeedSequence(seed).spawn(n)):
        words = child.generate_state(4, np.uint64)
        if not words.any():  # the one forbidden state; never seen in practice
            words[0] = 1
        states[i] = words
    return states


@njit(cache=True, inline="always")
def _rotl(x: np.uint64, k: int) -> np.uint64:
    return (x << np.uint64(k)) | (x >> np.uint64(64 - k))


@njit(cache=True)
def next_u64(state: np.ndarray) -> np.uint64:
    """Advance ``state`` (uint64[4], in place) and return 64 random bits."""
    s0, s1, s2, s3 = state[0], state[1], state[2], state[3]
    result = _rotl(s1 * np.uint64(5), 7) * np.uint64(9)
    t = s1 << np.uint64(17)
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, 45)
    state[0], state[1], state[2], state[3] = s0, s1, s2, s3
    return result


@njit(cache=True)
def next_double(state: np.ndarray) -> float:
    """A uniform double in [0, 1) with 53 random bits."""
    return float(next_u64(state) >> np.uint64(11)) * TO_DOUBLE


@njit(cache=True)
def uniform_index(state: np.ndarray, n: int) -> int:
    """Uniform in 0..n-1; no draw when n == 1."""
    if n <= 1:
        return 0
    return min(int(next_double(state) * n), n - 1)


@njit(cache=True)
def categorical(state: np.ndarray, cumulative: np.ndarray, lo: int, hi: int) -> int:
    """The first i in lo..hi-1 with u < cumulative[i] (the last one is 1.0), u one double;
    no draw when there is one choice. Long rows are searched by bisection (same answer)."""
    if hi - lo <= 1:
        return lo
    u = next_double(state)
    if hi - lo <= 8:
        for i in range(lo, hi - 1):
            if u < cumulative[i]:
                return i
        return hi - 1
    left, right = lo, hi - 1  # the answer lies in [left, right]; cumulative[right] > u
    while left < right:
        mid = (left + right) // 2
        if u < cumulative[mid]:
            right = mid
        else:
            left = mid + 1
    return left


@njit(cache=True)
def normal(state: np.ndarray) -> float:
    """A standard normal from two doubles u1, u2: sqrt(-2 ln(1 - u1)) cos(2π u2) (1 - u1 > 0)."""
    u1 = next_double(state)
    u2 = next_double(state)
    return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)


class Xoshiro:
    """The same generator in plain Python, for the reference implementation."""

    def __init__(self, state: np.ndarray):
        self.s = [int(w) for w in state]

    def next_u64(self) -> int:
        s0, s1, s2, s3 = self.s
        result = (_rotl_py((s1 * 5) & MASK, 7) * 9) & MASK
        t = (s1 << 17) & MASK
        s2 ^= s0
        s3 ^= s1
        s1 ^= s2
        s0 ^= s3
        s2 ^= t
        s3 = _rotl_py(s3, 45)
        self.s = [s0, s1, s2, s3]
        return result

    def random(self) -> float:
        return (self.next_u64() >> 11) * TO_DOUBLE

    def uniform_index(self, n: int) -> int:
        if n <= 1:
            return 0
        return min(int(self.random() * n), n - 1)

    def normal(self) -> float:
        u1 = self.random()
        u2 = self.random()
        return math.sqrt(-2.0 * math.log(1.0 - u1)) * math.cos(2.0 * math.pi * u2)

    def categorical(self, cumulative, lo: int, hi: int) -> int:
        if hi - lo <= 1:
            return lo
        u = self.random()
        for i in range(lo, hi - 1):
            if u < cumulative[i]:
                return i
        return hi - 1


def _rotl_py(x: int, k: int) -> int:
    return ((x << k) | (x >> (64 - k))) & MASK
