"""The claims of Figs. 10 and 12 (PRQ-learning on target tasks with the knowledge of n
sources), one function per claim, each returning its :class:`~.claims.Claim`.

Every function takes a :class:`Transfer`: the groups of one experiment and the means of each
method, computed once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from .claims import GAIN, Claim, untested
from .config import GENERALIZED, NO_TRANSFER
from .significance import Summary, benjamini_hochberg, mean_band, significant_from, stratified_bootstrap_ci, welch
from .significance import format_p as _p
from .significance import p_is as _p_is
from .verdicts import ALPHA, combine_verdicts, order_verdict

EARLY = 10  # "early": c_k at episode 10


def _fmt(x: float) -> str:
    return f"{x:.4f}"


def final(strata: list[Summary]) -> list[Summary]:
    """The summaries at the last episode only."""
    return [Summary(s.count, s.mean[-1:], s.m2[-1:]) for s in strata]


@dataclass
class Transfer:
    """One transfer experiment's data: per method the per-target summaries, the mean band of
    c_k, and the c_K and success tables (mean and stratified bootstrap interval)."""

    name: str
    methods: list[str]
    targets: list[str]
    strata: dict[str, list[Summary]]
    bands: dict[str, tuple[np.ndarray, np.ndarray, np.ndarray]]
    table: dict[str, tuple[float, float, float]]
    success: dict[str, tuple[float, float, float]]

    @classmethod
    def of(cls, exp: Any, groups: dict, name: str) -> "Transfer":
        methods, targets = list(exp.methods), list(exp.targets)
        strata = {m: [groups[(m, exp.n, t)].summary for t in targets] for m in methods}
        return cls(name, methods, targets, strata, {m: mean_band(strata[m]) for m in methods},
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

    def claim(self, text: str, measured: str, verdict: str, rule: str, decider: str, value: float) -> Claim:
        return Claim(f"{self.name}: {text}", self.name, GAIN, measured, verdict, rule, decider, float(value))

    def untested(self, text: str, needs: str, decider: str) -> Claim:
        return untested(f"{self.name}: {text}", self.name, needs, decider)


PAIRS = "every pair a claimed order (Welch, BH over the pairs); holds if all hold"


def beats_no_transfer_early(d: Transfer) -> Claim:
    text, decider = f"every transfer method beats no transfer early (c_{EARLY})", "smallest c_10 margin over no transfer"
    if NO_TRANSFER not in d.methods or not d.transfer or d.K < EARLY:
        return d.untested(text, f"no transfer, a transfer method and at least {EARLY} episodes", decider)
    k = EARLY - 1
    p_all = benjamini_hochberg(np.array([welch(d.strata[m], d.strata[NO_TRANSFER])[1][k] for m in d.transfer]))
    diffs = [d.bands[m][0][k] - d.bands[NO_TRANSFER][0][k] for m in d.transfer]
    pieces = [f"{m}: {x:+.4f} (p{_p_is(p)})" for m, x, p in zip(d.transfer, diffs, p_all)]
    return d.claim(text, "; ".join(pieces), combine_verdicts([order_verdict(x, p) for x, p in zip(diffs, p_all)]),
                   PAIRS, decider, min(diffs))


def beats_no_transfer_on_average(d: Transfer) -> Claim:
    text, decider = f"every transfer method beats no transfer on average (c_{d.K})", f"smallest c_{d.K} margin over no transfer"
    if NO_TRANSFER not in d.methods or not d.transfer:
        return d.untested(text, "no transfer and a transfer method", decider)
    p_all = benjamini_hochberg(np.array([welch(final(d.strata[m]), final(d.strata[NO_TRANSFER]))[1][0] for m in d.transfer]))
    diffs = [d.table[m][0] - d.table[NO_TRANSFER][0] for m in d.transfer]
    pieces = [f"{m}: {x:+.4f} (p{_p_is(p)})" for m, x, p in zip(d.transfer, diffs, p_all)]
    return d.claim(text, "; ".join(pieces), combine_verdicts([order_verdict(x, p) for x, p in zip(diffs, p_all)]),
                   PAIRS, decider, min(diffs))


def generalized_best(d: Transfer) -> Claim:
    text, decider = f"the generalized policy is best on average (c_{d.K})", "generalized minus the best other c_K"
    if GENERALIZED not in d.methods or len(d.methods) < 2:
        return d.untested(text, "the generalized policy and another method", decider)
    others = [m for m in d.methods if m != GENERALIZED]
    finals = {m: d.table[m][0] for m in d.methods}
    p = benjamini_hochberg(np.array([welch(final(d.strata[GENERALIZED]), final(d.strata[m]))[1][0] for m in others]))
    best = max(finals, key=lambda m: finals[m])
    measured = ", ".join(f"{m} {_fmt(finals[m])}" for m in d.methods) + "; BH p vs generalized: " + \
        ", ".join(f"{m} {_p(q)}" for m, q in zip(others, p))
    if best == GENERALIZED:
        verdict = "holds" if (p < ALPHA).all() else "unclear"
    else:
        verdict = "does not hold" if p[others.index(best)] < ALPHA else "unclear"
    return d.claim(text, measured, verdict, "the best method against the generalized policy (Welch, BH)", decider,
                   finals[GENERALIZED] - max(finals[m] for m in others))


def differs_after_early(d: Transfer) -> Claim:
    text = "generalized differs from every library after episode 10 at >99.9% (BH)"
    decider = "latest episode from which a library differs (K+1: never)"
    if GENERALIZED not in d.methods or not d.libraries:
        return d.untested(text, "the generalized policy and a library", decider)
    froms, verdicts, starts = [], [], []
    for m in d.libraries:
        _, p = welch(d.strata[GENERALIZED], d.strata[m])
        start = significant_from(benjamini_hochberg(p), 0.001)
        better = d.bands[GENERALIZED][0][-1] > d.bands[m][0][-1]
        froms.append(f"{m}: from episode {start}" if start else f"{m}: never for good")
        starts.append(start if start is not None else d.K + 1)
        worse_at_end = not better and benjamini_hochberg(p)[-1] < 0.001
        verdicts.append("holds" if start is not None and start <= EARLY + 1 and better
                        else "does not hold" if worse_at_end else "unclear")
    return d.claim(text, "; ".join(froms), combine_verdicts(verdicts),
                   "per library the first episode from which every later one differs at 0.001 (Welch, BH)",
                   decider, float(max(starts)))


def libraries_alike(d: Transfer) -> Claim:
    text, decider = "L25, L50, L100 cannot be told apart after episode 10", "largest share of significant episodes over the pairs"
    similar = [m for m in ("L25", "L50", "L100") if m in d.methods]
    if len(similar) < 2 or d.K <= EARLY:
        return d.untested(text, f"two of L25, L50, L100 and more than {EARLY} episodes", decider)
    pairs = [(a, b) for i, a in enumerate(similar) for b in similar[i + 1:]]
    p = benjamini_hochberg(np.array([welch(d.strata[a], d.strata[b])[1][EARLY:] for a, b in pairs]))
    share = (p < ALPHA).mean(axis=1)
    measured = "; ".join(f"{a}-{b}: {100 * s:.0f}% of episodes > 10 significant" for (a, b), s in zip(pairs, share))
    verdict = "holds" if share.max() == 0 else "does not hold" if share.max() > 0.5 else "unclear"
    return d.claim(text, measured, verdict, "share of significant episodes after 10 (Welch, BH)", decider,
                   float(share.max()))


def l0_weakest(d: Transfer) -> Claim:
    text, decider = "L0 is the weakest transfer method", "smallest c_K margin of another transfer method over L0"
    if "L0" not in d.methods or len(d.transfer) < 2:
        return d.untested(text, "L0 and another transfer method", decider)
    others = [m for m in d.transfer if m != "L0"]
    p = benjamini_hochberg(np.array([welch(final(d.strata["L0"]), final(d.strata[m]))[1][0] for m in others]))
    measured = ", ".join(f"{m} {_fmt(d.table[m][0])}" for m in d.transfer) + "; BH p vs L0: " + \
        ", ".join(f"{m} {_p(q)}" for m, q in zip(others, p))
    verdicts = [order_verdict(d.table[m][0] - d.table["L0"][0], q) for m, q in zip(others, p)]
    return d.claim(text, measured, combine_verdicts(verdicts), PAIRS, decider,
                   min(d.table[m][0] - d.table["L0"][0] for m in others))


def l25_slightly_better(d: Transfer) -> Claim:
    text, decider = "L25 slightly better than L50 and L100", "smallest c_K margin of L25 over L50 and L100"
    if not all(m in d.methods for m in ("L25", "L50", "L100")):
        return d.untested(text, "L25, L50 and L100", decider)
    f = {m: d.table[m][0] for m in ("L25", "L50", "L100")}
    p = benjamini_hochberg(np.array([welch(final(d.strata["L25"]), final(d.strata[m]))[1][0] for m in ("L50", "L100")]))
    measured = ", ".join(f"{m} {_fmt(v)}" for m, v in f.items()) + f"; BH p vs L25: L50 {_p(p[0])}, L100 {_p(p[1])}"
    verdicts = [order_verdict(f["L25"] - f[m], q) for m, q in zip(("L50", "L100"), p)]
    return d.claim(text, measured, combine_verdicts(verdicts), PAIRS, decider,
                   min(f["L25"] - f["L50"], f["L25"] - f["L100"]))


COMMON: tuple[Callable[[Transfer], Claim], ...] = (beats_no_transfer_early, beats_no_transfer_on_average, generalized_best)
CLAIMS: dict[str, tuple[Callable[[Transfer], Claim], ...]] = {
    "Fig. 10": COMMON + (differs_after_early, libraries_alike, l0_weakest),
    "Fig. 12": COMMON + (l25_slightly_better,),
}
"""The claims of each transfer experiment, in the report's order."""


def transfer_claims(d: Transfer) -> list[Claim]:
    return [claim(d) for claim in CLAIMS[d.name]]
