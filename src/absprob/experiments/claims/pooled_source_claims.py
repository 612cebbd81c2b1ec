"""The claims of a source-count experiment over many targets (kind ``source-count-targets``):
Fig. 11's claims with targets and orderings as random effects, each decided by a test declared
before any run in ``[evaluation]`` (``trend``, ``rise_n``, ``decline_n``; docs/decisions.md).

A rise or a decline is a contrast of each (target, ordering)'s cell means over a declared
window of n: ``difference``, the mean over the window's two largest n minus the mean over its
two smallest (one each when it holds fewer than four n), or ``slope``, the least-squares slope
over its n; with the crossed interval over targets and orderings (``inference.contrast``),
orderings paired across the n. Nothing is chosen from the data there. Where a claim does choose
(the best library at each n of "generalized best for every n"; the n of the highest value under
``trend = "peak"``), it chooses on one half of the orderings and tests on the other
(``measures.ordering_halves``): two halves of the executions would share each ordering's
libraries, and with them whatever made that ordering's curve peak. A verdict "does not hold"
needs a significant difference of the wrong sign (an interval that excludes the claim); anything
short of both ways is "unclear".
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Callable

import numpy as np

from .record import GAIN, NAN, READINGS, Claim, untested
from .comparisons import Comparison, compare_contrasts, every_pair_verdict, headline
from ..run.config import DIFFERENCE, GENERALIZED, NO_TRANSFER, PEAK, SLOPE, EvaluationConfig
from .measures import FINAL, ordering_halves
from ..stats.inference import Estimate, hierarchical_mean
from .source_claims import Sources, flat_where_no_policy_added, rise_pairs
from .verdicts import NOT_TESTED

SELECT, TEST = 0, 1  # the halves of the orderings


@dataclass
class Pooled(Sources):
    """A source-count experiment's data over its targets: ``half`` (SELECT or TEST) of
    :meth:`nested` and :meth:`mean` is a half of the orderings, never of the executions."""

    @property
    def targets(self) -> list[str]:
        return list(self.exp.targets)

    @property
    def judged(self) -> list[str]:
        """The methods the claims judge: those reusing knowledge (a curve without it is flat by
        construction)."""
        return [m for m in self.methods if m != NO_TRANSFER]

    @property
    def libraries(self) -> list[str]:
        return [m for m in self.judged if m != GENERALIZED]

    @cached_property
    def orderings(self) -> int:
        """How many orderings hold executions (the same at every method, n and target)."""
        values = self.measures.nested(self.experiment, self.judged[0], self.ns[0], self.targets[:1], GAIN, FINAL)
        return len(values[self.targets[0]])

    def halves(self) -> tuple[list[int], list[int]]:
        return ordering_halves(self.orderings, self.evaluation.seed, self.experiment)

    def nested(self, method: str, n: int, reading: str, half: int | None = None) -> dict[str, list[np.ndarray]]:
        values = self.measures.nested(self.experiment, method, n, self.targets, reading, FINAL)
        if half is None:
            return values
        chosen = self.halves()[half]
        return {t: [parts[o] for o in chosen] for t, parts in values.items()}

    def mean(self, method: str, n: int, reading: str, half: int | None = None) -> float:
        """The mean over targets of the per-target value (mean over orderings of the executions' mean)."""
        return float(np.mean([np.mean([a.mean() for a in parts]) for parts in self.nested(method, n, reading, half).values()]))

    def curve(self, method: str, reading: str = GAIN) -> tuple[dict[str, np.ndarray], list[Estimate]]:
        """Per target its value at each n, and at each n the mean over targets with its interval
        (the declared design's: targets and orderings as random effects)."""
        resampling = self.evaluation.resampling()
        values = [self.nested(method, n, reading) for n in self.ns]
        per_target = {t: np.array([np.mean([a.mean() for a in v[t]]) for v in values]) for t in self.targets}
        return per_target, [hierarchical_mean(v, resampling) for v in values]

    def window(self, bounds: tuple[int, int]) -> list[int]:
        return [n for n in self.ns if bounds[0] <= n <= bounds[1]]

    def weights(self, window: list[int]) -> dict[int, float]:
        """The declared contrast over the window's n (``[evaluation] trend``): n -> weight."""
        if self.evaluation.trend == DIFFERENCE:
            k = 2 if len(window) >= 4 else 1
            return {**{n: -1.0 / k for n in window[:k]}, **{n: 1.0 / k for n in window[-k:]}}
        x = np.array(window, dtype=float)
        slope = (x - x.mean()) / float(((x - x.mean()) ** 2).sum())
        return {n: float(w) for n, w in zip(window, slope)}

    def contrast_words(self, window: list[int], fall: bool = False) -> str:
        """The declared contrast in words: a rise, or with ``fall`` its opposite."""
        if self.evaluation.trend == DIFFERENCE:
            w = self.weights(window)
            high, low = (", ".join(str(n) for n in w if w[n] * sign > 0) for sign in ((-1, 1) if fall else (1, -1)))
            return f"mean at n in {{{high}}} minus mean at n in {{{low}}}"
        return f"{'minus the ' if fall else ''}least-squares slope over n = {', '.join(map(str, window))} (per source task)"


def _of(reading: str, what: str) -> str:
    return what if reading == GAIN else f"{what} (success rate)"


def _halves_words(d: Pooled) -> str:
    select, test = d.halves()
    return (f"the orderings split in two halves by a permutation seeded from [evaluation] seed {d.evaluation.seed} "
            f"and the experiment's name ({len(select)} selecting, {len(test)} testing of {d.orderings})")


def _verdict_words(alpha: float, what: str = "") -> str:
    """The verdict rule in words: of every difference of a claim (BH-adjusted), or of ``what`` alone."""
    if not what:
        return (f"holds when every difference is above 0 with BH p < {alpha:g}, does not hold when one is below 0 "
                f"with BH p < {alpha:g} (its interval excludes the claim), unclear otherwise")
    return (f"holds when {what} is above 0 with p < {alpha:g}, does not hold when it is below 0 with p < {alpha:g} "
            "(its interval excludes the claim), unclear otherwise")


def _rule(what: str, comparisons: list[Comparison], alpha: float, over: str) -> str:
    bootstrap = comparisons[0].estimate.rule if comparisons else ""
    return f"{what} ({bootstrap}); BH over {over}; {_verdict_words(alpha)}"


def generalized_best_every_n(d: Pooled, reading: str) -> Claim:
    text = "generalized best for every n"
    decider = _of(reading, "smallest difference of generalized over the best library (testing orderings)")
    if GENERALIZED not in d.methods or not d.libraries:
        return untested(f"{d.name}: {text}", d.name, "the generalized policy and a library", decider, reading)
    if d.orderings < 2:
        return untested(f"{d.name}: {text}", d.name, "two orderings (one half chooses the best library, the other "
                        "tests it)", decider, reading)
    same = d.same_policies()
    ns = [n for n in d.ns if n not in same]
    if not ns:
        return d.claim(text, reading, f"at every n = {same} all methods reuse the same policies", NOT_TESTED,
                       "the configuration lacks what the claim needs", decider, NAN)
    best = {n: max(d.libraries, key=lambda m: d.mean(m, n, reading, SELECT)) for n in ns}
    comparisons = d.compare([d.pair((GENERALIZED, n), (best[n], n), reading, TEST,
                                    f"generalized - {best[n]} at n={n} (testing orderings)") for n in ns])
    alpha = d.evaluation.alpha
    decisive = min(comparisons, key=lambda c: c.estimate.estimate)
    details = tuple(c.text() for c in comparisons)
    note = f"; at n = {same} all methods reuse the same policies and are not compared" if same else ""
    rule = _rule(f"{_halves_words(d)}; at each n where the methods reuse different policies, the library of the "
                 "highest mean over targets on the selecting orderings is the best, and the generalized policy minus "
                 "it on the testing orderings is that n's paired difference (orderings paired)", comparisons, alpha,
                 f"the {len(ns)} n")
    return headline(lambda **f: d.claim(text, reading, "; ".join(details) + note, every_pair_verdict(comparisons, alpha),
                                        rule, decider, decisive.estimate.estimate, **f),
                    comparisons, decisive, details=details)


def _contrasts(d: Pooled, methods: list[str], window: list[int], reading: str, sign: float, what: str) -> list[Comparison]:
    weights = d.weights(window)
    return compare_contrasts([(f"{m}: {what}", [d.nested(m, n, reading) for n in weights],
                               [sign * w for w in weights.values()]) for m in methods], d.evaluation.resampling())


def rises_to_maximum(d: Pooled, reading: str) -> Claim:
    text = "every method rises with n to a maximum"
    if d.evaluation.trend == PEAK:
        return _peak_rise(d, reading, text)
    bounds = d.evaluation.rise_n
    window = d.window(bounds)
    decider = _of(reading, "smallest rise over [evaluation] rise_n")
    if len(window) < 2 or not d.judged:
        return untested(f"{d.name}: {text}", d.name, f"a method reusing knowledge and two n values in [evaluation] "
                        f"rise_n = {list(bounds)}", decider, reading)
    what = d.contrast_words(window)
    comparisons = _contrasts(d, d.judged, window, reading, 1.0, what)
    alpha = d.evaluation.alpha
    decisive = min(comparisons, key=lambda c: c.estimate.estimate)
    details = tuple(c.text() for c in comparisons)
    rule = _rule(f"the rise of each method over n in [{bounds[0]}, {bounds[1]}] ([evaluation] rise_n, trend = "
                 f"{d.evaluation.trend!r}): the {what}, per target and ordering, declared before the run",
                 comparisons, alpha, f"the {len(comparisons)} methods")
    return headline(lambda **f: d.claim(text, reading, "; ".join(details), every_pair_verdict(comparisons, alpha),
                                        rule, decider, decisive.estimate.estimate, **f),
                    comparisons, decisive, details=details)


def l100_declines(d: Pooled, reading: str) -> Claim:
    text = "L100 declines for large n"
    if "L100" not in d.methods:
        return untested(f"{d.name}: {text}", d.name, "L100", _of(reading, "L100's fall"), reading)
    if d.evaluation.trend == PEAK:
        return _peak_decline(d, reading, text)
    bounds = d.evaluation.decline_n
    window = d.window(bounds)
    decider = _of(reading, "L100's fall over [evaluation] decline_n")
    if len(window) < 2:
        return untested(f"{d.name}: {text}", d.name, f"two n values in [evaluation] decline_n = {list(bounds)}",
                        decider, reading)
    what = d.contrast_words(window, fall=True)
    [c] = _contrasts(d, ["L100"], window, reading, -1.0, what)
    alpha = d.evaluation.alpha
    rule = (f"L100's fall over n in [{bounds[0]}, {bounds[1]}] ([evaluation] decline_n, trend = "
            f"{d.evaluation.trend!r}): the {what}, per target and ordering, declared before the run "
            f"({c.estimate.rule}); {_verdict_words(alpha, 'the fall')}")
    return headline(lambda **f: d.claim(text, reading, c.text(), c.verdict(alpha), rule, decider,
                                        c.estimate.estimate, **f), [c], c, details=(c.text(),))


def _peak_rise(d: Pooled, reading: str, text: str) -> Claim:
    """``trend = "peak"``: the n of the highest value chosen on the selecting orderings (the next
    highest where that is the first n), tested against the first n on the testing orderings."""
    ns, decider = d.ns, _of(reading, "smallest rise from the first n to the chosen n (testing orderings)")
    if len(ns) < 2 or not d.judged or d.orderings < 2:
        return untested(f"{d.name}: {text}", d.name, "a method reusing knowledge, two n values and two orderings",
                        decider, reading)
    comparisons = d.compare(rise_pairs(d, d.judged, reading, "testing orderings", "the selecting ones peak at the first n"))
    alpha = d.evaluation.alpha
    decisive = min(comparisons, key=lambda c: c.estimate.estimate)
    details = tuple(c.text() for c in comparisons)
    rule = _rule(f"{_halves_words(d)}; each method's n of the highest mean over targets is chosen on the selecting "
                 "orderings (where that is the first n, the next highest) and tested against the first n on the "
                 "testing orderings ([evaluation] trend = 'peak')", comparisons, alpha, f"the {len(comparisons)} methods")
    return headline(lambda **f: d.claim(text, reading, "; ".join(details), every_pair_verdict(comparisons, alpha),
                                        rule, decider, decisive.estimate.estimate, **f),
                    comparisons, decisive, details=details)


def _peak_decline(d: Pooled, reading: str, text: str) -> Claim:
    """``trend = "peak"``: L100's n of the highest value chosen on the selecting orderings, tested
    against the largest n on the testing orderings; where the selecting ones peak at the largest
    n, the decline does not hold if the testing ones confirm that lead over the next highest n."""
    ns, decider = d.ns, _of(reading, "L100 at the chosen n minus L100 at the largest n (testing orderings)")
    if len(ns) < 3 or d.orderings < 2:
        return untested(f"{d.name}: {text}", d.name, "L100, three n values and two orderings", decider, reading)
    first = [d.mean("L100", n, reading, SELECT) for n in ns]
    top = ns[int(np.argmax(first))]
    alpha = d.evaluation.alpha
    if top != ns[-1]:
        [c] = d.compare([d.pair(("L100", top), ("L100", ns[-1]), reading, TEST,
                                f"L100 n={top} - n={ns[-1]} (testing orderings)")])
        verdict, value = c.verdict(alpha), c.estimate.estimate
    else:
        runner_up = ns[int(np.argmax(first[:-1]))]
        [c] = d.compare([d.pair(("L100", ns[-1]), ("L100", runner_up), reading, TEST,
                                f"L100 n={ns[-1]} - n={runner_up} (testing orderings; the selecting ones peak at the "
                                "largest n)")])
        verdict = "does not hold" if c.estimate.estimate > 0 and c.p < alpha else "unclear"
        value = -c.estimate.estimate
    rule = (f"{_halves_words(d)}; L100's n of the highest mean over targets is chosen on the selecting orderings and "
            f"tested against the largest n on the testing orderings ({c.estimate.rule}; [evaluation] trend = 'peak'); "
            f"{_verdict_words(alpha, 'the fall')}; when the selecting orderings peak at the largest n, the claim does "
            "not hold if the testing ones confirm that lead over the next highest n with p < α, and is unclear otherwise")
    return headline(lambda **f: d.claim(text, reading, c.text(), verdict, rule, decider, value, **f), [c], c,
                    details=(c.text(),))


def rules_words(evaluation: EvaluationConfig) -> str:
    """How the claims of an experiment over many targets are decided, for the report's "How a
    verdict is decided" (the words follow the rules above)."""
    test = {DIFFERENCE: "the mean at the window's two largest n minus the mean at its two smallest (one each "
                        "when it holds fewer than four n)",
            SLOPE: "the least-squares slope over the window's n",
            PEAK: "the n of the highest mean over targets chosen on the selecting orderings, tested against the "
                  "first n (L100: the largest n) on the testing ones"}[evaluation.trend]
    return f"""
**An experiment over many targets** (kind `source-count-targets`) judges Fig. 11's claims on every
target it names, with the interval above, by tests declared in `[evaluation]` before the run
(`trend = "{evaluation.trend}"`: {test}):

- *Every method rises with n to a maximum*: each method's rise over n in [{evaluation.rise_n[0]}, \
{evaluation.rise_n[1]}] (`rise_n`), per target and ordering, the orderings paired across the n; BH over the
  methods; it holds when every rise is above 0 and significant.
- *L100 declines for large n*: L100's fall over n in [{evaluation.decline_n[0]}, {evaluation.decline_n[1]}] \
(`decline_n`) the same way, claimed above 0.
- *Generalized best for every n*: at each n where the methods reuse different policies, the library of the
  highest mean on the selecting half of the orderings, and the generalized policy minus it on the testing
  half; BH over the n; it holds when every n's difference is above 0 and significant.
- A choice made on the data (the best library; the n of the highest value under `trend = "peak"`) is made on
  half of the **orderings** (a permutation seeded from the declared seed), never of the executions, which
  share their ordering's libraries; the declared contrasts choose nothing and are tested on all the data.
  "Does not hold" needs a significant difference below 0 (an interval that excludes the claim).
"""


Judge = Callable[[Pooled, str], Claim]
CLAIMS: tuple[Judge, ...] = (generalized_best_every_n, rises_to_maximum, flat_where_no_policy_added, l100_declines)


def pooled_source_claims(d: Pooled) -> list[Claim]:
    """Every claim of the experiment on both readings, the gain's first."""
    return [claim(d, reading) for claim in CLAIMS for reading in READINGS]
