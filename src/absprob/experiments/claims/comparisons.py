"""The comparisons a claim is made of, with targets and orderings as random effects.

A comparison is the paired per-target difference of two methods (method minus comparator) on
one reading and quantity, with its hierarchical-bootstrap interval and p
(``inference.paired_difference``); the p-values of one claim's comparisons are adjusted
together by Benjamini-Hochberg. Orderings are paired by index when both sides are built from
the same orderings (every method but no transfer, which uses none). A contrast of one method's
values at several n (its rise over a window of n, ``inference.contrast``) is a comparison too,
its orderings paired across the n (:func:`compare_contrasts`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from .record import Claim
from ..run.config import NO_TRANSFER
from ..stats.inference import Equivalence, Estimate, Nested, Resampling, bh_adjust, contrast, paired_difference
from ..stats.significance import p_is
from .verdicts import IDENTICAL, combine_verdicts, order_verdict


@dataclass(frozen=True, eq=False)
class Comparison:
    """One paired difference of a claim; ``p`` BH-adjusted over the claim's comparisons."""

    label: str
    estimate: Estimate
    p: float
    identical: float | None = None
    """The one value every execution of both sides holds, when they do (else None)."""

    def verdict(self, alpha: float, refute: float | None = None) -> str:
        """The claimed positive difference: holds / does not hold / unclear, or identical in the
        data; ``refute``: the level at which a negative difference does not hold (else ``alpha``)."""
        if self.identical is not None:
            return IDENTICAL
        verdict = order_verdict(self.estimate.estimate, self.p, alpha)
        if verdict == "unclear" and refute is not None and self.estimate.estimate < 0 and self.p < refute:
            return "does not hold"
        return verdict

    def text(self) -> str:
        e = self.estimate
        if self.identical is not None:
            return f"{self.label}: identical, every execution of both at {self.identical:g}"
        return (f"{self.label}: {e.estimate:+.4f} [{e.low:+.4f}, {e.high:+.4f}], p{p_is(self.p)}, "
                f"{e.positive} of {len(e.per_target)} targets > 0 (fixed effects [{e.fixed_low:+.4f}, {e.fixed_high:+.4f}])")


Pair = tuple[str, Nested, Nested, bool]
"""(label, method's values, comparator's values, paired by ordering)."""


def compare(pairs: Sequence[Pair], resampling: Resampling) -> list[Comparison]:
    """Each pair's paired difference, the p-values adjusted together (BH)."""
    estimates = [paired_difference(a, b, resampling, paired_orderings=paired) for _, a, b, paired in pairs]
    adjusted = bh_adjust([e.p for e in estimates]) if estimates else np.zeros(0)
    return [Comparison(label, e, float(p), _identical(a, b))
            for (label, a, b, _), e, p in zip(pairs, estimates, adjusted)]


Contrast = tuple[str, Sequence[Nested], Sequence[float]]
"""(label, the values of its parts, their weights): one method's values at several n, its
orderings paired across the parts (``inference.contrast``)."""


def compare_contrasts(contrasts: Sequence[Contrast], resampling: Resampling) -> list[Comparison]:
    """Each contrast with its interval and p, the p-values adjusted together (BH)."""
    estimates = [contrast(parts, weights, resampling, paired_orderings=True) for _, parts, weights in contrasts]
    adjusted = bh_adjust([e.p for e in estimates]) if estimates else np.zeros(0)
    return [Comparison(label, e, float(p), _identical(*parts))
            for (label, parts, _), e, p in zip(contrasts, estimates, adjusted)]


def _identical(*sides: Nested) -> float | None:
    """The value every execution of every side holds, or None."""
    values = np.concatenate([np.ravel(x) for side in sides for parts in side.values() for x in parts])
    return float(values[0]) if values.size and bool((values == values[0]).all()) else None


def paired_by_ordering(*methods: str) -> bool:
    """Whether the methods are built from the same library orderings."""
    return NO_TRANSFER not in methods


def headline(claim: Callable[..., Claim], comparisons: Sequence[Comparison], decisive: Comparison, **fields) -> Claim:
    """``claim(...)`` with the interval fields of the deciding comparison."""
    e = decisive.estimate
    return claim(estimate=e.estimate, low=e.low, high=e.high, p=decisive.p, positive=e.positive,
                 targets=len(e.per_target), fixed_low=e.fixed_low, fixed_high=e.fixed_high, **fields)


def every_pair_rule(what: str, comparisons: Sequence[Comparison], alpha: float) -> str:
    """The rule in words of a claim made of claimed positive differences."""
    bootstrap = comparisons[0].estimate.rule if comparisons else ""
    return (f"{what}, each a paired per-target difference ({bootstrap}); BH over the {len(comparisons)} "
            f"comparisons; holds when every difference is above 0 with BH p < {alpha:g}, does not hold when one is "
            f"below 0 with BH p < {alpha:g}, unclear otherwise")


def every_pair_verdict(comparisons: Sequence[Comparison], alpha: float, refute: float | None = None) -> str:
    return combine_verdicts([c.verdict(alpha, refute) for c in comparisons]) if comparisons else "unclear"


def tost_text(label: str, result: Equivalence, alpha: float) -> str:
    return (f"{label}: TOST p{p_is(result.p)}, {100 * (1 - 2 * alpha):g} % interval "
            f"[{result.low:+.4f}, {result.high:+.4f}] within ±{result.margin:g}: "
            f"{'equivalent' if result.equivalent else 'not shown equivalent'}")
