"""Significance statistics against scipy and hand-computed values."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from absprob.errors import ParameterError
from absprob.experiments.stats.significance import (
    Summary, benjamini_hochberg, combine, mean_band, significant_from, stratified, stratified_bootstrap_ci, welch,
    welch_samples,
)


def test_benjamini_hochberg_by_hand():
    # sorted p = .01 .02 .03 .5 ; m = 4: .04 .04 .04 .5 after the step-up minimum
    p = np.array([0.03, 0.5, 0.01, 0.02])
    np.testing.assert_allclose(benjamini_hochberg(p), [0.04, 0.5, 0.04, 0.04])


@pytest.mark.parametrize("seed", range(5))
def test_benjamini_hochberg_matches_scipy(seed):
    p = np.random.default_rng(seed).uniform(size=37) ** 3
    np.testing.assert_allclose(benjamini_hochberg(p), stats.false_discovery_control(p), rtol=1e-12)


def test_benjamini_hochberg_keeps_shape_and_counts_nan_as_one():
    p = np.array([[0.01, np.nan], [0.02, 0.04]])
    out = benjamini_hochberg(p)
    assert out.shape == (2, 2)
    np.testing.assert_allclose(out, stats.false_discovery_control(np.array([[0.01, 1.0], [0.02, 0.04]]).ravel()).reshape(2, 2))


def test_combine_equals_summary_of_union():
    x = np.random.default_rng(1).normal(size=(11, 5))
    parts = [Summary.of(x[:3]), Summary.of(x[3:4]), Summary.of(x[4:])]
    whole = combine(parts)
    assert whole.count == 11
    np.testing.assert_allclose(whole.mean, x.mean(axis=0))
    np.testing.assert_allclose(whole.var, x.var(axis=0, ddof=1))


def test_welch_on_summaries_equals_scipy_ttest_ind():
    rng = np.random.default_rng(2)
    x, y = rng.normal(0.0, 1.0, size=(9, 4)), rng.normal(0.5, 2.0, size=(14, 4))
    t, p = welch([Summary.of(x)], [Summary.of(y)])
    ref = stats.ttest_ind(x, y, axis=0, equal_var=False)
    np.testing.assert_allclose(t, ref.statistic)
    np.testing.assert_allclose(p, ref.pvalue)
    np.testing.assert_allclose(welch_samples(x, y)[1], ref.pvalue)


def test_welch_by_hand():
    # x = 1,2,3 (mean 2, var 1); y = 2,4,6 (mean 4, var 4): t = -2/sqrt(1/3+4/3) = -1.5492
    # df = (5/3)^2 / ((1/3)^2/2 + (4/3)^2/2) = 2.9412
    t, p = welch([Summary.of(np.array([[1.0], [2.0], [3.0]]))], [Summary.of(np.array([[2.0], [4.0], [6.0]]))])
    assert t[0] == pytest.approx(-2 / np.sqrt(5 / 3))
    assert p[0] == pytest.approx(2 * stats.t.sf(2 / np.sqrt(5 / 3), (25 / 9) / (1 / 18 + 16 / 18)))


def test_welch_without_spread():
    same = Summary.of(np.ones((3, 1)))
    t, p = welch([same], [same])
    assert (t[0], p[0]) == (0.0, 1.0)
    t, p = welch([same], [Summary.of(np.zeros((3, 1)))])
    assert t[0] == np.inf and p[0] == 0.0


def test_stratified_mean_and_variance_by_hand():
    a = Summary.of(np.array([[1.0], [3.0]]))  # mean 2, var 2
    b = Summary.of(np.array([[4.0], [6.0], [8.0]]))  # mean 6, var 4
    s = stratified([a, b])
    assert s.mean[0] == pytest.approx(4.0)
    assert s.var[0] == pytest.approx((2 / 2 + 4 / 3) / 4)
    mean, lo, hi = mean_band([a, b])
    half = stats.t.ppf(0.975, s.df[0]) * np.sqrt(s.var[0])
    assert (lo[0], hi[0]) == (pytest.approx(4 - half), pytest.approx(4 + half))


def test_mean_band_of_one_stratum_is_the_student_t_interval():
    x = np.random.default_rng(3).normal(size=(8, 1))
    _, lo, hi = mean_band([Summary.of(x)])
    ref = stats.t.interval(0.95, 7, loc=x.mean(), scale=stats.sem(x[:, 0]))
    np.testing.assert_allclose([lo[0], hi[0]], ref)


def test_stratified_needs_two_executions():
    with pytest.raises(ParameterError, match="at least 2 executions"):
        stratified([Summary.of(np.ones((1, 3)))])


@pytest.mark.parametrize(("p", "expected"), [
    ([0.5, 0.01, 0.2, 0.01, 0.001], 4),
    ([0.01, 0.01], 1),
    ([0.01, 0.5], None),
    ([], None),
])
def test_significant_from(p, expected):
    assert significant_from(np.array(p), 0.05) == expected


def test_bootstrap_of_constant_groups_is_exact():
    mean, lo, hi = stratified_bootstrap_ci([np.full(5, 1.0), np.full(3, 3.0)])
    assert (mean, lo, hi) == (2.0, 2.0, 2.0)


def test_bootstrap_is_stratified_and_seeded():
    rng = np.random.default_rng(4)
    groups = [rng.normal(0, 1, 40), rng.normal(10, 1, 4)]
    a = stratified_bootstrap_ci(groups, seed=3)
    assert a == stratified_bootstrap_ci(groups, seed=3)
    assert a[0] == pytest.approx((groups[0].mean() + groups[1].mean()) / 2)
    assert a[1] < a[0] < a[2]
    # each group weighs 1/2 whatever its size: the interval is near the mean of the means (about 5), not 0.9
    assert 3 < a[1] and a[2] < 7
    with pytest.raises(ParameterError, match="non-empty"):
        stratified_bootstrap_ci([np.array([])])


def test_verdict_of_a_claimed_positive_difference() -> None:
    from absprob.experiments.claims.verdicts import combine_verdicts as _combine_verdicts
    from absprob.experiments.claims.verdicts import order_verdict as _order_verdict

    assert _order_verdict(0.1, 0.01) == "holds"
    assert _order_verdict(-0.1, 0.01) == "does not hold"
    assert _order_verdict(0.1, 0.2) == "unclear" and _order_verdict(-0.1, 0.2) == "unclear"
    assert _combine_verdicts(["holds", "holds"]) == "holds"
    assert _combine_verdicts(["holds", "unclear"]) == "unclear"
    assert _combine_verdicts(["unclear", "does not hold"]) == "does not hold"


def test_welch_of_stratified_means_equals_the_satterthwaite_formula():
    # SciPy's ttest_ind_from_stats (through _as_sample) against the formula written out
    rng = np.random.default_rng(5)
    a = [Summary.of(rng.normal(0.0, 1.0 + t, size=(6 + 3 * t, 5))) for t in range(3)]
    b = [Summary.of(rng.normal(0.3, 0.5, size=(8, 5))) for _ in range(3)]
    t, p = welch(a, b)
    v = [[s.var / (s.count * 9) for s in side] for side in (a, b)]
    var = sum(v[0]) + sum(v[1])
    df = var**2 / sum(vt**2 / (s.count - 1) for side, vs in zip((a, b), v) for s, vt in zip(side, vs))
    t_ref = (sum(s.mean for s in a) - sum(s.mean for s in b)) / 3 / np.sqrt(var)
    np.testing.assert_allclose(t, t_ref, rtol=1e-13)
    np.testing.assert_allclose(p, 2 * stats.t.sf(np.abs(t_ref), df), rtol=1e-12)


def test_welch_with_one_constant_side_uses_the_other_sides_spread():
    rng = np.random.default_rng(6)
    x, y = np.zeros((5, 2)), rng.normal(0.2, 1.0, size=(7, 2))
    t, p = welch([Summary.of(x)], [Summary.of(y)])
    ref = stats.ttest_1samp(y, 0.0, axis=0)  # Welch with a constant side is the one-sample test of the other
    np.testing.assert_allclose(-t, ref.statistic)
    np.testing.assert_allclose(p, ref.pvalue)


def test_benjamini_hochberg_equals_the_step_up_formula():
    p = np.random.default_rng(7).random(50) ** 3
    order = np.argsort(p)
    adjusted = np.minimum.accumulate((p[order] * 50 / np.arange(1, 51))[::-1])[::-1]
    expected = np.empty(50)
    expected[order] = np.minimum(adjusted, 1.0)
    np.testing.assert_allclose(benjamini_hochberg(p), expected, rtol=1e-15)


def test_bootstrap_interval_of_non_negative_data_never_goes_below_zero():
    groups = [np.r_[np.zeros(24), 0.12], np.r_[np.zeros(23), 0.05, 0.0]]  # a t interval would reach below 0
    mean, lo, hi = stratified_bootstrap_ci(groups)
    assert 0.0 <= lo <= mean <= hi
    # the same percentile interval by hand: resample each group with replacement, mean of the means
    rng = np.random.default_rng(11)
    boot = np.mean([[rng.choice(g, len(g)).mean() for g in groups] for _ in range(4000)], axis=1)
    assert lo == pytest.approx(np.quantile(boot, 0.025), abs=0.002)
    assert hi == pytest.approx(np.quantile(boot, 0.975), abs=0.002)


def test_underflowed_p_values_print_as_below_1e_300():
    from absprob.experiments.stats.significance import format_p as _p
    from absprob.experiments.stats.significance import p_is as _p_is

    assert _p(0.0) == "< 1e-300" and _p(1e-301) == "< 1e-300" and _p(0.01234) == "0.012" and _p(1e-300) == "1e-300"
    assert f"p{_p_is(0.0)}" == "p < 1e-300" and f"p{_p_is(0.5)}" == "p=0.5"
