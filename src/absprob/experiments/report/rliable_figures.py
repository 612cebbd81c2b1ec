"""The rliable measures as PNG figures (matplotlib, Agg), in the conventions of figures.py: one
colour per method, and a caption in each figure saying what its intervals are, over how many
runs and tasks, from how many resamples. The numbers come from inference.py's wrappers."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...support import files  # noqa: E402
from .figures import _caption, label, styles  # noqa: E402
from ..stats.inference import Resampling  # noqa: E402

SCORE = "normalised score c_K / (W*/γ)"  # c_K over the target's best expected gain


def _bootstrap(resampling: Resampling, runs: int, tasks: int, independent: bool = False) -> str:
    resampled = ("the runs of each method resampled apart within each task" if independent
                 else "runs resampled within each task, the tasks kept")
    return (f"{100 * resampling.level:g} % percentile intervals of rliable's stratified bootstrap ({resampled}; "
            f"{resampling.resamples:,} resamples, seed {resampling.seed}) over {runs} runs x {tasks} tasks.")


def _save(fig: Any, path: Path, bottom: float) -> Path:
    """Lay the figure out above its caption (``bottom``: the caption's share of the height), write it, close it."""
    fig.tight_layout(rect=(0, bottom, 1, 1))
    files.save_figure(fig, path)
    plt.close(fig)
    return path


def iqm_figure(path: Path, intervals: Mapping[str, tuple[float, float, float]], resampling: Resampling,
               runs: int, tasks: int, score: str = SCORE) -> Path:
    """The interquartile mean of each method with its interval, one row per method (the first on top)."""
    methods = list(intervals)
    fig, ax = plt.subplots(figsize=(6.5, 0.45 * len(methods) + 1.8), dpi=110)
    for row, (method, (colour, _)) in enumerate(styles(methods).items()):
        iqm, low, high = intervals[method]
        ax.errorbar([iqm], [row], xerr=[[iqm - low], [high - iqm]], fmt="o", color=colour, capsize=4, ms=5, lw=1.5)
    ax.set_yticks(np.arange(len(methods)), [label(m) for m in methods], fontsize=8)
    ax.set_ylim(len(methods) - 0.5, -0.5)
    ax.set_xlabel(f"IQM of the {score}")
    ax.set_title("Interquartile mean (rliable)")
    ax.grid(alpha=0.3, axis="x")
    _caption(fig, "Markers: the interquartile mean (the mean of the middle 50 % of all runs' scores over all tasks). "
                  "Bars: " + _bootstrap(resampling, runs, tasks))
    return _save(fig, path, bottom=0.1)


def profile_figure(path: Path, profiles: Mapping[str, tuple[np.ndarray, np.ndarray, np.ndarray]],
                   thresholds: np.ndarray, resampling: Resampling, runs: int, tasks: int, score: str = SCORE) -> Path:
    """Performance profiles: the share of runs (over all tasks) whose score exceeds τ, against τ."""
    tau = np.asarray(thresholds, dtype=np.float64)
    fig, ax = plt.subplots(figsize=(7.0, 4.8), dpi=110)
    for method, (colour, line) in styles(list(profiles)).items():
        profile, low, high = profiles[method]
        ax.plot(tau, profile, color=colour, linestyle=line, lw=1.5, label=label(method))
        ax.fill_between(tau, low, high, color=colour, alpha=0.18, lw=0)
    ax.set_xlabel(f"threshold τ of the {score}")
    ax.set_ylabel("share of runs with score > τ")
    ax.set_ylim(-0.02, 1.02)
    ax.set_title("Performance profiles (rliable score distributions)")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    _caption(fig, "Lines: the share of all runs' scores, pooled over the tasks, above each threshold. "
                  "Shaded bands: " + _bootstrap(resampling, runs, tasks))
    return _save(fig, path, bottom=0.08)


def improvement_figure(path: Path, probabilities: Mapping[str, tuple[float, float, float]], method: str,
                       resampling: Resampling, runs: int, tasks: int) -> Path:
    """P(method > X) for each other method X with its interval; 0.5 marks no improvement."""
    others = list(probabilities)
    colours = styles([method, *others])
    fig, ax = plt.subplots(figsize=(6.5, 0.45 * len(others) + 1.8), dpi=110)
    for row, other in enumerate(others):
        p, low, high = probabilities[other]
        ax.errorbar([p], [row], xerr=[[p - low], [high - p]], fmt="o", color=colours[other][0], capsize=4, ms=5, lw=1.5)
    ax.axvline(0.5, color="grey", lw=1, linestyle="--")
    ax.set_yticks(np.arange(len(others)), [f"{label(method)} > {label(o)}" for o in others], fontsize=8)
    ax.set_ylim(len(others) - 0.5, -0.5)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel("probability of improvement P(X > Y)")
    ax.set_title("Probability of improvement (rliable)")
    ax.grid(alpha=0.3, axis="x")
    _caption(fig, "Markers: the probability that a run of the first method scores above a run of the second on a task "
                  "(ties count 1/2), averaged over the tasks; 0.5 (dashed) is no improvement. Bars: "
                  + _bootstrap(resampling, runs, tasks, independent=True))
    return _save(fig, path, bottom=0.12)
