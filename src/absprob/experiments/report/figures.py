"""The figures of the reproduction as PNG files (matplotlib, Agg): the Fig. 10, 11 and 12
analogues with their 95% confidence bands, the two maps with their source and target goals
(Figs. 8 and 9) and the library sizes per δ beside the paper's. Every figure says in itself
what its bands or bars are and over how many executions and targets."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.ticker import FixedLocator, FuncFormatter, LogLocator, MaxNLocator, NullFormatter  # noqa: E402

from ...support import files  # noqa: E402
from ..run.config import GENERALIZED, NO_TRANSFER  # noqa: E402

LABELS = {GENERALIZED: "Generalized policy", NO_TRANSFER: "No transfer"}
# one colour and one line style per method, none shared
STYLES = {GENERALIZED: ("tab:red", "-"), NO_TRANSFER: ("black", ":"), "L0": ("tab:orange", (0, (5, 2))),
          "L25": ("tab:blue", "-."), "L50": ("tab:green", "--"), "L100": ("tab:purple", (0, (3, 1, 1, 1, 1, 1))),
          "LG": ("tab:brown", (0, (8, 2)))}
LABELS["LG"] = "Library of generalized policies (LG)"
# methods without a style of their own (e.g. another δ) take the next unused pair
SPARE_STYLES = [("tab:cyan", (0, (6, 1, 1, 1))), ("tab:olive", (0, (2, 2))),
                ("tab:pink", (0, (4, 1, 4, 4)))]
Y_LABEL = "c_k: cumulative average of discounted gains Σ γ^h r_h"
GAIN_RANGE = (0.0, 1.0)  # bands are cut to the range of a gain (docs/decisions.md)


def label(method: str) -> str:
    return LABELS.get(method, method)


def styles(methods: Sequence[str]) -> dict[str, tuple[str, object]]:
    """(colour, line style) per method: the fixed ones, then unused spare pairs in turn."""
    spare = itertools.cycle(SPARE_STYLES)
    return {m: STYLES[m] if m in STYLES else next(spare) for m in methods}


def log_episode_axis(ax, episodes: int) -> None:
    """Episodes 1..K on a log x-axis labelled 1, 10, 100, ... in plain numbers: the first episodes,
    where transfer matters, get as much room as the last decades."""
    ax.set_xscale("log")
    ax.set_xlim(1, max(episodes, 2))
    decades = [10**i for i in range(len(str(max(episodes, 1))))]
    ax.xaxis.set_major_locator(FixedLocator(decades + ([episodes] if episodes not in decades else [])))
    ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:,.0f}"))
    ax.xaxis.set_minor_locator(LogLocator(subs=tuple(range(2, 10))))
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("episode k (log scale)")


def _caption(fig, text: str) -> None:
    fig.text(0.01, 0.01, text, ha="left", va="bottom", fontsize=7, wrap=True)


def curves_figure(path: Path, bands: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]], title: str,
                  executions: int | None = None, targets: int | None = None) -> Path:
    """Fig. 10 / 12: c_k against k per method, with its 95% confidence band."""
    fig, ax = plt.subplots(figsize=(7.5, 5.0), dpi=110)
    for method, (colour, line) in styles(list(bands)).items():
        mean, lo, hi = bands[method]
        k = np.arange(1, len(mean) + 1)
        ax.plot(k, mean, linestyle=line, color=colour, label=label(method), lw=1.5)
        ax.fill_between(k, np.clip(lo, *GAIN_RANGE), np.clip(hi, *GAIN_RANGE), color=colour, alpha=0.18, lw=0)
    log_episode_axis(ax, max(len(b[0]) for b in bands.values()))
    ax.set_ylabel(Y_LABEL)
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    over = ""
    if executions is not None and targets is not None:
        over = (f" over {executions} executions per target x {targets} target{'s' if targets != 1 else ''} "
                f"(mean over targets, each weighing 1/{targets})")
    _caption(fig, f"Lines: mean c_k{over}. Shaded bands: 95% confidence intervals of that mean (Student t, "
                  "stratified over targets, Welch-Satterthwaite degrees of freedom), cut to [0, 1].")
    fig.tight_layout(rect=(0, 0.06, 1, 1))
    files.save_figure(fig, path)
    plt.close(fig)
    return path


MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*")


def source_count_figure(path: Path, ns: Sequence[int], points: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
                        episodes: int, target: str, executions: int | None = None,
                        same: Sequence[int] = (), title: str = "Fig. 11") -> Path:
    """Fig. 11: c_K after K episodes against the number of source tasks n, with 95% CIs: one
    marker per method and n, no lines (nothing was measured between two n values), the methods
    side by side at each n; ``same``: the n at which every method reuses the same policies."""
    fig, ax = plt.subplots(figsize=(7.5, 5.2), dpi=110)
    methods = list(points)
    position = np.arange(len(ns), dtype=float)  # evenly spaced: n = 1, 5, 20 as well as 1..20
    width = min(0.6, 0.15 * len(methods))
    for j, (method, (colour, _)) in enumerate(styles(methods).items()):
        mean, lo, hi = points[method]
        lo, hi = np.clip(lo, *GAIN_RANGE), np.clip(hi, *GAIN_RANGE)
        offset = position - width / 2 + width * (j + 0.5) / len(methods)
        ax.errorbar(offset, mean, yerr=[mean - lo, hi - mean], fmt=MARKERS[j % len(MARKERS)], linestyle="none",
                    color=colour, label=label(method), capsize=3, ms=5, lw=1.2)
    ax.set_xlabel("number of source tasks n")
    ax.set_ylabel(f"c_{episodes}: cumulative average of discounted gains\nafter {episodes} episodes")
    ax.set_title(f"{title} analogue: target {target}")
    ax.set_xticks(position, [str(n) for n in ns])
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3, axis="y")
    over = f" over {executions} executions" if executions is not None else ""
    note = ""
    if same:
        note = (f" At n = {', '.join(map(str, same))} every method reuses the very same policy (one source task: its "
                "own policy is the generalized policy and the only member of every library); the methods differ "
                "there only by their independent learning runs (each has its own seeds).")
    _caption(fig, f"Markers: mean c_{episodes}{over} on target {target}, side by side at each n (evenly spaced, "
                  "not to scale). Error bars: 95% confidence intervals of the mean (Student t), cut to [0, 1]." + note)
    fig.tight_layout(rect=(0, 0.09 if same else 0.05, 1, 1))
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def source_count_targets_figure(path: Path, ns: Sequence[int],
                                curves: Mapping[str, tuple[Mapping[str, np.ndarray], np.ndarray, np.ndarray, np.ndarray]],
                                episodes: int, title: str, band: str, executions: int | None = None,
                                same: Sequence[int] = ()) -> Path:
    """Fig. 11 over many targets, one panel per method: c_K against n on every target (thin
    lines) and the mean over targets (thick, one marker per n) with its 95% interval (``band``
    says which); ``curves[method] = (per-target values over n, mean, low, high)``."""
    methods = list(curves)
    fig, axes = plt.subplots(1, len(methods), figsize=(3.3 * len(methods) + 1.0, 4.6), dpi=110, sharey=True,
                             squeeze=False)
    x = np.asarray(ns, dtype=float)
    targets = max(len(curves[m][0]) for m in methods)
    for ax, (method, (colour, line)) in zip(axes[0], styles(methods).items()):
        per_target, mean, lo, hi = curves[method]
        for values in per_target.values():
            ax.plot(x, values, color=colour, lw=0.6, alpha=0.35)
        ax.fill_between(x, np.clip(lo, *GAIN_RANGE), np.clip(hi, *GAIN_RANGE), color=colour, alpha=0.22, lw=0)
        ax.plot(x, mean, color=colour, linestyle=line, lw=2.0, marker="o", ms=3.5)
        ax.set_title(label(method), fontsize=9)
        ax.set_xlabel("number of source tasks n")
        ax.xaxis.set_major_locator(MaxNLocator(integer=True))
        ax.grid(alpha=0.3)
    axes[0][0].set_ylabel(f"c_{episodes}: cumulative average of discounted gains\nafter {episodes} episodes")
    fig.suptitle(f"{title} analogue: {targets} target{'s' if targets != 1 else ''}", fontsize=11)
    over = f", {executions} executions per n and target" if executions is not None else ""
    note = ""
    if same:
        note = (f" At n = {', '.join(map(str, same))} every method reuses the very same policy; the methods differ "
                "there only by their independent learning runs.")
    _caption(fig, f"Thin lines: each target's mean c_{episodes} (mean over the orderings of the executions' mean{over}). "
                  f"Thick line: the mean over the {targets} targets, each weighing 1/{targets}; band: its 95% interval "
                  f"from {band}, cut to [0, 1]. Lines join the measured n; nothing was measured between them." + note)
    fig.tight_layout(rect=(0, 0.1, 1, 1))
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def sizes_figure(path: Path, measured: Mapping[str, float], paper: Mapping[str, int], n: int,
                 per_ordering: Mapping[str, Sequence[float]] | None = None) -> Path:
    """Library sizes after n sources per δ (mean over orderings, with each ordering's size
    and the range over them) beside the paper's."""
    names = list(measured)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(6.5, 4.4), dpi=110)
    spread = None
    if per_ordering:
        sizes = [np.asarray(per_ordering[m], dtype=float) for m in names]
        spread = [[measured[m] - s.min() for m, s in zip(names, sizes)], [s.max() - measured[m] for m, s in zip(names, sizes)]]
    count = len(next(iter(per_ordering.values()))) if per_ordering else None
    measured_label = f"measured: mean over {count} orderings (error bar: their range)" if count else "measured: mean over orderings"
    ax.bar(x - 0.2, [measured[m] for m in names], 0.4, yerr=spread, capsize=4, label=measured_label, color="tab:blue")
    if per_ordering:
        for i, m in enumerate(names):
            ax.plot(np.full(len(per_ordering[m]), x[i] - 0.2), per_ordering[m], "k.", ms=5,
                    label="one ordering" if i == 0 else None)
    ax.bar(x + 0.2, [paper.get(m, np.nan) for m in names], 0.4, label="paper", color="tab:orange")
    ax.set_xticks(x, names)
    ax.yaxis.set_major_locator(MaxNLocator(integer=True, steps=[1, 2, 5, 10]))  # sizes: whole numbers of policies
    ax.set_xlabel("library L<100·δ>: the similarity threshold δ of the library builder")
    ax.set_ylabel(f"library size after {n} source tasks")
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def sensitivity_figure(path: Path, panels: Mapping[str, Mapping[str, Mapping[str, tuple[float, float, float]]]],
                       runs: Sequence[str], episodes: int, names: Mapping[str, str] | None = None) -> Path:
    """The sensitivity study: c_K of each method per run with its 95% CI, one panel per
    experiment (``panels[title][method][run] = (mean, lo, hi)``). The runs are rows, read
    from the top, each labelled ``names[run]`` (e.g. "v1: learning.ties=first"), else by its key."""
    names = names or {}
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels) + 2.2, 0.32 * len(runs) + 1.9), dpi=110,
                             squeeze=False, sharey=True)
    y = np.arange(len(runs))
    handles = []
    for ax, (title, methods) in zip(axes[0], panels.items()):
        height = 0.8 / max(1, len(methods))
        for j, (method, values) in enumerate(methods.items()):
            colour, _ = STYLES.get(method, (None, "-"))
            points = np.array([values.get(r, (np.nan, np.nan, np.nan)) for r in runs], dtype=float)
            offset = y - 0.4 + height * (j + 0.5)
            drawn = ax.errorbar(points[:, 0], offset, xerr=[points[:, 0] - points[:, 1], points[:, 2] - points[:, 0]],
                                fmt="o", ms=3, color=colour, label=label(method), capsize=2, lw=1)
            if ax is axes[0][0]:
                handles.append(drawn)
        ax.set_yticks(y, [names.get(r, r) for r in runs], fontsize=8)
        ax.set_ylim(len(runs) - 0.5, -0.5)  # the first run on top
        for edge in y[:-1] + 0.5:
            ax.axhline(edge, color="grey", lw=0.3, alpha=0.5)
        ax.set_xlabel(f"c_{episodes} (mean over targets, 95% CI)")
        ax.set_title(title)
        ax.grid(alpha=0.3, axis="x")
    fig.legend(handles=handles, loc="lower center", ncol=min(len(handles), 7), fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def choice_figure(path: Path, curves: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray, float]], title: str,
                  last: int, executions: int, targets: int, orderings: int) -> Path:
    """Which policy PRQ-learning chooses, one panel per method: per episode the probability of
    choosing π_l, the cell's most chosen member and its other members, pooled over the cells
    (targets, orderings) and their executions, beside the uniform level 1/(m+1);
    ``curves[method] = (π_l, most chosen, others, uniform)``."""
    methods = list(curves)
    columns = min(3, len(methods))
    rows = -(-len(methods) // columns)
    fig, axes = plt.subplots(rows, columns, figsize=(3.4 * columns + 0.6, 3.2 * rows + 0.9), dpi=110, sharey=True,
                             squeeze=False)
    for ax, method in zip(axes.flat, methods):
        own, top, others, uniform = curves[method]
        k = np.arange(1, len(own) + 1)
        ax.plot(k, own, color="black", lw=1.4, label="π_l (Q-learning's own)")
        ax.plot(k, top, color="tab:red", lw=1.4, ls="--", label=f"most chosen member (last {last} episodes)")
        ax.plot(k, others, color="tab:blue", lw=1.0, ls=":", label="the other members")
        ax.axhline(uniform, color="grey", lw=0.8, ls="-.", label="uniform 1/(m+1)")
        log_episode_axis(ax, len(own))
        decades = [10**i for i in range(len(str(len(own))))]
        if len(own) < 3 * decades[-1]:  # a narrow panel: K's label would overlap the last decade's
            ax.xaxis.set_major_locator(FixedLocator(decades))
        ax.set_ylim(0.0, 1.0)
        ax.set_title(label(method), fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(methods):]:
        ax.set_visible(False)
    for ax in axes[:, 0]:
        ax.set_ylabel("probability of choosing")
    axes.flat[0].legend(loc="upper right", fontsize=6.5)
    fig.suptitle(title, fontsize=10)
    _caption(fig, f"Per episode k, PRQ-learning's probability of choosing each option, pooled over {targets} "
                  f"target{'s' if targets != 1 else ''}, {orderings} ordering{'s' if orderings != 1 else ''} and "
                  f"{executions} executions per target (each execution weighs the same): π_l, the policy being "
                  "learned; the member (a reused policy) of the largest summed probability over a cell's last "
                  f"{last} episodes, chosen per cell, not per execution; all other members together. The uniform "
                  "level is 1/(m+1) for the cell's m reused policies, pooled likewise.")
    fig.tight_layout(rect=(0, 0.08 if rows == 1 else 0.05, 1, 1))
    files.save_figure(fig, path)
    plt.close(fig)
    return path
