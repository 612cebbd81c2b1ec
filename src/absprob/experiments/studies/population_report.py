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
from ...planning.grouping import FULL_TESTS, TEST_ITERATIONS  # noqa: E402
from ..stats.inference import CROSSED, NESTED  # noqa: E402
from .population_power import half_width  # noqa: E402
from .population_stats import verdict  # noqa: E402

MEASURES = {"unseen_share": "share of target visits in abstract states no source has",
            "cross_evaluation": "cross-evaluation of the sources (mean W_j(π_i) / W*_j, j ≠ i)"}
PAPER_EXECUTIONS = 100
PAPER_ORDERINGS = 20
VERDICT_RULE = ("the claim holds over buildings when the population interval lies above 0, does not hold when it "
                "lies below 0, and is unclear otherwise")
FAMILY_NAMES = {"buildings": "buildings", "minigrid": "MiniGrid layouts", "pooled": "pooled"}
FAMILY_COLOURS = {"buildings": "tab:red", "minigrid": "tab:purple"}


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
    several = len(data.get("families") or {}) > 1
    only_buildings = list(data.get("families") or ["buildings"]) == ["buildings"]
    lines = [f"# A population of {'buildings' if only_buildings else 'maps'}: does the generalized policy beat the best "
             "library beyond fv2006?", ""]
    if data["command"]:
        lines += [f"Command: `{data['command']}`", ""]
    smaller = ("" if c["executions"] >= PAPER_EXECUTIONS else
               f" This is a smaller run than the paper's {PAPER_EXECUTIONS} executions per method and target: its "
               "intervals are wider, and the last line of this page says what the paper's size would take.")
    design = (f"{c['orderings']} orderings of the {c['sources']} sources × {c['per_ordering']} executions, crossed with "
              "the targets" if "per_ordering" in c else f"{c['orderings']} orderings of the {c['sources']} sources")
    lines += [f"Scale `{c['scale']}`: {c['executions']} executions per method and target ({design}), "
              f"K = {c['episodes']} episodes, methods {', '.join(c['methods'])}."
              + _tests_text(c.get("group_test_iterations"))
              + smaller, "",
              f"Run time: {data['seconds']:.1f} s for {n} {'buildings' if only_buildings else 'maps'}"
              + (" and the fv2006 reference" if ref else "")
              + f" ({sum(b['computed'] for b in buildings + ([ref] if ref else []))} cells computed, "
              f"{sum(b['reused'] for b in buildings + ([ref] if ref else []))} read back)"
              + _load_text(data.get("load"), data.get("cpus")) + ".", ""]
    families = c.get("families", ["buildings"])
    lines += ["## The rule", ""]
    if "buildings" in families:
        built = [b for b in buildings if b.get("family", "buildings") == "buildings"]
        states = [b["states"] for b in built]
        lines.append(f"* **Buildings**: {len(built)} maps from `generate.building`, building k with its size drawn "
                     f"uniformly from {c['cells'][0]}-{c['cells'][1]} cells and its layout seed beside it, both from "
                     f"the study seed {c['seed']} and k; here {min(states)}-{max(states)} ground states "
                     f"(fv2006: {ref['states'] if ref else 'not run'}). Each has {c['sources']} sources and "
                     f"{c['targets']} targets on distinct room cells drawn uniformly, the targets disjoint from the "
                     "sources.")
    if "minigrid" in families:
        lines.append(_minigrid_rule(data))
    unit, folder = ("map", "map") if "families" in data else ("building's own map", "building")
    lines += [f"* **Runs**: the Fig. 10 experiment on each {unit} through the experiment runner (one run "
              f"folder per {folder}, and a twin that repeats its cells' first {c['early']} episodes for each execution's "
              f"{q_early}" + (f", with {c['early_executions']} executions per method and target" if "early_executions" in c
                              else "") + ").",
              _split_rule(c)]
    if "power" in data:
        lines.append(_power_rule(data["power"], c))
    lines += [f"* **Intervals**: {_intervals(c['resampling'], level)}",
              f"* **Verdict**: {VERDICT_RULE}" + (f" (each family apart, and pooled over all the maps of both: the "
                                                  f"units resampled are then the {n} maps, each weighing the same)"
                                                  if len(families) > 1 else "") + ".", ""]
    groups = _groups(data)
    lines += ["## The answer", "",
              ("| maps |" if several else "|") + " quantity | population gap [interval] | p | verdict | "
              f"{'buildings' if only_buildings else 'maps'} with gap > 0 | interval > 0 | interval < 0 | fv2006 gap [interval] |",
              "| --- | --- | --- | --- | --- | --- | --- | --- |" + (" --- |" if several else "")]
    for name, group in groups:
        for q in data["quantities"]:
            g = group[q]
            fv = _interval(ref["gaps"][q]) if ref else "not run"
            lines.append(("| " + FAMILY_NAMES[name] + " " if several else "") +
                         f"| {q} | {_interval(g)} | {_p(g['p'])} | {g['verdict']} | {g['positive']} of {g['units']} | "
                         f"{g['above']} | {g['below']} | {fv} |")
    lines += [""]
    for name, group in groups:
        what = f"{group[q_long]['units']} {FAMILY_NAMES[name]}" if name != "pooled" else (
            f"{group[q_long]['units']} maps of both families pooled")
        for q in (q_early, q_long):
            g = group[q]
            lines.append(f"* At {q} the generalized policy minus the best library is {_interval(g)} over the {what}"
                         f"; verdict: **{g['verdict']}** by the rule above. It is positive on "
                         f"{g['positive']} of {g['units']} {'buildings' if only_buildings else 'maps'}"
                         + (f"; on fv2006 it is {_interval(ref['gaps'][q])}." if ref and not several else "."))
        if several:
            lines.append(f"* On the success rate ({q_success}) over the {what}: {_interval(group[q_success])}, "
                         f"**{group[q_success]['verdict']}**.")
    if several and ref:
        lines.append(f"* fv2006 (reference, outside the population): at {q_early} {_interval(ref['gaps'][q_early])}, "
                     f"at {q_long} {_interval(ref['gaps'][q_long])}.")
    if ref and not several:
        lines.append(f"* fv2006 alone, by the same rule on its own interval: at {q_early} **{_verdict_of(ref['gaps'][q_early])}**, "
                     f"at {q_long} **{_verdict_of(ref['gaps'][q_long])}**; over the buildings: at {q_early} "
                     f"**{pop[q_early]['verdict']}**, at {q_long} **{pop[q_long]['verdict']}**.")
    if not several:
        lines.append(f"* Read as success rates ({q_success}, the share of episodes that reached the goal), the gap is "
                     f"{_interval(pop[q_success])}: **{pop[q_success]['verdict']}**.")
    chosen = {q: _counts([b["gaps"][q]["chosen"] for b in buildings]) for q in (q_early, q_long)}
    lines += ["", f"Libraries chosen as the best: at {q_early} {chosen[q_early]}; at {q_long} {chosen[q_long]}.", ""]
    lines += ["![the gap per building](figures/population_gaps.png)", "",
              f"Each {'building' if only_buildings else 'map'}'s gap with its {level} % interval (sorted; the widest "
              "cut at the plot's edges), the population's estimate and interval (band), and fv2006 (reference, not in "
              "the population).", ""]
    lines += ["## Similarity of targets to sources", "",
              "Visits are the exact expected discounted visits (C_π from b0) of the generalized policy of all the "
              "sources on each target, averaged over the orderings' policies, goal states left out; a building's "
              "share is the mean over its targets. Cross-evaluation: the own policy of each source evaluated "
              "exactly on every other source, as a share of that source's optimum W*.", "",
              ("| maps " if several else "") + "| gap | measure | Spearman ρ | p | p (BH over "
              + ("the group's tests) |" if several else "these tests) |"),
              ("| --- " if several else "") + "| --- | --- | --- | --- | --- |"]
    for r in data["relations"]:
        lines.append((f"| {FAMILY_NAMES[r['family']]} " if several else "") +
                     f"| {r['gap']} | {MEASURES[r['measure']]} | {_f(r['rho'], 3)} | {_p(r['p'])} | {_p(r['p_bh'])} |")
    if not data["relations"]:
        lines.append("| — | fewer than 3 buildings: no rank correlation | | | |")
    lines += ["", "![gap against similarity](figures/population_similarity.png)", "",
              f"ρ and its p-value are scipy.stats.spearmanr over the {n} {'buildings' if only_buildings else 'maps'}"
              + (", each family apart and pooled; a pooled ρ also carries the difference between the families in "
                 "both the gap and the measure" if several else "")
              + " (fv2006 drawn for reference only).", ""]
    lines += [f"## Per {'building' if only_buildings else 'map'}", "",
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


def _groups(data: Mapping[str, Any]) -> list[tuple[str, Mapping[str, Any]]]:
    """(name, population gaps) of each family and, with two, the pooled ones; data of one family
    (or made before families were recorded) have the one population."""
    families = data.get("families") or {}
    if len(families) <= 1:
        return [(next(iter(families), "buildings"), data["population"])]
    return [*families.items(), ("pooled", data["population"])]


def _split_rule(c: Mapping[str, Any]) -> str:
    """The selection rule the data were computed by (data without a ``split`` split by position)."""
    libraries = ", ".join(c["libraries"])
    if c.get("split") == "ordering":
        return ("* **Best library without selection bias**: each map's orderings split by index; the "
                f"{c['orderings'] // 2} even-indexed ones choose the best of {libraries} (highest mean over targets), "
                f"the {c['orderings'] // 2} odd-indexed ones measure the gap (generalized minus the chosen library), "
                "so the choice never sees the executions that judge it, nor the libraries (both halves of one "
                "ordering would share its libraries)."
                + (f" With {c['orderings'] // 2} judging orderings a map's own crossed interval rests on that few "
                   "ordering levels (a t with few degrees of freedom), so the per-map intervals, fv2006's among them, "
                   "are wide; the population intervals resample the maps." if c["orderings"] // 2 < 5 else ""))
    return ("* **Best library without selection bias**: each ordering's executions split by position; the even ones "
            f"choose the best of {libraries} (highest mean over targets), the odd ones measure the "
            "gap (generalized minus the chosen library), so the choice never sees the executions that judge it.")


def _minigrid_rule(data: Mapping[str, Any]) -> str:
    c = data["config"]
    layouts = [b for b in data["buildings"] if b.get("family") == "minigrid"]
    states = [b["states"] for b in layouts]
    generators = ", ".join(f"{g.removeprefix('MiniGrid-')} {k}" for g, k in c["generators"])
    return (f"* **MiniGrid layouts**: {len(layouts)} maps imported by `absprob map import minigrid`'s rule (hallways "
            f"as corridors) from MiniGrid's generators {generators}; each generator's reset seeds taken in the order "
            f"of a permutation of 0-99 drawn from the study seed {c['seed']} and the generator (seeds from 100 on "
            f"never used), a seed whose map has fewer than {c['sources'] + c['targets']} room cells passed over; "
            f"here {min(states)}-{max(states)} ground states. Each has {c['sources']} sources and {c['targets']} "
            "targets on distinct room cells drawn uniformly (MiniGrid's own goal left out).")


def _power_rule(power: Mapping[str, Any], c: Mapping[str, Any]) -> str:
    """The c_10 power computation (``population_power``), per family, with the numbers it used."""
    twin = c["early_executions"] // c["orderings"]
    text = ("* **Power at c_10**: the population interval's half-width is about z·√(σ²_B/U + 2σ²_T/(U·T) + "
            "3σ²_e/(U·T·m)) (the hierarchical bootstrap resamples maps, targets and executions; m judging executions "
            f"per target); the c_10 twin has {twin} executions per ordering."
            + (" Components from halves by ordering carry the ordering effects in σ²_e and σ²_B, so what they ask is "
               "an upper bound." if any(p["components"].get("split") == "ordering" for p in power.values()) else ""))
    for family, p in power.items():
        k = p["components"]
        m = p["judging_orderings"] * twin
        name = FAMILY_NAMES[family]
        text += (f" {name[0].upper()}{name[1:]}, from {k['source']}: σ²_e = {k['execution']:.5f}, σ²_T = "
                 f"{k['target']:.5f}, σ²_B = {k['between']:.6f} (raw {k['between_raw']:.6f}); at its m = "
                 f"{k['executions']} the formula gives ±{half_width(k, k['units'], k['targets'], k['executions']):.4f} "
                 f"against the ±{k['observed_half_width']:.4f} observed. ")
        if p["reachable"]:
            text += (f"A half-width of {p['half_width']} at U = {p['units']} needs m ≥ {p['executions_per_target']:.1f}, "
                     f"{p['per_ordering_needed']} per judging ordering ({p['judging_orderings']} judge); the twin's "
                     f"m = {m} gives ±{half_width(k, p['units'], p['targets'], m, p['level']):.4f}.")
        else:
            text += (f"A half-width of {p['half_width']} at U = {p['units']} is out of reach at any m: the maps' and "
                     f"targets' parts alone exceed it, and it would take U ≥ {p['units_needed']}; the twin's m = {m} "
                     f"gives ±{half_width(k, p['units'], p['targets'], m, p['level']):.4f}.")
    return text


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
    groups = _groups(data)

    def part(g: Mapping[str, Any]) -> str:
        return f"{_interval(g)}, {g['verdict']}, positive on {g['positive']} of {g['units']}"

    if len(groups) == 1:
        return (f"Beyond fv2006, on {n} generated buildings ([docs/population/POPULATION.md]"
                f"(docs/population/POPULATION.md), the `{c['scale']}` scale: {c['executions']} executions per method "
                f"and target), the generalized policy minus the best library (chosen on half of the executions, "
                f"measured on the other) is at {q_long} {part(pop[q_long])}; at {q_early} {part(pop[q_early])}; on the "
                f"success rate {part(pop[q_success])}.")
    counts = " and ".join(f"{group[q_long]['units']} {FAMILY_NAMES[name]}" for name, group in groups[:-1])

    def parts(q: str) -> str:
        return "; ".join(f"{FAMILY_NAMES[name]} {part(group[q])}" for name, group in groups)

    return (f"Beyond fv2006, on {counts} ([docs/population/POPULATION.md](docs/population/POPULATION.md), the "
            f"`{c['scale']}` scale: {c['executions']} executions per method and target, {c['orderings']} orderings), "
            f"the generalized policy minus the best library (chosen on half of the orderings, measured on the other) "
            f"is at {q_long}: {parts(q_long)}. At {q_early}: {parts(q_early)}. On the success rate: {parts(q_success)}.")


def _counts(names: list[str]) -> str:
    out = {name: names.count(name) for name in sorted(set(names), key=names.index)}
    return ", ".join(f"{name} {count}×" for name, count in sorted(out.items(), key=lambda item: -item[1]))


def _cost_line(data: Mapping[str, Any]) -> str:
    """What the paper's 100 executions per method and target would take, from this run's costs:
    planning as measured, learning scaled by the executions (LG's grouping, if the paper's
    methods gain it, not included). Data of the crossed scales (with ``per_ordering``) also scale
    the planning by the paper's 20 orderings and the learning by LG's cells."""
    c = data["config"]
    runs = data["buildings"] + ([data["reference"]] if data["reference"] else [])
    if any(r["reused"] for r in runs):
        return "Per-cell costs: not measured (this run read cells back from an earlier one)."
    planning = sum(r["planning_seconds"] for r in runs)
    learning = sum(r["seconds"] - r["planning_seconds"] for r in runs)
    if "per_ordering" not in c:
        paper = planning + learning * PAPER_EXECUTIONS / c["executions"]
        return (f"Measured costs: planning {planning:.1f} s and learning {learning:.1f} s for {len(runs)} runs of "
                f"{c['executions']} executions; at the paper's {PAPER_EXECUTIONS} executions per method and target the "
                f"same runs would take about {paper:.0f} s ({paper / 60:.0f} min) on the same machine, LG's grouping "
                "not included.")
    methods = len(c["methods"]) + (0 if "LG" in c["methods"] else 1)
    scale = PAPER_ORDERINGS / c["orderings"]
    paper = planning * scale + learning * PAPER_EXECUTIONS / c["executions"] * methods / len(c["methods"])
    return (f"Measured costs: planning {planning:.1f} s and learning {learning:.1f} s for {len(runs)} runs of "
            f"{c['executions']} executions ({c['orderings']} orderings); at the paper scale ({PAPER_EXECUTIONS} "
            f"executions per method and target, {PAPER_ORDERINGS} orderings, LG's cells added) the same runs would "
            f"take about {paper:.0f} s ({paper / 60:.0f} min) on the same machine: planning × {scale:g}, learning × "
            f"{PAPER_EXECUTIONS / c['executions']:g} × {methods}/{len(c['methods'])}, LG's grouping not included.")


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
    several = len(data.get("families") or {}) > 1
    fig, axes = plt.subplots(1, len(quantities), figsize=(5.5 * len(quantities) * (1.6 if several else 1), 4.2),
                             squeeze=False)
    for ax, q in zip(axes[0], quantities):
        rows = sorted(data["buildings"], key=lambda b: b["gaps"][q]["estimate"])
        x = np.arange(len(rows))
        est = np.array([b["gaps"][q]["estimate"] for b in rows])
        low = np.array([b["gaps"][q]["low"] for b in rows])
        high = np.array([b["gaps"][q]["high"] for b in rows])
        for family, colour in FAMILY_COLOURS.items():
            at = np.array([b.get("family", "buildings") == family for b in rows], dtype=bool)
            if at.any():
                ax.errorbar(x[at], est[at], yerr=[(est - low)[at], (high - est)[at]], fmt="o", color=colour, ms=4,
                            capsize=2, label=f"{FAMILY_NAMES[family].rstrip('s')} (gap, interval)")
        g = data["population"][q]
        ax.axhspan(g["low"], g["high"], color="tab:blue", alpha=0.2, label="population interval")
        ax.axhline(g["estimate"], color="tab:blue", label="population estimate" + (" (pooled)" if several else ""))
        if several:
            for family, gaps in data["families"].items():
                ax.axhline(gaps[q]["estimate"], color=FAMILY_COLOURS[family], ls=":",
                           label=f"{FAMILY_NAMES[family]}' estimate")
        ax.axhline(0.0, color="black", lw=0.8)
        if data["reference"]:
            ax.axhline(data["reference"]["gaps"][q]["estimate"], color="tab:green", ls="--", label="fv2006")
        # a map's interval on few judging orderings can be very wide: the axis keeps 0, the estimates
        # and most intervals in view, and cuts the widest at its edges
        bottom = min(float(np.percentile(low, 10)), float(est.min()), g["low"], 0.0)
        top = max(float(np.percentile(high, 90)), float(est.max()), g["high"], 0.0)
        pad = 0.1 * (top - bottom)
        ax.set_ylim(bottom - pad, top + pad)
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
    relations: dict[tuple[str, str], list[str]] = {}
    for r in data["relations"]:
        group = FAMILY_NAMES[r["family"]].split()[0] + " " if "family" in r else ""
        relations.setdefault((r["gap"], r["measure"]), []).append(f"{group}ρ = {r['rho']:.2f} (p = {r['p']:.2g})")
    for i, q in enumerate(quantities):
        for j, measure in enumerate(MEASURES):
            ax = axes[i][j]
            key = "unseen_share_mean" if measure == "unseen_share" else measure
            for family, colour in FAMILY_COLOURS.items():
                rows = [b for b in data["buildings"] if b.get("family", "buildings") == family]
                if rows:
                    ax.scatter([b[key] for b in rows], [b["gaps"][q]["estimate"] for b in rows], color=colour, s=16,
                               label=FAMILY_NAMES[family].rstrip("s"))
            if data["reference"]:
                ax.scatter([data["reference"][key]], [data["reference"]["gaps"][q]["estimate"]], color="tab:green",
                           marker="*", s=90, label="fv2006")
            ax.axhline(0.0, color="black", lw=0.8)
            found = relations.get((q, measure))
            ax.set_title(f"{q}: " + "; ".join(found) if found else q, fontsize=8 if found and len(found) > 1 else 9)
            ax.set_xlabel(MEASURES[measure], fontsize=8)
            ax.set_ylabel(f"gap at {q}")
            ax.legend(fontsize=7)
    fig.tight_layout()
    files.save_figure(fig, path, dpi=110)
    plt.close(fig)


def _tests_text(iterations: int | None) -> str:
    """What the study's option ``group_test_iterations`` (None: unset, LG's rule) made of LG's merge tests."""
    if iterations is None or iterations == TEST_ITERATIONS:
        return ""
    if iterations == FULL_TESTS:
        return (" Each of LG's merge tests was the union's full plan (an option: LG's rule tests on "
                f"{TEST_ITERATIONS} iterations, docs/experiments.md).")
    return (f" LG's merge tests were planned on {iterations} iterations (an option: LG's rule tests on "
            f"{TEST_ITERATIONS}, docs/experiments.md).")
