"""``REPORT.md``: the configuration, run time, figures and a table of the paper's claims
(docs/experiments.md) with the measured numbers and a verdict (holds / does not hold / unclear /
not tested at this scale).

Verdict rules, so a reader can check them (the report states them in words, from
``verdict_rules.py``): "holds" needs the claimed ordering of the means and, where the claim is
about a difference, significance after Benjamini-Hochberg (α = 0.05 unless the claim names a
level); "does not hold" means the opposite ordering or, for "cannot be told apart", significant
differences; "unclear" is everything in between; "not tested at this scale" is a claim whose
methods, episodes or n values the configuration lacks.

Every claim row is (claim, measured, verdict, decider, value): ``value`` is the one number the
verdict turns on (``decider`` names it), e.g. the smallest margin of the transfer methods over
no transfer, so a sensitivity study can say by how much a switch moved a verdict.
"""

from __future__ import annotations

import json
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .. import files
from ..errors import ResultsError

from .config import GENERALIZED, NO_TRANSFER, PAPER_LIBRARY_SIZES, config_toml, library_name
from . import extra_methods, readings
from .methods import parse_method
from .figures import curves_figure, map_figure, sizes_figure, source_count_figure
from .runner import RunSummary
from .store import policy_hash
from .verdict_rules import NOT_TESTED, doc_link, rules_section, untested
from .significance import Summary, benjamini_hochberg, combine, mean_band, significant_from, stratified_bootstrap_ci, welch
from .significance import format_p as _p
from .significance import p_is as _p_is

ALPHA = 0.05
EARLY = 10  # "early": c_k at episode 10


@dataclass
class Group:
    """All executions of one (method, n, target): the combined summary and the final c_K."""

    summary: Summary
    final: np.ndarray
    success: np.ndarray
    """Per execution, the share of its episodes that reached the goal."""
    episode_steps: np.ndarray | None = None
    greedy_ratio: np.ndarray | None = None
    """Per execution, its readings (readings.py), None for cells stored before they existed."""


def aggregate(run: RunSummary) -> dict[str, dict[tuple[str, int, str], Group]]:
    parts = defaultdict(list)
    for cell, result in sorted(run.results.items()):
        parts[(cell.experiment, cell.method, cell.n, cell.target)].append(result)
    out: dict[str, dict] = defaultdict(dict)
    for (exp, method, n, target), results in parts.items():
        summary = combine([Summary(r.count, r.mean, r.m2) for r in results])
        out[exp][(method, n, target)] = Group(summary, np.concatenate([r.final for r in results]),
                                              np.concatenate([r.success for r in results]),
                                              *(readings.per_execution(results, name) for name in readings.READINGS))
    return out


def _strata(groups, method: str, n: int, targets) -> list[Summary]:
    return [groups[(method, n, t)].summary for t in targets]


def _final(strata: list[Summary]) -> list[Summary]:
    return [Summary(s.count, s.mean[-1:], s.m2[-1:]) for s in strata]


def _fmt(x: float) -> str:
    return f"{x:.4f}"




