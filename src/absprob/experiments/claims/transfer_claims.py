"""The claims of Figs. 10 and 12 (PRQ-learning on target tasks with the knowledge of n
sources), one function per claim, each judging one reading (the discounted gain or the
success rate) and returning its :class:`~.claims.Claim`.

Every comparison is a paired per-target difference with targets and orderings as random
effects (comparisons.py); "early" is the declared window starting at episode 1 (c_10 at the
default windows), "on average" the whole run (c_K); "after episode 10" is every declared
window that starts after the early one. "Cannot be told apart" is TOST with the declared
margin of the reading.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from .record import GAIN, READINGS, Claim, untested
from .comparisons import Comparison, Pair, compare, every_pair_rule, every_pair_verdict, headline, paired_by_ordering
from .comparisons import tost_text
from ..run.config import GENERALIZED, NO_TRANSFER, EvaluationConfig
from ..stats.inference import NESTED, tost
from .measures import FINAL, Measures, Quantity
from ..stats.significance import Summary, mean_band, stratified_bootstrap_ci
from .verdicts import NOT_TESTED

EARLY = 10  # "early": c_k at episode 10, the end of the default first window
DIFFERS_LEVEL = 0.001  # the level the claim "differs ... at >99.9%" names


def final(strata: list[Summary]) -> list[Summary]:
    """The summaries at the last episode only."""
    return [Summary(s.count, s.mean[-1:], s.m2[-1:]) for s in strata]


@dataclass
class Transfer:
    """One transfer experiment: its methods and targets, the per-execution values (Measures),
    the declared evaluation, and for the report's figure and table the mean band of c_k and the
    c_K and success tables of each method."""

    name: str
    experiment: str
    methods: list[str]
    targets: list[str]
    n: int
    measures: Measures
    evaluation: EvaluationConfig
    bands: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]
    table: dict[str, tuple[float, float, float]]
    success: dict[str, tuple[float, float, float]]

    @classmethod
    def of(cls, exp: Any, groups: dict, name: str, measures: Measures, evaluation: EvaluationConfig) -> "Transfer":
        methods, targets = list(exp.methods), list(exp.targets)
        strata = {m: [groups[(m, exp.n, t)].summary for t in targets] for m in methods}
        return cls(name, name.split()[-1], methods, targets, exp.n, measures, evaluation,
                   {m: mean_band(strata[m]) for m in methods},
                   {m: stratified_bootstrap_ci([groups[(m, exp.n, t)].final for t in targets]) for m in methods},
                   {m: stratified_bootstrap_ci([groups[(m, exp.n, t)].success for t in targets]) for m in methods})

    @property
    def K(self) -> int:
        return len(self.bands[self.methods[0]][0])

    @property
    def transfer(self) -> list[str]:
        return [m for m in self.methods if m != NO_TRANSFER]

    @property
    def libraries(self) -> list[str]:
        return [m for m in self.transfer if m != GENERALIZED]

    @property
    def early(self) -> tuple[int, int] | None:
        """(window index, last episode) of the declared window starting at episode 1."""
        i = self.measures.window(self.experiment, 1)
        return None if i is None else (i, self.measures.windows[self.experiment][i][1])

    def later(self) -> list[tuple[int, tuple[int, int]]]:
        """The declared windows after the early one: (index, (first, last))."""
        early = self.early
        end = EARLY if early is None else early[1]
        return [(i, w) for i, w in enumerate(self.measures.windows.get(self.experiment, ())) if w[0] > end]

    def pair(self, a: str, b: str, reading: str, quantity: Quantity, label: str | None = None) -> Pair:
        get = self.measures.nested
        return (label or f"{a} - {b}", get(self.experiment, a, self.n, self.targets, reading, quantity),
                get(self.experiment, b, self.n, self.targets, reading, quantity), paired_by_ordering(a, b))

    def compare(self, pairs: list[Pair]) -> list[Comparison]:
        return compare(pairs, self.evaluation.resampling())

    def claim(self, text: str, reading: str, measured: str, verdict: str, rule: str, decider: str, value: float,
              **fields: Any) -> Claim:
        return Claim(f"{self.name}: {text}", self.name, reading, measured, verdict, rule, decider, float(value), **fields)

    def untested(self, text: str, needs: str, decider: str, reading: str) -> Claim:
        return untested(f"{self.name}: {text}", self.name, needs, decider, reading)


def _of(reading: str, what: str) -> str:
    return what if reading == GAIN else f"{what} (success rate)"


EARLY_WINDOW, ALL_EPISODES = "early", "all"
"""Where an :class:`EveryPairAbove` claim compares: the declared window starting at episode 1, or c_K."""


@dataclass(frozen=True)
class EveryPairAbove:
    """A claim that each of its pairs (method, comparator) is a positive difference, decided by
    the smallest. Its pairs and where it compares are declared here, once: the report judges
    the claim from them (calling the record) and a study's deciding quantity reads the same
    pairs (:mod:`.deciding`). ``{k}`` in the texts is the episode it compares at: the early
    window's last, or K."""

    text: str
    at: str
    pairs: Callable[[Sequence[str]], list[tuple[str, str]]]
    """The experiment's methods -> the pairs the claim compares (none: it cannot be tested)."""
    needs: str
    """What an experiment must hold to test it (its untested message)."""
    decider: str
    compared: str
    """The rule's words for what is compared."""
    needs_window: str | None = None
    """The untested message when the claim compares early and no window starts at episode 1
    (unset: ``needs``)."""

    def episode(self, K: int, early: int | None) -> int:
        """The episode of ``{k}``: K, or the last of the early window (10 when there is none)."""
        return K if self.at == ALL_EPISODES else EARLY if early is None else early

    def title(self, K: int, early: int | None) -> str:
        return self.text.format(k=self.episode(K, early))

    def __call__(self, d: Transfer, reading: str) -> Claim:
        early = d.early
        end = None if early is None else early[1]
        k = self.episode(d.K, end)
        text, decider = self.title(d.K, end), _of(reading, self.decider.format(k=k))
        if self.at == EARLY_WINDOW and early is None:
            return d.untested(text, self.needs if self.needs_window is None else self.needs_window, decider, reading)
        pairs = self.pairs(d.methods)
        if not pairs:
            return d.untested(text, self.needs, decider, reading)
        quantity = FINAL if self.at == ALL_EPISODES or early is None else early[0]
        comparisons = d.compare([d.pair(a, b, reading, quantity) for a, b in pairs])
        alpha = d.evaluation.alpha
        decisive = min(comparisons, key=lambda c: c.estimate.estimate)
        details = tuple(c.text() for c in comparisons)
        rule = every_pair_rule(self.compared.format(k=k), comparisons, alpha)
        return headline(lambda **f: d.claim(text, reading, "; ".join(details), every_pair_verdict(comparisons, alpha),
                                            rule, decider, decisive.estimate.estimate, **f),
                        comparisons, decisive, details=details)


