"""POPULATION.md and its two figures, rendered from the study's data (``population.json``)
alone: every number in the document is a value of that file, formatted."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...support import files  # noqa: E402
from ..stats.inference import CROSSED, NESTED  # noqa: E402
from .population_stats import verdict  # noqa: E402

MEASURES = {"unseen_share": "share of target visits in abstract states no source has",
            "cross_evaluation": "cross-evaluation of the sources (mean W_j(π_i) / W*_j, j ≠ i)"}
PAPER_EXECUTIONS = 100
VERDICT_RULE = ("the claim holds over buildings when the population interval lies above 0, does not hold when it "
                "lies below 0, and is unclear otherwise")


def _f(x: Any, digits: int = 4) -> str:
    return "n/a" if x is None else f"{x:.{digits}f}"


def _p(x: Any) -> str:
    return "n/a" if x is None else f"{x:.3g}"


def _interval(g: Mapping[str, Any]) -> str:
    return f"{g['estimate']:+.4f} [{g['low']:+.4f}, {g['high']:+.4f}]"


def render_population(data: Mapping[str, Any]) -> str:
    """The text of POPULATION.md."""
    c = data["config"]
    buildings, ref, pop = data["buildings"], data["reference"], data["population"]
    q_early, q_long, q_success = data["quantities"]
    level = round(100 * c["resampling"]["level"])
    n = len(buildings)
    cells = [b["states"] for b in buildings]
    lines = ["# A population of buildings: does the generalized policy beat the best library beyond fv2006?", ""]
    if data["command"]:
        lines += [f"Command: `{data['command']}`", ""]
    smaller = ("" if c["executions"] >= PAPER_EXECUTIONS else
               f" This is a smaller run than the paper's {PAPER_EXECUTIONS} executions per method and target: its "
               "intervals are wider, and the last line of this page says what the paper's size would take.")
    lines += [f"Scale `{c['scale']}`: {c['executions']} executions per method and target ({c['orderings']} orderings "
              f"of the {c['sources']} sources), K = {c['episodes']} episodes, methods {', '.join(c['methods'])}."
              + (f" LG's merge tests were planned on {c['group_test_iterations']} iterations (an option: not LG's "
                 "rule, docs/experiments.md)." if c.get("group_test_iterations") else "")
              + smaller, "",
              f"Run time: {data['seconds']:.1f} s for {n} buildings"
              + (" and the fv2006 reference" if ref else "")
              + f" ({sum(b['computed'] for b in buildings + ([ref] if ref else []))} cells computed, "
              f"{sum(b['reused'] for b in buildings + ([ref] if ref else []))} read back)"
              + _load_text(data.get("load"), data.get("cpus")) + ".", ""]
    lines += ["## The rule", "",
              f"* **Buildings**: {n} maps from `generate.building`, building k with its size drawn uniformly from "
              f"{c['cells'][0]}-{c['cells'][1]} cells and its layout seed beside it, both from the study seed "
              f"{c['seed']} and k; here {min(cells)}-{max(cells)} ground states "
              f"(fv2006: {ref['states'] if ref else 'not run'}). Each has {c['sources']} sources and {c['targets']} "
              "targets on distinct room cells drawn uniformly, the targets disjoint from the sources.",
              "* **Runs**: the Fig. 10 experiment on each building's own map through the experiment runner (one run "
              f"folder per building, and a twin that repeats its cells' first {c['early']} episodes for each "
              f"execution's {q_early}).",
              "* **Best library without selection bias**: each ordering's executions split by position; the even ones "
              f"choose the best of {', '.join(c['libraries'])} (highest mean over targets), the odd ones measure the "
              "gap (generalized minus the chosen library), so the choice never sees the executions that judge it.",
              f"* **Intervals**: {_intervals(c['resampling'], level)}",
              f"* **Verdict**: {VERDICT_RULE}.", ""]
    lines += ["## The answer", "",
              "| quantity | population gap [interval] | p | verdict | buildings with gap > 0 | interval > 0 | "
              "interval < 0 | fv2006 gap [interval] |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for q in data["quantities"]:
        g = pop[q]
        fv = _interval(ref["gaps"][q]) if ref else "not run"
        lines.append(f"| {q} | {_interval(g)} | {_p(g['p'])} | {g['verdict']} | {g['positive']} of {g['units']} | "
                     f"{g['above']} | {g['below']} | {fv} |")
    lines += [""]
    for q in (q_early, q_long):
        g = pop[q]
        lines.append(f"* At {q} the generalized policy minus the best library is {_interval(g)} over the {n} "
                     f"buildings; verdict: **{g['verdict']}** by the rule above. It is positive on "
                     f"{g['positive']} of {g['units']} buildings"
                     + (f"; on fv2006 it is {_interval(ref['gaps'][q])}." if ref else "."))
    if ref:
        lines.append(f"* fv2006 alone, by the same rule on its own interval: at {q_early} **{_verdict_of(ref['gaps'][q_early])}**, "
                     f"at {q_long} **{_verdict_of(ref['gaps'][q_long])}**; over the buildings: at {q_early} "
                     f"**{pop[q_early]['verdict']}**, at {q_long} **{pop[q_long]['verdict']}**.")
    lines.append(f"* Read as success rates ({q_success}, the share of episodes that reached the goal), the gap is "
                 f"{_interval(pop[q_success])}: **{pop[q_success]['verdict']}**.")
    chosen = {q: _counts([b["gaps"][q]["chosen"] for b in buildings]) for q in (q_early, q_long)}
    lines += ["", f"Libraries chosen as the best: at {q_early} {chosen[q_early]}; at {q_long} {chosen[q_long]}.", ""]
    lines += ["![the gap per building](figures/population_gaps.png)", "",
              f"Each building's gap with its {level} % interval (sorted), the population's estimate and interval "
              "(band), and fv2006 (reference, not in the population).", ""]
    lines += ["## Similarity of targets to sources", "",
              "Visits are the exact expected discounted visits (C_π from b0) of the generalized policy of all the "
              "sources on each target, averaged over the orderings' policies, goal states left out; a building's "
              "share is the mean over its targets. Cross-evaluation: the own policy of each source evaluated "
              "exactly on every other source, as a share of that source's optimum W*.", "",
              "| gap | measure | Spearman ρ | p | p (BH over these tests) |", "| --- | --- | --- | --- | --- |"]
    for r in data["relations"]:
        lines.append(f"| {r['gap']} | {MEASURES[r['measure']]} | {_f(r['rho'], 3)} | {_p(r['p'])} | "
                     f"{_p(r['p_bh'])} |")
    if not data["relations"]:
        lines.append("| — | fewer than 3 buildings: no rank correlation | | | |")
    lines += ["", "![gap against similarity](figures/population_similarity.png)", "",
              f"ρ and its p-value are scipy.stats.spearmanr over the {n} buildings (fv2006 drawn for reference only).", ""]
    lines += ["## Per building", "",
              f"| building | grid | rooms | states | best at {q_early} | gap {q_early} | best at {q_long} | "
              f"gap {q_long} | gap {q_success} | unseen share | cross-evaluation | time (s) |",
              "| --- |" + " --- |" * 11]
    for b in buildings + ([ref] if ref else []):
        name = b["label"] + (" (reference)" if b is ref else "")
        lines.append(f"| {name} | {b['rows']}×{b['columns']} | {b['rooms']} | {b['states']} | "
                     f"{b['gaps'][q_early]['chosen']} | {_interval(b['gaps'][q_early])} | "
                     f"{b['gaps'][q_long]['chosen']} | {_interval(b['gaps'][q_long])} | "
                     f"{_interval(b['gaps'][q_success])} | {_f(b['unseen_share_mean'], 3)} | "
                     f"{_f(b['cross_evaluation'], 3)} | {b['seconds']:.1f} |")
    lines += ["", _cost_line(data), ""]
    return "\n".join(lines)


def _intervals(resampling: Mapping[str, Any], level: int) -> str:
    """The rule of the intervals, as the data were computed: a study's data without a design
    (made before the design was recorded) have the nested rule within each building."""
    head = f"{resampling['resamples']} resamples, seed {resampling['seed']}"
    population = "over buildings, targets (paired) and executions."
    if resampling.get("design", NESTED) == CROSSED:
        return (f"{level} % intervals of the inference API, {head}: per building the crossed bootstrap (each "
                "ordering's libraries serve every target of the building: targets and, once for all of them, the "
                "orderings resampled, paired, then the executions), the estimate ± t × standard error at "
                "Satterthwaite degrees of freedom; over the population, whose buildings each have targets and "
                f"orderings of their own, the hierarchical bootstrap {population}")
    return (f"{level} % hierarchical bootstrap of the inference API, {head}: per building over targets, orderings "
            f"(paired) and executions; over the population {population}")


def _verdict_of(g: Mapping[str, Any]) -> str:
    return verdict(g["low"], g["high"])


def _load_text(load: Any, cpus: Any) -> str:
    if not load or None in load:
        return ""
    return f"; load average {load[0]:.1f} at the start and {load[1]:.1f} at the end, on {cpus} cores"


def summary_paragraph(data: Mapping[str, Any]) -> str:
    """The README's paragraph on the population study, from its data (a test keeps them equal)."""
    c, pop = data["config"], data["population"]
    q_early, q_long, q_success = data["quantities"]
    n = len(data["buildings"])

    def part(q: str) -> str:
        g = pop[q]
        return f"{_interval(g)}, {g['verdict']}, positive on {g['positive']} of {g['units']}"

    return (f"Beyond fv2006, on {n} generated buildings ([docs/population/POPULATION.md]"
            f"(docs/population/POPULATION.md), the `{c['scale']}` scale: {c['executions']} executions per method and "
            f"target), the generalized policy minus the best library (chosen on half of the executions, measured on "
            f"the other) is at {q_long} {part(q_long)}; at {q_early} {part(q_early)}; on the success rate "
            f"{part(q_success)}.")


