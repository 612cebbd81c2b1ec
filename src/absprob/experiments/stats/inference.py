"""Inference for the verdicts: targets and library orderings as random effects.

The data of one method are nested: targets, within a target the library orderings (a method
without orderings has one), within an ordering the executions. The score of a method is the
mean over targets of the per-target value, itself the mean over orderings (each weighing the
same) of the mean over executions.

**Hierarchical bootstrap.** One resample draws the targets with replacement; within each drawn
target it draws as many orderings as the target has, with replacement; within each drawn
ordering as many executions as it has, with replacement; the statistic is the mean over the
drawn targets of the drawn per-target values. The interval is the percentile interval of the
resampled statistics (``numpy.quantile``'s default, linear interpolation, at (1 - level) / 2
and (1 + level) / 2). A comparison (:func:`paired_difference`) draws the same targets for the
method and the comparator and resamples the difference of their per-target values; its
orderings are drawn apart, or by the same ordering index when ``paired_orderings``
(libraries built from the same orderings); executions are always drawn apart (they are
independent runs). Resampling every level counts the noise of the lower levels once more than
resampling targets alone would, so the interval errs wide where executions or orderings vary
as much as targets do. No library resamples nested data like this, hence the few lines of numpy.

**Bootstrap p-value** of "difference = 0", two-sided, from the shares of the B resampled
differences on each side of 0 with the usual +1 correction (so that it is never 0):
p = min(1, 2 · min(1 + #{d* <= 0}, 1 + #{d* >= 0}) / (B + 1)). It is below 1 - level when the
percentile interval at that level leaves out 0 (up to the interpolation between neighbouring
resamples), and never below 2 / (B + 1).

**Fixed-effect interval**: the executions as the unit, targets and orderings fixed (each
(target, ordering) a stratum weighing 1 / (T · O_t)): the Student t interval with
Welch-Satterthwaite degrees of freedom, as in significance.py; reports label it so.

**Equivalence** (:func:`tost`): statsmodels' two one-sided t-tests on the per-target
differences (targets as the unit). **Multiple comparisons**: Benjamini-Hochberg by statsmodels.
**rliable measures** (Agarwal et al. 2021): IQM, performance profiles and the probability of
improvement from the ``rliable`` package, with its stratified bootstrap (executions resampled
within each target, the targets kept).
"""

from __future__ import annotations

import contextlib
import gc
import math
import threading
import warnings
from dataclasses import dataclass, replace
from typing import Iterator, Mapping, Sequence

import numpy as np
from scipy import stats

from ...support.checks import LIMITS, check_range, shown
from ...errors import ParameterError
from .significance import Stratified

Nested = Mapping[str, Sequence[np.ndarray]]
"""target name -> one 1-D float array per library ordering (a method without orderings has
one), each holding one value per execution."""

NESTED, CROSSED = "nested", "crossed"
DESIGNS = (NESTED, CROSSED)
"""How orderings relate to targets: drawn anew within each target (nested), or one ordering
draw shared by every target of a resample (crossed: each ordering's libraries serve every target)."""
RESAMPLES = (100, 10**7)  # fewer than 100 resamples cannot place a 95 % percentile bound
DRAW_BUDGET = 1 << 21  # values drawn at once (bounds the memory of a chunk of resamples: ~50 MB)


@dataclass(frozen=True)
class Resampling:
    """How intervals are resampled; declared in the configuration ([evaluation] table) before
    any run, never chosen after seeing numbers."""

    resamples: int = 2000
    """Bootstrap resamples per interval (at 2,000 a 95 % bound rests on 50 resamples beyond it)."""
    level: float = 0.95
    """Confidence level of every interval."""
    seed: int = 2014
    """Seed of the resampling; the same data and seed give the same numbers."""
    design: str = NESTED
    """How orderings relate to targets (:data:`DESIGNS`): ``nested``, the hierarchical bootstrap's
    percentile interval; ``crossed``, the crossed bootstrap's t interval (:func:`crossed_estimate`)."""

    def __post_init__(self) -> None:
        if self.design not in DESIGNS:
            raise ParameterError(f"evaluation.design = {shown(self.design)} is not one of {', '.join(DESIGNS)}")
        check_range("evaluation.resamples", self.resamples, *RESAMPLES, integer=True)
        check_range("evaluation.level", self.level, 0.0, 1.0, low_open=True, high_open=True)
        check_range("evaluation.seed", self.seed, *LIMITS["seed"], integer=True)


@dataclass(frozen=True, eq=False)
class Estimate:
    """A mean over targets (or a paired difference) with its intervals and the rule in words."""

    estimate: float
    """Mean over targets of the per-target value (orderings weighted equally)."""
    low: float
    high: float
    """Hierarchical-bootstrap percentile interval (targets, then orderings, then executions)."""
    p: float
    """Two-sided bootstrap p-value of "estimate = 0" (NaN for a plain mean)."""
    per_target: np.ndarray
    """Per-target values (differences for a paired comparison), targets sorted by name."""
    positive: int
    """How many targets have per_target > 0."""
    fixed_low: float
    fixed_high: float
    """Fixed-effect interval (executions as the unit, targets and orderings fixed)."""
    rule: str
    """One sentence: what was resampled, how many times, the level."""
    se: float = math.nan
    """The crossed bootstrap's standard error (NaN under the nested scheme's percentile interval)."""
    df: float = math.nan
    """The degrees of freedom of the crossed scheme's t interval (NaN under the nested scheme)."""


