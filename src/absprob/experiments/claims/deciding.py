"""Each claim's deciding quantity per target: the paired difference a verdict of Fig. 10 or 12
turns on, kept per target and library ordering so a study can pool it across runs (factorial
design points, goal placements) with targets and orderings as random effects.

A claim's deciding quantity compares methods, e.g. "the smallest c_K margin of a transfer method
over no transfer". Which method it names is chosen the way the report chooses it, on the means
over targets of this run (the method with the smallest margin, the best other method); the
per-target value is then that method minus its comparator on each target, per ordering (each
ordering's mean over its executions; no transfer uses no knowledge, so its mean over all its
executions stands for every ordering). Its mean over targets and orderings is the claim's
deciding quantity of the run when the executions are spread evenly over the orderings.

Both readings: the gain (c_K, or c_10 early) and the success rate (the share of all episodes
that reached the goal, or of the first 10 over the declared window [1, 10]).

Claims whose deciding quantity is not a per-target difference (an episode number, a share of
tests, Fig. 11's single target) have no entry.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any, Mapping

import numpy as np

from .record import GAIN, READINGS
from ..run.config import GENERALIZED, NO_TRANSFER
from ..run.runner import RunSummary
from ..run.store import CellResult
from ..methods import paper_only

EARLY = 10  # "early": c_10, as in the report


def _cell_total(result: CellResult, reading: str, at: int | None) -> tuple[float, int] | None:
    """(sum over the cell's executions, their count) of c_at (c_K when None) on the gain, or of
    the share of successes over all episodes (``at`` None) or over the window [1, at]; None when
    the cell kept no such window."""
    if reading == GAIN:
        value = result.mean[-1] if at is None else result.mean[at - 1]
        return float(value) * result.count, result.count
    if at is None:
        return float(result.success.sum()), len(result.success)
    windows = [tuple(w) for w in np.asarray(result.windows).tolist()]
    if (1, at) not in windows:
        return None
    column = result.window_success[:, windows.index((1, at))]
    return float(column.sum()), len(column)


def ordering_means(run: RunSummary, experiment: str, at: int | None,
                   reading: str = GAIN) -> dict[str, dict[str, list[float]]] | None:
    """method → target → per ordering the mean over its executions of c_at (c_K when None), or
    of the success rate; None when a cell lacks the success rate's window [1, at]."""
    sums: dict[tuple[str, str, int], list[float]] = defaultdict(lambda: [0.0, 0.0])
    for cell, result in run.results.items():
        if cell.experiment != experiment:
            continue
        total = _cell_total(result, reading, at)
        if total is None:
            return None
        acc = sums[(cell.method, cell.target, cell.ordering)]
        acc[0] += total[0]
        acc[1] += total[1]
    out: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    for (method, target, _), (total_sum, count) in sorted(sums.items()):  # orderings in index order
        out[method][target].append(total_sum / count)
    return out


def _difference(means: Mapping[str, Mapping[str, list[float]]], method: str, comparator: str) -> dict[str, list[float]]:
    """target → per ordering, method minus comparator (paired by ordering unless the comparator is no transfer)."""
    out = {}
    for t, values in means[method].items():
        other = means[comparator][t]
        out[t] = [v - float(np.mean(other)) if comparator == NO_TRANSFER else v - w for v, w in zip(values, other)]
    return out


def _mean(diff: Mapping[str, list[float]]) -> float:
    return float(np.mean([np.mean(v) for v in diff.values()]))


def _smallest(means, pairs: list[tuple[str, str]]) -> dict[str, Any]:
    """The pair (method, comparator) with the smallest mean difference, and its per-target values."""
    diffs = {pair: _difference(means, *pair) for pair in pairs}
    pair = min(pairs, key=lambda p: _mean(diffs[p]))
    return {"method": pair[0], "comparator": pair[1], "per_target": diffs[pair]}


def deciding_values(run: RunSummary) -> dict[str, dict[str, Any]]:
    """claim → {method, comparator, per_target: target → per-ordering differences} for every claim
    of Fig. 10 and 12 whose deciding quantity is a per-target difference, on both readings (a
    claim's key names the success-rate reading as the report's claims do)."""
    out: dict[str, dict[str, Any]] = {}
    for reading in READINGS:
        suffix = "" if reading == GAIN else f" [{reading}]"
        out.update({claim + suffix: entry for claim, entry in _reading_values(run, reading).items()})
    return out


def _reading_values(run: RunSummary, reading: str) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    config = run.config
    for experiment, name in (("10", "Fig. 10"), ("12", "Fig. 12")):
        if experiment not in config.experiments:
            continue
        exp = paper_only(getattr(config, f"fig{experiment}"))  # the claims judge the paper's methods
        K = config.learning.episodes
        methods = list(exp.methods)
        final = ordering_means(run, experiment, None, reading)
        if final is None:  # never: every cell has its final gain and success rate
            continue
        early = ordering_means(run, experiment, EARLY, reading) if K >= EARLY else None
        transfer = [m for m in methods if m != NO_TRANSFER]
        if NO_TRANSFER in methods and transfer:
            if early is not None:
                out[f"{name}: every transfer method beats no transfer early (c_{EARLY})"] = _smallest(
                    early, [(m, NO_TRANSFER) for m in transfer])
            out[f"{name}: every transfer method beats no transfer on average (c_{K})"] = _smallest(
                final, [(m, NO_TRANSFER) for m in transfer])
        if GENERALIZED in methods and len(methods) > 1:
            others = [m for m in methods if m != GENERALIZED]
            best = max(others, key=lambda m: np.mean([np.mean(v) for v in final[m].values()]))
            out[f"{name}: the generalized policy is best on average (c_{K})"] = {
                "method": GENERALIZED, "comparator": best, "per_target": _difference(final, GENERALIZED, best)}
        if name == "Fig. 10" and "L0" in methods and len(transfer) > 1:
            others = [(m, "L0") for m in transfer if m != "L0"]
            if early is not None:
                out[f"Fig. 10: L0 is the weakest transfer method (c_{EARLY})"] = _smallest(early, others)
            out[f"Fig. 10: L0 is the weakest transfer method (c_{K})"] = _smallest(final, others)
        if name == "Fig. 12" and all(m in methods for m in ("L25", "L50", "L100")):
            out["Fig. 12: L25 slightly better than L50 and L100"] = _smallest(
                final, [("L25", m) for m in ("L50", "L100")])
    return out