def _counts(names: list[str]) -> str:
    out = {name: names.count(name) for name in sorted(set(names), key=names.index)}
    return ", ".join(f"{name} {count}×" for name, count in sorted(out.items(), key=lambda item: -item[1]))


def _cost_line(data: Mapping[str, Any]) -> str:
    """What the paper's 100 executions per method and target would take, from this run's costs:
    planning as measured, learning scaled by the executions (LG's grouping, if the paper's
    methods gain it, not included)."""
    c = data["config"]
    runs = data["buildings"] + ([data["reference"]] if data["reference"] else [])
    if any(r["reused"] for r in runs):
        return "Per-cell costs: not measured (this run read cells back from an earlier one)."
    planning = sum(r["planning_seconds"] for r in runs)
    learning = sum(r["seconds"] - r["planning_seconds"] for r in runs)
    paper = planning + learning * PAPER_EXECUTIONS / c["executions"]
    return (f"Measured costs: planning {planning:.1f} s and learning {learning:.1f} s for {len(runs)} runs of "
            f"{c['executions']} executions; at the paper's {PAPER_EXECUTIONS} executions per method and target the same runs would "
            f"take about {paper:.0f} s ({paper / 60:.0f} min) on the same machine, LG's grouping not included.")


# -- figures ------------------------------------------------------------------------------------------


