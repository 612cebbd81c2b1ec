"""The inference of the verdicts: the hierarchical bootstrap against known variances, a mixed
model and hand-computed values; TOST worked out by hand; the rliable wrappers against rliable."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from scipy import stats

from absprob.errors import AbsprobError, ParameterError
from absprob.experiments.stats import inference
from absprob.experiments.stats.inference import (
    Resampling, bh_adjust, bootstrap_p, contrast, hierarchical_mean, improvement, iqm, iqm_intervals, paired_difference,
    performance_profiles, probability_of_improvement, tost, window_means,
)
from absprob.experiments.stats.significance import Summary, benjamini_hochberg, mean_band

R = Resampling()


def simulated(rng: np.random.Generator, targets: int, sd_between: float, executions: int, sd_within: float,
              orderings: int = 1, mean: float = 0.3) -> dict[str, list[np.ndarray]]:
    """Targets whose true means are drawn with ``sd_between``, executions around them with ``sd_within``."""
    centres = mean + sd_between * rng.standard_normal(targets)
    return {f"T{i:02d}": [c + sd_within * rng.standard_normal(executions) for _ in range(orderings)]
            for i, c in enumerate(centres)}


# -- the hierarchical bootstrap against known variances ---------------------------------------------


def test_interval_half_width_is_the_between_target_standard_error():
    # 40 targets, true means with sd 0.05, executions with sd 0.0005: the mean over targets has
    # standard error 0.05/sqrt(40) = 0.0079, so a 95 % interval is about ±1.96 · 0.0079 = ±0.0155.
    data = simulated(np.random.default_rng(11), 40, 0.05, 20, 0.0005)
    e = hierarchical_mean(data, R)
    half = (e.high - e.low) / 2
    # Given these data the bootstrap estimates the standard error by the plug-in s·sqrt((T-1)/T)/sqrt(T)
    # of the 40 realised target means; its 2.5 % and 97.5 % quantiles from 2,000 resamples carry a
    # Monte Carlo error of about 3 % of the half-width, so 10 % is over three of those.
    means = e.per_target
    plug_in = 1.96 * means.std(ddof=0) / math.sqrt(40)
    assert half == pytest.approx(plug_in, rel=0.10)
    # Against the true 1.96 · 0.05/sqrt(40): the sample sd of 40 draws itself varies by about
    # 1/sqrt(2 · 39) = 11 %, so 30 % (under three of those, plus the Monte Carlo error).
    assert half == pytest.approx(1.96 * 0.05 / math.sqrt(40), rel=0.30)
    # executions as the unit see only the execution noise: an interval some hundred times narrower
    assert (e.fixed_high - e.fixed_low) / 2 < half / 50
    assert e.low < e.estimate < e.high
    assert e.fixed_low < e.estimate < e.fixed_high


def test_coverage_over_repeated_data_sets():
    # 200 data sets of 40 targets (true mean 0.3, between-target sd 0.05, tiny execution noise):
    # the 95 % interval should hold 0.3 in about 95 % of them. Percentile intervals over 40 units
    # run slightly short (about 94 %: the bootstrap's variance has T - 1 over T, and t_39 is wider
    # than the normal), so the band is Binomial(200, 0.95)'s central 99.9 % widened by that 1 %.
    rng = np.random.default_rng(2014)
    resampling = Resampling(resamples=500, seed=3)
    hits = 0
    for _ in range(200):
        e = hierarchical_mean(simulated(rng, 40, 0.05, 2, 0.0005), resampling)
        hits += e.low <= 0.3 <= e.high
    low, high = stats.binom.ppf([0.0005, 0.9995], 200, 0.95)
    assert low - 2 <= hits <= high


def test_orderings_count_as_a_level():
    # Two orderings per target whose means differ by ±0.05 around each target: with targets alone
    # (one ordering) the interval would miss that spread; the interval must widen with it.
    rng = np.random.default_rng(5)
    base = simulated(rng, 15, 0.02, 10, 0.001)
    spread = {t: [a[0] - 0.05, a[0] + 0.05] for t, a in base.items()}
    one = hierarchical_mean(base, R)
    two = hierarchical_mean(spread, R)
    assert two.estimate == pytest.approx(one.estimate)
    assert (two.high - two.low) > 1.5 * (one.high - one.low)


def test_agrees_with_a_mixed_model():
    # Paired data: each target has an offset shared by both methods (sd 0.05) and a difference
    # of its own (0.02 + sd 0.01); executions with sd 0.002. A linear mixed model (statsmodels
    # MixedLM) with a random intercept per target and a random slope of the method (the difference
    # varies by target) estimates the mean difference and its standard error.
    import pandas as pd
    import statsmodels.formula.api as smf

    rng = np.random.default_rng(8)
    T, n = 30, 10
    offset = 0.05 * rng.standard_normal(T)
    difference = 0.02 + 0.01 * rng.standard_normal(T)
    method, comparator, rows = {}, {}, []
    for t in range(T):
        m = 0.3 + offset[t] + difference[t] + 0.002 * rng.standard_normal(n)
        c = 0.3 + offset[t] + 0.002 * rng.standard_normal(n)
        method[f"T{t:02d}"], comparator[f"T{t:02d}"] = [m], [c]
        rows += [(f"T{t:02d}", 1.0, v) for v in m] + [(f"T{t:02d}", 0.0, v) for v in c]
    frame = pd.DataFrame(rows, columns=["target", "method", "y"])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # convergence chatter of the variance components
        fit = smf.mixedlm("y ~ method", frame, groups=frame["target"], re_formula="~method").fit(reml=True)
    e = paired_difference(method, comparator, R)
    # balanced data: the mixed model's fixed effect is the mean of the per-target differences
    assert e.estimate == pytest.approx(fit.params["method"], abs=1e-6)
    # its standard error against the bootstrap's half-width / 1.96: the bootstrap's plug-in
    # variance is (T - 1)/T of the model's (-1.7 % in sd at T = 30), its quantiles carry ~3 %
    # Monte Carlo error, and the model's variance estimate its own: 15 %.
    assert (e.high - e.low) / 2 / 1.96 == pytest.approx(fit.bse["method"], rel=0.15)
    assert e.p < 0.01


# -- hand-computed values ----------------------------------------------------------------------------


def test_per_target_weighs_orderings_equally_and_sorts_targets():
    # b: orderings with means 2 and 5 -> 3.5 (pooling the executions would give 2.75); a: 0
    values = {"b": [np.array([1.0, 2.0, 3.0]), np.array([5.0])], "a": [np.array([-1.0, 1.0])]}
    e = hierarchical_mean(values, R)
    np.testing.assert_array_equal(e.per_target, [0.0, 3.5])
    assert e.estimate == 1.75
    assert e.positive == 1  # 0 is not > 0
    assert math.isnan(e.p)
    assert math.isnan(e.fixed_low) and math.isnan(e.fixed_high)  # one execution: no spread to estimate


def test_paired_per_target_and_positive_by_hand():
    method = {"b": [np.array([1.0, 2.0, 3.0]), np.array([5.0])], "a": [np.array([-1.0, 1.0])]}
    comparator = {"a": [np.array([0.5])], "b": [np.array([1.0]), np.array([2.0])]}
    e = paired_difference(method, comparator, R)
    np.testing.assert_array_equal(e.per_target, [-0.5, 2.0])
    assert e.estimate == 0.75
    assert e.positive == 1


def test_fixed_interval_equals_the_stratified_t_interval():
    # one ordering per target, equal counts: the (target, ordering) strata are the targets, so the
    # fixed-effect interval is significance.mean_band's (Welch-Satterthwaite) interval
    data = simulated(np.random.default_rng(3), 6, 0.05, 9, 0.02)
    e = hierarchical_mean(data, R)
    mean, lo, hi = mean_band([Summary.of(data[t][0]) for t in sorted(data)], 0.95)
    assert e.estimate == pytest.approx(float(mean), rel=1e-12)
    assert (e.fixed_low, e.fixed_high) == pytest.approx((float(lo), float(hi)), rel=1e-12)


def test_fixed_interval_of_one_target_is_welch():
    rng = np.random.default_rng(4)
    x, y = rng.normal(0.3, 0.05, 12), rng.normal(0.25, 0.1, 7)
    e = paired_difference({"T": [x]}, {"T": [y]}, R)
    ci = stats.ttest_ind(x, y, equal_var=False).confidence_interval(0.95)
    assert (e.fixed_low, e.fixed_high) == pytest.approx((ci.low, ci.high), rel=1e-12)


@pytest.mark.parametrize("design", ["nested", "crossed"])
def test_a_contrast_of_two_parts_is_the_paired_difference_bit_for_bit(design):
    rng = np.random.default_rng(8)
    a = {f"T{i}": [rng.normal(0.1 * i, 1, 5) for _ in range(4)] for i in range(5)}
    b = {f"T{i}": [rng.normal(0.1 * i + 0.3, 1, 5) for _ in range(4)] for i in range(5)}
    resampling = Resampling(500, 0.95, 3, design)
    d, c = paired_difference(a, b, resampling, paired_orderings=True), contrast([a, b], [1, -1], resampling)
    assert (c.estimate, c.low, c.high, c.p, c.fixed_low, c.fixed_high) == \
        (d.estimate, d.low, d.high, d.p, d.fixed_low, d.fixed_high)
    assert c.rule.startswith("contrast of 2 parts (weights +1, -1)")


def test_a_contrast_by_hand():
    # per target and ordering the contrast of the cell means: T1 (0.5·(2 + 4) - 0.5·(1 + 1)) = 2 in both
    # orderings; T2 (0.5·(3 + 3) - 0.5·(2 + 0)) = 2 and (0.5·(5 + 5) - 0.5·(1 + 1)) = 4, so 3: the mean 2.5
    parts = [{"T1": [np.array([1.0]), np.array([1.0])], "T2": [np.array([2.0]), np.array([1.0])]},
             {"T1": [np.array([1.0]), np.array([1.0])], "T2": [np.array([0.0]), np.array([1.0])]},
             {"T1": [np.array([2.0]), np.array([2.0])], "T2": [np.array([3.0]), np.array([5.0])]},
             {"T1": [np.array([4.0]), np.array([4.0])], "T2": [np.array([3.0]), np.array([5.0])]}]
    e = contrast(parts, [-0.5, -0.5, 0.5, 0.5], R)
    np.testing.assert_array_equal(e.per_target, [2.0, 3.0])
    assert e.estimate == 2.5 and e.positive == 2


def test_the_fixed_interval_of_a_contrast_weighs_each_variance_by_its_weight_squared():
    # one target, one ordering: 0.5·x + 0.5·y - z, each part's variance of the mean times its weight²
    rng = np.random.default_rng(5)
    x, y, z = rng.normal(0.3, 0.05, 12), rng.normal(0.35, 0.1, 9), rng.normal(0.2, 0.02, 7)
    e = contrast([{"T": [x]}, {"T": [y]}, {"T": [z]}], [0.5, 0.5, -1.0], R)
    v = [w * w * a.var(ddof=1) / a.size for w, a in zip([0.5, 0.5, -1.0], [x, y, z])]
    df = sum(v) ** 2 / sum(u * u / (a.size - 1) for u, a in zip(v, [x, y, z]))
    half = stats.t.ppf(0.975, df) * math.sqrt(sum(v))
    mean = 0.5 * x.mean() + 0.5 * y.mean() - z.mean()
    assert (e.fixed_low, e.fixed_high) == pytest.approx((mean - half, mean + half), rel=1e-12)


def test_a_contrast_refuses_what_it_cannot_weigh():
    with pytest.raises(ParameterError, match="two or more parts and one weight each"):
        contrast([GOOD], [1.0], R)
    with pytest.raises(ParameterError, match="not all 0"):
        contrast([GOOD, GOOD], [0.0, 0.0], R)
    with pytest.raises(ParameterError, match="as many orderings in every part"):
        contrast([GOOD, {"a": [np.array([0.1]), np.array([0.2])], "b": [np.array([0.3])]}], [1, -1], R)


def test_bootstrap_p_by_hand():
    # B = 4: one draw <= 0, three >= 0: 2 · (1 + 1)/5
    assert bootstrap_p(np.array([-1.0, 1.0, 2.0, 3.0])) == pytest.approx(0.8)
    assert bootstrap_p(np.array([1.0, 2.0, 3.0, 4.0])) == pytest.approx(0.4)  # the floor 2/(B + 1)
    assert bootstrap_p(np.zeros(9)) == 1.0  # every draw on both sides
    assert bootstrap_p(np.array([-3.0, -2.0, -1.0, 1.0, 2.0])) == 1.0  # capped


def test_identical_methods_have_p_one_and_a_zero_interval():
    values = {"a": [np.array([0.2, 0.2])], "b": [np.array([0.4, 0.4])]}
    e = paired_difference(values, values, R)
    assert (e.estimate, e.low, e.high, e.p) == (0.0, 0.0, 0.0, 1.0)
    assert (e.fixed_low, e.fixed_high) == (0.0, 0.0)


def test_a_clear_difference_has_the_smallest_p():
    rng = np.random.default_rng(6)
    base = simulated(rng, 15, 0.05, 10, 0.001)
    shifted = {t: [a[0] + 0.05] for t, a in base.items()}
    e = paired_difference(shifted, base, R)
    assert e.p == pytest.approx(2 / (R.resamples + 1))
    assert e.positive == 15
    assert e.low > 0


# -- pairing -----------------------------------------------------------------------------------------


def test_pairing_by_target_removes_the_between_target_variance():
    # both methods share each target's offset (sd 0.05); the method is 0.01 better everywhere
    rng = np.random.default_rng(9)
    comparator = simulated(rng, 15, 0.05, 20, 0.002)
    method = {t: [a[0] + 0.01 + 0.002 * rng.standard_normal(20)] for t, a in comparator.items()}
    paired = paired_difference(method, comparator, R)
    a, b = hierarchical_mean(method, R), hierarchical_mean(comparator, R)
    unpaired = math.hypot(a.high - a.low, b.high - b.low)  # width of independent resampling
    assert paired.high - paired.low < 0.1 * unpaired
    assert paired.low > 0 and paired.estimate == pytest.approx(0.01, abs=0.002)


def test_paired_orderings_remove_the_between_ordering_variance():
    # four libraries (orderings) per target, each with an offset (sd 0.03) that two methods built
    # from the same orderings share; the method is 0.005 better in each
    rng = np.random.default_rng(10)
    offsets = 0.03 * rng.standard_normal((12, 4))
    centre = 0.3 + 0.001 * rng.standard_normal(12)
    comparator = {f"T{t}": [centre[t] + offsets[t, o] + 0.001 * rng.standard_normal(10) for o in range(4)]
                  for t in range(12)}
    method = {t: [a + 0.005 + 0.001 * rng.standard_normal(10) for a in orderings] for t, orderings in comparator.items()}
    apart = paired_difference(method, comparator, R)
    together = paired_difference(method, comparator, R, paired_orderings=True)
    assert together.estimate == apart.estimate
    assert together.high - together.low < 0.2 * (apart.high - apart.low)
    assert together.low > 0 and apart.low < 0
    assert "orderings paired by index" in together.rule and "orderings drawn apart" in apart.rule


def test_rule_says_what_was_resampled():
    data = simulated(np.random.default_rng(1), 15, 0.05, 25, 0.01, orderings=4)
    e = hierarchical_mean(data, R)
    assert e.rule == ("hierarchical bootstrap over 15 targets, 4 orderings per target and 25 executions per "
                      "ordering (2,000 resamples, seed 2014): 95 % percentile interval")
    flat = hierarchical_mean(simulated(np.random.default_rng(1), 10, 0.05, 100, 0.01), R)
    assert flat.rule.startswith("hierarchical bootstrap over 10 targets and 100 executions per target (")
    d = paired_difference(data, {t: [np.concatenate(a)] for t, a in data.items()}, Resampling(level=0.9))
    assert "method: 4 orderings per target and 25 executions per ordering; comparator: 100 executions per target" in d.rule
    assert "90 % percentile interval and two-sided bootstrap p-value" in d.rule


def test_same_seed_same_numbers_other_seed_other_numbers():
    data = simulated(np.random.default_rng(2), 15, 0.05, 25, 0.01, orderings=4)
    other = simulated(np.random.default_rng(3), 15, 0.05, 25, 0.01)
    first, again = paired_difference(data, other, R), paired_difference(data, other, R)
    assert (first.low, first.high, first.p) == (again.low, again.high, again.p)
    moved = paired_difference(data, other, Resampling(seed=2015))
    assert (moved.low, moved.high) != (first.low, first.high)
    assert moved.estimate == first.estimate


def test_many_executions_are_resampled_in_chunks(monkeypatch):
    # the memory bound splits the resamples into chunks; a smaller bound gives other draws (the
    # generator's stream is cut elsewhere) but the same interval to Monte Carlo precision
    data = simulated(np.random.default_rng(7), 15, 0.05, 25, 0.01, orderings=4)
    whole = hierarchical_mean(data, R)
    monkeypatch.setattr(inference, "DRAW_BUDGET", 15 * 4 * 25 * 7)  # 7 resamples a chunk
    chunked = hierarchical_mean(data, R)
    assert chunked.low == pytest.approx(whole.low, abs=0.15 * (whole.high - whole.low))
    assert chunked.high == pytest.approx(whole.high, abs=0.15 * (whole.high - whole.low))


# -- TOST --------------------------------------------------------------------------------------------


def test_tost_by_hand():
    # per-target differences d = .01 .02 .00 .03 -.01: mean 0.01, squared deviations sum to 0.001,
    # s² = 0.00025, standard error s/sqrt(5) = 0.01/sqrt(2). Margin 0.03:
    #   t_low  = (0.01 + 0.03)/(0.01/sqrt 2) =  4 sqrt 2, p_low  = P(t_4 >  4 sqrt 2)
    #   t_high = (0.01 - 0.03)/(0.01/sqrt 2) = -2 sqrt 2, p_high = P(t_4 < -2 sqrt 2)
    # With 4 degrees of freedom, P(t_4 > x) = 1/2 - (3/8)·u·(1 - u²/12), u = x/sqrt(1 + x²/4);
    # at x = 2 sqrt 2, u² = 8/3: p_high = 1/2 - (7/24)·sqrt(8/3) = 0.023710; p_low is far smaller.
    # The 90 % interval: 0.01 ± t_{0.95, 4} · 0.01/sqrt 2 = 0.01 ± 2.131847 · 0.0070711.
    d = [0.01, 0.02, 0.00, 0.03, -0.01]
    base = [0.30, 0.25, 0.40, 0.35, 0.20]
    comparator = {f"T{i}": [np.array([c - 0.1, c + 0.1]), np.array([c])] for i, c in enumerate(base)}
    method = {f"T{i}": [np.array([c + x])] for i, (c, x) in enumerate(zip(base, d))}
    result = tost(method, comparator, margin=0.03)
    assert result.p == pytest.approx(0.5 - 7 / 24 * math.sqrt(8 / 3), rel=1e-9)
    half = 2.131847 * 0.01 / math.sqrt(2)
    assert (result.low, result.high) == pytest.approx((0.01 - half, 0.01 + half), abs=1e-7)
    assert result.equivalent and result.margin == 0.03
    assert result.rule.startswith("TOST (two one-sided paired t-tests, statsmodels ttost_paired) on the 5 per-target")
    assert "90 % t interval lies inside (-0.03, 0.03)" in result.rule
    # a margin of 0.02: t_high = -sqrt 2, p = P(t_4 > sqrt 2) = 1/2 - (3/8)·u·(1 - u²/12), u² = 2/1.5
    narrow = tost(method, comparator, margin=0.02)
    u = math.sqrt(2) / math.sqrt(1.5)
    assert narrow.p == pytest.approx(0.5 - 3 / 8 * u * (1 - u * u / 12), rel=1e-9)
    assert not narrow.equivalent


def test_tost_without_spread():
    same = {"a": [np.array([0.1])], "b": [np.array([0.2])]}
    near = {"a": [np.array([0.105])], "b": [np.array([0.205])]}
    assert tost(near, same, margin=0.01).equivalent
    assert not tost(near, same, margin=0.004).equivalent


# -- multiple comparisons, windows -------------------------------------------------------------------


def test_bh_adjust_by_hand_and_against_scipy():
    # sorted .01 .03 .04 .5, m = 4: .04, min(.06, .0533), .0533, .5
    np.testing.assert_allclose(bh_adjust([0.01, 0.04, 0.03, 0.5]), [0.04, 0.16 / 3, 0.16 / 3, 0.5])
    p = np.random.default_rng(0).uniform(size=23) ** 2
    np.testing.assert_allclose(bh_adjust(list(p)), benjamini_hochberg(p), rtol=1e-12)
    assert bh_adjust([]).size == 0


def test_holm_adjust_leaves_the_collectors_freeze_as_it_found_it():
    # statsmodels' Holm branch runs gc.collect(); holm_adjust freezes the heap around it and
    # thaws it after, but never thaws what the program froze itself
    import gc

    from absprob.experiments.stats.inference import holm_adjust

    assert gc.get_freeze_count() == 0
    np.testing.assert_allclose(holm_adjust([0.01, 0.04, 0.03]), [0.03, 0.06, 0.06])
    assert gc.get_freeze_count() == 0
    gc.freeze()
    try:
        frozen = gc.get_freeze_count()
        np.testing.assert_allclose(holm_adjust([0.5, 0.9]), [1.0, 1.0])
        assert gc.get_freeze_count() > frozen - 100  # still frozen (a few may have been freed since)
    finally:
        gc.unfreeze()


@pytest.mark.parametrize("bad", [[0.1, float("nan")], [0.2, 1.5], [-0.1]])
def test_bh_adjust_refuses_what_is_no_p_value(bad):
    with pytest.raises(ParameterError, match="bh_adjust: p-value"):
        bh_adjust(bad)


def test_window_means_by_hand():
    curves = np.array([[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], [0.0, 0.0, 0.0, 6.0, 6.0, 6.0]])
    out = window_means(curves, [(1, 1), (2, 4), (1, 6), (6, 6)])
    np.testing.assert_array_equal(out, [[1.0, 3.0, 3.5, 6.0], [0.0, 2.0, 3.0, 6.0]])
    assert window_means(curves, []).shape == (2, 0)


@pytest.mark.parametrize("window, message", [((0, 2), "window 1 first episode = 0"),
                                             ((3, 2), "window 1 last episode = 2"),
                                             ((1, 7), "window 1 last episode = 7"),
                                             ((1,), "is not \\(first, last\\)")])
def test_window_means_refuses_windows_off_the_curve(window, message):
    with pytest.raises(ParameterError, match=message):
        window_means(np.zeros((3, 6)), [window])


# -- bad input ---------------------------------------------------------------------------------------


GOOD = {"a": [np.array([0.1, 0.2])], "b": [np.array([0.3, 0.4])]}


@pytest.mark.parametrize("values, message", [
    ({}, "no targets"),
    ({"a": []}, "target 'a' has no orderings"),
    ({"a": [np.array([0.1]), np.array([])]}, "target 'a', ordering 2 has no executions"),
    ({"a": [np.array([0.1, np.nan])]}, "target 'a', ordering 1, execution 2: value nan is not a finite number"),
    ({"a": [np.zeros((2, 2))]}, "1-D array"),
    ({"a": np.array([0.1, 0.2])}, "not a sequence of orderings"),
])
def test_bad_nested_values_are_refused(values, message):
    with pytest.raises(ParameterError, match=message) as caught:
        hierarchical_mean(values, R)
    assert isinstance(caught.value, AbsprobError)


def test_mismatched_targets_are_named():
    other = {"a": [np.array([0.1, 0.2])], "c": [np.array([0.3, 0.4])]}
    with pytest.raises(ParameterError, match="the method has 'b' that the comparator lacks; the comparator has 'c'"):
        paired_difference(GOOD, other, R)
    with pytest.raises(ParameterError, match="tost: the targets differ"):
        tost(GOOD, other, margin=0.1)


def test_paired_orderings_need_as_many_orderings():
    two = {"a": [np.array([0.1]), np.array([0.2])], "b": [np.array([0.3])]}
    with pytest.raises(ParameterError, match="target 'a' has 1 for the method, 2 for the comparator"):
        paired_difference(GOOD, two, R, paired_orderings=True)


@pytest.mark.parametrize("margin", [0.0, -0.01, float("nan")])
def test_tost_refuses_a_margin_that_is_not_positive(margin):
    with pytest.raises(ParameterError, match="margin"):
        tost(GOOD, GOOD, margin=margin)


def test_tost_needs_two_targets():
    with pytest.raises(ParameterError, match="at least 2 targets"):
        tost({"a": [np.array([0.1])]}, {"a": [np.array([0.2])]}, margin=0.1)


@pytest.mark.parametrize("changes, message", [
    ({"resamples": 99}, "evaluation.resamples = 99 is out of range"),
    ({"resamples": 2000.0}, "evaluation.resamples = 2000.0 must be an integer"),
    ({"level": 0.0}, "evaluation.level = 0.0 is out of range"),
    ({"level": 1.0}, "evaluation.level = 1.0 is out of range"),
    ({"level": 95}, "evaluation.level = 95 is out of range"),
    ({"seed": -1}, "evaluation.seed = -1 is out of range"),
])
def test_bad_resampling_is_refused(changes, message):
    with pytest.raises(ParameterError, match=message):
        Resampling(**changes)


# -- rliable -----------------------------------------------------------------------------------------


def _scores(seed: int, runs: int = 12, tasks: int = 5) -> np.ndarray:
    return np.random.default_rng(seed).beta(2, 5, size=(runs, tasks))


def _rliable_direct(seed: int, call):
    """rliable called as its documentation does it: np.random seeded before the call."""
    saved = np.random.get_state()
    np.random.set_state(np.random.RandomState(np.random.MT19937(seed)).get_state())
    try:
        return call()
    finally:
        np.random.set_state(saved)


def test_iqm_intervals_are_rliables():
    from rliable import library, metrics

    resampling = Resampling(resamples=300, seed=5)
    scores = {"generalized": _scores(1), "L0": _scores(2)}
    ours = iqm_intervals(scores, resampling)
    for name, x in scores.items():
        point, interval = _rliable_direct(5, lambda: library.get_interval_estimates(
            {name: x}, lambda s: np.array([metrics.aggregate_iqm(s)]), reps=300))
        assert ours[name] == (point[name][0], interval[name][0, 0], interval[name][1, 0])
        assert ours[name][0] == pytest.approx(stats.trim_mean(x, 0.25, axis=None))
    # each method's interval is the same whichever others are given
    assert iqm_intervals({"L0": scores["L0"]}, resampling)["L0"] == ours["L0"]


@pytest.mark.parametrize("shape", [(1, 1), (3, 1), (7, 5), (10, 4), (13, 15)])
def test_iqm_is_rliables_aggregate_bit_for_bit(shape):
    from rliable import metrics

    rng = np.random.default_rng(sum(shape))
    for x in (rng.normal(size=shape), np.round(rng.uniform(size=shape), 1)):  # rounded: ties at the cuts
        assert iqm(x) == metrics.aggregate_iqm(x)


def test_performance_profiles_are_rliables():
    from rliable import library

    resampling = Resampling(resamples=200, seed=9)
    tau = np.linspace(0.0, 1.0, 11)
    x = _scores(3)
    profile, low, high = performance_profiles({"m": x}, tau, resampling)["m"]
    ref, band = _rliable_direct(9, lambda: library.create_performance_profile({"m": x}, tau, reps=200))
    np.testing.assert_array_equal(profile, ref["m"])
    np.testing.assert_array_equal(low, band["m"][0])
    np.testing.assert_array_equal(high, band["m"][1])
    # the profile is the share of runs over all tasks above each threshold
    np.testing.assert_array_equal(profile, [(x > t).mean() for t in tau])


def test_improvement_equals_rliables_metric():
    from rliable import metrics

    rng = np.random.default_rng(4)
    x = np.round(rng.uniform(size=(9, 6)), 1)  # rounded: many ties
    y = np.round(rng.uniform(size=(7, 6)), 1)
    assert improvement(x, y) == pytest.approx(metrics.probability_of_improvement(x, y), rel=1e-15)
    same = rng.uniform(size=(5, 3))
    assert improvement(same, same) == 0.5 == metrics.probability_of_improvement(same, same)
    assert improvement(x + 2, y) == 1.0


def test_probability_of_improvement_is_rliables():
    from rliable import library, metrics

    resampling = Resampling(resamples=100, seed=2)
    x, y = _scores(5, runs=6, tasks=3) + 0.05, _scores(6, runs=5, tasks=3)
    ours = probability_of_improvement(x, y, resampling)
    point, interval = _rliable_direct(2, lambda: library.get_interval_estimates(
        {"x": [x, y]}, lambda a, b: np.array([metrics.probability_of_improvement(a, b)]), reps=100))
    assert ours == pytest.approx((point["x"][0], interval["x"][0, 0], interval["x"][1, 0]), rel=1e-12)


def test_rliable_wrappers_leave_the_global_random_state_alone():
    np.random.seed(123)
    expected = np.random.random(3)
    np.random.seed(123)
    iqm_intervals({"m": _scores(1)}, Resampling(resamples=100))
    np.testing.assert_array_equal(np.random.random(3), expected)


@pytest.mark.parametrize("scores, message", [
    ({}, "no methods"),
    ({"m": np.zeros(5)}, "runs x tasks matrix"),
    ({"m": np.zeros((0, 3))}, "runs x tasks matrix"),
    ({"m": np.array([[0.1, np.inf]])}, "run 1, task 2 = inf is not finite"),
    ({"m": np.zeros((3, 2)), "n": np.zeros((3, 4))}, "different numbers of tasks"),
])
def test_rliable_wrappers_refuse_bad_scores(scores, message):
    with pytest.raises(ParameterError, match=message):
        iqm_intervals(scores, R)


def test_probability_of_improvement_needs_the_same_tasks():
    with pytest.raises(ParameterError, match="x has 3 tasks, y has 2"):
        probability_of_improvement(np.zeros((4, 3)), np.zeros((4, 2)), R)
