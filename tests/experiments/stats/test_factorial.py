"""Factorial effects on a synthetic 2^3 design with known main effects and one known interaction:
exact recovery without noise, intervals covering the truth with noise; the weights by hand."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.experiments.stats.factorial import contrast_weights, design, design_matrix, factorial_effects
from absprob.experiments.stats.inference import Resampling

LEVELS = {"A": ("a0", "a1"), "B": ("b0", "b1"), "C": ("c0", "c1")}
# y = 1 + 2 xA + 0.5 xB - 1 xC + 0.75 xA xB (x = ±1): main effects are twice the coefficients
# (the mean at + minus the mean at −), the A × B interaction likewise 1.5, every other one 0
TRUE = {"A=a1": 4.0, "B=b1": 1.0, "C=c1": -2.0, "A=a1 × B=b1": 1.5, "A=a1 × C=c1": 0.0, "B=b1 × C=c1": 0.0}
TARGETS = [f"T{i}" for i in range(12)]


def _points(noise: float, orderings: int = 3, executions: int = 4, seed: int = 0):
    rng = np.random.default_rng(seed)
    offsets = {t: rng.normal(0, 0.3) for t in TARGETS}  # targets differ in level only
    points = []
    for p in design(LEVELS):
        a, b, c = (1.0 if p[f].endswith("1") else -1.0 for f in "ABC")
        y = 1 + 2 * a + 0.5 * b - 1 * c + 0.75 * a * b
        points.append({t: [y + offsets[t] + rng.normal(0, noise, executions) for _ in range(orderings)]
                       for t in TARGETS})
    return points


def test_design_is_every_combination_last_factor_fastest():
    assert design({"A": ("0", "1"), "B": ("x", "y", "z")}) == [
        {"A": "0", "B": "x"}, {"A": "0", "B": "y"}, {"A": "0", "B": "z"},
        {"A": "1", "B": "x"}, {"A": "1", "B": "y"}, {"A": "1", "B": "z"}]
    assert design_matrix({"A": ("0", "1"), "B": ("x", "y", "z")}).tolist() == [[0, 0], [0, 1], [0, 2], [1, 0], [1, 1], [1, 2]]


def test_weights_by_hand():
    w = {" × ".join(f"{f}={v}" for f, v in zip(fs, vs)): weights for fs, vs, weights in contrast_weights(
        {"A": ("0", "1"), "B": ("0", "1")})}
    assert set(w) == {"A=1", "B=1", "A=1 × B=1"}
    np.testing.assert_array_equal(w["A=1"], [-0.5, -0.5, 0.5, 0.5])  # points 00, 01, 10, 11
    np.testing.assert_array_equal(w["B=1"], [-0.5, 0.5, -0.5, 0.5])
    np.testing.assert_array_equal(w["A=1 × B=1"], [0.5, -0.5, -0.5, 0.5])
    three = {vs: weights for fs, vs, weights in contrast_weights({"A": ("0", "1", "2")})}
    np.testing.assert_array_equal(three[("2",)], [-1.0, 0.0, 1.0])  # level 2 against the reference
    for _, _, weights in contrast_weights(LEVELS):
        assert weights.sum() == pytest.approx(0.0)


def test_exact_recovery_without_noise():
    effects = factorial_effects(LEVELS, _points(noise=0.0), Resampling(resamples=200))
    assert [e.name for e in effects] == list(TRUE)
    for e in effects:
        assert e.estimate.estimate == pytest.approx(TRUE[e.name], abs=1e-12)
        np.testing.assert_allclose(e.estimate.per_target, TRUE[e.name], atol=1e-12)  # target offsets cancel


def test_intervals_cover_the_truth_with_noise():
    effects = factorial_effects(LEVELS, _points(noise=0.5, seed=3), Resampling(resamples=1000, seed=5))
    for e in effects:
        assert e.estimate.low <= TRUE[e.name] <= e.estimate.high, e.name
        assert e.estimate.high - e.estimate.low < 0.5  # and they are informative
    assert {e.name for e in effects if e.estimate.low > 0 or e.estimate.high < 0} == {"A=a1", "B=b1", "C=c1", "A=a1 × B=b1"}


def test_bad_designs_are_refused():
    with pytest.raises(ParameterError, match="--factorial A: needs two or more levels, got 1"):
        design({"A": ("0",)})
    with pytest.raises(ParameterError, match="--factorial A: a level is given twice"):
        design({"A": ("0", "0")})
    points = _points(0.0)
    points[2] = {t: v for t, v in points[2].items() if t != "T0"}
    with pytest.raises(ParameterError, match="design point 3 has targets"):
        factorial_effects(LEVELS, points, Resampling(resamples=100))
