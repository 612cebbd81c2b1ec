"""The population study's numbers: per building the generalized-minus-best-library gap, the
gap's distribution over buildings, and the similarity of each building's targets to its sources.

The best library without selection bias. A building's orderings split in two halves by index:
the even-indexed ones (0, 2, ...) choose, the odd-indexed ones judge. The comparator of a
building is the paper's library (L0, L25, L50, L100) with the highest mean on the choosing
orderings (mean over targets of the mean over those orderings; a tie goes to the first in that
order); the gap is the generalized policy minus that library on the judging orderings only, so
the choice never sees the executions that measure it. The split is by ordering, not within
one: both halves of an ordering would share its libraries (one permutation of the sources
builds them for every execution), so a library that is lucky in one ordering would be lucky on
both sides and the choice would still be judged on what chose it.

Intervals. Within a building the orderings are crossed with the targets: a building's run
draws one permutation of its sources per ordering and builds each ordering's libraries and
generalized policy from it for every target (``cells.orderings``, ``Knowledge.library`` takes
no target), so a building's gap has the crossed bootstrap's t interval
(:func:`~absprob.experiments.stats.inference.crossed_estimate`, the study's declared
``PopulationConfig.resampling``), orderings paired (the generalized policy and the library
come from the same orderings). Over the population the design is nested: each building has
targets and orderings of its own (the same names T1, S1, ... are other goals on another map,
and an ordering is a permutation of that building's sources), so a target or an ordering of
one building shares nothing with those of another; the population gap therefore resamples
buildings, then targets within each (paired), then executions (:func:`population_gap`, the
hierarchical bootstrap whatever the declared design). A building's executions of one target
are pooled over its orderings (which weighs the orderings equally since each has as many):
the ordering effect a building's targets share is part of that building's mean, which the
resampling of buildings carries whole.

Similarity, per building: the share of a target's expected discounted visits to non-goal
states (C_π of the exact evaluation, from b0, under the generalized policy of all the sources,
averaged over the orderings' policies) that fall in abstract states no source task has, which
are those outside the generalized policy's table (``planning.fallback.coverage``); and
the cross-evaluation of the sources: the mean over sources i of the mean over the other
sources j of W_j(π_i) / W*_j, π_i the own policy of source i.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Mapping, Sequence

import numpy as np
from scipy import stats

from ...errors import ParameterError
from ...planning.fallback import coverage
from ...planning.evaluation import evaluate, optimal_values
from ..run.config import GENERALIZED, ReproductionConfig
from ..run.runner import compiled, parsed_policy
from ..stats.inference import NESTED, Estimate, Resampling, bh_adjust, paired_difference

Nested = Mapping[str, Sequence[np.ndarray]]


# -- the gap -----------------------------------------------------------------------------------------


def split_halves(arrays: Sequence[np.ndarray]) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """(choosing, judging): the executions of the even-indexed orderings (0, 2, ...) and those of
    the odd-indexed ones, each ordering's array whole."""
    if len(arrays) < 2 or len(arrays) % 2:
        raise ParameterError(f"{len(arrays)} ordering(s): halves by ordering need an even number, at least 2")
    return [np.asarray(a) for a in arrays[0::2]], [np.asarray(a) for a in arrays[1::2]]


def halves(values: Nested) -> tuple[dict[str, list[np.ndarray]], dict[str, list[np.ndarray]]]:
    choose, judge = {}, {}
    for target, arrays in values.items():
        choose[target], judge[target] = split_halves(arrays)
    return choose, judge


def nested_mean(values: Nested) -> float:
    """Mean over targets of the mean over orderings of the mean over executions."""
    if not values:
        raise ParameterError("no targets to average")
    return float(np.mean([np.mean([np.mean(a) for a in arrays]) for arrays in values.values()]))


def choose_library(choosing: Mapping[str, Nested], libraries: Sequence[str]) -> tuple[str, dict[str, float]]:
    """The library with the highest mean on the choosing half (the first on a tie), and every one's mean."""
    means = {name: nested_mean(choosing[name]) for name in libraries if name in choosing}
    if not means:
        raise ParameterError(f"none of the libraries {', '.join(libraries)} was run")
    best = max(means, key=lambda name: (means[name], -list(means).index(name)))
    return best, means


def building_gap(values: Mapping[str, Nested], libraries: Sequence[str], resampling: Resampling) -> dict[str, Any]:
    """The generalized-minus-best-library gap of one building and one quantity (method -> target
    -> orderings' per-execution arrays): the library chosen on the even-indexed orderings, their
    means, and the odd-indexed orderings' paired difference, orderings paired, with the interval
    of ``resampling``'s design (the study declares the crossed one: the judging orderings crossed
    with the building's targets)."""
    split = {method: halves(nested) for method, nested in values.items()}
    best, means = choose_library({m: s[0] for m, s in split.items()}, libraries)
    estimate = paired_difference(split[GENERALIZED][1], split[best][1], resampling, paired_orderings=True)
    return {"chosen": best, "choosing_means": means, "judging": {m: nested_mean(split[m][1]) for m in split},
            **estimate_fields(estimate)}


