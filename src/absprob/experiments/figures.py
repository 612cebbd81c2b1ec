"""The figures of the reproduction as PNG files (matplotlib, Agg): the Fig. 10, 11 and 12
analogues with 95% confidence bands labelled as in the paper, the two maps with their source
and target goals (Figs. 8 and 9) and the library sizes per δ beside the paper's."""

from __future__ import annotations

from pathlib import Path
from typing import Mapping, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .. import files  # noqa: E402
from ..domains.navigation import load_map  # noqa: E402
from ..render import GOAL_COLOURS, map_rgb, save_png  # noqa: E402
from .config import GENERALIZED, NO_TRANSFER  # noqa: E402

LABELS = {GENERALIZED: "Generalized policy", NO_TRANSFER: "No transfer"}
STYLES = {GENERALIZED: ("tab:red", "-"), NO_TRANSFER: ("black", ":"), "L0": ("tab:gray", "--"),
          "L25": ("tab:blue", "-."), "L50": ("tab:green", "--"), "L100": ("tab:purple", "-.")}


def label(method: str) -> str:
    return LABELS.get(method, method)


def curves_figure(path: Path, bands: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]], title: str) -> Path:
    """Fig. 10 / 12: c_k against k per method, with its 95% confidence band."""
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for method, (mean, lo, hi) in bands.items():
        colour, line = STYLES.get(method, (None, "-"))
        k = np.arange(1, len(mean) + 1)
        ax.plot(k, mean, line, color=colour, label=label(method), lw=1.4)
        ax.fill_between(k, lo, hi, color=colour, alpha=0.2, lw=0)
    ax.set_xscale("log")
    ax.set_xlabel("Episodes")
    ax.set_ylabel("Cumulative average of rewards")
    ax.set_title(title)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def source_count_figure(path: Path, ns: Sequence[int], points: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
                        episodes: int, target: str) -> Path:
    """Fig. 11: c_K after K episodes against the number of source tasks n, with 95% CIs."""
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=110)
    for method, (mean, lo, hi) in points.items():
        colour, line = STYLES.get(method, (None, "-"))
        ax.errorbar(ns, mean, yerr=[mean - lo, hi - mean], fmt="o" + line, color=colour, label=label(method),
                    capsize=3, ms=4, lw=1.2)
    ax.set_xlabel("Number of source tasks (n)")
    ax.set_ylabel(f"Cumulative average of rewards after {episodes} episodes")
    ax.set_title(f"Fig. 11 analogue: target {target}")
    ax.set_xticks(list(ns))
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def sizes_figure(path: Path, measured: Mapping[str, float], paper: Mapping[str, int], n: int) -> Path:
    """Library sizes after n sources per δ (mean over orderings) beside the paper's."""
    names = list(measured)
    x = np.arange(len(names))
    fig, ax = plt.subplots(figsize=(5.5, 3.8), dpi=110)
    ax.bar(x - 0.2, [measured[m] for m in names], 0.4, label="measured (mean over orderings)", color="tab:blue")
    ax.bar(x + 0.2, [paper.get(m, np.nan) for m in names], 0.4, label="paper", color="tab:orange")
    ax.set_xticks(x, names)
    ax.set_ylabel(f"library size after {n} source tasks")
    ax.legend(fontsize=8)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def map_figure(path: Path, map_name: str, goals: Sequence[str]) -> Path:
    """Fig. 8 / 9 analogue: the map with the goals used (blue sources, green targets)."""
    navmap = load_map(map_name)
    markers = {}
    for name in goals:
        g = navmap.goal(name)
        markers[g.cell] = (GOAL_COLOURS[g.role], "square")
    save_png(map_rgb(navmap, markers=markers, cell_pixels=14), path)
    return path
