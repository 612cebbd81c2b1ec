"""The sensitivity study's pooled sections: the factorial design's effects on each claim's
deciding quantity, which switches are sufficient or necessary to flip a verdict, and the
estimates pooled over random goal placements.

Everything here reads the finished runs as the study records them (``sensitivity.json``: per
run its summary numbers, its design point and, per claim, the per-target deciding quantity of
:mod:`.deciding`), so SENSITIVITY.md can be rendered again from the committed data.
"""

from __future__ import annotations

import math
from typing import Any, Mapping, Sequence

import numpy as np

from ..claims.deciding import decisive
from ..claims.record import read_claims
from ..stats.factorial import design, factorial_effects
from ..stats.inference import Nested, Resampling, hierarchical_mean

STUDY_RESAMPLING = Resampling()
"""The study's intervals: 2,000 resamples at 95 % from seed 2014, the inference defaults,
declared before any run (docs/decisions.md)."""


def claim_row(row: Any) -> tuple[str, str, str, float | None]:
    """(claim, verdict, decider, value) of one claim entry of a summary.json, whatever its form
    (see claims.read_claims); the claim is its key, which names the reading."""
    (claim,) = read_claims({"claims": [row]})
    return claim.key, claim.verdict, claim.decider, claim.value if math.isfinite(claim.value) else None


def claim_rows(run: Mapping[str, Any]) -> dict[str, tuple[str, str, str, float | None]]:
    """claim → (claim, verdict, decider, value) of one finished run."""
    return {r[0]: r for r in (claim_row(row) for row in run["numbers"]["claims"])}


def _nested(per_target: Mapping[str, Sequence[float]]) -> Nested:
    """target → one array per ordering, each holding the ordering's value."""
    return {t: [np.array([v]) for v in values] for t, values in per_target.items()}


def _interval(low: float, high: float) -> str:
    return f"[{low:+.4f}, {high:+.4f}]"


def design_runs(done: Sequence[Mapping[str, Any]], levels: Mapping[str, Sequence[str]]) -> list[Mapping[str, Any]]:
    """The finished run of every design point, in design order (the baseline is the point with
    every factor at its reference level)."""
    by_point = {tuple(sorted(r["point"].items())): r for r in done if r.get("point")}
    return [by_point[tuple(sorted(p.items()))] for p in design(levels)]


def flip_sets(runs: Sequence[Mapping[str, Any]], levels: Mapping[str, Sequence[str]], claim: str) -> dict[str, Any]:
    """For ``claim``: the design points whose verdict differs from the baseline's, the factors
    (at a level) sufficient to flip it alone, and the factors necessary for a flip.

    Sufficient: the point with only that factor moved from its reference level has another
    verdict. Necessary: no point with that factor at its reference level has another verdict
    (said only when some point flips the verdict)."""
    reference = {f: values[0] for f, values in levels.items()}
    verdicts = [claim_rows(r).get(claim) for r in runs]
    base = next(v for r, v in zip(runs, verdicts) if r["point"] == reference)
    flipped = [r["point"] for r, v in zip(runs, verdicts) if v is not None and base is not None and v[1] != base[1]]
    moved = [{f: v for f, v in p.items() if v != reference[f]} for p in flipped]
    sufficient = [f"{f}={v}" for m in moved if len(m) == 1 for f, v in m.items()]
    necessary = [f for f in levels if flipped and all(f in m for m in moved)]
    return {"baseline": base[1] if base else None, "flipped": moved, "sufficient": sufficient, "necessary": necessary}


def factorial_section(done: Sequence[Mapping[str, Any]], levels: Mapping[str, Sequence[str]],
                      resampling: Resampling = STUDY_RESAMPLING) -> list[str]:
    """SENSITIVITY.md's factorial section: per claim with a per-target deciding quantity, the
    main effects and two-way interactions with their intervals, and the sufficient and
    necessary switches."""
    runs = design_runs(done, levels)
    factors = ", ".join(f"`{f}` ({' / '.join(v)})" for f, v in levels.items())
    lines = ["", f"## Factorial design: {len(runs)} runs", "",
             f"Factors (reference level first, the baseline's): {factors}. An effect is the mean of the claim's "
             "deciding quantity over the design points at the named level minus the mean over those at the "
             "reference level (±1 contrast, every other factor averaged over); a two-way interaction is half the "
             "difference between one factor's effect at the other's named level and at its reference. Each is "
             "computed per target and ordering from the per-target paired difference the claim's verdict turns "
             f"on; its interval is the hierarchical bootstrap over targets, then orderings ({resampling.resamples:,} "
             f"resamples, seed {resampling.seed}, {100 * resampling.level:g} % percentile interval): targets and "
             "orderings as random effects. *Sufficient*: flipping that factor alone from the reference level "
             "flips the verdict. *Necessary*: no design point with that factor at its reference level flips it.", ""]
    claims = [c for c in runs[0].get("deciding", {}) if all(c in r.get("deciding", {}) for r in runs)]
    if not claims:
        return lines + ["No claim has a per-target deciding quantity in every design point."]
    left = [c for c in claim_rows(runs[0]) if c not in claims]
    if left:
        lines += ["Not in the design's tables (their deciding quantity is no per-target paired difference of the "
                  "paper's methods: an episode number, a share of tests, a library size, Fig. 11's single target, or "
                  "an extra method's row): "
                  + "; ".join(left) + ".", ""]
    for claim in claims:
        points = [_nested(decisive(r["deciding"][claim])["per_target"]) for r in runs]
        effects = factorial_effects(levels, points, resampling)
        decider = claim_rows(runs[0])[claim][2]
        flips = flip_sets(runs, levels, claim)
        lines += [f"### {claim}", "", f"Deciding quantity: {decider}; baseline verdict: {flips['baseline']}.", "",
                  "| effect | estimate | interval | targets > 0 |", "| --- | --- | --- | --- |"]
        for e in effects:
            est = e.estimate
            lines.append(f"| {e.name} | {est.estimate:+.4f} | {_interval(est.low, est.high)} | "
                         f"{est.positive} of {len(est.per_target)} |")
        lines += ["", _flip_sentence(flips), ""]
    return lines


