"""The claims of Fig. 11 (c_K on one target as the number n of source tasks grows), one
function per claim, each judging one reading and returning its :class:`~.claims.Claim`.

Every comparison pairs the orderings by index (the libraries and generalized policies of one
ordering at every n are built from the same source order). A claim about where a curve peaks
picks the peak on one half of the executions and tests it on the other (the split-half rule,
``measures.halves``), so the test is free of the bias of choosing the maximum on the data it
is tested on. Steps of n at which a library adds no policy in any ordering reuse the very same
policies: they are reported as identical by construction, not judged.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .record import GAIN, NAN, READINGS, Claim, untested
from .comparisons import Comparison, Pair, compare, every_pair_rule, every_pair_verdict, headline
from ..run.config import GENERALIZED, EvaluationConfig
from .measures import FINAL, Measures
from ..methods import parse_method
from ..stats.significance import mean_band
from ..run.store import policy_hash
from .transfer_claims import final
from .verdicts import BY_CONSTRUCTION, NOT_TESTED

FIGURE = "Fig. 11"
SELECT, TEST = 0, 1  # the halves of the split-half rule


@dataclass
class Sources:
    """Fig. 11's data: the per-execution values, the knowledge (to see which libraries stay the
    same), the δ of each library, the declared evaluation, and for the figure the mean band of
    c_K over n of each method."""

    exp: Any
    measures: Measures
    knowledge: Any
    deltas: dict[str, float]
    evaluation: EvaluationConfig
    points: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]
    experiment: str = "11"
    """The experiment's name (its cells'), and its title, which starts every claim."""
    name: str = FIGURE

    @classmethod
    def of(cls, exp: Any, groups: dict, knowledge: Any, deltas: dict[str, float], measures: Measures,
           evaluation: EvaluationConfig, experiment: str = "11", name: str = FIGURE) -> "Sources":
        points = {}
        for m in exp.methods:
            bands = [mean_band(final([groups[(m, n, exp.target)].summary])) for n in exp.n_values]
            points[m] = tuple(np.array([b[i][0] for b in bands]) for i in range(3))
        return cls(exp, measures, knowledge, deltas, evaluation, points, experiment, name)  # type: ignore[arg-type]

    @property
    def ns(self) -> list[int]:
        return list(self.exp.n_values)

    @property
    def methods(self) -> list[str]:
        return list(self.exp.methods)

    def nested(self, method: str, n: int, reading: str, half: int | None = None) -> dict[str, list[np.ndarray]]:
        split = None if half is None else self.evaluation.seed
        return self.measures.nested(self.experiment, method, n, [self.exp.target], reading, FINAL, split, half or 0)

    def pair(self, a: tuple[str, int], b: tuple[str, int], reading: str, half: int | None = None,
             label: str | None = None) -> Pair:
        return (label or f"{a[0]} n={a[1]} - {b[0]} n={b[1]}", self.nested(*a, reading, half),
                self.nested(*b, reading, half), True)

    def mean(self, method: str, n: int, reading: str, half: int | None = None) -> float:
        """The per-target value (mean over orderings of the executions' mean) on the target."""
        return float(np.mean([a.mean() for a in self.nested(method, n, reading, half)[self.exp.target]]))

    def compare(self, pairs: list[Pair]) -> list[Comparison]:
        return compare(pairs, self.evaluation.resampling())

    def same_policies(self) -> list[int]:
        """The n at which every method reuses the very same policies in every ordering (n = 1:
        the generalized policy of one task is that task's own policy, the only one in every
        library): the methods cannot differ there."""
        return [n for n in self.ns if all(
            len({tuple(policy_hash(p) for p in self.knowledge.policies(parse_method(m, tuple(self.deltas.values()), len(self.knowledge.own)), o, n)) for m in self.methods}) == 1
            for o in range(len(self.knowledge.orderings)))]

    def claim(self, text: str, reading: str, measured: str, verdict: str, rule: str, decider: str, value: float,
              **fields: Any) -> Claim:
        return Claim(f"{self.name}: {text}", self.name, reading, measured, verdict, rule, decider, float(value), **fields)


def _of(reading: str, what: str) -> str:
    return what if reading == GAIN else f"{what} (success rate)"


def generalized_best_every_n(d: Sources, reading: str) -> Claim:
    text, decider = "generalized best for every n", _of(reading, "smallest difference of generalized over another method")
    if GENERALIZED not in d.methods or len(d.methods) < 2:
        return untested(f"{d.name}: {text}", d.name, "the generalized policy and another method", decider, reading)
    same = d.same_policies()
    pairs = [d.pair((GENERALIZED, n), (m, n), reading, label=f"generalized - {m} at n={n}")
             for n in d.ns if n not in same for m in d.methods if m != GENERALIZED]
    if not pairs:
        return d.claim(text, reading, f"at every n = {same} all methods reuse the same policies", NOT_TESTED,
                       "the configuration lacks what the claim needs", decider, NAN)
    comparisons = d.compare(pairs)
    alpha = d.evaluation.alpha
    decisive = min(comparisons, key=lambda c: c.estimate.estimate)
    details = tuple(c.text() for c in comparisons)
    note = f"; at n = {same} all methods reuse the same policies and are not compared" if same else ""
    return headline(lambda **f: d.claim(text, reading, "; ".join(details) + note, every_pair_verdict(comparisons, alpha),
                                        every_pair_rule("the generalized policy minus each other method at each n "
                                                        "(orderings paired)", comparisons, alpha), decider,
                                        decisive.estimate.estimate, **f), comparisons, decisive, details=details)


def _split_rule(what: str, comparisons: list[Comparison], alpha: float, seed: int) -> str:
    bootstrap = comparisons[0].estimate.rule if comparisons else ""
    return (f"split-half: each (method, n, ordering)'s executions split in two halves by a permutation seeded from "
            f"[evaluation] seed {seed} and the cell's identity; {what} chosen on the first half and tested on the "
            f"second ({bootstrap}; BH over the methods tested); a claimed positive difference holds with BH p < "
            f"{alpha:g}, does not hold when negative with BH p < {alpha:g}, unclear otherwise")


def rise_pairs(d: Sources, methods: list[str], reading: str, tested: str, peaked: str) -> list[Pair]:
    """Per method, its n of the highest value on the SELECT half (where that is the first n, the
    next highest: a fall from the first n is evidence against a rise) against the first n, on
    the TEST half; labels name the ``tested`` half and say when the selecting one ``peaked`` at the first n."""
    ns = d.ns
    first = {m: [d.mean(m, n, reading, SELECT) for n in ns] for m in methods}
    chosen = {m: ns[int(np.argmax(v))] if int(np.argmax(v)) != 0 else ns[1 + int(np.argmax(v[1:]))]
              for m, v in first.items()}
    return [d.pair((m, chosen[m]), (m, ns[0]), reading, TEST, f"{m}: n={chosen[m]} - n={ns[0]} ({tested}"
                   + (f"; {peaked})" if np.argmax(first[m]) == 0 else ")")) for m in methods]


def rises_to_maximum(d: Sources, reading: str) -> Claim:
    text, decider = "every method rises with n to a maximum", _of(reading, "smallest rise from the first n to the chosen n")
    ns = d.ns
    if len(ns) < 2:
        return untested(f"{d.name}: {text}", d.name, "two n values", decider, reading)
    comparisons = d.compare(rise_pairs(d, d.methods, reading, "second half", "the first half peaks at the first n"))
    alpha = d.evaluation.alpha
    details = tuple(c.text() for c in comparisons)
    rule = _split_rule("the n of the highest value", comparisons, alpha, d.evaluation.seed) + \
        "; where the first half peaks at the first n, the next highest n is tested against it the same way"
    return headline(lambda **f: d.claim(text, reading, "; ".join(details), every_pair_verdict(comparisons, alpha),
                                        rule, decider, min(c.estimate.estimate for c in comparisons), **f),
                    comparisons, min(comparisons, key=lambda c: c.estimate.estimate), details=details)


def flat_where_no_policy_added(d: Sources, reading: str) -> Claim:
    text, decider = "L25 and L50 flat where they stop adding policies", _of(reading, "number of unchanged-library steps")
    if not any(m in d.methods for m in ("L25", "L50")):
        return untested(f"{d.name}: {text}", d.name, "L25 or L50", decider, reading)
    orderings = range(len(d.knowledge.orderings))
    steps = [(m, a, b) for m in ("L25", "L50") if m in d.methods for a, b in zip(d.ns, d.ns[1:])
             if all(d.knowledge.library(o, d.deltas[m], a) == d.knowledge.library(o, d.deltas[m], b) for o in orderings)]
    if not steps:
        return d.claim(text, reading, "no consecutive n values with unchanged libraries in every ordering", NOT_TESTED,
                       "the configuration lacks what the claim needs", decider, NAN)
    measured = "; ".join(f"{m} n={a}->{b}" for m, a, b in steps) + ": the same policies in every ordering"
    return d.claim(text, reading, measured, BY_CONSTRUCTION,
                   "where a library holds the same policies at two n in every ordering, both n learn with identical "
                   "inputs: equal by construction, so no test is evidence for the claim", decider, float(len(steps)))


def l100_declines(d: Sources, reading: str) -> Claim:
    text, decider = "L100 declines for large n", _of(reading, "L100 at the chosen n minus L100 at the largest n")
    ns = d.ns
    if "L100" not in d.methods or len(ns) < 3:
        return untested(f"{d.name}: {text}", d.name, "L100 and three n values", decider, reading)
    first = [d.mean("L100", n, reading, SELECT) for n in ns]
    top = ns[int(np.argmax(first))]
    alpha = d.evaluation.alpha
    if top != ns[-1]:
        [c] = d.compare([d.pair(("L100", top), ("L100", ns[-1]), reading, TEST,
                                f"L100 n={top} - n={ns[-1]} (second half)")])
        verdict = c.verdict(alpha)
    else:  # the first half peaks at the largest n: a decline only if that lead is not confirmed
        runner_up = ns[int(np.argmax(first[:-1]))]
        [c] = d.compare([d.pair(("L100", ns[-1]), ("L100", runner_up), reading, TEST,
                                f"L100 n={ns[-1]} - n={runner_up} (second half; the first half peaks at the largest n)")])
        verdict = "does not hold" if c.estimate.estimate > 0 and c.p < alpha else "unclear"
    rule = _split_rule("the n of L100's highest value", [c], alpha, d.evaluation.seed) + \
        "; when the first half peaks at the largest n, the claim does not hold if the second half confirms that lead " \
        "over the next highest n with p < α, and is unclear otherwise"
    value = c.estimate.estimate if top != ns[-1] else -c.estimate.estimate
    return headline(lambda **f: d.claim(text, reading, c.text(), verdict, rule, decider, value, **f), [c], c,
                    details=(c.text(),))


Judge = Callable[[Sources, str], Claim]
CLAIMS: tuple[Judge, ...] = (generalized_best_every_n, rises_to_maximum, flat_where_no_policy_added, l100_declines)


def source_count_claims(d: Sources) -> list[Claim]:
    """Every claim of Fig. 11 on both readings, the gain's first."""
    return [claim(d, reading) for claim in CLAIMS for reading in READINGS]