def transfer_claims(exp, groups, name: str) -> tuple[list[tuple], dict]:
    """Claims of Fig. 10 / 12 and the table of final c_K per method."""
    methods, targets = exp.methods, exp.targets
    strata = {m: _strata(groups, m, exp.n, targets) for m in methods}
    bands = {m: mean_band(strata[m]) for m in methods}
    table = {m: stratified_bootstrap_ci([groups[(m, exp.n, t)].final for t in targets]) for m in methods}
    success = {m: stratified_bootstrap_ci([groups[(m, exp.n, t)].success for t in targets]) for m in methods}
    rows = []
    K = len(bands[methods[0]][0])
    transfer = [m for m in methods if m != NO_TRANSFER]
    libraries = [m for m in transfer if m != GENERALIZED]
    if NO_TRANSFER in methods and transfer and K >= EARLY:
        k = EARLY - 1
        pieces, verdicts = [], []
        p_all = benjamini_hochberg(np.array([welch(strata[m], strata[NO_TRANSFER])[1][k] for m in transfer]))
        for m, p in zip(transfer, p_all):
            diff = bands[m][0][k] - bands[NO_TRANSFER][0][k]
            pieces.append(f"{m}: {diff:+.4f} (p{_p_is(p)})")
            verdicts.append("holds" if diff > 0 and p < ALPHA else "does not hold" if diff < 0 and p < ALPHA else "unclear")
        rows.append((f"{name}: every transfer method beats no transfer early (c_{EARLY})",
                     "; ".join(pieces), _combine_verdicts(verdicts), "smallest c_10 margin over no transfer",
                     min(bands[m][0][k] - bands[NO_TRANSFER][0][k] for m in transfer)))
    else:
        rows.append(untested(f"{name}: every transfer method beats no transfer early (c_{EARLY})",
                             f"no transfer, a transfer method and at least {EARLY} episodes",
                             "smallest c_10 margin over no transfer"))
    if NO_TRANSFER in methods and transfer:
        p_all = benjamini_hochberg(np.array([welch(_final(strata[m]), _final(strata[NO_TRANSFER]))[1][0] for m in transfer]))
        diffs = [table[m][0] - table[NO_TRANSFER][0] for m in transfer]
        pieces = [f"{m}: {d:+.4f} (p{_p_is(p)})" for m, d, p in zip(transfer, diffs, p_all)]
        rows.append((f"{name}: every transfer method beats no transfer on average (c_{K})", "; ".join(pieces),
                     _combine_verdicts([_order_verdict(d, p) for d, p in zip(diffs, p_all)]),
                     f"smallest c_{K} margin over no transfer", min(diffs)))
    else:
        rows.append(untested(f"{name}: every transfer method beats no transfer on average (c_{K})",
                             "no transfer and a transfer method", f"smallest c_{K} margin over no transfer"))
    if GENERALIZED in methods and len(methods) > 1:
        others = [m for m in methods if m != GENERALIZED]
        finals = {m: table[m][0] for m in methods}
        p = benjamini_hochberg(np.array([welch(_final(strata[GENERALIZED]), _final(strata[m]))[1][0] for m in others]))
        best = max(finals, key=lambda m: finals[m])
        text = ", ".join(f"{m} {_fmt(finals[m])}" for m in methods) + "; BH p vs generalized: " + \
            ", ".join(f"{m} {_p(q)}" for m, q in zip(others, p))
        if best == GENERALIZED:
            verdict = "holds" if (p < ALPHA).all() else "unclear"
        else:
            verdict = "does not hold" if p[others.index(best)] < ALPHA else "unclear"
        rows.append((f"{name}: the generalized policy is best on average (c_{K})", text, verdict,
                     "generalized minus the best other c_K", finals[GENERALIZED] - max(finals[m] for m in others)))
    else:
        rows.append(untested(f"{name}: the generalized policy is best on average (c_{K})",
                             "the generalized policy and another method", "generalized minus the best other c_K"))
    if GENERALIZED in methods and libraries and name == "Fig. 10":
        froms, verdicts, starts = [], [], []
        for m in libraries:
            t, p = welch(strata[GENERALIZED], strata[m])
            start = significant_from(benjamini_hochberg(p), 0.001)
            better = bands[GENERALIZED][0][-1] > bands[m][0][-1]
            froms.append(f"{m}: from episode {start}" if start else f"{m}: never for good")
            starts.append(start if start is not None else K + 1)
            worse_at_end = not better and benjamini_hochberg(p)[-1] < 0.001
            verdicts.append("holds" if start is not None and start <= EARLY + 1 and better
                            else "does not hold" if worse_at_end else "unclear")
        rows.append(("Fig. 10: generalized differs from every library after episode 10 at >99.9% (BH)",
                     "; ".join(froms), _combine_verdicts(verdicts),
                     "latest episode from which a library differs (K+1: never)", float(max(starts))))
    elif name == "Fig. 10":
        rows.append(untested("Fig. 10: generalized differs from every library after episode 10 at >99.9% (BH)",
                             "the generalized policy and a library",
                             "latest episode from which a library differs (K+1: never)"))
    similar = [m for m in ("L25", "L50", "L100") if m in methods]
    if name == "Fig. 10" and len(similar) >= 2 and K > EARLY:
        pairs = [(a, b) for i, a in enumerate(similar) for b in similar[i + 1:]]
        p = benjamini_hochberg(np.array([welch(strata[a], strata[b])[1][EARLY:] for a, b in pairs]))
        share = (p < ALPHA).mean(axis=1)
        text = "; ".join(f"{a}-{b}: {100 * s:.0f}% of episodes > 10 significant" for (a, b), s in zip(pairs, share))
        verdict = "holds" if share.max() == 0 else "does not hold" if share.max() > 0.5 else "unclear"
        rows.append(("Fig. 10: L25, L50, L100 cannot be told apart after episode 10", text, verdict,
                     "largest share of significant episodes over the pairs", float(share.max())))
    elif name == "Fig. 10":
        rows.append(untested("Fig. 10: L25, L50, L100 cannot be told apart after episode 10",
                             f"two of L25, L50, L100 and more than {EARLY} episodes",
                             "largest share of significant episodes over the pairs"))
    if "L0" in methods and len(transfer) > 1 and name == "Fig. 10":
        others = [m for m in transfer if m != "L0"]
        p = benjamini_hochberg(np.array([welch(_final(strata["L0"]), _final(strata[m]))[1][0] for m in others]))
        text = ", ".join(f"{m} {_fmt(table[m][0])}" for m in transfer) + "; BH p vs L0: " + \
            ", ".join(f"{m} {_p(q)}" for m, q in zip(others, p))
        verdicts = [_order_verdict(table[m][0] - table["L0"][0], q) for m, q in zip(others, p)]
        rows.append(("Fig. 10: L0 is the weakest transfer method", text, _combine_verdicts(verdicts),
                     "smallest c_K margin of another transfer method over L0",
                     min(table[m][0] - table["L0"][0] for m in others)))
    elif name == "Fig. 10":
        rows.append(untested("Fig. 10: L0 is the weakest transfer method", "L0 and another transfer method",
                             "smallest c_K margin of another transfer method over L0"))
    if name == "Fig. 12" and all(m in methods for m in ("L25", "L50", "L100")):
        f = {m: table[m][0] for m in ("L25", "L50", "L100")}
        p = benjamini_hochberg(np.array([welch(_final(strata["L25"]), _final(strata[m]))[1][0] for m in ("L50", "L100")]))
        text = ", ".join(f"{m} {_fmt(v)}" for m, v in f.items()) + f"; BH p vs L25: L50 {_p(p[0])}, L100 {_p(p[1])}"
        verdicts = [_order_verdict(f["L25"] - f[m], q) for m, q in zip(("L50", "L100"), p)]
        rows.append(("Fig. 12: L25 slightly better than L50 and L100", text, _combine_verdicts(verdicts),
                     "smallest c_K margin of L25 over L50 and L100", min(f["L25"] - f["L50"], f["L25"] - f["L100"])))
    elif name == "Fig. 12":
        rows.append(untested("Fig. 12: L25 slightly better than L50 and L100", "L25, L50 and L100",
                             "smallest c_K margin of L25 over L50 and L100"))
    return rows, {"bands": bands, "table": table, "success": success}


