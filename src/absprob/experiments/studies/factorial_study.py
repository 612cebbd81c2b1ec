"""The sensitivity study's pooled sections: the factorial design's effects on every pair each
claim compares (:mod:`.effects`), and the estimates pooled over random goal placements.

Everything here reads the finished runs as the study records them (``sensitivity.json``: per
run its summary numbers, its design point and, per claim, the per-target deciding quantity of
:mod:`.deciding`), so SENSITIVITY.md can be rendered again from the committed data.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ..claims.deciding import pair_name, pairs_of
from ..claims.record import read_claims
from ..stats.factorial import design
from ..stats.inference import NESTED, Resampling, hierarchical_mean
from . import effects

STUDY_RESAMPLING = Resampling(design=NESTED)
"""The placements' pooled intervals: 2,000 resamples at 95 % from seed 2014, the inference
defaults, declared before any run (docs/decisions.md); nested, placements then targets then
orderings (the changes and effects use :data:`.effects.EFFECT_RESAMPLING`, crossed)."""


def claim_row(row: Any) -> tuple[str, str, str, float | None]:
    """(claim, verdict, decider, value) of one claim entry of a summary.json, whatever its form
    (see claims.read_claims); the claim is its key, which names the reading."""
    (claim,) = read_claims({"claims": [row]})
    return claim.key, claim.verdict, claim.decider, claim.value if math.isfinite(claim.value) else None


def claim_rows(run: Mapping[str, Any]) -> dict[str, tuple[str, str, str, float | None]]:
    """claim → (claim, verdict, decider, value) of one finished run."""
    return {r[0]: r for r in (claim_row(row) for row in run["numbers"]["claims"])}


def _interval(low: float, high: float) -> str:
    return f"[{low:+.4f}, {high:+.4f}]"


def design_runs(done: Sequence[Mapping[str, Any]], levels: Mapping[str, Sequence[str]]) -> list[Mapping[str, Any]]:
    """The finished run of every design point, in design order (the baseline is the point with
    every factor at its reference level)."""
    by_point = {tuple(sorted(r["point"].items())): r for r in done if r.get("point")}
    return [by_point[tuple(sorted(p.items()))] for p in design(levels)]


def factorial_section(done: Sequence[Mapping[str, Any]], levels: Mapping[str, Sequence[str]],
                      evaluation: Any) -> list[str]:
    """SENSITIVITY.md's factorial section: per claim with per-target pairs, the main effects and
    two-way interactions on every pair with their crossed intervals and outcomes (:mod:`.effects`)."""
    runs = design_runs(done, levels)
    factors = ", ".join(f"`{f}` ({' / '.join(v)})" for f, v in levels.items())
    lines = ["", f"## Factorial design: {len(runs)} runs", "",
             f"Factors (reference level first, the baseline's): {factors}. An effect is the mean of a pair's value "
             "over the design points at the named level minus the mean over those at the reference level (±1 "
             "contrast, every other factor averaged over); a two-way interaction is half the difference between one "
             "factor's effect at the other's named level and at its reference. Each is computed per target and "
             "ordering from the per-target paired difference of the pair.",
             effects.rule_sentence(effects.margins_text(evaluation), "the effect"), ""]
    claims = [c for c in runs[0].get("deciding", {}) if all(c in r.get("deciding", {}) for r in runs)]
    if not claims:
        return lines + ["No claim has per-target pairs in every design point."]
    left = [c for c in claim_rows(runs[0]) if c not in claims]
    if left:
        lines += ["Not in the design's tables (their deciding quantity is no per-target paired difference of the "
                  "paper's methods: an episode number, a share of tests, a library size, Fig. 11's single target, or "
                  "an extra method's row): "
                  + "; ".join(left) + ".", ""]
    for claim in claims:
        changes = effects.factorial_changes(levels, runs, claim, effects.thresholds(claim, evaluation))
        row = claim_rows(runs[0])[claim]
        value = "n/a" if row[3] is None else f"{row[3]:.4g}"
        lines += [f"### {claim}", "", f"Baseline: {row[1]} ({row[2]}: {value}, on "
                  f"{effects.decisive_pair(runs[0], claim)}).", ""]
        lines += effects.table(changes, "effect") + ["", effects.summary(changes), ""]
    return lines


def pooled_placements(placements: Sequence[Mapping[str, Any]], claim: str,
                      resampling: Resampling = STUDY_RESAMPLING) -> dict[str, Any] | None:
    """Each pair of the claim pooled over placements: per placement the per-target values (each
    the mean over orderings), a bootstrap over placements, then targets within a placement, then
    orderings. pair → estimate; None when a placement lacks the claim."""
    if not placements or not all(claim in r.get("deciding", {}) for r in placements):
        return None
    out = {}
    for pair in pairs_of(placements[0]["deciding"][claim]):
        name = pair_name(pair)
        data = {}
        for r in placements:
            match = [p for p in pairs_of(r["deciding"][claim]) if pair_name(p) == name]
            if not match:
                break
            data[r["name"]] = [np.asarray(v, dtype=float) for _, v in sorted(match[0]["per_target"].items())]
        else:
            out[name] = hierarchical_mean(data, resampling)
    return out


def placement_section(placements: Sequence[Mapping[str, Any]], baseline: Mapping[str, Any],
                      resampling: Resampling = STUDY_RESAMPLING) -> list[str]:
    """SENSITIVITY.md's pooled placement estimates of every pair, beside the per-placement verdict counts."""
    claims = [c for c in baseline.get("deciding", {})]
    rows = [(c, e) for c in claims if (e := pooled_placements(placements, c, resampling))]
    if not rows:
        return []
    base = claim_rows(baseline)
    lines = ["", f"### Pooled over the {len(placements)} placements", "",
             "Placement as a random effect: per placement each pair's per-target value (mean over orderings), then a "
             "hierarchical bootstrap over placements, then targets within a placement, then orderings "
             f"({resampling.resamples:,} resamples, seed {resampling.seed}, {100 * resampling.level:g} % percentile "
             "interval; nested: this three-level resampling does not cross the orderings with the targets). The "
             "estimate is the mean over placements of the mean over targets. Every pair of the claim is shown; the "
             "baseline value is the claim's deciding quantity (its smallest pair) on the shipped goals.", "",
             "| claim | pair | baseline value | pooled estimate | interval | placements > 0 |",
             "| --- | --- | --- | --- | --- | --- |"]
    for claim, pooled in rows:
        value = base[claim][3]
        shown = "n/a" if value is None else f"{value:+.4f}"
        for pair, est in pooled.items():
            lines.append(f"| {claim} | {pair} | {shown} | {est.estimate:+.4f} | {_interval(est.low, est.high)} | "
                         f"{est.positive} of {len(est.per_target)} |")
    return lines


def switch_list(names: Sequence[str]) -> str:
    """`a`, `b` and `c` (names in backticks, for prose)."""
    quoted = [f"`{n}`" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " and " + quoted[-1]