def write_population(data: Mapping[str, Any], out: Path) -> Path:
    """POPULATION.md and figures/ under ``out``."""
    figures = files.make_folder(out / "figures", what="the figures folder")
    gap_figure(data, figures / "population_gaps.png")
    similarity_figure(data, figures / "population_similarity.png")
    path = out / "POPULATION.md"
    files.atomic_write(path, render_population(data))
    return path


def gap_figure(data: Mapping[str, Any], path: Path) -> None:
    quantities = data["quantities"][:2]
    fig, axes = plt.subplots(1, len(quantities), figsize=(5.5 * len(quantities), 4.2), squeeze=False)
    for ax, q in zip(axes[0], quantities):
        rows = sorted(data["buildings"], key=lambda b: b["gaps"][q]["estimate"])
        x = np.arange(len(rows))
        est = np.array([b["gaps"][q]["estimate"] for b in rows])
        low = np.array([b["gaps"][q]["low"] for b in rows])
        high = np.array([b["gaps"][q]["high"] for b in rows])
        ax.errorbar(x, est, yerr=[est - low, high - est], fmt="o", color="tab:red", ms=4, capsize=2,
                    label="building (gap, interval)")
        g = data["population"][q]
        ax.axhspan(g["low"], g["high"], color="tab:blue", alpha=0.2, label="population interval")
        ax.axhline(g["estimate"], color="tab:blue", label="population estimate")
        ax.axhline(0.0, color="black", lw=0.8)
        if data["reference"]:
            ax.axhline(data["reference"]["gaps"][q]["estimate"], color="tab:green", ls="--", label="fv2006")
        ax.set_xticks(x, [b["label"] for b in rows], rotation=90, fontsize=6)
        ax.set_title(f"generalized minus best library at {q}")
        ax.set_ylabel("gap (judging half)")
        ax.legend(fontsize=7)
    fig.tight_layout()
    files.save_figure(fig, path, dpi=110)
    plt.close(fig)


def similarity_figure(data: Mapping[str, Any], path: Path) -> None:
    quantities = data["quantities"][:2]
    fig, axes = plt.subplots(len(quantities), len(MEASURES), figsize=(10, 4 * len(quantities)), squeeze=False)
    relations = {(r["gap"], r["measure"]): r for r in data["relations"]}
    for i, q in enumerate(quantities):
        for j, measure in enumerate(MEASURES):
            ax = axes[i][j]
            key = "unseen_share_mean" if measure == "unseen_share" else measure
            ax.scatter([b[key] for b in data["buildings"]], [b["gaps"][q]["estimate"] for b in data["buildings"]],
                       color="tab:red", s=16, label="building")
            if data["reference"]:
                ax.scatter([data["reference"][key]], [data["reference"]["gaps"][q]["estimate"]], color="tab:green",
                           marker="*", s=90, label="fv2006")
            ax.axhline(0.0, color="black", lw=0.8)
            r = relations.get((q, measure))
            ax.set_title(f"{q}: ρ = {r['rho']:.2f}, p = {r['p']:.2g}" if r else q, fontsize=9)
            ax.set_xlabel(MEASURES[measure], fontsize=8)
            ax.set_ylabel(f"gap at {q}")
            ax.legend(fontsize=7)
    fig.tight_layout()
    files.save_figure(fig, path, dpi=110)
    plt.close(fig)
