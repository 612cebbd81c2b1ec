"""The claims of Fig. 11 (c_K on one target as the number n of source tasks grows), one
function per claim, each returning its :class:`~.claims.Claim`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .claims import GAIN, NAN, Claim, untested
from .config import GENERALIZED
from .significance import Summary, benjamini_hochberg, mean_band, welch
from .significance import p_is as _p_is
from .store import policy_hash
from .transfer_claims import final
from .verdicts import ALPHA, NOT_TESTED, combine_verdicts, order_verdict

FIGURE = "Fig. 11"


def _fmt(x: float) -> str:
    return f"{x:.4f}"


@dataclass
class Sources:
    """Fig. 11's data: per method and n the summary of c_K and the mean band over n; the
    knowledge (to see which libraries stay the same) and the δ of each library."""

    exp: Any
    groups: dict
    knowledge: Any
    deltas: dict[str, float]
    points: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]

    @classmethod
    def of(cls, exp: Any, groups: dict, knowledge: Any, deltas: dict[str, float]) -> "Sources":
        points = {}
        for m in exp.methods:
            bands = [mean_band(final([groups[(m, n, exp.target)].summary])) for n in exp.n_values]
            points[m] = tuple(np.array([b[i][0] for b in bands]) for i in range(3))
        return cls(exp, groups, knowledge, deltas, points)  # type: ignore[arg-type]

    @property
    def ns(self) -> list[int]:
        return list(self.exp.n_values)

    @property
    def methods(self) -> list[str]:
        return list(self.exp.methods)

    def summary(self, method: str, n: int) -> Summary:
        return self.groups[(method, n, self.exp.target)].summary

    def welch_final(self, a: tuple[str, int], b: tuple[str, int]) -> float:
        """Welch's p of c_K between (method, n) ``a`` and ``b``."""
        return float(welch([self.summary(*a)], [self.summary(*b)])[1][-1])

    def same_policies(self) -> list[int]:
        """The n at which every method reuses the very same policies in every ordering (n = 1:
        the generalized policy of one task is that task's own policy, the only one in every
        library): the methods cannot differ there."""
        return [n for n in self.ns if all(
            len({tuple(policy_hash(p) for p in self.knowledge.policies(m, o, n, self.deltas)) for m in self.methods}) == 1
            for o in range(len(self.knowledge.orderings)))]

    def claim(self, text: str, measured: str, verdict: str, rule: str, decider: str, value: float) -> Claim:
        return Claim(f"{FIGURE}: {text}", FIGURE, GAIN, measured, verdict, rule, decider, float(value))


def generalized_best_every_n(d: Sources) -> Claim:
    text, decider = "generalized best for every n", "smallest margin of generalized over another method"
    if GENERALIZED not in d.methods or len(d.methods) < 2:
        return untested(f"{FIGURE}: {text}", FIGURE, "the generalized policy and another method", decider)
    ns, mean = d.ns, {m: d.points[m][0] for m in d.methods}
    same = d.same_policies()
    compared = [n for n in ns if n not in same]
    wins = [n for i, n in enumerate(ns) if n in compared and all(mean[GENERALIZED][i] >= mean[m][i] for m in d.methods)]
    others = [m for m in d.methods if m != GENERALIZED]
    pairs = [(i, m) for i, n in enumerate(ns) if n in compared for m in others]
    p = benjamini_hochberg(np.array([d.welch_final((GENERALIZED, ns[i]), (m, ns[i])) for i, m in pairs]))
    verdicts = [order_verdict(mean[GENERALIZED][i] - mean[m][i], q) for (i, m), q in zip(pairs, p)]
    clear_wins = [ns[j] for j in sorted({i for i, _ in pairs})
                  if all(v == "holds" for (i, _), v in zip(pairs, verdicts) if i == j)]
    measured = f"best at n = {wins} of {compared}; significantly above every other method (BH) at n = {clear_wins}"
    if same:
        measured += f" (at n = {same} all methods reuse the same policies and are not compared)"
    margins = [mean[GENERALIZED][i] - mean[m][i] for i, m in pairs]
    return d.claim(text, measured, combine_verdicts(verdicts) if pairs else NOT_TESTED,
                   "every (n, method) pair a claimed order (Welch, BH); n with the same policies left out",
                   decider, min(margins) if margins else NAN)


