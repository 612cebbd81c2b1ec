"""Orderings crossed with targets: the crossed random-effects variance worked out by hand,
checked against statsmodels' mixed model and against the crossed bootstrap, and the coverage
of its 95 % interval on data simulated with target, ordering and interaction variance (where
the nested scheme, which draws orderings anew within each target, falls short)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from absprob.errors import ParameterError
from absprob.experiments.stats.inference import (
    CROSSED, NESTED, Resampling, crossed_mixed_model, crossed_moments, hierarchical_mean, paired_difference, tost,
)

# variance components of generalized - L0 on Fig. 10 (docs/baselines/data.json: SD 0.0131 between
# targets, 0.0127 between orderings), an interaction and an execution noise of that order
TARGET_SD, ORDERING_SD, INTERACTION_SD, EXECUTION_SD = 0.013, 0.0127, 0.005, 0.03


def crossed_data(rng: np.random.Generator, targets: int, orderings: int, executions: int,
                 mean: float = 0.0, effects: np.ndarray | None = None) -> dict[str, list[np.ndarray]]:
    """A crossed layout: one effect per target, one per ordering shared by every target, one
    per (target, ordering) (``effects`` [T, K] given: those), executions drawn around them."""
    if effects is None:
        effects = (TARGET_SD * rng.standard_normal(targets)[:, None] + ORDERING_SD * rng.standard_normal(orderings)
                   + INTERACTION_SD * rng.standard_normal((targets, orderings)))
    return {f"T{t:02d}": [mean + effects[t, o] + EXECUTION_SD * rng.standard_normal(executions)
                          for o in range(orderings)] for t in range(targets)}


def cells_of(data) -> np.ndarray:
    return np.array([[x.mean() for x in data[t]] for t in sorted(data)])


def test_the_crossed_variance_of_a_two_by_two_table_by_hand():
    # [[1, 2], [3, 5]]: grand mean 2.75; target means 1.5, 4; ordering means 2, 3.5;
    # MS_T = 2 (1.25² + 1.25²) = 6.25, MS_O = 2 (0.75² + 0.75²) = 2.25, residuals ±0.25: MS_res = 0.25;
    # Var = (6.25 + 2.25 - 0.25) / 4 = 2.0625; df = 8.25² / (6.25² + 2.25² + 0.25²) = 68.0625 / 44.1875
    variance, df = crossed_moments(np.array([[1.0, 2.0], [3.0, 5.0]]))
    assert variance == pytest.approx(2.0625, abs=1e-12) and df == pytest.approx(68.0625 / 44.1875, abs=1e-12)


def test_one_ordering_or_one_target_is_the_one_way_variance_of_the_mean():
    column = np.array([[1.0], [2.0], [4.0]])  # sample variance 7/3, over 3
    assert crossed_moments(column) == pytest.approx((7 / 9, 2.0))
    assert crossed_moments(column.T) == pytest.approx((7 / 9, 2.0))
    variance, df = crossed_moments(np.array([[0.5]]), executions=10)
    assert math.isnan(variance) and df == 9.0


def test_main_effects_below_zero_fall_back_to_the_residual():
    # a table whose rows and columns have equal means: MS_T = MS_O = 0
    variance, df = crossed_moments(np.array([[1.0, -1.0], [-1.0, 1.0]]))
    assert variance == pytest.approx(4.0 / 4) and df == 1.0


def test_the_mixed_model_agrees_with_the_moments():
    # balanced, every component estimated above zero: REML gives the ANOVA estimates, so the
    # intercept's standard error is sqrt((MS_T + MS_O - MS_res) / (T K))
    cells = cells_of(crossed_data(np.random.default_rng(4), 15, 20, 10))
    variance, _ = crossed_moments(cells)
    intercept, se = crossed_mixed_model(cells)
    assert intercept == pytest.approx(cells.mean(), abs=1e-9)
    assert se == pytest.approx(math.sqrt(variance), rel=0.02)


@pytest.mark.parametrize("orderings", [4, 20])
def test_the_crossed_bootstrap_standard_error_matches_the_mixed_model(orderings):
    # the bootstrap counts the ordering component (K - 1) / K times and the residual more than
    # once: within 25 % of the model's standard error at these components
    data = crossed_data(np.random.default_rng(orderings), 15, orderings, 10)
    e = hierarchical_mean(data, Resampling(resamples=2000, seed=1, design=CROSSED))
    _, se = crossed_mixed_model(cells_of(data))
    assert 0.8 < e.se / se < 1.25
    assert e.low == pytest.approx(e.estimate - (e.estimate - e.low)) and e.low < e.estimate < e.high
    assert "crossed bootstrap" in e.rule and f"t({e.df:.1f})" in e.rule


def test_a_paired_difference_draws_one_ordering_draw_for_both_sides():
    # two methods sharing the orderings' effects exactly: the crossed difference cancels them,
    # so its interval is far narrower than either mean's
    rng = np.random.default_rng(8)
    effects = 0.05 * rng.standard_normal((15, 4))  # large, and the same for both methods
    a = crossed_data(rng, 15, 4, 10, 0.01, effects)
    b = crossed_data(rng, 15, 4, 10, 0.0, effects)  # its own executions
    d = paired_difference(a, b, Resampling(resamples=1000, seed=2, design=CROSSED), paired_orderings=True)
    m = hierarchical_mean(a, Resampling(resamples=1000, seed=2, design=CROSSED))
    assert d.estimate == pytest.approx(0.01, abs=0.005) and d.low > 0  # executions: sd 0.03 sqrt(2 / 600) = 0.0017
    assert (d.high - d.low) < (m.high - m.low) / 3 and d.p < 0.05


def test_a_side_without_orderings_is_the_same_for_every_ordering_drawn():
    rng = np.random.default_rng(9)
    a = crossed_data(rng, 15, 4, 10)
    none = {t: [np.full(10, 0.0)] for t in a}  # no transfer: one "ordering"
    d = paired_difference(a, none, Resampling(resamples=1000, seed=2, design=CROSSED))
    m = hierarchical_mean(a, Resampling(resamples=1000, seed=2, design=CROSSED))
    assert d.estimate == pytest.approx(m.estimate) and d.se == pytest.approx(m.se, rel=0.1)
    assert d.df == pytest.approx(m.df)


def test_a_crossed_design_needs_the_same_orderings_on_every_target():
    data = {"T1": [np.ones(3), np.ones(3)], "T2": [np.ones(3)]}
    with pytest.raises(ParameterError, match="orderings crossed with targets need the same orderings"):
        hierarchical_mean(data, Resampling(design=CROSSED))
    with pytest.raises(ParameterError, match="evaluation.design = 'both' is not one of nested, crossed"):
        Resampling(design="both")


def coverage(targets: int, orderings: int, design: str, data_sets: int = 300) -> float:
    """Share of simulated crossed data sets whose 95 % interval holds the true mean 0."""
    rng = np.random.default_rng(2014 + orderings)
    resampling = Resampling(resamples=400, seed=5, design=design)
    hits = 0
    for _ in range(data_sets):
        e = hierarchical_mean(crossed_data(rng, targets, orderings, 4), resampling)
        hits += e.low <= 0.0 <= e.high
    return hits / data_sets


@pytest.mark.parametrize("orderings", [4, 20])
def test_the_crossed_interval_covers_the_truth_and_the_nested_one_falls_short(orderings, capsys):
    crossed, nested = coverage(15, orderings, CROSSED), coverage(15, orderings, NESTED)
    with capsys.disabled():
        print(f"\n15 targets x {orderings} orderings, 95 % intervals over 300 data sets: "
              f"crossed covers {crossed:.1%}, nested {nested:.1%}")
    assert crossed >= 0.93
    assert nested < crossed - 0.05


def test_the_crossed_tost_by_hand_from_its_standard_error():
    # p is the larger one-sided t p-value of (d + m) / se and (m - d) / se at the stated df; the
    # interval d ± t(1 - alpha, df) se; equivalence when that interval lies inside ±m
    rng = np.random.default_rng(12)
    effects = 0.02 * rng.standard_normal((15, 20))
    a, b = crossed_data(rng, 15, 20, 10, 0.001, effects), crossed_data(rng, 15, 20, 10, 0.0, effects)
    resampling = Resampling(resamples=1000, seed=3, design=CROSSED)
    d = paired_difference(a, b, resampling, paired_orderings=True)
    result = tost(a, b, 0.01, 0.05, resampling=resampling)
    expected = max(stats.t.sf((d.estimate + 0.01) / d.se, d.df), stats.t.sf((0.01 - d.estimate) / d.se, d.df))
    assert result.p == pytest.approx(expected, rel=1e-12) and result.equivalent == (expected < 0.05)
    half = stats.t.ppf(0.95, d.df) * d.se
    assert (result.low, result.high) == pytest.approx((d.estimate - half, d.estimate + half), rel=1e-12)
    assert f"t with {d.df:.1f} degrees of freedom" in result.rule
    assert not tost(a, b, 0.0005, 0.05, resampling=resampling).equivalent
