"""Which policy PRQ-learning chooses in a transfer experiment, per episode, in REPORT.md: a
figure per method that reuses policies and a table of the probabilities at a few episodes
(stats/choice.py says how they are pooled). It shows how the choice is spread; it measures no
effect of the choice on the gains."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ..run.runner import RunSummary
from ..stats.choice import LAST, ChoiceCurves, pooled, quoted_episodes
from .figures import choice_figure, label

MISSING = ("not recorded: some of these cells were stored before they kept their choice probabilities; run the "
           "same command again to compute them")


def choice_curves(run: RunSummary, experiment: str, exp: Any) -> dict[str, ChoiceCurves | None]:
    """Per method of ``exp`` that reuses policies, its pooled curves, or None when a cell of
    it lacks its choice probabilities."""
    out: dict[str, ChoiceCurves | None] = {}
    for m in exp.methods:
        if not run.config.method(m).uses_knowledge:
            continue
        cells = [r for c, r in run.results.items()
                 if c.experiment == experiment and c.method == m and c.n == exp.n and c.target in exp.targets]
        kept = [(r.count, r.choice) for r in cells if r.choice is not None]
        out[m] = pooled(kept, min(LAST, len(kept[0][1]))) if kept and len(kept) == len(cells) else None
    return out


def choice_section(run: RunSummary, experiment: str, exp: Any, title: str, stem: str, figures: Path
                   ) -> tuple[str, dict[str, Any]]:
    """The Markdown text (figure and table) and the numbers for summary.json."""
    curves = choice_curves(run, experiment, exp)
    if not curves:
        return "", {}
    if any(c is None for c in curves.values()):
        return f"Which policy PRQ-learning chooses: {MISSING}.\n", {}
    shown = {m: c for m, c in curves.items() if c is not None}
    episodes = len(next(iter(shown.values())).own)
    last = min(LAST, episodes)
    orderings = len({c.ordering for c in run.results if c.experiment == experiment})
    png = choice_figure(figures / f"{stem}_choice.png", {m: (c.own, c.top, c.others, c.uniform) for m, c in shown.items()},
                        f"{title} analogue: which policy PRQ-learning chooses", last, exp.executions, len(exp.targets),
                        orderings)
    quoted = quoted_episodes(episodes)
    numbers = {"last": last, "episodes": list(quoted),
               "methods": {m: {"options": c.options, "uniform": c.uniform, "cells": c.cells, "executions": c.executions,
                               "at": {str(k): c.at(k) for k in quoted}} for m, c in shown.items()}}
    header = " | ".join(f"k = {k}" for k in quoted)
    rows = "\n".join(f"| {label(m)} | {c.options:.2f} | {c.uniform:.3f} | "
                     + " | ".join("{own:.3f} / {most_chosen:.3f} / {others:.3f}".format(**c.at(k)) for k in quoted) + " |"
                     for m, c in shown.items())
    text = (f"![{title} choice](figures/{png.name})\n\n"
            "Which policy PRQ-learning chooses: per episode k, the probability of choosing π_l (the policy being "
            "learned, Q-learning's own) / the cell's most chosen member (the reused policy of the largest summed "
            f"probability over the cell's last {last} episodes, one per cell, not per execution) / all its other "
            f"members together, pooled over the targets, the orderings and the executions ({exp.executions} per "
            "target, each weighing the same); m+1 is the number of options (the m reused policies and π_l) and "
            "1/(m+1) the uniform level, both pooled likewise. These are the probabilities of the choice (the softmax "
            "of W_k; 0 or 1 under the ucb and thompson selectors), not the gains they lead to.\n\n"
            f"| method | m+1 | 1/(m+1) | {header} |\n|{' --- |' * (3 + len(quoted))}\n{rows}\n")
    return text, numbers
