"""The paper's score and its uncertainty: cumulative averages of episode gains and Student-t
confidence intervals of their mean over executions."""

from __future__ import annotations

import warnings

import numpy as np
from scipy import stats

from ...support.checks import check_range
from ...errors import ParameterError

PRECISION_LOSS = "Precision loss occurred in moment calculation"  # the start of SciPy's warning


def mean_ci(x: np.ndarray, axis: int = 0, confidence: float = 0.95) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, lo, hi) along ``axis``: mean ± t_{(1+c)/2, n-1} · s/√n with s the sample standard
    deviation (SciPy's ``ttest_1samp(...).confidence_interval``). With fewer than two samples
    the bounds are NaN (no spread to estimate)."""
    check_range("confidence", confidence, 0.0, 1.0, low_open=True, high_open=True)
    x = np.asarray(x, dtype=np.float64)
    if x.ndim == 0:
        raise ParameterError("mean_ci needs an array of samples, got a scalar")
    n = x.shape[axis]
    if n == 0:
        raise ParameterError(f"mean_ci needs at least one sample along axis {axis}, got none")
    mean = x.mean(axis=axis)
    if n < 2:
        nan = np.full_like(mean, np.nan)
        return mean, nan, nan.copy()
    spread = x.std(axis=axis, ddof=1) > 0
    # Samples without spread have a zero-width interval, the mean itself. SciPy would warn of
    # catastrophic cancellation on them (every deviation from the mean is 0), so they reach it as
    # stand-ins that differ (0, 1, 2, ...), whose interval is thrown away; SciPy computes each
    # column on its own, so the other columns' intervals are bit for bit SciPy's on those columns alone.
    stand_in = np.arange(n, dtype=np.float64).reshape([n if d == axis % x.ndim else 1 for d in range(x.ndim)])
    samples = np.where(np.expand_dims(spread, axis), x, stand_in)
    with np.errstate(divide="ignore", invalid="ignore"), warnings.catch_warnings():
        if _nearly_equal(samples, axis).any():
            # equal samples whose mean rounds off (0.2 three times): a spread of a few ulps whose
            # interval is the mean to within them, which is what it says
            warnings.filterwarnings("ignore", PRECISION_LOSS, RuntimeWarning)
        interval = stats.ttest_1samp(samples, 0.0, axis=axis).confidence_interval(confidence)
    lo = np.where(spread, interval.low, mean)
    hi = np.where(spread, interval.high, mean)
    return mean, lo, hi


def _nearly_equal(x: np.ndarray, axis: int) -> np.ndarray:
    """SciPy's test for its precision-loss warning (scipy.stats._stats_py._demean): the largest
    deviation from the mean is below 10 ulps of the mean."""
    mean = x.mean(axis=axis, keepdims=True)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.max(np.abs(x - mean), axis=axis) / np.abs(np.squeeze(mean, axis)) < 10 * np.finfo(np.float64).eps


def cumulative_average(gains: np.ndarray, axis: int = -1) -> np.ndarray:
    """c_k = (1/k) Σ_{i <= k} gain_i along ``axis`` (the paper's learning-curve score)."""
    gains = np.asarray(gains, dtype=np.float64)
    if gains.ndim == 0:
        raise ParameterError("cumulative_average needs an array of gains, got a scalar")
    k = np.arange(1, gains.shape[axis] + 1, dtype=np.float64)
    shape = [1] * gains.ndim
    shape[axis] = -1
    return np.cumsum(gains, axis=axis) / k.reshape(shape)