def source_count_claims(exp, groups, knowledge, deltas) -> tuple[list[tuple], dict]:
    ns = list(exp.n_values)
    points = {}
    for m in exp.methods:
        bands = [mean_band(_final([groups[(m, n, exp.target)].summary])) for n in ns]
        points[m] = tuple(np.array([b[i][0] for b in bands]) for i in range(3))
    rows = []
    same: list[int] = []
    if GENERALIZED in exp.methods and len(exp.methods) > 1:
        # where every method reuses the very same policies (n = 1: the generalized policy of one
        # task is that task's own policy, the only one in every library) they cannot differ
        same = [n for n in ns if all(
            len({tuple(policy_hash(p) for p in knowledge.policies(parse_method(m, tuple(deltas.values()), len(knowledge.own)), o, n)) for m in exp.methods}) == 1
            for o in range(len(knowledge.orderings)))]
        compared = [n for n in ns if n not in same]
        wins = [n for i, n in enumerate(ns) if n in compared
                and all(points[GENERALIZED][0][i] >= points[m][0][i] for m in exp.methods)]
        others = [m for m in exp.methods if m != GENERALIZED]
        pairs = [(i, m) for i, n in enumerate(ns) if n in compared for m in others]
        p = benjamini_hochberg(np.array([welch([groups[(GENERALIZED, ns[i], exp.target)].summary],
                                               [groups[(m, ns[i], exp.target)].summary])[1][-1] for i, m in pairs]))
        verdicts = [_order_verdict(points[GENERALIZED][0][i] - points[m][0][i], q) for (i, m), q in zip(pairs, p)]
        clear_wins = [ns[j] for j in sorted({i for i, _ in pairs})
                      if all(v == "holds" for (i, _), v in zip(pairs, verdicts) if i == j)]
        text = f"best at n = {wins} of {compared}; significantly above every other method (BH) at n = {clear_wins}"
        if same:
            text += f" (at n = {same} all methods reuse the same policies and are not compared)"
        margins = [points[GENERALIZED][0][i] - points[m][0][i] for i, m in pairs]
        rows.append(("Fig. 11: generalized best for every n", text, _combine_verdicts(verdicts) if pairs else NOT_TESTED,
                     "smallest margin of generalized over another method", min(margins) if margins else float("nan")))
    else:
        rows.append(untested("Fig. 11: generalized best for every n", "the generalized policy and another method",
                             "smallest margin of generalized over another method"))
    if len(ns) > 1:
        tops = {m: int(np.argmax(points[m][0])) for m in exp.methods}
        p = benjamini_hochberg(np.array([welch([groups[(m, ns[tops[m]], exp.target)].summary],
                                               [groups[(m, ns[0], exp.target)].summary])[1][-1] for m in exp.methods]))
        text = "; ".join(f"{m}: n={ns[0]} {_fmt(points[m][0][0])}, max {_fmt(points[m][0][tops[m]])} at n={ns[tops[m]]} "
                         f"(BH p{_p_is(q)})" for m, q in zip(exp.methods, p))
        verdicts = [_order_verdict(points[m][0][tops[m]] - points[m][0][0], q) if tops[m] else "does not hold"
                    for m, q in zip(exp.methods, p)]
        rows.append(("Fig. 11: every method rises with n to a maximum", text, _combine_verdicts(verdicts),
                     "smallest rise of a method from the first n to its maximum",
                     min(points[m][0][tops[m]] - points[m][0][0] for m in exp.methods)))
    else:
        rows.append(untested("Fig. 11: every method rises with n to a maximum", "two n values",
                             "smallest rise of a method from the first n to its maximum"))
    flat = []
    for m in ("L25", "L50"):
        if m in exp.methods:
            for a, b in zip(ns, ns[1:]):
                if all(knowledge.library(o, deltas[m], a) == knowledge.library(o, deltas[m], b) for o in range(len(knowledge.orderings))):
                    p = welch([groups[(m, a, exp.target)].summary], [groups[(m, b, exp.target)].summary])[1][-1]
                    flat.append((m, a, b, p))
    if any(m in exp.methods for m in ("L25", "L50")):
        if flat:
            p = benjamini_hochberg(np.array([f[3] for f in flat]))
            text = "; ".join(f"{m} n={a}->{b}: p{_p_is(q)}" for (m, a, b, _), q in zip(flat, p))
            rows.append(("Fig. 11: L25 and L50 flat where they stop adding policies", text,
                         "holds" if (p >= ALPHA).all() else "does not hold",
                         "smallest BH p over the unchanged-library steps", float(p.min())))
        else:
            rows.append(("Fig. 11: L25 and L50 flat where they stop adding policies",
                         "no consecutive n values with unchanged libraries in every ordering", NOT_TESTED,
                         "smallest BH p over the unchanged-library steps", float("nan")))
    else:
        rows.append(untested("Fig. 11: L25 and L50 flat where they stop adding policies", "L25 or L50",
                             "smallest BH p over the unchanged-library steps"))
    if "L100" in exp.methods and len(ns) > 2:
        mean = points["L100"][0]
        top = int(np.argmax(mean))
        p = welch([groups[("L100", ns[top], exp.target)].summary], [groups[("L100", ns[-1], exp.target)].summary])[1][-1]
        text = f"max {_fmt(mean[top])} at n={ns[top]}, {_fmt(mean[-1])} at n={ns[-1]} (p{_p_is(p)})"
        if top == len(ns) - 1:  # highest at the largest n: a decline only if that lead is not significant
            runner_up = int(np.argmax(mean[:-1]))
            p = welch([groups[("L100", ns[-1], exp.target)].summary], [groups[("L100", ns[runner_up], exp.target)].summary])[1][-1]
            text += f"; the largest n is the maximum (p{_p_is(p)} vs n={ns[runner_up]})"
            verdict = "does not hold" if p < ALPHA else "unclear"
        else:
            verdict = "holds" if p < ALPHA else "unclear"
        rows.append(("Fig. 11: L100 declines for large n", text, verdict,
                     "L100's maximum minus its value at the largest n", float(mean[top] - mean[-1])))
    else:
        rows.append(untested("Fig. 11: L100 declines for large n", "L100 and three n values",
                             "L100's maximum minus its value at the largest n"))
    return rows, {"points": points, "same": same}


