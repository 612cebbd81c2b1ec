import numpy as np
import pytest
from scipy import stats

from absprob.errors import ParameterError
from absprob.experiments.stats.statistics import cumulative_average, mean_ci


def test_mean_ci_by_hand():
    # mean 2, s = 1, n = 3. With 2 degrees of freedom the t CDF is 1/2 + t / (2 sqrt(2 + t^2)),
    # so t_{0.975,2} solves t / sqrt(2 + t^2) = 0.95: t^2 = 0.9025 * 2 / (1 - 0.9025).
    mean, lo, hi = mean_ci(np.array([1.0, 2.0, 3.0]))
    half = np.sqrt(0.9025 * 2 / 0.0975) / np.sqrt(3)
    assert mean == pytest.approx(2.0)
    assert lo == pytest.approx(2.0 - half, rel=1e-9)  # scipy < 1.14 gives t quantiles to ~1e-10
    assert hi == pytest.approx(2.0 + half, rel=1e-9)


def test_mean_ci_matches_scipy_interval_along_an_axis():
    x = np.random.default_rng(1).normal(size=(7, 5))
    mean, lo, hi = mean_ci(x, axis=0, confidence=0.99)
    for j in range(5):
        col = x[:, j]
        a, b = stats.t.interval(0.99, len(col) - 1, loc=col.mean(), scale=stats.sem(col))
        assert mean[j] == pytest.approx(col.mean())
        assert lo[j] == pytest.approx(a) and hi[j] == pytest.approx(b)
    mean1, lo1, hi1 = mean_ci(x.T, axis=1, confidence=0.99)
    np.testing.assert_allclose([mean1, lo1, hi1], [mean, lo, hi])


def test_mean_ci_single_sample_has_no_interval():
    mean, lo, hi = mean_ci(np.array([[0.5, 1.0]]), axis=0)
    np.testing.assert_array_equal(mean, [0.5, 1.0])
    assert np.isnan(lo).all() and np.isnan(hi).all()


@pytest.mark.parametrize("confidence", [0.0, 1.0, 1.5, float("nan")])
def test_mean_ci_rejects_bad_confidence(confidence):
    with pytest.raises(ParameterError, match="confidence"):
        mean_ci(np.ones(3), confidence=confidence)


def test_mean_ci_rejects_no_samples():
    with pytest.raises(ParameterError, match="at least one sample"):
        mean_ci(np.zeros((0, 3)))


def test_cumulative_average_by_hand():
    gains = np.array([[1.0, 0.0, 0.5, 0.5], [0.0, 0.0, 0.0, 1.0]])
    np.testing.assert_allclose(cumulative_average(gains), [[1.0, 0.5, 0.5, 0.5], [0.0, 0.0, 0.0, 0.25]])
    np.testing.assert_allclose(cumulative_average(gains.T, axis=0), cumulative_average(gains).T)


@pytest.mark.filterwarnings("error::RuntimeWarning")
@pytest.mark.parametrize("x", [np.full(3, 0.0184), np.full((4, 2), 0.2), np.array([[0.5, 1.0], [0.5, 2.0], [0.5, 4.0]])])
def test_mean_ci_of_equal_samples_is_the_mean_without_a_warning(x):
    # W of one greedy policy in every execution: SciPy warned of catastrophic cancellation
    mean, lo, hi = mean_ci(x)
    constant = np.ptp(x, axis=0) == 0
    np.testing.assert_array_equal(np.where(constant, lo, mean), mean)
    np.testing.assert_array_equal(np.where(constant, hi, mean), mean)


def test_mean_ci_columns_with_spread_are_scipys_bit_for_bit_beside_equal_ones():
    x = np.random.default_rng(3).random((6, 4))
    x[:, 1] = 0.7
    _, lo, hi = mean_ci(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        interval = stats.ttest_1samp(x[:, [0, 2, 3]], 0.0, axis=0).confidence_interval(0.95)
    np.testing.assert_array_equal(lo[[0, 2, 3]], interval.low)
    np.testing.assert_array_equal(hi[[0, 2, 3]], interval.high)
    assert lo[1] == pytest.approx(0.7) and hi[1] == pytest.approx(0.7)
