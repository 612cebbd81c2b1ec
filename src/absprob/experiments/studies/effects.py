"""Effect sizes of a sensitivity study: how far each variant, or each factorial effect, moves
each pair a claim compares, with its crossed interval, in place of whether a verdict flips.

A claim of Figs. 10 and 12 whose verdict turns on per-target paired differences has every pair
it declares kept by the study (:mod:`..claims.deciding`; none chosen on the data, so a pair is
the same quantity in every run). A variant's *change* of a pair is, per target and ordering, the
variant's value minus the baseline's: both runs' cells share their seeds (a cell's seed derives
from its identity, never from the configuration), so the change is paired by common random
numbers. A factorial effect is the contrast of :mod:`..stats.factorial` of the same values over
the design points. Each has the crossed bootstrap's interval and t test (targets and orderings
drawn independently, one ordering draw shared by every target: :func:`.inference.crossed_estimate`).

The family of one claim is every (variant or effect, pair) of the section; Holm's step-down
adjustment runs over it, for the tests of "no change" and for the equivalence tests alike. A
change *raises* or *lowers* the pair when its Holm-adjusted p of "no change" is below alpha; it
*moves nothing* when its Holm-adjusted p of the TOST within the declared margin is below alpha
(the two one-sided t tests on the crossed standard error); otherwise it is *unclear*. The margin
is ``[evaluation] margin`` on the gain and ``success_margin`` on the success rate, alpha is
``[evaluation] alpha``: the baseline configuration's, declared before any run. A change may be
both significant and inside the margin (small and well measured): it is then said to raise or
lower the pair, within the margin.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ..claims.deciding import decisive, pair_name, pairs_of
from ..claims.record import SUCCESS
from ..stats.factorial import factorial_effects
from ..stats.inference import (CROSSED, Estimate, Nested, Resampling, holm_adjust, paired_difference, t_test_p,
                               tost_p)

RAISES, LOWERS, NOTHING, UNCLEAR = "raises", "lowers", "moves nothing", "unclear"
MARKS = {RAISES: "↑", LOWERS: "↓", NOTHING: "=", UNCLEAR: "?"}
EFFECT_RESAMPLING = Resampling(design=CROSSED)
"""The studies' intervals of changes and effects: 2,000 resamples at 95 % from seed 2014 (the
inference defaults), orderings crossed with targets; declared before any run (docs/decisions.md)."""


@dataclass(frozen=True)
class Change:
    """One (variant or effect, pair) of a claim: the estimate with its crossed interval, the
    Holm-adjusted p-values of "no change" and of the equivalence test, and the outcome."""

    what: str
    pair: str
    estimate: Estimate
    p_change: float
    p_same: float
    outcome: str
    within: bool
    """The equivalence test's Holm-adjusted p is below alpha too (a change inside the margin)."""


@dataclass(frozen=True)
class Thresholds:
    """The declared margin of the claim's reading and the level of the tests."""

    margin: float
    alpha: float


def thresholds(claim: str, evaluation: Any) -> Thresholds:
    """The claim's equivalence margin (by its reading: the key of a success-rate claim ends with
    ``[success rate]``) and alpha, from an :class:`~..run.config.EvaluationConfig`."""
    success = claim.endswith(f" [{SUCCESS}]")
    return Thresholds(float(evaluation.success_margin if success else evaluation.margin), float(evaluation.alpha))


def _nested(per_target: Mapping[str, Sequence[float]]) -> Nested:
    """target → one array per ordering, each holding the ordering's value."""
    return {t: [np.array([v]) for v in values] for t, values in sorted(per_target.items())}


def equivalence_p(estimate: Estimate, margin: float) -> float:
    """The TOST p-value of ``|effect| < margin`` on the crossed standard error at its degrees of
    freedom (:func:`.inference.tost_p`)."""
    return tost_p(estimate.estimate, estimate.se, estimate.df, margin)


def t_p(estimate: Estimate) -> float:
    """The two-sided p of "effect = 0": the estimate's own (a paired difference), else the t test
    on its crossed standard error at its degrees of freedom (a contrast over design points)."""
    return float(estimate.p) if math.isfinite(estimate.p) else t_test_p(estimate.estimate, estimate.se, estimate.df)


def judge(items: Sequence[tuple[str, str, Estimate]], limits: Thresholds) -> list[Change]:
    """Each (what, pair, estimate) of one claim's family with its Holm-adjusted p-values and outcome."""
    p_change = holm_adjust([t_p(e) for _, _, e in items])
    p_same = holm_adjust([equivalence_p(e, limits.margin) for _, _, e in items])
    out = []
    for (what, pair, e), pc, ps in zip(items, p_change, p_same):
        same = bool(ps < limits.alpha)
        outcome = (RAISES if e.estimate > 0 else LOWERS) if pc < limits.alpha else NOTHING if same else UNCLEAR
        out.append(Change(what, pair, e, float(pc), float(ps), outcome, same))
    return out