def library_sizes(run: RunSummary) -> dict[str, float]:
    k, n = run.config.knowledge, run.config.sizes.n
    return {library_name(d): float(np.mean([len(run.knowledge.library(o, d, n)) for o in range(k.orderings)]))
            for d in k.deltas}


def library_sizes_per_ordering(run: RunSummary) -> dict[str, list[int]]:
    k, n = run.config.knowledge, run.config.sizes.n
    return {library_name(d): [len(run.knowledge.library(o, d, n)) for o in range(k.orderings)] for d in k.deltas}


def _order_verdict(diff: float, p: float) -> str:
    """A claimed positive difference: holds if positive and significant, does not hold if
    negative and significant, unclear otherwise (verdict_rules.py says so in the report)."""
    if p < ALPHA:
        return "holds" if diff > 0 else "does not hold" if diff < 0 else "unclear"
    return "unclear"


def _combine_verdicts(verdicts: list[str]) -> str:
    if all(v == "holds" for v in verdicts):
        return "holds"
    return "does not hold" if "does not hold" in verdicts else "unclear"


def _cell(text: str) -> str:
    """Text for a Markdown table cell: a literal ``|`` (as in |L25| = 4.25) would end the cell."""
    return text.replace("|", "\\|")


WHY = "why.md"
"""A hand-written reading of the verdicts kept in the output folder: REPORT.md includes it."""


