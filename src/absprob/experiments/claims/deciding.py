"""Each claim's deciding quantity per target: the paired difference a verdict of a transfer
experiment turns on, kept per target and library ordering so a study can pool it across runs
(factorial design points, goal placements) with targets and orderings as random effects.

The claims are read from their declarations (:class:`.transfer_claims.EveryPairAbove`: the pairs
each compares and where), so this module names no claim. Every pair the claim declares is kept,
none chosen on the data: a study compares a pair's values between runs, and a pair chosen as the
smallest on each run would make it compare different quantities from run to run. A pair's
per-target value is its method minus its comparator on each target, per ordering (each
ordering's mean over its executions; no transfer uses no knowledge, so its mean over all its
executions stands for every ordering). The report's deciding quantity of the claim is the
smallest of the pairs' means over targets and orderings (when the executions are spread evenly
over the orderings): :func:`decisive` finds that pair, for display only.

Both readings: the gain (c_K, or c_k at the end of the declared window starting at episode 1)
and the success rate (the share of all episodes that reached the goal, or of those of that
window).

Claims whose deciding quantity is not a per-target difference (an episode number, a share of
tests, the largest p of a family, Fig. 11's single target) have no entry.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any, Mapping

import numpy as np

from .record import GAIN, READINGS
from .transfer_claims import ALL_EPISODES, CLAIMS, COMMON, EveryPairAbove
from ..run.config import NO_TRANSFER
from ..run.runner import RunSummary
from ..run.store import CellResult
from ..methods import paper_only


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


def _every_pair(means, pairs: list[tuple[str, str]]) -> dict[str, Any]:
    """Every declared pair (method, comparator) with its per-target values, in the declaration's order."""
    return {"pairs": [{"method": m, "comparator": c, "per_target": _difference(means, m, c)} for m, c in pairs]}


def pairs_of(entry: Mapping[str, Any]) -> list[dict[str, Any]]:
    """The pairs of one claim's entry: ``{"pairs": [...]}``, or the one pair of an entry written
    before every pair was kept (``{method, comparator, per_target}``: the run's smallest)."""
    return list(entry["pairs"]) if "pairs" in entry else [dict(entry)]


def pair_name(pair: Mapping[str, Any]) -> str:
    """``method − comparator`` of one pair."""
    return f"{pair['method']} − {pair['comparator']}"


def decisive(entry: Mapping[str, Any]) -> dict[str, Any]:
    """The pair with the smallest mean over targets (orderings weighted equally): the one the
    report's verdict of the claim turns on in that run."""
    return min(pairs_of(entry), key=lambda p: _mean(p["per_target"]))


def deciding_values(run: RunSummary) -> dict[str, dict[str, Any]]:
    """claim → {pairs: [{method, comparator, per_target: target → per-ordering differences}]} for
    every claim of Fig. 10 and 12 whose deciding quantity is a per-target difference, on both
    readings (a claim's key names the success-rate reading as the report's claims do)."""
    out: dict[str, dict[str, Any]] = {}
    for reading in READINGS:
        suffix = "" if reading == GAIN else f" [{reading}]"
        out.update({claim + suffix: entry for claim, entry in _reading_values(run, reading).items()})
    return out


def _reading_values(run: RunSummary, reading: str) -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    config = run.config
    K = config.learning.episodes
    early = next((b for a, b in config.evaluation.windows_for(K) if a == 1), None)
    for exp in config.named():
        if exp.kind.name != "transfer":
            continue
        methods = paper_only(exp.record).methods  # the claims judge the paper's methods
        means: dict[int | None, Any] = {}
        for claim in CLAIMS.get(exp.title, COMMON):
            if not isinstance(claim, EveryPairAbove):
                continue
            pairs = claim.pairs(methods)
            if not pairs or (claim.at != ALL_EPISODES and early is None):
                continue
            at = None if claim.at == ALL_EPISODES else early
            if at not in means:
                means[at] = ordering_means(run, exp.name, at, reading)
            if means[at] is not None:  # None never: every cell keeps its declared windows
                out[f"{exp.title}: {claim.title(K, early)}"] = _every_pair(means[at], pairs)
    return out