def _over_no_transfer(methods: Sequence[str]) -> list[tuple[str, str]]:
    return [(m, NO_TRANSFER) for m in methods if m != NO_TRANSFER] if NO_TRANSFER in methods else []


def _generalized_over_others(methods: Sequence[str]) -> list[tuple[str, str]]:
    return [(GENERALIZED, m) for m in methods if m != GENERALIZED] if GENERALIZED in methods else []


def _others_over_l0(methods: Sequence[str]) -> list[tuple[str, str]]:
    return [(m, "L0") for m in methods if m not in (NO_TRANSFER, "L0")] if "L0" in methods else []


def _l25_over_l50_l100(methods: Sequence[str]) -> list[tuple[str, str]]:
    return [("L25", m) for m in ("L50", "L100")] if all(m in methods for m in ("L25", "L50", "L100")) else []


beats_no_transfer_early = EveryPairAbove(
    "every transfer method beats no transfer early (c_{k})", EARLY_WINDOW, _over_no_transfer,
    "no transfer, a transfer method and a window of episodes starting at 1",
    "smallest c_{k} difference over no transfer", "each transfer method minus no transfer over episodes 1-{k}")
beats_no_transfer_on_average = EveryPairAbove(
    "every transfer method beats no transfer on average (c_{k})", ALL_EPISODES, _over_no_transfer,
    "no transfer and a transfer method", "smallest c_{k} difference over no transfer",
    "each transfer method minus no transfer over all episodes")
generalized_best = EveryPairAbove(
    "the generalized policy is best on average (c_{k})", ALL_EPISODES, _generalized_over_others,
    "the generalized policy and another method", "smallest generalized-minus-other difference",
    "the generalized policy minus each other method over all episodes")


def differs_after_early(d: Transfer, reading: str) -> Claim:
    text = "generalized differs from every library after episode 10 at >99.9% (BH)"
    decider = _of(reading, "largest BH p over the libraries and windows after episode 10 (the smallest of a "
                           "difference below 0 that refutes it)")
    later = d.later()
    if GENERALIZED not in d.methods or not d.libraries or not later:
        return d.untested(text, "the generalized policy, a library and a window after episode 10", decider, reading)
    pairs = [d.pair(GENERALIZED, m, reading, i, f"generalized - {m}, episodes {a}-{b}") for m in d.libraries
             for i, (a, b) in later]
    comparisons = d.compare(pairs)
    decisive = max(comparisons, key=lambda c: c.p)
    details = tuple(c.text() for c in comparisons)
    alpha = d.evaluation.alpha
    rule = every_pair_rule("the generalized policy minus each library in each declared window after episode 10",
                           comparisons, DIFFERS_LEVEL) + \
        (f" (the level the claim names); a difference below 0 with BH p < α = {alpha:g} also does not hold"
         + (f"; a bootstrap p is never below 2/(B + 1) = {2 / (d.evaluation.resamples + 1):.2g}, so under the "
            "nested rule this level is reached only by differences beyond all resamples"
            if d.evaluation.design == NESTED else "; the crossed rule's t test reaches any level"))
    verdict = every_pair_verdict(comparisons, DIFFERS_LEVEL, refute=alpha)
    refuting = [c for c in comparisons if c.verdict(DIFFERS_LEVEL, alpha) == "does not hold"]
    if refuting:  # the row that decides it is the one refuting it
        decisive = min(refuting, key=lambda c: c.p)
    return headline(lambda **f: d.claim(text, reading, "; ".join(details), verdict, rule, decider, decisive.p, **f),
                    comparisons, decisive, details=details)


