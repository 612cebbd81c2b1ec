"""The claims in REPORT.md: one row per claim with the headline of each reading (the
random-effects paired difference with its interval, p and k of N targets, the fixed-effect
interval beside it) and a verdict column per reading; then each claim's rule in words, every
comparison, and the equivalence tests with their margin."""

from __future__ import annotations

import math
from typing import Sequence

from .record import GAIN, READINGS, SUCCESS, Claim
from ..stats.significance import p_is
from .verdicts import interval_words


def _cell(text: str) -> str:
    """Text for a Markdown table cell: a literal ``|`` (as in |L25| = 4.25) would end the cell."""
    return text.replace("|", "\\|")


def headline(c: Claim) -> str:
    """The headline of a claim on one reading, in words."""
    if not math.isfinite(c.estimate):
        return c.measured
    fixed = f"; fixed effects [{c.fixed_low:+.4f}, {c.fixed_high:+.4f}]" if math.isfinite(c.fixed_low) else ""
    margin = f"; TOST margin ±{c.margin:g}" if math.isfinite(c.margin) else ""
    return (f"{c.estimate:+.4f} [{c.low:+.4f}, {c.high:+.4f}], p{p_is(c.p)}, {c.positive} of {c.targets} "
            f"targets > 0{fixed}{margin}")


def grouped(claims: Sequence[Claim]) -> dict[str, dict[str, Claim]]:
    """text -> reading -> claim, in the claims' order."""
    out: dict[str, dict[str, Claim]] = {}
    for c in claims:
        out.setdefault(c.text, {})[c.reading] = c
    return out


def claims_section(claims: Sequence[Claim], design: str = "crossed") -> str:
    rows = []
    for text, readings in grouped(claims).items():
        cells = []
        for reading in READINGS:
            c = readings.get(reading) or readings[GAIN]
            cells += [_cell(headline(c)), f"**{c.verdict}**"]
        rows.append(f"| {_cell(text)} | " + " | ".join(cells) + " |")
    return ("Each row: the deciding paired difference (method minus comparator, the claim's comparison that "
            f"decides it: interval from {interval_words(design)}, BH-adjusted p, the targets whose difference is positive, and the fixed-effect interval beside it) "
            "and the verdict, for each reading.\n\n"
            "| claim | discounted gain: deciding difference | verdict (gain) | success rate: deciding difference | "
            "verdict (success) |\n| --- | --- | --- | --- | --- |\n" + "\n".join(rows) + "\n")


def rules_of_claims(claims: Sequence[Claim]) -> str:
    """Per claim, the rule in words that decided it, and every comparison of each reading."""
    lines = ["## Each claim's rule and comparisons\n"]
    for text, readings in grouped(claims).items():
        gain = readings.get(GAIN) or next(iter(readings.values()))
        lines.append(f"**{_cell(text)}**. Rule: {gain.rule}.\n")
        for reading in READINGS:
            c = readings.get(reading)
            if c is not None and c.details:
                lines.append(f"- {reading}: " + "; ".join(c.details))
        lines.append("")
    return "\n".join(lines) + "\n"


def tost_section(claims: Sequence[Claim]) -> str:
    """The equivalence tests (claims with a margin), per reading."""
    tested = [c for c in claims if math.isfinite(c.margin)]
    if not tested:
        return ""
    lines = ["## Equivalence tests (TOST)\n",
             "| claim | reading | margin | verdict | pairs and windows |", "| --- | --- | --- | --- | --- |"]
    for c in tested:
        pieces = []
        for detail in c.details:  # "<pair>: <difference>; equivalence: <TOST>"
            head, _, test = detail.partition("; equivalence: ")
            pieces.append(f"{head.split(':')[0]}: {test}")
        lines.append(f"| {_cell(c.text)} | {c.reading} | ±{c.margin:g} | **{c.verdict}** | {_cell('<br>'.join(pieces))} |")
    return "\n".join(lines) + "\n\n"


def _short(c: Claim) -> str:
    """A verdict and, when the claim has one, its deciding difference with its interval."""
    if not math.isfinite(c.estimate):
        return f"**{c.verdict}**"
    return f"**{c.verdict}** ({c.estimate:+.4f} [{c.low:+.4f}, {c.high:+.4f}], {c.positive} of {c.targets} targets > 0)"


def verdicts_digest(claims: Sequence[Claim]) -> str:
    """The paper's claims (not the extra rows) with the verdict of each reading and its deciding
    difference, as a Markdown table: what the README's findings quote, generated from a
    summary.json's claims so that it cannot drift from the data."""
    rows = []
    for text, readings in grouped([c for c in claims if not c.extra]).items():
        cells = [_cell(_short(readings[r])) if r in readings else "—" for r in READINGS]
        rows.append(f"| {_cell(text)} | " + " | ".join(cells) + " |")
    return ("| claim | discounted gain | success rate |\n| --- | --- | --- |\n" + "\n".join(rows) + "\n")


__all__ = ["SUCCESS", "claims_section", "headline", "rules_of_claims", "tost_section", "verdicts_digest"]
