"""Readings of a transfer experiment beside c_K and the success rate: the mean steps per
episode and the final greedy policy's W/W* on the target, per method, each the mean over
targets with a stratified bootstrap 95% interval (significance.stratified_bootstrap_ci)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .significance import stratified_bootstrap_ci

READINGS = {"episode_steps": "steps per episode", "greedy_ratio": "greedy W/W*"}
MISSING = ("not recorded: these cells were stored before the readings existed; delete the folder's cells/ "
           "(or choose a new --out) to compute them")


def per_execution(results: list[Any], name: str) -> np.ndarray | None:
    """The reading ``name`` of every execution of the results, or None when one lacks it."""
    arrays = [getattr(r, name) for r in results]
    return None if any(a is None for a in arrays) else np.concatenate(arrays)


def readings(exp, groups) -> dict[str, dict[str, tuple[float, float, float] | None]]:
    """Per method, per reading: (mean, lo, hi) over the targets, or None when not recorded."""
    out: dict[str, dict[str, tuple[float, float, float] | None]] = {}
    for m in exp.methods:
        values = {}
        for name in READINGS:
            per_target = [getattr(groups[(m, exp.n, t)], name) for t in exp.targets]
            values[name] = None if any(v is None for v in per_target) else stratified_bootstrap_ci(per_target)
        out[m] = values
    return out


def section(exp, groups) -> tuple[str, dict[str, dict[str, Any]]]:
    """The Markdown table of the readings and their numbers for summary.json."""
    table = readings(exp, groups)
    if any(v is None for values in table.values() for v in values.values()):
        return f"Steps per episode and the final greedy policy's W/W*: {MISSING}.\n", {}
    rows = "\n".join(f"| {m} | " + " | ".join(_cell(v) for v in values.values()) + " |" for m, values in table.items())
    header = " | ".join(f"{label} | 95% CI" for label in READINGS.values())
    text = ("Steps per episode (an episode that misses the goal counts its H steps) and W/W* of the greedy policy "
            "of each execution's final Q on its target (exact evaluation), each the mean over targets with a "
            f"stratified bootstrap 95% CI:\n\n| method | {header} |\n|{' --- |' * (1 + 2 * len(READINGS))}\n{rows}\n")
    numbers = {m: {k: dict(zip(("mean", "lo", "hi"), v)) for k, v in values.items() if v is not None}
               for m, values in table.items()}
    return text, numbers


def _cell(value: tuple[float, float, float] | None) -> str:
    assert value is not None
    return f"{value[0]:.4g} | [{value[1]:.4g}, {value[2]:.4g}]"