def _why(out: Path) -> str:
    """The section "Why we differ from the paper" from ``out/why.md`` when the folder has one
    (written by hand from the sensitivity study, so that regenerating the report keeps it)."""
    path = out / WHY
    if not path.is_file():
        return ""
    return "## Why we differ from the paper\n\n" + path.read_text(encoding="utf-8").strip() + "\n\n"


def write_report(run: RunSummary, out: str | Path) -> Path:
    """Figures and REPORT.md under ``out``; also ``summary.json`` with every number shown."""
    out = Path(out)
    figures = out / "figures"
    files.make_folder(figures, ResultsError, "the figures folder")
    config = run.config
    groups = aggregate(run)
    claims: list[tuple] = []
    sections: list[str] = []
    numbers: dict[str, Any] = {}
    deltas = {library_name(d): d for d in config.knowledge.deltas}
    for exp_id, title in (("10", "Fig. 10"), ("12", "Fig. 12")):
        if exp_id not in config.experiments:
            continue
        exp = getattr(config, f"fig{exp_id}")
        rows, data = transfer_claims(extra_methods.paper_only(exp), groups[exp_id], title)
        more, extra_bands, extra_table, extra_success = extra_methods.transfer_rows(exp, groups[exp_id], title,
                                                                                    data["table"])
        data["bands"].update(extra_bands)
        data["table"].update(extra_table)
        data["success"].update(extra_success)
        claims += rows + more
        png = curves_figure(figures / f"fig{exp_id}.png", data["bands"],
                            f"{title} analogue: {exp.map}, n = {exp.n}, mean over {len(exp.targets)} targets",
                            executions=exp.executions, targets=len(exp.targets))
        numbers[f"fig{exp_id}"] = {
            m: {**dict(zip(("mean", "lo", "hi"), v)), f"c{EARLY}": float(data["bands"][m][0][min(EARLY, len(data["bands"][m][0])) - 1]),
                **dict(zip(("success", "success_lo", "success_hi"), data["success"][m]))}
            for m, v in data["table"].items()}
        reading_text, reading_numbers = readings.section(exp, groups[exp_id])
        for m, values in reading_numbers.items():
            numbers[f"fig{exp_id}"][m].update(values)
        table = "\n".join(f"| {m} | {v[0]:.4f} | [{v[1]:.4f}, {v[2]:.4f}] | {100 * r[0]:.1f}% | [{100 * r[1]:.1f}, {100 * r[2]:.1f}] |"
                          for (m, v), r in zip(data["table"].items(), data["success"].values()))
        sections.append(f"## {title} analogue\n\n![{title}](figures/{png.name})\n\n"
                        f"c_{config.learning.episodes}, the discounted gain, and the success rate (the share of the "
                        "episodes that reached the goal), each the mean over targets with a stratified bootstrap 95% CI:\n\n"
                        f"| method | c_K | 95% CI | success | 95% CI |\n| --- | --- | --- | --- | --- |\n{table}\n\n"
                        + reading_text)
    if "11" in config.experiments:
        exp = config.fig11
        rows, data = source_count_claims(extra_methods.paper_only(exp), groups["11"], run.knowledge, deltas)
        more, points = extra_methods.source_count_rows(exp, groups["11"], data["points"])
        data["points"].update(points)
        claims += rows + more
        png = source_count_figure(figures / "fig11.png", exp.n_values, data["points"], exp.episodes, exp.target,
                                  executions=exp.executions, same=data["same"])
        numbers["fig11"] = {m: {"n": list(exp.n_values), "mean": v[0].tolist()} for m, v in data["points"].items()}
        sections.append(f"## Fig. 11 analogue\n\n![Fig. 11](figures/{png.name})\n")
    if "sizes" in config.experiments:
        sizes = library_sizes(run)
        paper = {library_name(d): s for d, s in PAPER_LIBRARY_SIZES.items()}
        numbers["sizes"] = sizes
        png = sizes_figure(figures / "sizes.png", sizes, paper, config.sizes.n, per_ordering=library_sizes_per_ordering(run))
        ok = all(abs(sizes[m] - paper[m]) <= max(1.0, 0.2 * paper[m]) for m in sizes if m in paper)
        comparable = config.sizes.n == 20 and any(m in paper for m in sizes)
        claims.append((f"library sizes after {config.sizes.n} tasks are 1, 5, 11, 20",
                       ", ".join(f"|{m}| = {v:g}" for m, v in sizes.items()),
                       ("holds" if ok else "does not hold") if comparable else NOT_TESTED,
                       "largest |size - paper's size|",
                       max((abs(sizes[m] - paper[m]) for m in sizes if m in paper), default=float("nan"))))
        sections.append(f"## Library sizes\n\n![sizes](figures/{png.name})\n")
    k = config.knowledge
    fig10_targets = list(config.fig10.targets) if "10" in config.experiments and config.fig10.map == k.map else []
    maps = [map_figure(figures / "fig8_map.png", k.map, list(k.sources) + fig10_targets)] if config.domain == "navigation" else []
    if "12" in config.experiments and maps:  # the pictures draw navigation maps (other classes have no picture)
        maps.append(map_figure(figures / "fig9_map.png", config.fig12.map, list(config.fig12.targets)))
    numbers["claims"] = [[*c[:4], float(c[4]) if np.isfinite(c[4]) else None] for c in claims]
    files.atomic_write(out / "summary.json", json.dumps(numbers, indent=1, default=float) + "\n")
    claim_rows = "\n".join(f"| {_cell(c)} | {_cell(m)} | **{v}** |" for c, m, v, *_ in claims)
    text = (
        "# Reproduction of Koga, Freire & Costa (2014), §VI\n\n"
        f"Scale: `{config.scale}`; experiments: {', '.join(config.experiments)}.\n"
        f"Run time: {run.seconds:.1f} s ({run.computed} cells computed, {run.reused} reused from earlier runs; "
        f"{run.steps:,} environment steps in all stored cells).\n\n"
        f"## Claims of the paper\n\nThe claims of the paper's §VI ({doc_link('experiments.md', out)} lists them); "
        "\"How a verdict is decided\" below gives the rule of each verdict.\n\n"
        "| claim | measured | verdict |\n| --- | --- | --- |\n"
        f"{claim_rows}\n\n" + rules_section(out) + "\n" + _why(out) + "\n".join(sections) +
        "\n## Maps\n\n" + "\n".join(f"![{p.stem}](figures/{p.name})" for p in maps) +
        "\n\nBlue squares: source goals; green squares: target goals (each labelled with its name).\n\n"
        f"## Configuration\n\n```toml\n{config_toml(config)}```\n"
    )
    path = out / "REPORT.md"
    files.atomic_write(path, text)
    return path
