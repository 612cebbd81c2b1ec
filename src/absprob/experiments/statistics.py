"""The paper's score and its uncertainty: cumulative averages of episode gains and Student-t
confidence intervals of their mean over executions."""

from __future__ import annotations

import numpy as np
from scipy import stats

from ..checks import check_range
from ..errors import ParameterError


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
    with np.errstate(divide="ignore", invalid="ignore"):  # constant samples: a zero-width interval
        interval = stats.ttest_1samp(x, 0.0, axis=axis).confidence_interval(confidence)
    spread = x.std(axis=axis, ddof=1) > 0
    lo = np.where(spread, interval.low, mean)
    hi = np.where(spread, interval.high, mean)
    return mean, lo, hi


def cumulative_average(gains: np.ndarray, axis: int = -1) -> np.ndarray:
    """c_k = (1/k) Σ_{i <= k} gain_i along ``axis`` (the paper's learning-curve score)."""
    gains = np.asarray(gains, dtype=np.float64)
    if gains.ndim == 0:
        raise ParameterError("cumulative_average needs an array of gains, got a scalar")
    k = np.arange(1, gains.shape[axis] + 1, dtype=np.float64)
    shape = [1] * gains.ndim
    shape[axis] = -1
    return np.cumsum(gains, axis=axis) / k.reshape(shape)