def libraries_alike(d: Transfer, reading: str) -> Claim:
    text = "L25, L50, L100 cannot be told apart after episode 10"
    decider = _of(reading, "largest TOST p over the pairs and windows after episode 10")
    similar = [m for m in ("L25", "L50", "L100") if m in d.methods]
    later = d.later()
    if len(similar) < 2 or not later or len(d.targets) < 2:
        return d.untested(text, "two of L25, L50, L100, a window after episode 10 and two targets", decider, reading)
    margin = d.evaluation.margin if reading == GAIN else d.evaluation.success_margin
    alpha = d.evaluation.alpha
    pairs = [d.pair(a, b, reading, i, f"{a} - {b}, episodes {lo}-{hi}") for x, a in enumerate(similar)
             for b in similar[x + 1:] for i, (lo, hi) in later]
    comparisons = d.compare(pairs)
    resampling = d.evaluation.resampling()
    tests = [tost(a, b, margin, alpha, resampling=resampling, paired_orderings=paired) for _, a, b, paired in pairs]
    equivalent = all(t.equivalent for t in tests)
    apart = any(t.low > margin or t.high < -margin for t in tests)
    verdict = "holds" if equivalent else "does not hold" if apart else "unclear"
    worst = max(range(len(tests)), key=lambda j: tests[j].p)
    details = tuple(f"{c.text()}; {tost_text('equivalence', t, alpha)}" for c, t in zip(comparisons, tests))
    rule = (f"each pair in each declared window after episode 10 tested for equivalence within ±{margin:g}: "
            f"{tests[0].rule}; no adjustment, since the claim needs every pair (intersection-union); holds when every "
            f"pair is equivalent, does not hold when some pair's {100 * (1 - 2 * alpha):g} % interval lies wholly "
            "outside the margin, unclear otherwise; beside it each pair's paired difference "
            f"({comparisons[0].estimate.rule}, BH over the {len(comparisons)})")
    return headline(lambda **f: d.claim(text, reading, "; ".join(details), verdict, rule, decider, tests[worst].p, **f),
                    comparisons, comparisons[worst], details=details, margin=margin)


l0_weakest_early = EveryPairAbove(
    "L0 is the weakest transfer method (c_{k})", EARLY_WINDOW, _others_over_l0, "L0 and another transfer method",
    "smallest c_{k} difference of another transfer method over L0", "each other transfer method minus L0 at c_{k}",
    needs_window="a window of episodes starting at 1")
l0_weakest = EveryPairAbove(
    "L0 is the weakest transfer method (c_{k})", ALL_EPISODES, _others_over_l0, "L0 and another transfer method",
    "smallest c_{k} difference of another transfer method over L0", "each other transfer method minus L0 at c_{k}")
l25_slightly_better = EveryPairAbove(
    "L25 slightly better than L50 and L100", ALL_EPISODES, _l25_over_l50_l100, "L25, L50 and L100",
    "smallest c_K difference of L25 over L50 and L100", "L25 minus L50 and minus L100 over all episodes")


Judge = Callable[[Transfer, str], Claim]
COMMON: tuple[Judge, ...] = (beats_no_transfer_early, beats_no_transfer_on_average, generalized_best)
CLAIMS: dict[str, tuple[Judge, ...]] = {
    "Fig. 10": COMMON + (differs_after_early, libraries_alike, l0_weakest_early, l0_weakest),
    "Fig. 12": COMMON + (l25_slightly_better,),
}
"""The claims of each of the paper's transfer experiments, in the report's order; a user's
transfer experiment is judged on the claims common to both (:data:`COMMON`)."""


def transfer_claims(d: Transfer) -> list[Claim]:
    """Every claim of the experiment on both readings, the gain's first."""
    return [claim(d, reading) for claim in CLAIMS.get(d.name, COMMON) for reading in READINGS]


__all__ = ["CLAIMS", "EARLY", "NOT_TESTED", "EveryPairAbove", "Transfer", "final", "transfer_claims"]
