"""Methods beyond the paper in the report: the libraries of generalized policies (LG, LG<k>),
the other selectors, the oracle libraries and the exploration baselines (experiments/methods.py).

The paper's claims are judged on the paper's methods only (so adding LG changes none of
them); LG gets its own rows, marked as extra, stating that it beats the generalized policy and
the best of the paper's libraries (Figs. 10, 12) or the generalized policy at every n (Fig. 11),
with the report's verdict rule for an ordering: holds when every pair is in that order with
significance (BH), does not hold when some pair is significantly in the opposite order, unclear
otherwise. Its curves and points join the figures.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from .methods import GENERALIZED, NO_TRANSFER, is_paper
from .significance import (
    Summary,
    benjamini_hochberg,
    mean_band,
    p_is,
    stratified_bootstrap_ci,
    welch,
)


ALPHA = 0.05


def paper_only(exp):
    """The experiment record with the extra methods left out (what the paper's claims judge)."""
    return dataclasses.replace(exp, methods=tuple(m for m in exp.methods if is_paper(m)))


def extra(exp) -> list[str]:
    return [m for m in exp.methods if not is_paper(m)]


def _final(strata: list[Summary]) -> list[Summary]:
    return [Summary(s.count, s.mean[-1:], s.m2[-1:]) for s in strata]


def transfer_rows(exp, groups, name: str, table: dict) -> tuple[list[tuple], dict, dict, dict]:
    """Rows, bands, c_K table and success-rate table of the extra methods of Fig. 10 / 12
    (``table``: the paper methods' c_K table, to find the best library)."""
    rows: list[tuple] = []
    bands, out_table, success = {}, {}, {}
    libraries = [m for m in table if m not in (GENERALIZED, NO_TRANSFER)]
    for m in extra(exp):
        strata = [groups[(m, exp.n, t)].summary for t in exp.targets]
        bands[m] = mean_band(strata)
        out_table[m] = stratified_bootstrap_ci([groups[(m, exp.n, t)].final for t in exp.targets])
        success[m] = stratified_bootstrap_ci([groups[(m, exp.n, t)].success for t in exp.targets])
        others = ([GENERALIZED] if GENERALIZED in table else []) + \
            ([max(libraries, key=lambda x: table[x][0])] if libraries else [])
        if not others:
            continue
        p = benjamini_hochberg(np.array([
            welch(_final(strata), _final([groups[(o, exp.n, t)].summary for t in exp.targets]))[1][0] for o in others]))
        text = f"{m} {out_table[m][0]:.4f}; " + ", ".join(
            f"{o} {table[o][0]:.4f} (BH p{p_is(q)})" for o, q in zip(others, p))
        rows.append((f"{name} (extra, not a paper claim): {m} beats the generalized policy and the best library (c_K)",
                     text, _ordering([out_table[m][0] - table[o][0] for o in others], p),
                     f"c_K of {m} minus the higher of the compared", out_table[m][0] - max(table[o][0] for o in others)))
    return rows, bands, out_table, success


def source_count_rows(exp, groups, points: dict) -> tuple[list[tuple], dict]:
    """Rows and points of the extra methods of Fig. 11."""
    rows, out = [], {}
    ns = list(exp.n_values)
    for m in extra(exp):
        bands = [mean_band(_final([groups[(m, n, exp.target)].summary])) for n in ns]
        out[m] = tuple(np.array([b[i][0] for b in bands]) for i in range(3))
        if GENERALIZED in points:
            p = benjamini_hochberg(np.array([welch([groups[(m, n, exp.target)].summary],
                                                   [groups[(GENERALIZED, n, exp.target)].summary])[1][-1] for n in ns]))
            diff = out[m][0] - points[GENERALIZED][0]
            text = "; ".join(f"n={n}: {d:+.4f} (BH p{p_is(q)})" for n, d, q in zip(ns, diff, p))
            rows.append((f"Fig. 11 (extra, not a paper claim): {m} beats the generalized policy at every n "
                         f"({m} minus generalized)", text, _ordering(list(diff), p),
                         f"smallest {m} - generalized difference over n", float(diff.min())))
    return rows, out


def _ordering(margins: list[float], p: np.ndarray) -> str:
    """The report's rule for "A better than each B": holds / does not hold / unclear."""
    each = ["holds" if d > 0 and q < ALPHA else "does not hold" if d < 0 and q < ALPHA else "unclear"
            for d, q in zip(margins, p)]
    if each and all(v == "holds" for v in each):
        return "holds"
    return "does not hold" if "does not hold" in each else "unclear"