def variant_changes(baseline: Mapping[str, Any], runs: Sequence[Mapping[str, Any]], claim: str,
                    limits: Thresholds, resampling: Resampling = EFFECT_RESAMPLING) -> list[Change]:
    """Every run's change of every pair of ``claim`` against the baseline (runs lacking the claim
    are left out), judged as one family."""
    base = {pair_name(p): p for p in pairs_of(baseline["deciding"][claim])}
    items = []
    for run in runs:
        entry = run.get("deciding", {}).get(claim)
        if entry is None:
            continue
        for pair in pairs_of(entry):
            name = pair_name(pair)
            if name in base:
                items.append((run["name"], name, paired_difference(
                    _nested(pair["per_target"]), _nested(base[name]["per_target"]), resampling, paired_orderings=True)))
    return judge(items, limits)


def factorial_changes(levels: Mapping[str, Sequence[str]], runs: Sequence[Mapping[str, Any]], claim: str,
                      limits: Thresholds, resampling: Resampling = EFFECT_RESAMPLING) -> list[Change]:
    """Every main effect and two-way interaction on every pair of ``claim`` that every design
    point has (``runs`` the design points in design order), judged as one family."""
    by_run = [{pair_name(p): p for p in pairs_of(r["deciding"][claim])} for r in runs]
    names = [n for n in by_run[0] if all(n in pairs for pairs in by_run)]  # a pair every design point has
    items = []
    for name in names:
        points = [_nested(pairs[name]["per_target"]) for pairs in by_run]
        items += [(e.name, name, e.estimate) for e in factorial_effects(levels, points, resampling)]
    return judge(items, limits)


def _cell(change: Change) -> str:
    e = change.estimate
    within = " (within the margin)" if change.within and change.outcome in (RAISES, LOWERS) else ""
    return f"{MARKS[change.outcome]} {e.estimate:+.4f} [{e.low:+.4f}, {e.high:+.4f}]{within}"


def table(changes: Sequence[Change], label: str) -> list[str]:
    """Rows the variants or effects, columns the pairs, each cell the mark, the change and its interval."""
    pairs = list(dict.fromkeys(c.pair for c in changes))
    rows = list(dict.fromkeys(c.what for c in changes))
    by = {(c.what, c.pair): c for c in changes}
    lines = [f"| {label} | " + " | ".join(pairs) + " |", "| --- |" + " --- |" * len(pairs)]
    for row in rows:
        lines.append(f"| {row} | " + " | ".join(_cell(by[(row, p)]) if (row, p) in by else "—" for p in pairs) + " |")
    return lines


def summary(changes: Sequence[Change], quote: str = "`") -> str:
    """One sentence: which rows raise or lower how many pairs, and how many move nothing on every pair."""
    rows = list(dict.fromkeys(c.what for c in changes))
    moved = []
    for row in rows:
        mine = [c for c in changes if c.what == row]
        counts = [f"{n} {MARKS[o]}" for o in (RAISES, LOWERS) if (n := sum(c.outcome == o for c in mine))]
        if counts:
            moved.append(f"{quote}{row}{quote} ({', '.join(counts)})")
    quiet = [r for r in rows if all(c.outcome == NOTHING for c in changes if c.what == r)]
    text = ("Moving a pair (Holm p < alpha; ↑ raised, ↓ lowered): " + "; ".join(moved) + ".") if moved else \
        "Nothing moves any pair at Holm p < alpha."
    return text + f" Moving nothing on every pair (TOST inside the margin, Holm): {len(quiet)} of {len(rows)}."


def rule_sentence(margins: str, family: str, resampling: Resampling = EFFECT_RESAMPLING) -> str:
    """The section's rule in words."""
    return (f"Every pair the claim declares is shown (none chosen on the data). Each cell is {family} with the "
            f"crossed bootstrap's interval ({resampling.resamples:,} resamples, seed {resampling.seed}: targets and "
            "orderings drawn independently, one ordering draw shared by every target; estimate ± t × its standard "
            f"error, {100 * resampling.level:g} %, each interval on its own, not adjusted). The family is every "
            "cell of the claim's table: Holm's adjustment over it for the t test of no change and for the "
            "equivalence test. ↑/↓: Holm p of no change below alpha; "
            f"=: moves nothing, Holm p of the TOST inside the declared margin below alpha ({margins}); "
            "?: neither.")


def margins_text(evaluation: Any) -> str:
    """The declared margins and alpha in words."""
    return (f"margin ±{evaluation.margin:g} on the gain, ±{evaluation.success_margin:g} on the success rate, "
            f"alpha {evaluation.alpha:g}")


def decisive_pair(run: Mapping[str, Any], claim: str) -> str:
    """The pair the run's verdict of ``claim`` turned on (the smallest mean), for display."""
    return pair_name(decisive(run["deciding"][claim]))