def pooled(values: Nested) -> list[np.ndarray]:
    """Per target (sorted by name), its executions of all orderings in one array."""
    return [np.concatenate([np.asarray(a) for a in values[t]]) for t in sorted(values)]


def population_gap(pairs: Mapping[str, tuple[Nested, Nested]], resampling: Resampling) -> Estimate:
    """Generalized minus chosen library over buildings: ``pairs`` maps each building to the judging
    halves (method, comparator); buildings are resampled, then targets (paired), then executions,
    by the hierarchical bootstrap whatever ``resampling.design`` (targets are nested in buildings:
    module docstring)."""
    method = {b: pooled(m) for b, (m, _) in pairs.items()}
    comparator = {b: pooled(c) for b, (_, c) in pairs.items()}
    return paired_difference(method, comparator, replace(resampling, design=NESTED), paired_orderings=True)


def judging_pair(values: Mapping[str, Nested], chosen: str) -> tuple[Nested, Nested]:
    return halves(values[GENERALIZED])[1], halves(values[chosen])[1]


def estimate_fields(estimate: Estimate) -> dict[str, Any]:
    return {"estimate": estimate.estimate, "low": estimate.low, "high": estimate.high, "p": estimate.p,
            "per_unit": [float(v) for v in estimate.per_target], "positive": int(estimate.positive),
            "units": len(estimate.per_target), "fixed_low": estimate.fixed_low, "fixed_high": estimate.fixed_high,
            "se": estimate.se, "df": estimate.df, "rule": estimate.rule}


def verdict(low: float, high: float) -> str:
    """"holds" when the interval lies above 0, "does not hold" below 0, else "unclear"."""
    return "holds" if low > 0 else "does not hold" if high < 0 else "unclear"


# -- similarity ----------------------------------------------------------------------------------------


def cross_evaluation(W: np.ndarray, W_star: np.ndarray) -> tuple[float, np.ndarray]:
    """``W[i, j]`` = W of source i's own policy on source j: the mean over i of the mean over
    j != i of W[i, j] / W*_j, and each source's mean."""
    W = np.asarray(W, dtype=np.float64)
    n = W.shape[0]
    if W.shape != (n, n) or n < 2:
        raise ParameterError(f"cross-evaluation needs a square matrix of at least 2 sources, got shape {W.shape}")
    ratio = W / np.asarray(W_star, dtype=np.float64)[None, :]
    off = ~np.eye(n, dtype=bool)
    per_source = np.array([ratio[i, off[i]].mean() for i in range(n)])
    return float(per_source.mean()), per_source


def similarity(config: ReproductionConfig, knowledge: Any) -> dict[str, Any]:
    """The two similarity measures of one building (module docstring), from its run's knowledge."""
    k, exp = config.knowledge, config.fig10
    gamma = config.learning.gamma
    sources = [compiled(k.map, s, gamma, k.existential) for s in k.sources]
    generalized = [parsed_policy(knowledge.generalized[(o, exp.n)]) for o in range(len(knowledge.orderings))]
    shares = {}
    for target in exp.targets:
        task = compiled(exp.map, target, gamma, k.existential)
        shares[target] = float(np.mean([coverage(p, task).unseen_visits for p in generalized]))
    own = [parsed_policy(knowledge.own[s]) for s in k.sources]
    W = np.array([[evaluate(task, policy).W for task in sources] for policy in own])
    W_star = np.array([optimal_values(task)[1] for task in sources])
    cross, per_source = cross_evaluation(W, W_star)
    return {"unseen_share": shares, "unseen_share_mean": float(np.mean(list(shares.values()))),
            "cross_evaluation": cross, "cross_per_source": dict(zip(k.sources, per_source.tolist()))}


def rank_relations(gaps: Mapping[str, Sequence[float]], measures: Mapping[str, Sequence[float]]) -> list[dict[str, Any]]:
    """Spearman's ρ (scipy.stats.spearmanr) of every gap against every measure over the buildings,
    with its p-value and the Benjamini-Hochberg adjusted one over all these tests."""
    rows: list[dict[str, Any]] = []
    p_values: list[float] = []
    for gap, g in gaps.items():
        for measure, m in measures.items():
            result = stats.spearmanr(g, m)
            p_values.append(float(result.pvalue))
            rows.append({"gap": gap, "measure": measure, "rho": float(result.statistic), "p": p_values[-1],
                         "p_bh": float("nan")})
    finite = [i for i, p in enumerate(p_values) if np.isfinite(p)]  # a constant column has no ρ (NaN)
    for i, q in zip(finite, bh_adjust([p_values[i] for i in finite]) if finite else []):
        rows[i]["p_bh"] = float(q)
    return rows


# -- the study's data -----------------------------------------------------------------------------------


__all__ = ["building_gap", "choose_library", "cross_evaluation", "population_gap", "rank_relations",
           "similarity", "split_halves", "verdict"]