def rises_to_maximum(d: Sources) -> Claim:
    text, decider = "every method rises with n to a maximum", "smallest rise of a method from the first n to its maximum"
    ns = d.ns
    if len(ns) < 2:
        return untested(f"{FIGURE}: {text}", FIGURE, "two n values", decider)
    mean = {m: d.points[m][0] for m in d.methods}
    tops = {m: int(np.argmax(mean[m])) for m in d.methods}
    p = benjamini_hochberg(np.array([d.welch_final((m, ns[tops[m]]), (m, ns[0])) for m in d.methods]))
    measured = "; ".join(f"{m}: n={ns[0]} {_fmt(mean[m][0])}, max {_fmt(mean[m][tops[m]])} at n={ns[tops[m]]} "
                         f"(BH p{_p_is(q)})" for m, q in zip(d.methods, p))
    verdicts = [order_verdict(mean[m][tops[m]] - mean[m][0], q) if tops[m] else "does not hold"
                for m, q in zip(d.methods, p)]
    return d.claim(text, measured, combine_verdicts(verdicts), "per method its highest c_K over n against the first n "
                   "(Welch, BH)", decider, min(mean[m][tops[m]] - mean[m][0] for m in d.methods))


def flat_where_no_policy_added(d: Sources) -> Claim:
    text, decider = "L25 and L50 flat where they stop adding policies", "smallest BH p over the unchanged-library steps"
    if not any(m in d.methods for m in ("L25", "L50")):
        return untested(f"{FIGURE}: {text}", FIGURE, "L25 or L50", decider)
    flat = []
    orderings = range(len(d.knowledge.orderings))
    for m in ("L25", "L50"):
        if m in d.methods:
            for a, b in zip(d.ns, d.ns[1:]):
                if all(d.knowledge.library(o, d.deltas[m], a) == d.knowledge.library(o, d.deltas[m], b) for o in orderings):
                    flat.append((m, a, b, d.welch_final((m, a), (m, b))))
    if not flat:
        return d.claim(text, "no consecutive n values with unchanged libraries in every ordering", NOT_TESTED,
                       "the configuration lacks what the claim needs", decider, NAN)
    p = benjamini_hochberg(np.array([f[3] for f in flat]))
    measured = "; ".join(f"{m} n={a}->{b}: p{_p_is(q)}" for (m, a, b, _), q in zip(flat, p))
    return d.claim(text, measured, "holds" if (p >= ALPHA).all() else "does not hold",
                   "no unchanged-library step significant (Welch, BH)", decider, float(p.min()))


def l100_declines(d: Sources) -> Claim:
    text, decider = "L100 declines for large n", "L100's maximum minus its value at the largest n"
    ns = d.ns
    if "L100" not in d.methods or len(ns) < 3:
        return untested(f"{FIGURE}: {text}", FIGURE, "L100 and three n values", decider)
    mean = d.points["L100"][0]
    top = int(np.argmax(mean))
    p = d.welch_final(("L100", ns[top]), ("L100", ns[-1]))
    measured = f"max {_fmt(mean[top])} at n={ns[top]}, {_fmt(mean[-1])} at n={ns[-1]} (p{_p_is(p)})"
    if top == len(ns) - 1:  # highest at the largest n: a decline only if that lead is not significant
        runner_up = int(np.argmax(mean[:-1]))
        p = d.welch_final(("L100", ns[-1]), ("L100", ns[runner_up]))
        measured += f"; the largest n is the maximum (p{_p_is(p)} vs n={ns[runner_up]})"
        verdict = "does not hold" if p < ALPHA else "unclear"
    else:
        verdict = "holds" if p < ALPHA else "unclear"
    return d.claim(text, measured, verdict, "L100's highest c_K over n against the largest n (one Welch test)",
                   decider, float(mean[top] - mean[-1]))


CLAIMS: tuple[Callable[[Sources], Claim], ...] = (generalized_best_every_n, rises_to_maximum,
                                                  flat_where_no_policy_added, l100_declines)


def source_count_claims(d: Sources) -> list[Claim]:
    return [claim(d) for claim in CLAIMS]
