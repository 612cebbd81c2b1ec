"""The claims of a source-count experiment over many targets on hand-built cells whose verdict is
known: a real rise holds, a rise only the selecting orderings show is not a rise, a decline
holds and a rise of L100 refutes it, and "generalized best for every n" with one n failing does
not hold (or is unclear where that n only ties)."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.experiments.claims.measures import Measures, ordering_halves
from absprob.experiments.claims.pooled_source_claims import (
    SELECT, TEST, Pooled, generalized_best_every_n, l100_declines, pooled_source_claims, rises_to_maximum,
)
from absprob.experiments.claims.record import GAIN, SUCCESS
from absprob.experiments.kinds import SourceCountTargetsConfig
from absprob.experiments.run.cells import Cell
from absprob.experiments.run.config import EvaluationConfig
from absprob.experiments.run.runner import Knowledge
from absprob.experiments.run.store import CellResult

K = 20
WINDOWS = ((1, 10), (11, 20))
TARGETS = tuple(f"T{i}" for i in range(1, 7))
ORDERINGS, PER_ORDERING = 8, 3
NS = (1, 2, 3, 4, 5, 6)
DELTAS = {"L25": 0.25, "L100": 1.0}
EXPERIMENT = "every"


def evaluation(**changes) -> EvaluationConfig:
    return EvaluationConfig(windows=WINDOWS, resamples=400, rise_n=(1, 4), decline_n=(3, 6), **changes)


def result(gain: np.ndarray) -> CellResult:
    """A cell whose every window (and c_K) holds ``gain``, and whose success rate holds it too."""
    curve = np.full(K, gain.mean())
    return CellResult(curve, np.full(K, gain.var() * len(gain) + 1e-6), gain, 100, gain,
                      windows=np.array(WINDOWS, dtype=np.int64), window_gain=np.stack([gain, gain], axis=1),
                      window_success=np.stack([gain, gain], axis=1))


def cells(curves: dict[str, list[float]], spike=None, seed: int = 0) -> dict:
    """method -> its value at each n of NS, over a per-target base (targets differ far more than
    the methods), with a small effect of each (target, ordering) and of each execution;
    ``spike(method, n, ordering)`` adds to a whole ordering's executions."""
    rng = np.random.default_rng(seed)
    base = {t: 0.2 + 0.04 * i for i, t in enumerate(TARGETS)}
    out = {}
    for method, values in curves.items():
        for n, value in zip(NS, values):
            for t in TARGETS:
                for o in range(ORDERINGS):
                    g = base[t] + value + rng.normal(0, 0.003) + rng.normal(0, 0.002, PER_ORDERING)
                    if spike is not None:
                        g = g + spike(method, n, o)
                    out[Cell(EXPERIMENT, method, n, o, t, 0, PER_ORDERING, K)] = result(g)
    return out


def knowledge() -> Knowledge:
    """Three sources in every ordering: at n = 1 the generalized policy is the first source's own
    (the only member of every library), so the methods reuse the same policy there only."""
    own = {s: {"policy": s} for s in ("S1", "S2", "S3")}
    generalized = {(o, n): own["S1"] if n == 1 else {"generalized": n} for o in range(ORDERINGS) for n in NS}
    entered = {(o, d): [True, True, True] for o in range(ORDERINGS) for d in DELTAS.values()}
    return Knowledge([("S1", "S2", "S3")] * ORDERINGS, own, generalized, entered)


def pooled(curves: dict[str, list[float]], spike=None, **changes) -> Pooled:
    exp = SourceCountTargetsConfig(targets=TARGETS, n_values=NS, executions=ORDERINGS * PER_ORDERING, episodes=K,
                                   methods=tuple(curves))
    return Pooled(exp, Measures(cells(curves, spike)), knowledge(), DELTAS, evaluation(**changes), {}, EXPERIMENT,
                  "Experiment every")


RISE = [0.0, 0.02, 0.04, 0.06, 0.06, 0.06]
FLAT = [0.0] * len(NS)


def test_the_orderings_split_into_a_seeded_partition():
    select, test = ordering_halves(ORDERINGS, 2014, EXPERIMENT)
    assert len(select) == len(test) == 4 and sorted(select + test) == list(range(ORDERINGS))
    assert ordering_halves(ORDERINGS, 2014, EXPERIMENT) == (select, test)
    assert ordering_halves(ORDERINGS, 2014, "other") != (select, test)
    assert [len(h) for h in ordering_halves(5, 1, EXPERIMENT)] == [2, 3]