def _flip_sentence(flips: Mapping[str, Any]) -> str:
    if not flips["flipped"]:
        return "No design point changes the verdict: no switch is sufficient, none necessary."
    points = "; ".join("+".join(f"{f}={v}" for f, v in m.items()) for m in flips["flipped"])
    sufficient = ", ".join(f"`{s}`" for s in flips["sufficient"]) or "none"
    necessary = ", ".join(f"`{s}`" for s in flips["necessary"]) or "none"
    return (f"The verdict changes at {len(flips['flipped'])} design point(s) ({points}). Sufficient alone: "
            f"{sufficient}. Necessary: {necessary}.")


def pooled_placements(placements: Sequence[Mapping[str, Any]], claim: str, resampling: Resampling = STUDY_RESAMPLING):
    """The claim's deciding quantity pooled over placements: per placement the per-target values
    (each the mean over orderings), a bootstrap over placements, then targets within a
    placement, then orderings. None when a placement lacks the claim."""
    if not placements or not all(claim in r.get("deciding", {}) for r in placements):
        return None
    data = {r["name"]: [np.asarray(v, dtype=float) for _, v in sorted(decisive(r["deciding"][claim])["per_target"].items())]
            for r in placements}
    return hierarchical_mean(data, resampling)


def placement_section(placements: Sequence[Mapping[str, Any]], baseline: Mapping[str, Any],
                      resampling: Resampling = STUDY_RESAMPLING) -> list[str]:
    """SENSITIVITY.md's pooled placement estimates, beside the per-placement verdict counts."""
    claims = [c for c in baseline.get("deciding", {})]
    rows = [(c, pooled_placements(placements, c, resampling)) for c in claims]
    rows = [(c, e) for c, e in rows if e is not None]
    if not rows:
        return []
    base = claim_rows(baseline)
    lines = ["", f"### Pooled over the {len(placements)} placements", "",
             "Placement as a random effect: per placement the claim's per-target deciding quantity (mean over "
             "orderings), then a hierarchical bootstrap over placements, then targets within a placement, then "
             f"orderings ({resampling.resamples:,} resamples, seed {resampling.seed}, {100 * resampling.level:g} % "
             "percentile interval). The estimate is the mean over placements of the mean over targets.", "",
             "| claim | baseline value | pooled estimate | interval | placements > 0 |", "| --- | --- | --- | --- | --- |"]
    for claim, est in rows:
        value = base[claim][3]
        shown = "n/a" if value is None else f"{value:+.4f}"
        lines.append(f"| {claim} | {shown} | {est.estimate:+.4f} | {_interval(est.low, est.high)} | "
                     f"{est.positive} of {len(est.per_target)} |")
    return lines


def sufficient_switches(done: Sequence[Mapping[str, Any]], claim: str) -> list[str]:
    """The one-at-a-time variants (and single-factor design points) whose verdict of ``claim``
    differs from the baseline's: each is sufficient to flip it, in the study's order."""
    baseline = next(r for r in done if r["kind"] == "baseline")
    verdict = claim_rows(baseline)[claim][1]
    moved = [r for r in done if r["kind"] == "variant" or (r["kind"] == "factorial" and "+" not in r["key"])]
    return [r["name"].removeprefix("factorial:") for r in moved
            if claim in claim_rows(r) and claim_rows(r)[claim][1] != verdict]


def switch_list(names: Sequence[str]) -> str:
    """`a`, `b` and `c` (names in backticks, for prose)."""
    quoted = [f"`{n}`" for n in names]
    return quoted[0] if len(quoted) == 1 else ", ".join(quoted[:-1]) + " and " + quoted[-1]
