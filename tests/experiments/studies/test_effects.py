"""The studies' effect sizes: a variant's change of each pair paired by target and ordering,
the crossed interval, Holm over the claim's family, and "moves nothing" only inside the margin."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from absprob.experiments.stats.inference import Estimate, crossed_moments, holm_adjust
from absprob.experiments.studies import effects
from absprob.experiments.studies.effects import LOWERS, NOTHING, RAISES, UNCLEAR, Thresholds


def estimate(value, se, df=10.0, p=math.nan):
    return Estimate(value, value - 2 * se, value + 2 * se, p, np.array([value]), int(value > 0), math.nan, math.nan,
                    "", se=se, df=df)


def test_holm_is_the_step_down_adjustment():
    # sorted 0.01, 0.03, 0.04: 3 x 0.01, then max(0.03, 2 x 0.03), then max(0.06, 1 x 0.04)
    assert list(holm_adjust([0.01, 0.04, 0.03])) == pytest.approx([0.03, 0.06, 0.06])
    assert list(holm_adjust([0.5, 0.9])) == pytest.approx([1.0, 1.0])  # capped at 1


def test_equivalence_p_is_the_larger_one_sided_t_test():
    e = estimate(0.001, 0.002)
    assert effects.equivalence_p(e, 0.01) == pytest.approx(stats.t.sf((0.01 - 0.001) / 0.002, 10.0))
    assert effects.equivalence_p(estimate(-0.001, 0.002), 0.01) == pytest.approx(stats.t.sf(4.5, 10.0))
    assert effects.equivalence_p(estimate(0.0, 0.0), 0.01) == 0.0  # no spread, inside the margin
    assert effects.equivalence_p(estimate(0.02, 0.0), 0.01) == 1.0  # no spread, outside


def test_outcomes_follow_the_holm_adjusted_tests():
    limits = Thresholds(margin=0.01, alpha=0.05)
    items = [("big up", "A − B", estimate(0.05, 0.005)),     # t = 10: raises
             ("big down", "A − B", estimate(-0.05, 0.005)),  # lowers
             ("tiny", "A − B", estimate(0.0005, 0.001)),     # well inside ±0.01: moves nothing
             ("noisy", "A − B", estimate(0.0, 0.05))]        # neither
    out = {c.what: c for c in effects.judge(items, limits)}
    assert [out[k].outcome for k in ("big up", "big down", "tiny", "noisy")] == [RAISES, LOWERS, NOTHING, UNCLEAR]
    raw = [2 * stats.t.sf(abs(e.estimate) / e.se, e.df) for _, _, e in items]
    assert [out[w].p_change for w, _, _ in items] == pytest.approx(list(holm_adjust(raw)))
    # alone, a change at raw p 0.03 is significant; in a family of four with three null ones it is not
    marginal = estimate(0.0, 0.001)
    t = stats.t.isf(0.015, 10.0)
    near = [("m", "A − B", estimate(t * 0.01, 0.01))] + [(f"n{i}", "A − B", marginal) for i in range(3)]
    assert effects.judge(near[:1], Thresholds(0.001, 0.05))[0].outcome == RAISES
    assert effects.judge(near, Thresholds(0.001, 0.05))[0].outcome == UNCLEAR


def run(name, pairs):
    return {"name": name, "deciding": {"C": {"pairs": [
        {"method": m, "comparator": c, "per_target": values} for (m, c), values in pairs.items()]}}}


def test_a_variant_change_is_paired_by_target_and_ordering():
    rng = np.random.default_rng(5)
    T, K = 12, 6
    base = rng.normal(0.0, 0.1, size=(T, K))  # a large spread between targets and orderings
    shift = 0.004 + rng.normal(0.0, 0.0005, size=(T, K))  # the variant moves every cell by about 0.004
    table = {f"T{t:02d}": list(base[t]) for t in range(T)}
    moved = {f"T{t:02d}": list(base[t] + shift[t]) for t in range(T)}
    baseline = run("baseline", {("A", "B"): table, ("A", "D"): table})
    variant = run("v", {("A", "B"): moved, ("A", "D"): table})
    changes = effects.variant_changes(baseline, [variant], "C", Thresholds(0.01, 0.05))
    ab, ad = changes
    assert (ab.what, ab.pair, ad.pair) == ("v", "A − B", "A − D")
    assert ab.estimate.estimate == pytest.approx(shift.mean(), abs=1e-12)
    # paired: the interval's width is that of the shift's spread, not of the values' (0.1)
    assert ab.estimate.high - ab.estimate.low < 0.002 and ab.outcome == RAISES and ab.within
    # the crossed standard error is that of the difference table: with no target or ordering
    # effect in the shift, between the moments' σ²/(TK) and the three times it that resampling
    # both targets and orderings counts (the pigeonhole bootstrap is conservative, Owen 2007)
    var, _ = crossed_moments(shift)
    assert math.sqrt(var) < ab.estimate.se < math.sqrt(3 * var)
    # an unchanged pair: every difference 0, moves nothing
    assert ad.estimate.estimate == 0.0 and ad.outcome == NOTHING


def test_the_margin_is_the_readings():
    evaluation = SimpleNamespace(margin=0.01, success_margin=0.02, alpha=0.05)
    assert effects.thresholds("Fig. 10: x (c_10)", evaluation) == Thresholds(0.01, 0.05)
    assert effects.thresholds("Fig. 10: x (c_10) [success rate]", evaluation) == Thresholds(0.02, 0.05)


def test_the_table_shows_every_pair_of_every_row():
    limits = Thresholds(0.01, 0.05)
    changes = effects.judge([("v1", "A − B", estimate(0.05, 0.005)), ("v1", "A − D", estimate(0.0, 0.05)),
                             ("v2", "A − B", estimate(0.0005, 0.001))], limits)
    lines = effects.table(changes, "variant")
    assert lines[0] == "| variant | A − B | A − D |"
    assert lines[2] == "| v1 | ↑ +0.0500 [+0.0400, +0.0600] | ? +0.0000 [-0.1000, +0.1000] |"
    assert lines[3] == "| v2 | = +0.0005 [-0.0015, +0.0025] | — |"
    assert effects.summary(changes) == ("Moving a pair (Holm p < alpha; ↑ raised, ↓ lowered): `v1` (1 ↑). "
                                        "Moving nothing on every pair (TOST inside the margin, Holm): 1 of 2.")