@pytest.mark.parametrize("trend", ["difference", "slope", "peak"])
def test_a_real_rise_holds(trend):
    claim = rises_to_maximum(pooled({"generalized": RISE, "L25": RISE}, trend=trend), GAIN)
    assert claim.verdict == "holds" and claim.positive == claim.targets == len(TARGETS)
    if trend == "difference":  # the mean at n = 3, 4 minus at n = 1, 2: 0.05 - 0.01
        assert claim.estimate == pytest.approx(0.04, abs=0.003)
        assert "generalized: mean at n in {3, 4} minus mean at n in {1, 2}" in claim.details[0]
        assert "contrast of 4 parts" in claim.rule and "crossed bootstrap over 6 targets" in claim.rule
    if trend == "slope":  # the least-squares slope of 0, 0.02, 0.04, 0.06 over n = 1..4
        assert claim.estimate == pytest.approx(0.02, abs=0.002)
    if trend == "peak":
        assert "(testing orderings)" in claim.details[0]


def test_a_flat_curve_is_not_a_rise_and_a_fall_refutes_it():
    flat = rises_to_maximum(pooled({"generalized": FLAT}), GAIN)
    assert flat.verdict == "unclear" and flat.low < 0 < flat.high
    falling = rises_to_maximum(pooled({"generalized": RISE, "L25": [-v for v in RISE]}), GAIN)
    assert falling.verdict == "does not hold" and falling.high < 0 and falling.details[1].startswith("L25:")


def spiked(method, n, ordering):
    """n = 3 looks best, but only in the orderings that choose it."""
    return 0.3 if n == 3 and ordering in ordering_halves(ORDERINGS, 2014, EXPERIMENT)[SELECT] else 0.0


def test_a_rise_only_the_selecting_orderings_show_is_not_a_rise():
    d = pooled({"generalized": FLAT}, spiked, trend="peak")
    assert d.mean("generalized", 3, GAIN, SELECT) - d.mean("generalized", 1, GAIN, SELECT) > 0.29  # what chose it
    claim = rises_to_maximum(d, GAIN)
    assert "generalized: n=3 - n=1 (testing orderings)" in claim.details[0]
    assert claim.verdict == "unclear" and abs(claim.estimate) < 0.01
    # halves of the executions within each ordering would both carry the spike: chosen and confirmed
    assert d.mean("generalized", 3, GAIN, TEST) - d.mean("generalized", 1, GAIN, TEST) < 0.01


def test_a_decline_holds_and_a_rise_of_l100_refutes_it():
    falling = [0.0, 0.06, 0.06, 0.04, 0.02, 0.0]
    for trend in ("difference", "slope", "peak"):
        claim = l100_declines(pooled({"L100": falling}, trend=trend), GAIN)
        assert claim.verdict == "holds" and claim.estimate > 0, trend
    decline = l100_declines(pooled({"L100": falling}), GAIN)  # the mean at n = 3, 4 minus at n = 5, 6: 0.05 - 0.01
    assert decline.estimate == pytest.approx(0.04, abs=0.003)
    assert decline.details[0].startswith("L100: mean at n in {3, 4} minus mean at n in {5, 6}")
    rising = l100_declines(pooled({"L100": [0.0, 0.0, 0.0, 0.02, 0.04, 0.06]}), GAIN)
    assert rising.verdict == "does not hold" and rising.high < 0
    assert l100_declines(pooled({"L25": falling}), GAIN).verdict == "not tested at this scale"


def test_generalized_best_for_every_n_with_one_n_failing_does_not_hold():
    lead = {"L25": [0.0] * 6, "L100": [0.0, -0.01, -0.01, -0.01, -0.01, -0.01]}
    ahead = pooled({"generalized": [0.0, 0.05, 0.05, 0.05, 0.05, 0.05], **lead})
    claim = generalized_best_every_n(ahead, GAIN)
    assert claim.verdict == "holds" and claim.estimate == pytest.approx(0.05, abs=0.005)
    assert len(claim.details) == 5 and not any("n=1 " in d for d in claim.details)  # n = 1: the same policies
    assert all("generalized - L25 at n=" in d and "(testing orderings)" in d for d in claim.details)
    behind = pooled({"generalized": [0.0, 0.05, 0.05, -0.05, 0.05, 0.05], **lead})
    worse = generalized_best_every_n(behind, GAIN)
    assert worse.verdict == "does not hold" and worse.high < 0 and "at n=4" in worse.details[2]
    tied = pooled({"generalized": [0.0, 0.05, 0.05, 0.0, 0.05, 0.05], **lead})
    assert generalized_best_every_n(tied, GAIN).verdict == "unclear"


def test_every_claim_on_both_readings():
    claims = pooled_source_claims(pooled({"generalized": RISE, "L25": RISE, "L100": FLAT}))
    assert [c.reading for c in claims] == [GAIN, SUCCESS] * 4
    assert [c.text for c in claims[::2]] == [f"Experiment every: {t}" for t in (
        "generalized best for every n", "every method rises with n to a maximum",
        "L25 and L50 flat where they stop adding policies", "L100 declines for large n")]
    assert all(c.figure == "Experiment every" for c in claims)
