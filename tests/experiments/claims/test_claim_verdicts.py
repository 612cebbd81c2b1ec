"""Each claim function on hand-built cells whose verdict is known: holds, does not hold,
unclear, TOST equivalent and not equivalent, both readings apart, and the split-half rule of
Fig. 11 (a peak that only the selecting half shows is not a rise)."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from absprob.experiments.run.cells import Cell, derived_seed
from absprob.experiments.claims.record import GAIN, SUCCESS
from absprob.experiments.run.config import EvaluationConfig, SourceCountConfig, TransferConfig
from absprob.experiments.claims.measures import Measures, halves
from absprob.experiments.report.document import aggregate
from absprob.experiments.claims.source_claims import Sources, l100_declines, rises_to_maximum
from absprob.experiments.run.store import CellResult
from absprob.experiments.claims.transfer_claims import (
    Transfer,
    beats_no_transfer_early,
    beats_no_transfer_on_average,
    libraries_alike,
)

K = 20
WINDOWS = ((1, 10), (11, 20))
EVALUATION = EvaluationConfig(windows=WINDOWS, resamples=400)
TARGETS = tuple(f"T{i}" for i in range(1, 7))
PER_ORDERING = 5


def result(gain: np.ndarray, success: np.ndarray) -> CellResult:
    """A cell whose every window (and c_K) holds ``gain`` and whose success holds ``success``."""
    n = len(gain)
    curve = np.full(K, gain.mean())
    return CellResult(curve, np.full(K, gain.var() * n + 1e-6), gain, 100, success,
                      windows=np.array(WINDOWS, dtype=np.int64), window_gain=np.stack([gain, gain], axis=1),
                      window_success=np.stack([success, success], axis=1))


def cells(experiment: str, effects: dict[tuple[str, int], tuple[list[float], list[float]]], targets=TARGETS,
          orderings: int = 2, noise: float = 0.002, seed: int = 0, spike=None) -> dict:
    """(method, n) -> per-target (gain effect, success effect) over a per-target base; each
    execution adds a little noise. ``spike(method, n, target, ordering)`` adds to some executions."""
    rng = np.random.default_rng(seed)
    base = {t: 0.2 + 0.04 * i for i, t in enumerate(targets)}  # targets differ much more than methods
    out = {}
    for (method, n), (gain, success) in effects.items():
        for i, t in enumerate(targets):
            for o in range(orderings):
                g = base[t] + gain[i] + rng.normal(0, noise, PER_ORDERING)
                s = 0.5 + success[i] + rng.normal(0, noise, PER_ORDERING)
                if spike is not None:
                    g = g + spike(method, n, t, o)
                out[Cell(experiment, method, n, o, t, 0, PER_ORDERING, K)] = result(g, s)
    return out


def transfer(effects: dict[str, tuple[list[float], list[float]]], orderings: int = 2, noise: float = 0.002) -> Transfer:
    methods = tuple(effects)
    results = cells("10", {(m, 3): e for m, e in effects.items()}, orderings=orderings, noise=noise)
    exp = TransferConfig(targets=TARGETS, n=3, executions=orderings * PER_ORDERING, methods=methods)
    return Transfer.of(exp, aggregate(SimpleNamespace(results=results))["10"], "Fig. 10", Measures(results), EVALUATION)


def same(x: float) -> list[float]:
    return [x] * len(TARGETS)


def test_beats_no_transfer_holds_on_the_gain_and_does_not_hold_on_the_success_rate():
    d = transfer({"generalized": (same(0.05), same(-0.05)), "L25": (same(0.03), same(-0.04)),
                  "no_transfer": (same(0.0), same(0.0))})
    gain, success = beats_no_transfer_on_average(d, GAIN), beats_no_transfer_on_average(d, SUCCESS)
    assert gain.verdict == "holds" and success.verdict == "does not hold"
    # the headline is the claim's smallest paired difference: L25's on the gain, the generalized policy's on success
    assert gain.estimate == pytest.approx(0.03, abs=0.003) and gain.positive == gain.targets == 6
    assert gain.low < gain.estimate < gain.high and gain.p < 0.05
    assert gain.fixed_low < gain.estimate < gain.fixed_high
    assert success.estimate == pytest.approx(-0.05, abs=0.003) and success.positive == 0
    assert "BH over the 2 comparisons" in gain.rule and "crossed bootstrap over 6 targets" in gain.rule
    assert len(gain.details) == 2 and gain.details[0].startswith("generalized - no_transfer: +0.05")


def test_a_difference_whose_sign_changes_across_targets_is_unclear():
    swings = [0.03, -0.03, 0.03, -0.03, 0.03, -0.03]
    d = transfer({"L25": (swings, swings), "no_transfer": (same(0.0), same(0.0))})
    claim = beats_no_transfer_early(d, GAIN)
    assert claim.verdict == "unclear" and claim.positive == 3 and claim.text.endswith("early (c_10)")
    assert abs(claim.estimate) < 0.005 and claim.p > 0.3
    # with the targets fixed the same data look precise: the fixed-effect interval is far narrower
    assert claim.fixed_high - claim.fixed_low < (claim.high - claim.low) / 3


def test_tost_holds_when_the_libraries_are_within_the_margin_and_fails_when_one_is_far():
    alike = transfer({"L25": (same(0.0), same(0.0)), "L50": (same(0.001), same(0.0)),
                      "L100": (same(-0.001), same(0.001))})
    claim = libraries_alike(alike, GAIN)
    assert claim.verdict == "holds" and claim.margin == EVALUATION.margin and claim.value < 0.05
    assert all("equivalent" in d and "not shown" not in d for d in claim.details) and len(claim.details) == 3
    far = transfer({"L25": (same(0.0), same(0.0)), "L50": (same(0.0), same(0.0)), "L100": (same(0.1), same(0.0))})
    apart, success = libraries_alike(far, GAIN), libraries_alike(far, SUCCESS)
    assert apart.verdict == "does not hold" and apart.value > 0.5  # the largest TOST p
    assert success.verdict == "holds" and success.margin == EVALUATION.success_margin


def test_untested_without_the_methods():
    d = transfer({"L25": (same(0.0), same(0.0)), "L50": (same(0.0), same(0.0))})
    assert beats_no_transfer_on_average(d, GAIN).verdict == "not tested at this scale"


def test_halves_are_a_seeded_partition_of_the_executions():
    values = np.arange(11.0)
    a, b = halves(values, np.random.default_rng(3))
    a2, b2 = halves(values, np.random.default_rng(3))
    assert len(a) == 5 and len(b) == 6 and sorted(np.concatenate([a, b])) == list(values)
    np.testing.assert_array_equal(a, a2) and np.testing.assert_array_equal(b, b2)
    assert list(a) == sorted(a) and list(b) == sorted(b)


def sources(effects: dict[int, float], spike=None) -> Sources:
    results = cells("11", {("L100", n): ([e], [0.0]) for n, e in effects.items()}, targets=("T1",), spike=spike)
    exp = SourceCountConfig(target="T1", n_values=tuple(effects), executions=2 * PER_ORDERING, episodes=K,
                            methods=("L100",))
    return Sources.of(exp, aggregate(SimpleNamespace(results=results))["11"], None, {"L100": 1.0}, Measures(results),
                      EVALUATION)


def selecting_half(n: int, target: str, ordering: int) -> np.ndarray:
    """A mask of the executions the split-half rule puts in the first (selecting) half."""
    rng = np.random.default_rng(derived_seed(EVALUATION.seed, f"fig11/L100/n{n}/{target}/o{ordering}"))
    first, _ = halves(np.arange(PER_ORDERING), rng)
    return np.isin(np.arange(PER_ORDERING), first)


def test_a_real_rise_holds_and_a_peak_only_the_selecting_half_shows_is_not_a_rise():
    assert rises_to_maximum(sources({1: 0.0, 2: 0.1, 3: 0.05}), GAIN).verdict == "holds"

    def spike(method, n, target, ordering):  # n = 3 looks best, but only in the executions that choose it
        return 0.3 * selecting_half(n, target, ordering) if n == 3 else 0.0

    claim = rises_to_maximum(sources({1: 0.0, 2: 0.0, 3: 0.0}, spike), GAIN)
    assert "L100: n=3 - n=1 (second half)" in claim.details[0]
    assert claim.verdict == "unclear" and abs(claim.estimate) < 0.01  # the argmax of all executions would call it a rise


def test_l100_declines_by_the_split_half_rule():
    assert l100_declines(sources({1: 0.0, 2: 0.1, 3: 0.0}), GAIN).verdict == "holds"
    rising = l100_declines(sources({1: 0.0, 2: 0.05, 3: 0.1}), GAIN)
    assert rising.verdict == "does not hold" and "the first half peaks at the largest n" in rising.details[0]


def test_a_fall_from_the_first_n_is_tested_not_assumed():
    # the first half peaks at n = 1: the next highest n is tested against it on the second half
    falling = rises_to_maximum(sources({1: 0.1, 2: 0.0, 3: 0.02}), GAIN)
    assert falling.verdict == "does not hold" and falling.estimate < 0
    assert "L100: n=3 - n=1 (second half; the first half peaks at the first n)" in falling.details[0]


def test_rows_identical_in_every_execution_are_said_to_be_so():
    # both at the ceiling: every execution of both succeeds, so the success reading cannot differ
    d = transfer({"generalized": (same(0.05), same(0.5)), "no_transfer": (same(0.0), same(0.5))}, noise=0.0)
    claim = beats_no_transfer_on_average(d, SUCCESS)
    assert claim.verdict == "identical in the data"
    assert claim.details == ("generalized - no_transfer: identical, every execution of both at 1",)


def test_a_significant_difference_of_the_wrong_sign_refutes_the_999_claim():
    from absprob.experiments.claims.transfer_claims import differs_after_early

    # 4 orderings: at 2 the crossed t test has too few degrees of freedom to reach p < 0.001
    better = transfer({"generalized": (same(0.05), same(0.0)), "L25": (same(0.0), same(0.0))}, orderings=4)
    assert differs_after_early(better, GAIN).verdict == "holds"
    # a difference below 0 at 0.001 < p < 0.05: not significant at the claim's level, yet evidence against it
    worse = transfer({"generalized": (same(-0.0015), same(0.0)), "L25": (same(0.0), same(0.0))}, orderings=4)
    claim = differs_after_early(worse, GAIN)
    assert claim.verdict == "does not hold" and claim.estimate < 0 and 0.001 < claim.p < 0.05
    assert "a difference below 0 with BH p < α = 0.05 also does not hold" in claim.rule
