"""Methods beyond the paper in the report: the libraries of generalized policies (LG, LG<k>),
the other selectors, the oracle libraries and the exploration baselines (experiments/methods.py).

The paper's claims are judged on the paper's methods only (so adding LG changes none of
them); LG gets its own rows, marked as extra, stating that it beats the generalized policy and
the best of the paper's libraries (Figs. 10, 12) or the generalized policy at every n (Fig. 11),
on both readings, by the report's rule for a claim made of claimed orders (paired per-target
differences, BH over the pairs; ``comparisons.every_pair_verdict``). Its curves and points join
the figures.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..claims.record import READINGS, Claim
from ..claims.comparisons import compare, every_pair_rule, every_pair_verdict, headline
from ..run.config import EvaluationConfig
from ..claims.measures import FINAL, Measures
from ..methods import GENERALIZED, NO_TRANSFER, is_paper
from ..stats.significance import Summary, mean_band, stratified_bootstrap_ci


def extra(exp: Any) -> list[str]:
    return [m for m in exp.methods if not is_paper(m)]


def _final(strata: list[Summary]) -> list[Summary]:
    return [Summary(s.count, s.mean[-1:], s.m2[-1:]) for s in strata]


def _claim(text: str, figure: str, reading: str, pairs: list, what: str, decider: str,
           evaluation: EvaluationConfig) -> Claim:
    comparisons = compare(pairs, evaluation.resampling())
    decisive = min(comparisons, key=lambda c: c.estimate.estimate)
    details = tuple(c.text() for c in comparisons)
    alpha = evaluation.alpha
    return headline(lambda **f: Claim(text, figure, reading, "; ".join(details), every_pair_verdict(comparisons, alpha),
                                      every_pair_rule(what, comparisons, alpha), decider, decisive.estimate.estimate,
                                      extra=True, **f), comparisons, decisive, details=details)


def transfer_rows(exp: Any, groups: dict, name: str, table: dict, measures: Measures,
                  evaluation: EvaluationConfig) -> tuple[list[Claim], dict, dict, dict]:
    """Rows, bands, c_K table and success-rate table of the extra methods of Fig. 10 / 12
    (``table``: the paper methods' c_K table, to find the best library)."""
    rows: list[Claim] = []
    bands, out_table, success = {}, {}, {}
    libraries = [m for m in table if m not in (GENERALIZED, NO_TRANSFER)]
    experiment = name.split()[-1]
    targets = list(exp.targets)
    for m in extra(exp):
        strata = [groups[(m, exp.n, t)].summary for t in targets]
        bands[m] = mean_band(strata)
        out_table[m] = stratified_bootstrap_ci([groups[(m, exp.n, t)].final for t in targets])
        success[m] = stratified_bootstrap_ci([groups[(m, exp.n, t)].success for t in targets])
        others = ([GENERALIZED] if GENERALIZED in table else []) + \
            ([max(libraries, key=lambda x: table[x][0])] if libraries else [])
        if not others:
            continue
        for reading in READINGS:
            pairs = [(f"{m} - {o}", measures.nested(experiment, m, exp.n, targets, reading, FINAL),
                      measures.nested(experiment, o, exp.n, targets, reading, FINAL), True) for o in others]
            rows.append(_claim(f"{name} (extra, not a paper claim): {m} beats the generalized policy and the best "
                               "library (c_K)", name, reading, pairs,
                               f"{m} minus the generalized policy and minus the library of the highest c_K",
                               f"smallest difference of {m} over the compared", evaluation))
    return rows, bands, out_table, success


def source_count_rows(exp: Any, groups: dict, points: dict, measures: Measures, evaluation: EvaluationConfig,
                      experiment: str = "11", name: str = "Fig. 11") -> tuple[list[Claim], dict]:
    """Rows and points of the extra methods of Fig. 11 (or of the source-count experiment ``experiment``
    titled ``name``)."""
    rows: list[Claim] = []
    out = {}
    ns = list(exp.n_values)
    for m in extra(exp):
        bands = [mean_band(_final([groups[(m, n, exp.target)].summary])) for n in ns]
        out[m] = tuple(np.array([b[i][0] for b in bands]) for i in range(3))
        if GENERALIZED in points:
            for reading in READINGS:
                pairs = [(f"{m} - generalized at n={n}", measures.nested(experiment, m, n, [exp.target], reading, FINAL),
                          measures.nested(experiment, GENERALIZED, n, [exp.target], reading, FINAL), True) for n in ns]
                rows.append(_claim(f"{name} (extra, not a paper claim): {m} beats the generalized policy at every n "
                                   f"({m} minus generalized)", name, reading, pairs,
                                   f"{m} minus the generalized policy at each n (orderings paired)",
                                   f"smallest {m} - generalized difference over n", evaluation))
    return rows, out