@dataclass(frozen=True)
class Equivalence:
    """The outcome of a TOST equivalence test."""

    margin: float
    p: float
    """TOST p-value: the larger of the two one-sided p-values."""
    low: float
    high: float
    """The (1 - 2 alpha) t interval of the mean per-target difference."""
    equivalent: bool
    rule: str


# -- nested data ------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Layout:
    """Nested values padded into arrays: values [T, O, N], counts [T, O], orderings [T]."""

    names: tuple[str, ...]
    values: np.ndarray
    counts: np.ndarray
    orderings: np.ndarray
    arrays: tuple[tuple[np.ndarray, ...], ...]

    def per_target(self) -> np.ndarray:
        return np.array([np.mean([a.mean() for a in target]) for target in self.arrays])


def _layout(values: Nested, what: str) -> _Layout:
    if not isinstance(values, Mapping) or not values:
        raise ParameterError(f"{what}: no targets (it needs a mapping target -> orderings -> executions)")
    names = tuple(sorted(values))
    arrays = []
    for name in names:
        orderings = values[name]
        if isinstance(orderings, np.ndarray) and orderings.ndim == 1:
            raise ParameterError(f"{what}: target {shown(name)} holds one array, not a sequence of orderings "
                                 "(wrap it in a list for a method without orderings)")
        if len(orderings) == 0:
            raise ParameterError(f"{what}: target {shown(name)} has no orderings")
        target = []
        for o, raw in enumerate(orderings, start=1):
            a = np.asarray(raw, dtype=np.float64)
            if a.ndim != 1:
                raise ParameterError(f"{what}: target {shown(name)}, ordering {o}: the executions must form "
                                     f"a 1-D array, got shape {a.shape}")
            if a.size == 0:
                raise ParameterError(f"{what}: target {shown(name)}, ordering {o} has no executions")
            bad = np.flatnonzero(~np.isfinite(a))
            if bad.size:
                raise ParameterError(f"{what}: target {shown(name)}, ordering {o}, execution {bad[0] + 1}: "
                                     f"value {float(a[bad[0]])!r} is not a finite number")
            target.append(a)
        arrays.append(tuple(target))
    widths = np.array([len(t) for t in arrays])
    N = max(len(a) for t in arrays for a in t)
    padded = np.zeros((len(names), widths.max(), N))
    counts = np.zeros((len(names), widths.max()), dtype=np.int64)
    for i, parts in enumerate(arrays):
        for o, a in enumerate(parts):
            padded[i, o, :len(a)] = a
            counts[i, o] = len(a)
    return _Layout(names, padded, counts, widths, tuple(arrays))


def _draw_target_values(data: _Layout, targets: np.ndarray, rng: np.random.Generator,
                        orderings: np.ndarray | None = None) -> np.ndarray:
    """[B, T] per-target values of B resamples: the drawn ``targets`` [B, T], within each the
    orderings (``orderings`` [B, T, O] given, or drawn), within each the executions.

    Where every target has all the orderings, their draw takes numpy's scalar-bound path (the
    same random stream as per-element bounds that are all equal, and faster); where moreover
    every ordering has all N executions, so does the executions' draw, and no slot is masked."""
    O_t = data.orderings[targets]  # [B, T]
    _, width, N = data.values.shape
    all_orderings = bool((data.orderings == width).all())
    if orderings is None:
        high = width if all_orderings else O_t[..., None]
        orderings = rng.integers(0, high, size=(*targets.shape, width))
    slot = targets[..., None] * width + orderings  # [B, T, O]: the (target, ordering) drawn in each slot
    if all_orderings and bool((data.counts == N).all()):
        executions = rng.integers(0, N, size=(*slot.shape, N))
        drawn = np.take(data.values.reshape(-1), slot[..., None] * N + executions)  # [B, T, O, N]
        return (drawn.sum(axis=-1) / N).sum(axis=-1) / width
    used = np.arange(width) < O_t[..., None]  # [B, T, O]: slots beyond the target's orderings
    n = np.where(used, data.counts.reshape(-1)[slot], 1)  # [B, T, O]
    executions = rng.integers(0, n[..., None], size=(*n.shape, N))
    drawn = np.take(data.values.reshape(-1), slot[..., None] * N + executions)  # [B, T, O, N]
    drawn = np.where(np.arange(N) < n[..., None], drawn, 0.0)
    ordering_means = drawn.sum(axis=-1) / n
    return np.where(used, ordering_means, 0.0).sum(axis=-1) / O_t


