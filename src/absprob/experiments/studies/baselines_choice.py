"""Which policy PRQ-learning chooses in the baselines run: the pooled choice curves of every
method that reuses policies (stats/choice.py says how they are pooled), kept compact in the
data file, drawn one panel per method and quoted at a few episodes. They show how the choice is
spread; they measure no effect of the choice on the gains."""

from __future__ import annotations

from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...support import files  # noqa: E402
from ..methods import ORACLE, library_name, parse_method  # noqa: E402
from ..report.figures import log_episode_axis  # noqa: E402
from ..stats.choice import LAST, pooled, quoted_episodes  # noqa: E402

EVERY = 10
"""The data file keeps each curve at episodes 1 to EVERY, then at every EVERY-th episode and the
quoted ones (the figure's axis is logarithmic: the first decade gets as much room as the last)."""
ROUND = 4
"""Decimals of the probabilities kept."""
CURVES = ("own", "most_chosen", "others")
"""π_l, the cell's most chosen member, its other members (stats.choice.ChoiceCurves)."""
NOT_RECORDED = "not recorded (the run's cells were stored without their choice probabilities)"


def sampled_episodes(episodes: int) -> list[int]:
    """1 to EVERY, every EVERY-th episode after, and the quoted episodes (1-based, ascending)."""
    return sorted({*range(1, min(EVERY, episodes) + 1), *range(EVERY, episodes + 1, EVERY), *quoted_episodes(episodes)})


def collect_choice(results: Sequence[tuple[str, int, np.ndarray | None]], methods: Sequence[str],
                   episodes: int) -> dict[str, Any] | None:
    """{"episodes", "quoted", "last", "methods": {method: {"own", "most_chosen", "others" (at
    "episodes"), "uniform", "options", "cells", "executions"}}} of the cells given as (method,
    executions, choice), for each of ``methods`` that has cells; None when a cell of one of them
    lacks its choice probabilities."""
    at = np.array(sampled_episodes(episodes)) - 1
    last = min(LAST, episodes)
    out: dict[str, Any] = {}
    for m in methods:
        cells = [(n, c) for name, n, c in results if name == m]
        if not cells:
            continue
        if any(c is None for _, c in cells):
            return None
        curves = pooled([(n, c) for n, c in cells if c is not None], last)
        out[m] = {"own": _rounded(curves.own[at]), "most_chosen": _rounded(curves.top[at]),
                  "others": _rounded(curves.others[at]), "uniform": round(curves.uniform, ROUND),
                  "options": round(curves.options, ROUND), "cells": curves.cells, "executions": curves.executions}
    return {"episodes": [int(k) + 1 for k in at], "quoted": list(quoted_episodes(episodes)), "last": last,
            "methods": out}


def _rounded(values: np.ndarray) -> list[float]:
    return [round(float(v), ROUND) for v in values]


def at(choice: dict[str, Any], method: str, episode: int) -> dict[str, float]:
    """The three probabilities of ``method`` at a kept episode."""
    i = choice["episodes"].index(episode)
    return {c: choice["methods"][method][c][i] for c in CURVES}


def grid(methods: Sequence[str], deltas: Sequence[float], sources: int) -> tuple[list[str], list[str]]:
    """(rows, columns) of the figure: a row per policy set (generalized, each L<100δ>, any other
    kind by its name), a column per selector or variant ("" for the configuration's selector)."""
    rows: list[str] = []
    columns: list[str] = []
    for m in methods:
        r, c = _place(m, deltas, sources)
        rows += [r] if r not in rows else []
        columns += [c] if c not in columns else []
    return rows, columns


def _place(method: str, deltas: Sequence[float], sources: int) -> tuple[str, str]:
    m = parse_method(method, deltas, sources)
    if m.delta is None and m.kind != "generalized":
        return method, ""
    row = "generalized" if m.delta is None else library_name(m.delta)
    return row, m.selector if m.selector is not None else ORACLE if m.kind == ORACLE else ""


def figure(path: Any, choice: dict[str, Any], deltas: Sequence[float], sources: int, title: str) -> Any:
    """One panel per method, rows by policy set and columns by selector: per episode the
    probability of choosing π_l, the most chosen member and the other members, and 1/(m+1)."""
    methods = list(choice["methods"])
    rows, columns = grid(methods, deltas, sources)
    fig, axes = plt.subplots(len(rows), len(columns), figsize=(2.9 * len(columns) + 0.6, 2.3 * len(rows) + 1.0),
                             dpi=100, sharey=True, sharex=True, squeeze=False)
    for ax in axes.flat:
        ax.set_visible(False)
    k = np.array(choice["episodes"])
    for m in methods:
        r, c = _place(m, deltas, sources)
        ax = axes[rows.index(r), columns.index(c)]
        ax.set_visible(True)
        curves = choice["methods"][m]
        ax.plot(k, curves["own"], color="black", lw=1.3, label="π_l (Q-learning's own)")
        ax.plot(k, curves["most_chosen"], color="tab:red", lw=1.3, ls="--",
                label=f"most chosen member (last {choice['last']} episodes)")
        ax.plot(k, curves["others"], color="tab:blue", lw=1.0, ls=":", label="the other members")
        ax.axhline(curves["uniform"], color="grey", lw=0.8, ls="-.", label="uniform 1/(m+1)")
        log_episode_axis(ax, int(k[-1]))
        ax.set_ylim(0.0, 1.0)
        ax.set_title(m, fontsize=9)
        ax.grid(alpha=0.3)
    first = _place(methods[0], deltas, sources)
    axes[rows.index(first[0]), columns.index(first[1])].legend(loc="upper right", fontsize=6)
    for ax in axes[:, 0]:
        ax.set_ylabel("probability of choosing")
    for ax in axes[:-1].flat:
        ax.set_xlabel("")
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    files.atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=100))
    plt.close(fig)
    return path


def table(choice: dict[str, Any]) -> str:
    """Per method, m+1 and the three probabilities at each quoted episode."""
    quoted = choice["quoted"]
    head = (f"| method | m+1 | 1/(m+1) | {' | '.join(f'k = {k}' for k in quoted)} |\n"
            f"|{' --- |' * (3 + len(quoted))}\n")
    rows = []
    for m, c in choice["methods"].items():
        cells = " | ".join("{own:.3f} / {most_chosen:.3f} / {others:.3f}".format(**at(choice, m, k)) for k in quoted)
        rows.append(f"| {m} | {c['options']:.2f} | {c['uniform']:.3f} | {cells} |")
    return head + "\n".join(rows) + "\n"
