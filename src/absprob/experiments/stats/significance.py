"""Significance statistics of the learning curves: Welch t-tests, Benjamini-Hochberg, the
episode from which a difference stays significant, and a stratified bootstrap CI.

Cells store, per episode, the mean and the sum of squared deviations of c_k over their
executions (:class:`Summary`); blocks combine exactly (Chan's formula), so the tests run on
summaries and equal ``scipy.stats.ttest_ind(equal_var=False)`` on the raw arrays. A mean over
several targets is a stratified mean (each target weighs 1/T); its variance is
Σ_t s_t² / (n_t T²) with Welch-Satterthwaite degrees of freedom, which for one target is
exactly Welch's test.

SciPy does the tests (``ttest_ind_from_stats``), the correction (``false_discovery_control``)
and the bootstrap (``bootstrap``). Own code remains only where SciPy has no function: combining
cell summaries (Chan's formula) and the stratified mean's variance and degrees of freedom.
The SciPy calls agree with the textbook formulas to within 1e-15 (relative), not bit for bit;
tests/experiments/stats/test_significance.py computes both sides of each comparison.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from scipy import stats

from ...support.checks import check_range
from ...errors import ParameterError


@dataclass(frozen=True, eq=False)
class Summary:
    """Count, mean and M2 = Σ (x - mean)² of samples, elementwise over an array of points."""

    count: int
    mean: np.ndarray
    m2: np.ndarray

    @classmethod
    def of(cls, samples: np.ndarray) -> "Summary":
        """Summary of ``samples`` [n, ...] along axis 0."""
        x = np.asarray(samples, dtype=np.float64)
        mean = x.mean(axis=0)
        return cls(len(x), mean, ((x - mean) ** 2).sum(axis=0))

    @property
    def var(self) -> np.ndarray:
        """Sample variance (n - 1 in the denominator); NaN with one sample."""
        return self.m2 / (self.count - 1) if self.count > 1 else np.full_like(self.mean, np.nan)


def combine(parts: Sequence[Summary]) -> Summary:
    """The summary of the union of the samples (Chan et al.'s pairwise update)."""
    if not parts:
        raise ParameterError("combine needs at least one summary")
    count, mean, m2 = parts[0].count, np.array(parts[0].mean, dtype=np.float64), np.array(parts[0].m2, dtype=np.float64)
    for p in parts[1:]:
        total = count + p.count
        delta = p.mean - mean
        mean = mean + delta * (p.count / total)
        m2 = m2 + p.m2 + delta**2 * (count * p.count / total)
        count = total
    return Summary(count, mean, m2)


@dataclass(frozen=True, eq=False)
class Stratified:
    """The mean over strata (targets) of the per-stratum means, its variance and its
    Welch-Satterthwaite pieces (Σ v_t² / (n_t - 1))."""

    mean: np.ndarray
    var: np.ndarray
    ws_denominator: np.ndarray

    @property
    def df(self) -> np.ndarray:
        with np.errstate(divide="ignore", invalid="ignore"):
            return self.var**2 / self.ws_denominator


def stratified(strata: Sequence[Summary]) -> Stratified:
    if not strata:
        raise ParameterError("stratified needs at least one stratum")
    T = len(strata)
    for s in strata:
        if s.count < 2:
            raise ParameterError(f"every stratum needs at least 2 executions to estimate its spread, got {s.count}")
    v = [s.var / (s.count * T * T) for s in strata]
    return Stratified(
        mean=np.asarray(sum(s.mean for s in strata) / T),
        var=np.asarray(sum(v)),
        ws_denominator=np.asarray(sum(vt**2 / (s.count - 1) for vt, s in zip(v, strata))),
    )


def mean_band(strata: Sequence[Summary], confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, lo, hi): the stratified mean ± the Student t half-width at ``confidence``."""
    check_range("confidence", confidence, 0.0, 1.0, low_open=True, high_open=True)
    s = stratified(strata)
    se = np.sqrt(s.var)
    with np.errstate(invalid="ignore"):
        half = stats.t.ppf(0.5 + confidence / 2, np.where(se > 0, s.df, 1.0)) * se
    return s.mean, s.mean - half, s.mean + half


def welch(a: Sequence[Summary], b: Sequence[Summary]) -> tuple[np.ndarray, np.ndarray]:
    """Pointwise two-sided Welch t-test of the stratified means of ``a`` and ``b``: (t, p).
    With one stratum each this is ``ttest_ind(equal_var=False)``. A point where neither side
    varies gets t = 0, p = 1 when the means are equal (no evidence of a difference)."""
    sa, sb = stratified(a), stratified(b)
    var = sa.var + sb.var
    diff = sa.mean - sb.mean
    with np.errstate(divide="ignore", invalid="ignore"):
        result = stats.ttest_ind_from_stats(*_as_sample(sa), *_as_sample(sb), equal_var=False)
    t, p = np.asarray(result.statistic), np.asarray(result.pvalue)
    flat = var == 0
    t = np.where(flat, np.where(diff == 0, 0.0, np.copysign(np.inf, diff)), t)
    p = np.where(flat, np.where(diff == 0, 1.0, 0.0), p)
    return t, p


def _as_sample(s: Stratified) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, std, nobs) of a sample that Welch's test cannot tell from the stratified mean:
    the variance of its mean is s.var and its Satterthwaite degrees of freedom s.df, i.e.
    nobs = df + 1 and std = √(var · nobs). (A side without spread gets nobs = 2: its terms
    vanish.) This is how a stratified mean goes through ``ttest_ind_from_stats``."""
    with np.errstate(divide="ignore", invalid="ignore"):
        nobs = np.where(s.ws_denominator > 0, s.df + 1.0, 2.0)
    return s.mean, np.sqrt(s.var * nobs), nobs


def welch_samples(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Pointwise Welch t-test on raw samples [n, points] (scipy's ``ttest_ind``)."""
    result = stats.ttest_ind(np.asarray(x), np.asarray(y), axis=0, equal_var=False)
    return result.statistic, result.pvalue


def benjamini_hochberg(p: np.ndarray) -> np.ndarray:
    """Benjamini-Hochberg adjusted p-values (step-up, monotone, capped at 1); NaN counts as 1."""
    p = np.where(np.isnan(np.asarray(p, dtype=np.float64)), 1.0, np.asarray(p, dtype=np.float64))
    if p.size == 0:
        return p
    return np.asarray(stats.false_discovery_control(p.ravel(), method="bh")).reshape(p.shape)


def significant_from(p_adjusted: np.ndarray, alpha: float) -> int | None:
    """The first episode (1-based) from which every later point is significant at ``alpha``;
    None when the last point is not."""
    significant = np.asarray(p_adjusted) < alpha
    if not significant.size or not significant[-1]:
        return None
    not_sig = np.flatnonzero(~significant)
    return int(not_sig[-1]) + 2 if len(not_sig) else 1


def stratified_bootstrap_ci(
    groups: Sequence[np.ndarray], confidence: float = 0.95, resamples: int = 2000, seed: int = 0
) -> tuple[float, float, float]:
    """(mean, lo, hi) of the mean over groups (targets) of the group means; the percentile
    interval of resampling the executions within each group with replacement (SciPy's
    ``bootstrap`` with one sample per group). A percentile interval stays inside the range of
    the data, so an interval of c_K, which cannot be negative, never goes below 0."""
    check_range("confidence", confidence, 0.0, 1.0, low_open=True, high_open=True)
    if not groups or any(len(g) == 0 for g in groups):
        raise ParameterError("stratified_bootstrap_ci needs at least one group, each non-empty")
    samples = [np.asarray(g, dtype=np.float64) for g in groups]
    mean = float(np.mean([np.mean(g) for g in samples]))
    if all(np.all(g == g[0]) for g in samples):  # nothing to resample (SciPy would warn)
        return mean, mean, mean

    def mean_of_means(*resampled: np.ndarray, axis: int = -1) -> np.ndarray:
        return sum(g.mean(axis=axis) for g in resampled) / len(resampled)

    result = stats.bootstrap(samples, mean_of_means, n_resamples=resamples, confidence_level=confidence,
                             method="percentile", vectorized=True, rng=np.random.default_rng(seed))
    return mean, float(result.confidence_interval.low), float(result.confidence_interval.high)


P_FLOOR = 1e-300  # below this a double p-value has underflowed (it prints as 0)


def format_p(p: float) -> str:
    """A p-value in two significant digits; one that underflowed is "< 1e-300", not 0."""
    return f"< {P_FLOOR:.0e}" if p < P_FLOOR else f"{p:.2g}"


def p_is(p: float) -> str:
    """" < 1e-300" or "=0.012", to follow a "p"."""
    text = format_p(p)
    return f" {text}" if text.startswith("<") else f"={text}"