def _chunks(resamples: int, per_resample: int) -> Iterator[int]:
    size = max(1, DRAW_BUDGET // max(1, per_resample))
    for start in range(0, resamples, size):
        yield min(size, resamples - start)


def _percentile(draws: np.ndarray, level: float) -> tuple[float, float]:
    low, high = np.quantile(draws, [(1 - level) / 2, (1 + level) / 2])
    return float(low), float(high)


def bootstrap_p(draws: np.ndarray) -> float:
    """Two-sided bootstrap p-value of "the statistic is 0" from its resampled values (module docstring)."""
    B = draws.size
    below, above = np.count_nonzero(draws <= 0), np.count_nonzero(draws >= 0)
    return min(1.0, 2 * (1 + int(min(below, above))) / (B + 1))


def _strata(data: _Layout) -> Stratified:
    """Mean, variance and Welch-Satterthwaite pieces with executions as the unit, each (target,
    ordering) a stratum weighing 1 / (T · O_t) (significance.stratified weighs strata equally)."""
    T = len(data.names)
    mean, var, ws = 0.0, 0.0, 0.0
    for target in data.arrays:
        w = 1.0 / (T * len(target))
        for a in target:
            mean += w * a.mean()
            v = w * w * (a.var(ddof=1) / a.size if a.size > 1 else math.nan)
            var += v
            ws += v * v / (a.size - 1) if a.size > 1 else math.nan
    return Stratified(np.asarray(mean), np.asarray(var), np.asarray(ws))


def _fixed_interval(parts: Sequence[Stratified], sign: Sequence[float], level: float) -> tuple[float, float]:
    mean = float(sum(s * float(p.mean) for s, p in zip(sign, parts)))
    var = float(sum(s * s * float(p.var) for s, p in zip(sign, parts)))  # a weight s scales a variance by s²
    if math.isnan(var):  # a stratum with one execution: no spread to estimate
        return math.nan, math.nan
    if var == 0:
        return mean, mean
    df = var**2 / float(sum(s**4 * float(p.ws_denominator) for s, p in zip(sign, parts)))
    half = float(stats.t.ppf((1 + level) / 2, df)) * math.sqrt(var)
    return mean - half, mean + half


def _within(data: _Layout) -> str:
    """'4 orderings per target and 25 executions per ordering', '100 executions per target'."""

    def span(values: np.ndarray) -> str:
        lo, hi = int(values.min()), int(values.max())
        return f"{lo:,}" if lo == hi else f"{lo:,}-{hi:,}"

    executions = span(data.counts[data.counts > 0])
    if data.orderings.max() == 1:
        return f"{executions} executions per target"
    return f"{span(data.orderings)} orderings per target and {executions} executions per ordering"


def _targets(data: _Layout) -> str:
    T = len(data.names)
    return f"{T} target{'s' if T != 1 else ''}"


def _same_targets(a: _Layout, b: _Layout, what: str) -> None:
    if a.names != b.names:
        only_a, only_b = sorted(set(a.names) - set(b.names)), sorted(set(b.names) - set(a.names))
        parts = ([f"the method has {', '.join(map(shown, only_a))} that the comparator lacks"] if only_a else []) + \
                ([f"the comparator has {', '.join(map(shown, only_b))} that the method lacks"] if only_b else [])
        raise ParameterError(f"{what}: the targets differ: {'; '.join(parts)}")


def _resampled(resampling: Resampling) -> str:
    return f"{resampling.resamples:,} resamples, seed {resampling.seed}"


def _level(level: float) -> str:
    return f"{100 * level:g} %"


# -- the estimates ----------------------------------------------------------------------------------


def hierarchical_mean(values: Nested, resampling: Resampling) -> Estimate:
    """The mean over targets of ``values`` with its hierarchical-bootstrap interval (crossed
    ``resampling.design``: the crossed bootstrap's t interval, :func:`crossed_estimate`)."""
    data = _layout(values, "hierarchical_mean")
    if resampling.design == CROSSED:
        return crossed_estimate([data], [1.0], resampling, paired_orderings=True, what="hierarchical_mean")
    rng = np.random.default_rng(resampling.seed)
    T = len(data.names)
    draws = []
    for size in _chunks(resampling.resamples, data.values.size):
        targets = rng.integers(0, T, size=(size, T))
        draws.append(_draw_target_values(data, targets, rng).mean(axis=1))
    low, high = _percentile(np.concatenate(draws), resampling.level)
    per_target = data.per_target()
    fixed_low, fixed_high = _fixed_interval([_strata(data)], [1.0], resampling.level)
    within = _within(data)
    rule = (f"hierarchical bootstrap over {_targets(data)}{',' if 'orderings' in within else ' and'} {within} "
            f"({_resampled(resampling)}): {_level(resampling.level)} percentile interval")
    return Estimate(float(per_target.mean()), low, high, math.nan, per_target, int(np.count_nonzero(per_target > 0)),
                    fixed_low, fixed_high, rule)


def paired_difference(method: Nested, comparator: Nested, resampling: Resampling,
                      *, paired_orderings: bool = False) -> Estimate:
    """``method`` minus ``comparator``, paired by target (the same resampled targets for both);
    ``paired_orderings`` also pairs by ordering index (libraries built from the same orderings).
    A crossed ``resampling.design``: orderings crossed with targets (:func:`crossed_estimate`)."""
    a = _layout(method, "paired_difference: method")
    b = _layout(comparator, "paired_difference: comparator")
    _same_targets(a, b, "paired_difference")
    if resampling.design == CROSSED:
        return crossed_estimate([a, b], [1.0, -1.0], resampling, paired_orderings=paired_orderings,
                                what="paired_difference")
    if paired_orderings:
        differ = [n for n, x, y in zip(a.names, a.orderings, b.orderings) if x != y]
        if differ:
            i = a.names.index(differ[0])
            raise ParameterError(f"paired_difference: paired_orderings needs as many orderings on both sides; target "
                                 f"{shown(differ[0])} has {a.orderings[i]} for the method, {b.orderings[i]} "
                                 "for the comparator")
    rng = np.random.default_rng(resampling.seed)
    T = len(a.names)
    draws = []
    for size in _chunks(resampling.resamples, a.values.size + b.values.size):
        targets = rng.integers(0, T, size=(size, T))
        orderings = None
        if paired_orderings:
            orderings = rng.integers(0, a.orderings[targets][..., None], size=(size, T, a.values.shape[1]))
        da = _draw_target_values(a, targets, rng, orderings)
        db = _draw_target_values(b, targets, rng, orderings)
        draws.append((da - db).mean(axis=1))
    drawn = np.concatenate(draws)
    low, high = _percentile(drawn, resampling.level)
    per_target = a.per_target() - b.per_target()
    fixed_low, fixed_high = _fixed_interval([_strata(a), _strata(b)], [1.0, -1.0], resampling.level)
    pairing = ("orderings paired by index" if paired_orderings
               else "orderings drawn apart" if max(a.orderings.max(), b.orderings.max()) > 1 else "")
    rule = (f"paired by target (method minus comparator): hierarchical bootstrap over {_targets(a)} (method: "
            f"{_within(a)}; comparator: {_within(b)}{'; ' + pairing if pairing else ''}; "
            f"{_resampled(resampling)}): {_level(resampling.level)} percentile interval and two-sided bootstrap p-value")
    return Estimate(float(per_target.mean()), low, high, bootstrap_p(drawn), per_target,
                    int(np.count_nonzero(per_target > 0)), fixed_low, fixed_high, rule)


def contrast(parts: Sequence[Nested], weights: Sequence[float], resampling: Resampling,
             *, paired_orderings: bool = True) -> Estimate:
    """The linear contrast Σ_k weights[k] · parts[k] of several sets of values (one method at
    several n, say: its mean at n = 4, 5 minus at n = 1, 2, or a least-squares slope over n),
    paired by target and, with ``paired_orderings``, by ordering index (parts built from the
    same orderings); each part's executions are drawn apart (independent runs). Per target and
    ordering it is the contrast of the cell means, so with two parts of weights 1 and -1 it is
    :func:`paired_difference`'s statistic. A crossed ``resampling.design``: the crossed
    bootstrap's t interval (:func:`crossed_estimate`); nested: the hierarchical bootstrap's
    percentile interval and bootstrap p."""
    if len(parts) < 2 or len(parts) != len(weights):
        raise ParameterError(f"contrast needs two or more parts and one weight each, got {len(parts)} parts and "
                             f"{len(weights)} weights")
    w = [float(x) for x in weights]
    if not all(math.isfinite(x) for x in w) or not any(w):
        raise ParameterError(f"contrast: the weights {shown(list(weights))} must be finite numbers, not all 0")
    layouts = [_layout(p, f"contrast: part {i}") for i, p in enumerate(parts, start=1)]
    for d in layouts[1:]:
        _same_targets(layouts[0], d, "contrast")
    if paired_orderings and any(not np.array_equal(d.orderings, layouts[0].orderings) for d in layouts[1:]):
        raise ParameterError("contrast: paired_orderings needs as many orderings in every part on every target")
    within = _within(layouts[0]) if len({_within(d) for d in layouts}) == 1 else \
        "; ".join(f"part {i}: {_within(d)}" for i, d in enumerate(layouts, start=1))
    pairing = ("orderings paired by index" if paired_orderings else "orderings drawn apart") \
        if layouts[0].orderings.max() > 1 else ""
    if resampling.design == CROSSED:
        e = crossed_estimate(layouts, w, resampling, paired_orderings=paired_orderings, what="contrast")
        rule = (f"contrast of {len(parts)} parts (weights {', '.join(f'{x:+.4g}' for x in w)}): crossed bootstrap over "
                f"{_targets(layouts[0])} and the orderings ({within}; orderings drawn once per resample for all targets"
                f"{', the same draw for every part' if paired_orderings else ''}; {_resampled(resampling)}): estimate "
                f"± t({e.df:.1f}) x its standard error, {_level(resampling.level)}, and the two-sided t p-value")
        return replace(e, rule=rule)
    rng = np.random.default_rng(resampling.seed)
    T = len(layouts[0].names)
    draws = []
    for size in _chunks(resampling.resamples, sum(d.values.size for d in layouts)):
        targets = rng.integers(0, T, size=(size, T))
        orderings = None
        if paired_orderings:
            orderings = rng.integers(0, layouts[0].orderings[targets][..., None], size=(size, T, layouts[0].values.shape[1]))
        total = sum((x * _draw_target_values(d, targets, rng, orderings) for d, x in zip(layouts, w)), np.zeros((size, T)))
        draws.append(total.mean(axis=1))
    drawn = np.concatenate(draws)
    low, high = _percentile(drawn, resampling.level)
    per_target = sum((x * d.per_target() for d, x in zip(layouts, w)), np.zeros(T))
    fixed_low, fixed_high = _fixed_interval([_strata(d) for d in layouts], w, resampling.level)
    rule = (f"contrast of {len(parts)} parts (weights {', '.join(f'{x:+.4g}' for x in w)}), paired by target: "
            f"hierarchical bootstrap over {_targets(layouts[0])} ({within}{'; ' + pairing if pairing else ''}; "
            f"{_resampled(resampling)}): {_level(resampling.level)} percentile interval and two-sided bootstrap p-value")
    return Estimate(float(per_target.mean()), low, high, bootstrap_p(drawn), per_target,
                    int(np.count_nonzero(per_target > 0)), fixed_low, fixed_high, rule)


# -- orderings crossed with targets ---------------------------------------------------------------


def _cell_means(data: _Layout, what: str) -> np.ndarray:
    """[T, O] the mean over executions of each (target, ordering) cell; every target must have
    the same orderings (a crossed design: each ordering's libraries serve every target)."""
    if not bool((data.orderings == data.orderings[0]).all()):
        i = int(np.flatnonzero(data.orderings != data.orderings[0])[0])
        raise ParameterError(f"{what}: orderings crossed with targets need the same orderings on every target; "
                             f"{shown(data.names[0])} has {data.orderings[0]}, {shown(data.names[i])} "
                             f"{data.orderings[i]}")
    return data.values.sum(axis=-1) / data.counts


def crossed_moments(cells: np.ndarray, executions: int = 2) -> tuple[float, float]:
    """(variance of the grand mean, its degrees of freedom) of a targets x orderings table of
    cell means under the crossed random-effects model y_to = mu + a_t + b_o + e_to (e the
    interaction and the executions' noise): the method of moments of the balanced two-way
    layout with T targets and K orderings, Var = (MS_T + MS_O - MS_res) / (T K), unbiased, with
    Satterthwaite's degrees of freedom for that sum of mean squares. With one ordering (or one
    target) it is the one-way variance of the mean, T - 1 (K - 1) degrees of freedom; with one
    cell, ``executions`` - 1. Where MS_T + MS_O - MS_res is at most MS_res (the two main effects
    together estimated at or below zero) it falls back to MS_res / (T K), (T - 1)(K - 1) degrees
    of freedom."""
    c = np.asarray(cells, dtype=np.float64)
    T, K = c.shape
    if T == 1 and K == 1:
        return math.nan, float(max(1, executions - 1))
    if T == 1 or K == 1:
        flat = c.ravel()
        return float(flat.var(ddof=1) / flat.size), float(flat.size - 1)
    g, mt, mo = c.mean(), c.mean(axis=1), c.mean(axis=0)
    ms_t = K * float(((mt - g) ** 2).sum()) / (T - 1)
    ms_o = T * float(((mo - g) ** 2).sum()) / (K - 1)
    df_r = (T - 1) * (K - 1)
    ms_r = float(((c - mt[:, None] - mo[None, :] + g) ** 2).sum()) / df_r
    total = ms_t + ms_o - ms_r
    if total <= ms_r:
        return ms_r / (T * K), float(df_r)
    df = total**2 / (ms_t**2 / (T - 1) + ms_o**2 / (K - 1) + ms_r**2 / df_r)
    return total / (T * K), float(df)


def _crossed_cells(parts: Sequence[_Layout], signs: Sequence[float], paired: bool, what: str) -> list[np.ndarray]:
    """The tables whose variances add up: one of differences where the sides share orderings
    (or one side has none), else one per side."""
    cells = [s * _cell_means(d, what) for d, s in zip(parts, signs)]
    widths = {c.shape[1] for c in cells}
    if len(cells) == 1 or (paired and len(widths) == 1) or 1 in widths:
        return [sum(cells[1:], cells[0])]  # broadcast: a side without orderings is the same for each
    return cells


def crossed_estimate(parts: Sequence[_Layout], signs: Sequence[float], resampling: Resampling,
                     *, paired_orderings: bool, what: str) -> Estimate:
    """The signed sum of the parts' means (one part: a mean; two: a paired difference) with the
    **crossed bootstrap**: one resample draws the targets with replacement and, once for all
    targets, the orderings with replacement (the same ordering draw for both sides when they
    share orderings, ``paired_orderings``; a side without orderings has none to draw), and within
    each drawn (target, ordering) cell its executions with replacement. The interval is
    estimate ± t · SE, SE the standard deviation of the resampled statistics and t Student's
    quantile at the Satterthwaite degrees of freedom of :func:`crossed_moments` (a percentile
    interval of four resampled orderings covers too little: tests/experiments/stats); p is
    that t test's two-sided p-value."""
    T = len(parts[0].names)
    moments = [crossed_moments(c, int(min(d.counts.min() for d in parts)))
               for c in _crossed_cells(parts, signs, paired_orderings, what)]  # checks the layout first
    rng = np.random.default_rng(resampling.seed)
    draws = []
    for size in _chunks(resampling.resamples, sum(d.values.size for d in parts)):
        targets = rng.integers(0, T, size=(size, T))
        shared: dict[int, np.ndarray] = {}
        total = np.zeros(size)
        for d, sign in zip(parts, signs):
            width = d.values.shape[1]
            orderings = None
            if width > 1:
                drawn = shared.get(width) if paired_orderings else None
                if drawn is None:
                    drawn = np.broadcast_to(rng.integers(0, width, size=(size, 1, width)), (size, T, width))
                    shared[width] = drawn
                orderings = drawn
            total += sign * _draw_target_values(d, targets, rng, orderings).mean(axis=1)
        draws.append(total)
    drawn = np.concatenate(draws)
    se = float(drawn.std(ddof=1))
    df = moments[0][1] if len(moments) == 1 else sum(v for v, _ in moments) ** 2 / sum(v * v / f for v, f in moments)
    per_target = sum((s * d.per_target() for d, s in zip(parts, signs)), np.zeros(T))
    estimate = float(per_target.mean())
    half = float(stats.t.ppf((1 + resampling.level) / 2, df)) * se
    p = t_test_p(estimate, se, df)
    fixed_low, fixed_high = _fixed_interval([_strata(d) for d in parts], signs, resampling.level)
    within = "; ".join(_within(d) for d in parts)
    pairing = "orderings drawn once per resample for all targets" + (
        ", the same draw for both sides" if paired_orderings and len(parts) > 1 else "")
    rule = (f"crossed bootstrap over {_targets(parts[0])} and the orderings ({within}; {pairing}; "
            f"{_resampled(resampling)}): estimate ± t({df:.1f}) x its standard error, {_level(resampling.level)}, "
            "and the two-sided t p-value")
    return Estimate(estimate, estimate - half, estimate + half, p if len(parts) > 1 else math.nan, per_target,
                    int(np.count_nonzero(per_target > 0)), fixed_low, fixed_high, rule, se=se, df=float(df))


def crossed_mixed_model(cells: np.ndarray) -> tuple[float, float]:
    """(intercept, its standard error) of statsmodels' linear mixed model with crossed random
    effects for target and ordering (variance components, one group; REML) fitted to a targets
    x orderings table of cell means: the cross-check of :func:`crossed_moments` and of the
    crossed bootstrap's standard error."""
    from statsmodels.regression.mixed_linear_model import MixedLM, VCSpec  # import cost: statsmodels is slow to import; only this cross-check

    c = np.asarray(cells, dtype=np.float64)
    T, K = c.shape
    target, ordering = np.repeat(np.arange(T), K), np.tile(np.arange(K), T)
    indicators = [np.eye(T)[target], np.eye(K)[ordering]]  # one column per target, per ordering
    components = VCSpec(["target", "ordering"], [[f"t{i}" for i in range(T)], [f"o{i}" for i in range(K)]],
                        [[indicators[0]], [indicators[1]]])
    model = MixedLM(c.ravel(), np.ones((T * K, 1)), np.zeros(T * K), exog_vc=components)
    with warnings.catch_warnings():  # a component estimated at 0 warns of the boundary
        warnings.simplefilter("ignore")
        fit = model.fit(reml=True)
    return float(fit.fe_params[0]), float(fit.bse_fe[0])


def tost(method: Nested, comparator: Nested, margin: float, alpha: float = 0.05, *,
         resampling: Resampling | None = None, paired_orderings: bool = True) -> Equivalence:
    """Equivalence of ``method`` and ``comparator`` within ±``margin``: statsmodels' paired TOST
    (``ttost_paired``) on the per-target means (targets as the unit, T - 1 degrees of freedom);
    equivalent when its p-value is below ``alpha``, i.e. when the (1 - 2 alpha) t interval of
    the mean difference lies inside (-margin, margin). A ``resampling`` of crossed design: the
    two one-sided t tests on the crossed bootstrap's standard error of the paired difference at
    its Satterthwaite degrees of freedom (:func:`crossed_estimate`)."""
    from statsmodels.stats.weightstats import DescrStatsW, ttost_paired  # import cost: statsmodels is slow to import; only this test needs it

    check_range("margin", margin, 0.0, low_open=True)
    check_range("alpha", alpha, 0.0, 0.5, low_open=True, high_open=True)
    a = _layout(method, "tost: method")
    b = _layout(comparator, "tost: comparator")
    _same_targets(a, b, "tost")
    if resampling is not None and resampling.design == CROSSED:
        return _crossed_tost(a, b, margin, alpha, resampling, paired_orderings)
    if len(a.names) < 2:
        raise ParameterError(f"tost needs at least 2 targets to estimate their spread, got {len(a.names)}")
    x, y = a.per_target(), b.per_target()
    with np.errstate(divide="ignore", invalid="ignore"):
        p = float(ttost_paired(x, y, -margin, margin)[0])
        low, high = DescrStatsW(x - y).tconfint_mean(alpha=2 * alpha)
    if math.isnan(p):  # no spread and a mean difference exactly at the margin: not shown equivalent
        p = 1.0
    T = len(a.names)
    rule = (f"TOST (two one-sided paired t-tests, statsmodels ttost_paired) on the {T} per-target differences, "
            f"margin ±{margin:g}: equivalent when p < {alpha:g}, i.e. when the {_level(1 - 2 * alpha)} t interval "
            f"lies inside (-{margin:g}, {margin:g})")
    return Equivalence(float(margin), p, float(low), float(high), bool(p < alpha), rule)


def _crossed_tost(a: _Layout, b: _Layout, margin: float, alpha: float, resampling: Resampling,
                  paired_orderings: bool) -> Equivalence:
    e = crossed_estimate([a, b], [1.0, -1.0], resampling, paired_orderings=paired_orderings, what="tost")
    p = tost_p(e.estimate, e.se, e.df, margin)
    half = float(stats.t.ppf(1 - alpha, e.df)) * e.se
    rule = (f"TOST (two one-sided t tests) on the crossed bootstrap's standard error of the paired difference "
            f"({_resampled(resampling)}), t with {e.df:.1f} degrees of freedom (Satterthwaite, crossed random "
            f"effects), margin ±{margin:g}: equivalent when p < {alpha:g}, i.e. when the {_level(1 - 2 * alpha)} "
            f"interval lies inside (-{margin:g}, {margin:g})")
    return Equivalence(float(margin), p, e.estimate - half, e.estimate + half, bool(p < alpha), rule)


def t_test_p(estimate: float, se: float, df: float) -> float:
    """The two-sided p of "estimate = 0" by Student's t on its standard error at ``df`` degrees
    of freedom; with no spread (``se`` 0), 1 when the estimate is 0, else 0."""
    if se > 0:
        return float(2 * stats.t.sf(abs(estimate) / se, df))
    return 1.0 if estimate == 0 else 0.0  # every resample the same: the data hold no spread


def tost_p(estimate: float, se: float, df: float, margin: float) -> float:
    """The TOST p of ``|effect| < margin``: the larger of the two one-sided t tests on ``se`` at
    ``df`` degrees of freedom; with no spread, 0 inside the margin, else 1."""
    if se > 0:
        return max(float(stats.t.sf((estimate + margin) / se, df)), float(stats.t.sf((margin - estimate) / se, df)))
    return 0.0 if abs(estimate) < margin else 1.0


def _adjusted(p: Sequence[float], method: str, name: str) -> np.ndarray:
    """statsmodels' ``multipletests(p, method=method)`` adjusted p-values, the p-values checked."""
    from statsmodels.stats.multitest import multipletests  # import cost: statsmodels is slow to import; only these tests need it

    values = np.asarray(p, dtype=np.float64)
    if values.ndim != 1:
        raise ParameterError(f"{name} needs a flat sequence of p-values, got shape {values.shape}")
    bad = np.flatnonzero(~((values >= 0) & (values <= 1)))
    if bad.size:
        raise ParameterError(f"{name}: p-value {bad[0] + 1} = {values[bad[0]]!r} is not in [0, 1]")
    if values.size == 0:
        return values
    # statsmodels' Holm branch calls gc.collect(), which scans every live object: with a study's
    # data loaded (hundreds of thousands of objects) that was 0.17 s a call and 12 of the 67 s
    # rendering the factorial study. Frozen objects are left out of the collection, so the call
    # only scans what it made itself; unfreezing puts them back in the oldest generation. A
    # program that froze objects of its own keeps its freeze: then nothing is frozen here.
    ours = gc.get_freeze_count() == 0
    if ours:
        gc.freeze()
    try:
        return np.asarray(multipletests(values, method=method)[1])
    finally:
        if ours:
            gc.unfreeze()


def bh_adjust(p: Sequence[float]) -> np.ndarray:
    """Benjamini-Hochberg adjusted p-values (statsmodels ``multipletests(method="fdr_bh")``)."""
    return _adjusted(p, "fdr_bh", "bh_adjust")


def holm_adjust(p: Sequence[float]) -> np.ndarray:
    """Holm's step-down adjusted p-values (statsmodels ``multipletests(method="holm")``)."""
    return _adjusted(p, "holm", "holm_adjust")


def window_means(curves: np.ndarray, windows: Sequence[tuple[int, int]]) -> np.ndarray:
    """executions x len(windows): the mean of each execution's per-episode values over episodes
    a..b inclusive (1-based) of each window, the area under its curve there over the width."""
    x = np.asarray(curves, dtype=np.float64)
    if x.ndim != 2:
        raise ParameterError(f"window_means needs executions x episodes, got shape {x.shape}")
    episodes = x.shape[1]
    means = []
    for i, window in enumerate(windows, start=1):
        if len(window) != 2:
            raise ParameterError(f"window {i} = {shown(window)} is not (first, last)")
        first, last = window
        check_range(f"window {i} first episode", first, 1, episodes, integer=True)
        check_range(f"window {i} last episode", last, first, episodes, integer=True)
        means.append(x[:, first - 1:last].mean(axis=1))
    return np.stack(means, axis=1) if means else np.zeros((x.shape[0], 0))


# -- rliable ----------------------------------------------------------------------------------------

_GLOBAL_STATE = threading.Lock()


@contextlib.contextmanager
def _seeded(seed: int) -> Iterator[None]:
    """rliable draws its resamples from numpy's global RandomState (``np.random.choice``),
    whatever ``random_state`` it is given: for the call the global state is set from ``seed``
    (MT19937 seeded through SeedSequence, which takes any seed absprob accepts) and restored
    after, under a lock so that two threads cannot interleave their draws."""
    with _GLOBAL_STATE:
        saved = np.random.get_state()
        np.random.set_state(np.random.RandomState(np.random.MT19937(seed)).get_state())
        try:
            yield
        finally:
            np.random.set_state(saved)


def _runs_by_tasks(name: str, scores: np.ndarray) -> np.ndarray:
    x = np.asarray(scores, dtype=np.float64)
    if x.ndim != 2 or 0 in x.shape:
        raise ParameterError(f"scores of {shown(name)} must be a non-empty runs x tasks matrix, got shape {x.shape}")
    if not np.isfinite(x).all():
        run, task = np.argwhere(~np.isfinite(x))[0]
        raise ParameterError(f"scores of {shown(name)}: run {run + 1}, task {task + 1} = {float(x[run, task])!r} is not finite")
    return x


def _score_dict(scores: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    if not scores:
        raise ParameterError("no methods to score")
    checked = {name: _runs_by_tasks(name, s) for name, s in scores.items()}
    tasks = {s.shape[1] for s in checked.values()}
    if len(tasks) > 1:
        raise ParameterError(f"the methods' scores cover different numbers of tasks: "
                             f"{', '.join(f'{shown(n)}: {s.shape[1]}' for n, s in checked.items())}")
    return checked


def iqm(scores: np.ndarray) -> float:
    """rliable's ``metrics.aggregate_iqm`` (SciPy's 25 % trimmed mean over all runs and tasks)
    by the same steps (flatten, partition at both cuts, mean of the middle), without SciPy's
    per-call argument handling, which dominates thousands of bootstrap resamples; equal to it
    bit for bit (tests compare them)."""
    flat = np.ravel(np.asarray(scores, dtype=np.float64))
    low = int(0.25 * flat.size)
    high = flat.size - low
    return float(np.mean(np.partition(flat, (low, high - 1))[low:high]))


def _exceeding(scores: np.ndarray, thresholds: np.ndarray) -> np.ndarray:
    """rliable's score distribution (``run_score_deviation`` at each threshold: the share of all
    runs and tasks above it) for all thresholds at once; equal to it (shares of counts)."""
    return np.asarray((np.ravel(scores)[:, None] > thresholds[None, :]).mean(axis=0))


def iqm_intervals(scores: Mapping[str, np.ndarray], resampling: Resampling) -> dict[str, tuple[float, float, float]]:
    """(IQM, low, high) per method: rliable's interquartile mean over runs and tasks with its
    stratified-bootstrap percentile interval. Each method is resampled from the same seed, so its
    interval does not depend on which other methods are given."""
    from rliable import library  # import cost: rliable is slow to import; only its figures need it

    result = {}
    for name, x in _score_dict(scores).items():
        with _seeded(resampling.seed):
            point, interval = library.get_interval_estimates(
                {name: x}, lambda s: np.array([iqm(s)]), reps=resampling.resamples,
                confidence_interval_size=resampling.level)
        result[name] = (float(point[name][0]), float(interval[name][0, 0]), float(interval[name][1, 0]))
    return result


def performance_profiles(scores: Mapping[str, np.ndarray], thresholds: np.ndarray,
                         resampling: Resampling) -> dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """(profile, low, high) per method: rliable's score distribution (the share of runs, over all
    tasks, whose score exceeds each threshold) with its stratified-bootstrap percentile band."""
    from rliable import library  # import cost: rliable is slow to import; only its figures need it

    tau = np.asarray(thresholds, dtype=np.float64)
    if tau.ndim != 1 or tau.size == 0 or not np.isfinite(tau).all():
        raise ParameterError(f"thresholds must be a non-empty 1-D array of finite numbers, got {shown(thresholds)}")
    result = {}
    for name, x in _score_dict(scores).items():
        with _seeded(resampling.seed):
            profile, band = library.create_performance_profile(
                {name: x}, tau, custom_profile_func=_exceeding, reps=resampling.resamples,
                confidence_interval_size=resampling.level)
        result[name] = (np.asarray(profile[name], dtype=np.float64), np.asarray(band[name][0], dtype=np.float64),
                        np.asarray(band[name][1], dtype=np.float64))
    return result


def improvement(x: np.ndarray, y: np.ndarray) -> float:
    """rliable's ``metrics.probability_of_improvement``, P(X > Y) + P(X = Y) / 2 averaged over
    tasks (its Mann-Whitney U / (n_x n_y), 1/2 on identical runs), counted over all pairs of
    runs at once: rliable calls SciPy's test once per task and resample, far slower at
    thousands of resamples; this is equal to it (tests compare them)."""
    greater = (x[:, None, :] > y[None, :, :]).mean(axis=(0, 1))
    equal = (x[:, None, :] == y[None, :, :]).mean(axis=(0, 1))
    return float(np.mean(greater + equal / 2))


def probability_of_improvement(x: np.ndarray, y: np.ndarray, resampling: Resampling) -> tuple[float, float, float]:
    """(P(X > Y), low, high): rliable's probability that a run of X beats a run of Y on a task,
    averaged over tasks, with rliable's stratified independent bootstrap (the runs of X and of Y
    resampled apart within each task) and its percentile interval."""
    from rliable import library  # import cost: rliable is slow to import; only its figures need it

    a, b = _runs_by_tasks("x", x), _runs_by_tasks("y", y)
    if a.shape[1] != b.shape[1]:
        raise ParameterError(f"probability_of_improvement: x has {a.shape[1]} tasks, y has {b.shape[1]}")
    with _seeded(resampling.seed):
        point, interval = library.get_interval_estimates(
            {"x": [a, b]}, lambda s, t: np.array([improvement(s, t)]), reps=resampling.resamples,
            confidence_interval_size=resampling.level)
    return float(point["x"][0]), float(interval["x"][0, 0]), float(interval["x"][1, 0])
