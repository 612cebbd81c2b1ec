"""The baselines comparison (docs/baselines/BASELINES.md): data from a run, then every table,
number and verdict of the document rendered from that data alone.

:func:`collect` reads a finished run (its cells' per-execution readings) into plain data;
:func:`render` turns the data into the document. Intervals are the crossed bootstrap of
:mod:`absprob.experiments.stats.inference` (:func:`~absprob.experiments.stats.inference.crossed_estimate`):
each ordering's libraries serve every target (one permutation of the sources per ordering), so
orderings are crossed with targets; a resample draws the targets and, once for all of them, the
orderings, then the executions within each drawn cell, and the interval is the estimate ± t
times the resamples' standard error at the Satterthwaite degrees of freedom, at the
``RESAMPLING`` declared here. A method that reuses no knowledge (no_transfer and the
exploration baselines) has no orderings: its cells' ordering index only spreads its executions
into blocks, so its executions form one array per target (:func:`nested`). Differences are
paired by target (and by ordering between two methods that reuse knowledge, which is built from
the same orderings: the same ordering draw for both).

The section "What explains the generalized policy's lead" follows fixed rules, stated in the
document: the lead is the generalized policy's c_K minus that of the best of the paper's
libraries; an explanation X (a better selector, the oracle library, exploration without
transfer) *closes* the lead when the generalized policy's c_K minus X's best has a 95 % interval
reaching 0 or below, *narrows* it when that residual stays above 0 but X's best beats the best
paper library (its interval above 0), and otherwise *does not explain* it. "Best" is the
highest mean, chosen on the same data (a winner's pick: it favours the explanations).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any, Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ...support import files  # noqa: E402
from ...errors import AbsprobError, ResultsError  # noqa: E402
from ..run.config import load_config  # noqa: E402
from ..run.maps import map_label  # noqa: E402
from ..run.runner import reproduce  # noqa: E402
from ..stats.inference import CROSSED, Estimate, Nested, Resampling, hierarchical_mean, paired_difference  # noqa: E402
from ..methods import GENERALIZED, is_paper, parse_method  # noqa: E402
from ..kinds import paper_of_kind, stem  # noqa: E402

RESAMPLING = Resampling(resamples=2000, level=0.95, seed=2014, design=CROSSED)
"""Every interval of the document: the crossed bootstrap (module docstring), 2,000 resamples, 95 %."""
READINGS = {"early": "c_10", "final": "c_K", "success": "success", "episode_steps": "steps/episode",
            "greedy_ratio": "greedy W/W*"}
"""The per-execution readings kept, and their column titles."""
DIGITS = 6
"""Significant digits of the values in the data file."""


def collect(run: Any) -> dict[str, Any]:
    """{experiment: {"map", "n", "episodes", "targets", "methods", "values": {method: {reading:
    {target: [per-ordering lists of per-execution values]}}}}} of a finished run."""
    out: dict[str, Any] = {}
    for exp_id, _, _ in paper_of_kind("transfer"):
        if exp_id not in run.config.experiments:
            continue
        exp = run.config.experiment_named(exp_id).record
        values: dict[str, Any] = {m: {r: {t: [] for t in exp.targets} for r in READINGS} for m in exp.methods}
        for cell, result in sorted(run.results.items()):
            if cell.experiment != exp_id:
                continue
            for reading in READINGS:
                array = getattr(result, reading)
                if array is None:
                    raise ResultsError(f"cell {cell.identity} has no {reading} (stored before the readings existed): "
                                       "run it again in a new --out folder")
                orderings = values[cell.method][reading][cell.target]
                while len(orderings) <= cell.ordering:
                    orderings.append([])
                orderings[cell.ordering].extend(float(f"{v:.{DIGITS}g}") for v in array)
        out[stem(exp_id)] = {"map": map_label(exp.map, run.config.domain), "n": exp.n, "episodes": run.config.learning.episodes,
                               "deltas": list(run.config.knowledge.deltas), "sources": len(run.config.knowledge.sources),
                               "targets": list(exp.targets), "methods": list(exp.methods), "values": values}
    return out


def write_data(path: str | Path, data: dict[str, Any]) -> None:
    files.atomic_write(path, json.dumps(data, separators=(",", ":")) + "\n")


def load_data(path: str | Path) -> dict[str, Any]:
    return files.load_json(Path(path), ResultsError, "the baselines data", 64 << 20)


def nested(exp: dict[str, Any], method: str, reading: str) -> Nested:
    """target -> per ordering the executions' values; a method that reuses no knowledge has no
    orderings, so its executions form one array per target (the claims' rule for no transfer)."""
    arrays = {t: [np.asarray(o, dtype=np.float64) for o in orderings if o]
              for t, orderings in exp["values"][method][reading].items()}
    if _knowledge(exp, method):
        return arrays
    return {t: [np.concatenate(parts)] for t, parts in arrays.items()}


def _knowledge(exp: dict[str, Any], method: str) -> bool:
    return parse_method(method, exp["deltas"], exp["sources"]).uses_knowledge


def difference(exp: dict[str, Any], a: str, b: str, reading: str = "final") -> Estimate:
    """``a`` minus ``b`` on a reading, paired by target (and by ordering when both reuse knowledge)."""
    both = _knowledge(exp, a) and _knowledge(exp, b)
    return paired_difference(nested(exp, a, reading), nested(exp, b, reading), RESAMPLING, paired_orderings=both)


def _fmt(e: Estimate, digits: int = 4) -> str:
    return f"{e.estimate:.{digits}f} [{e.low:.{digits}f}, {e.high:.{digits}f}]"


def _diff(e: Estimate) -> str:
    return f"{e.estimate:+.4f} [{e.low:+.4f}, {e.high:+.4f}] (t, {e.df:.1f} df), p = {e.p:.2g}"


def table(exp: dict[str, Any]) -> tuple[str, dict[str, dict[str, Estimate]]]:
    estimates = {m: {r: hierarchical_mean(nested(exp, m, r), RESAMPLING) for r in READINGS} for m in exp["methods"]}
    head = "| method | " + " | ".join(READINGS.values()) + " |\n|" + " --- |" * (1 + len(READINGS))
    rows = []
    for m, values in estimates.items():
        cells = []
        for r, e in values.items():
            digits = 1 if r in ("episode_steps", "success") else 3
            scale = 100.0 if r == "success" else 1.0
            cells.append(f"{scale * e.estimate:.{digits}f} [{scale * e.low:.{digits}f}, {scale * e.high:.{digits}f}]"
                         + ("%" if r == "success" else ""))
        rows.append(f"| {m} | " + " | ".join(cells) + " |")
    return head + "\n" + "\n".join(rows) + "\n", estimates


def _best(estimates: dict[str, dict[str, Estimate]], methods: Sequence[str], reading: str = "final") -> str:
    return max(methods, key=lambda m: estimates[m][reading].estimate)


SELECTOR = "a better selector (UCB1, Thompson)"
"""The explanation by PRQ-learning's choice among the policies."""


def _explanations(methods: Sequence[str]) -> dict[str, list[str]]:
    """The methods of each explanation of the lead (a better selector, the oracle library,
    exploration without transfer)."""
    return {
        SELECTOR: [m for m in methods if m.startswith("L") and m.split("-")[-1] in ("ucb", "thompson")],
        "the oracle library": [m for m in methods if m.endswith("-oracle")],
        "exploration without transfer": [m for m in methods if m in ("count_bonus", "optimistic", "no_transfer")],
    }


def explanation(exp: dict[str, Any], estimates: dict[str, dict[str, Estimate]], title: str) -> tuple[str, dict[str, Any]]:
    """The section's paragraph for one experiment and its numbers: the lead, each explanation's
    verdict by the module docstring's rules, the best selector on both sides, the final greedy
    policies, and the conclusion."""
    methods = exp["methods"]
    paper_libraries = [m for m in methods if is_paper(m) and m.startswith("L")]
    groups = _explanations(methods)
    if GENERALIZED not in methods or not paper_libraries:
        return f"{title}: the generalized policy or the paper's libraries are missing; nothing to explain.\n", {}
    library = _best(estimates, paper_libraries)
    lead = difference(exp, GENERALIZED, library)
    lines = [f"**{title}.** The lead: generalized minus the best of the paper's libraries ({library}) on c_K: "
             f"{_diff(lead)}."]
    numbers: dict[str, Any] = {"best_library": library, "lead": _numbers(lead), "explanations": {}}
    for name, candidates in groups.items():
        if candidates:
            line, numbers["explanations"][name] = _explain(exp, estimates, name, candidates, library, lead)
            lines.append(line)
    both = _best_selectors(exp, estimates, methods)
    if both is not None:
        line, numbers["best_selectors"] = both
        lines.append(line)
    greedy_lines, numbers["greedy"], numbers["greedy_top"] = _greedy(exp, estimates, methods, library)
    lines += greedy_lines
    lines.append(_conclusion(title, library, lead, numbers))
    return "\n".join(lines) + "\n", numbers


def _explain(exp: dict[str, Any], estimates: dict[str, dict[str, Estimate]], name: str, candidates: Sequence[str],
             library: str, lead: Estimate) -> tuple[str, dict[str, Any]]:
    """One explanation's line and numbers: its best method, the residual lead over it, its gain
    over the best paper library, the share of the lead it closes and its verdict."""
    best = _best(estimates, candidates)
    residual = difference(exp, GENERALIZED, best)
    gain = difference(exp, best, library)
    if residual.low <= 0:
        verdict = "closes the lead"
    elif gain.low > 0:
        verdict = "narrows the lead"
    else:
        verdict = "does not explain it"
    share = 1.0 - residual.estimate / lead.estimate if lead.estimate > 0 else float("nan")
    line = (f"- {name}: best {best}; generalized minus {best} {_diff(residual)}; {best} minus {library} "
            f"{_diff(gain)}; share of the lead it closes {share:.0%}: **{verdict}**.")
    return line, {"best": best, "residual": _numbers(residual), "gain": _numbers(gain), "share": share,
                  "verdict": verdict}


def _best_selectors(exp: dict[str, Any], estimates: dict[str, dict[str, Estimate]],
                    methods: Sequence[str]) -> tuple[str, dict[str, Any]] | None:
    """The best variant of the generalized policy minus the best library (selector variants
    included, the oracle and LG not); None without a selector variant of the generalized policy."""
    variants = [m for m in methods if m == GENERALIZED or m.startswith(GENERALIZED + "-")]
    libraries = [m for m in methods if m.startswith("L") and not m.endswith("-oracle") and not m.startswith("LG")]
    if len(variants) <= 1:
        return None
    g, lib = _best(estimates, variants), _best(estimates, libraries)
    both = difference(exp, g, lib)
    return (f"- the best selector on both sides: {g} minus {lib} {_diff(both)}.",
            {"generalized": g, "library": lib, "difference": _numbers(both)})


def _greedy(exp: dict[str, Any], estimates: dict[str, dict[str, Estimate]], methods: Sequence[str],
            library: str) -> tuple[list[str], dict[str, float], dict[str, Any]]:
    """The final greedy policies' W/W*: generalized against the best paper library, then against
    the highest of the other methods (lines, and the numbers of both differences)."""
    final = {m: estimates[m]["greedy_ratio"] for m in (GENERALIZED, library)}
    greedy = difference(exp, GENERALIZED, library, "greedy_ratio")
    top = _best(estimates, [m for m in methods if m != GENERALIZED], "greedy_ratio")
    versus = difference(exp, GENERALIZED, top, "greedy_ratio")
    lines = [f"- final greedy policy: W/W* generalized {_fmt(final[GENERALIZED])}, {library} {_fmt(final[library])}; "
             f"difference {_diff(greedy)}.",
             f"- the highest final greedy W/W* of the other methods: {top} {_fmt(estimates[top]['greedy_ratio'])}; "
             f"generalized minus {top} {_diff(versus)}."]
    return lines, _numbers(greedy), {"method": top, "difference": _numbers(versus)}


def _conclusion(title: str, library: str, lead: Estimate, numbers: dict[str, Any]) -> str:
    """The conclusion line, read off the numbers found above."""
    verdicts: dict[str, list[str]] = {v["verdict"]: [] for v in numbers["explanations"].values()}
    for name, v in numbers["explanations"].items():
        verdicts[v["verdict"]].append(name)
    said = "; ".join(f"{verdict}: {', '.join(names)}" for verdict, names in verdicts.items())
    ahead = "the lead is significant" if lead.low > 0 else "the lead itself is not significant (its interval reaches 0)"
    greedy = numbers["greedy"]
    end = ("ends better" if greedy["low"] > 0 else "ends worse" if greedy["high"] < 0 else "ends neither better nor worse")
    side = "above" if greedy["low"] > 0 else "below" if greedy["high"] < 0 else "around"
    return (f"- conclusion for {title}: {ahead}; {said}.{_both_sides(numbers)} The generalized policy's final greedy "
            f"policy {end} than {library}'s (interval of the difference {side} 0).")


def _both_sides(numbers: dict[str, Any]) -> str:
    """The conclusion's sentence on the best selector on both sides ("" without one)."""
    if "best_selectors" not in numbers:
        return ""
    d = numbers["best_selectors"]["difference"]
    text = (" With the best selector on both sides the generalized policy "
            + ("still leads" if d["low"] > 0 else "trails" if d["high"] < 0 else "can no longer be told apart")
            + f" ({numbers['best_selectors']['generalized']} against {numbers['best_selectors']['library']})")
    selector = numbers["explanations"].get(SELECTOR, {}).get("verdict")
    if selector == "closes the lead" and d["low"] > 0:
        text += (": the softmax's slow selection explains the lead over the paper's libraries, but a lead "
                 "of generalization remains when both sides select well")
    return text + "."


def _numbers(e: Estimate) -> dict[str, float]:
    return {"estimate": e.estimate, "low": e.low, "high": e.high, "p": e.p, "se": e.se, "df": e.df}


def figure(path: Path, estimates: dict[str, dict[str, Estimate]], title: str) -> Path:
    """c_K and the final greedy W/W* per method with their intervals, one row per method."""
    methods = list(estimates)
    fig, axes = plt.subplots(1, 2, figsize=(10, 0.32 * len(methods) + 1.4), sharey=True)
    for ax, reading in zip(axes, ("final", "greedy_ratio")):
        e = [estimates[m][reading] for m in methods]
        y = np.arange(len(methods))
        mean = np.array([x.estimate for x in e])
        ax.errorbar(mean, y, xerr=[mean - [x.low for x in e], [x.high for x in e] - mean], fmt="o", ms=4, capsize=2,
                    color="black")
        ax.set_xlabel(READINGS[reading] + " (95% crossed-bootstrap t interval)")
        ax.grid(axis="x", alpha=0.3)
    axes[0].set_yticks(np.arange(len(methods)), methods)
    axes[0].invert_yaxis()
    fig.suptitle(title)
    fig.tight_layout()
    files.atomic_write(path, lambda f: fig.savefig(f, format="png", dpi=110))
    plt.close(fig)
    return path


def render(data: dict[str, Any], config_text: str, command: str,
           figures: Path | None = None) -> tuple[str, dict[str, Any]]:
    """BASELINES.md and its numbers, from the data alone (and its figures into ``figures``)."""
    parts, numbers = [], {}
    explained = []
    for key, exp in data.items():
        title = {stem(name): title for name, _, title in paper_of_kind("transfer")}[key]
        text, estimates = table(exp)
        if figures is not None:
            figure(figures / f"{key}.png", estimates, f"{title}: {exp['map']}, {len(exp['targets'])} targets")
        parts.append(f"## {title}: {exp['map']}, n = {exp['n']}, {len(exp['targets'])} targets, K = {exp['episodes']}\n\n"
                     f"![{title}](figures/{key}.png)\n\n{text}")
        paragraph, found = explanation(exp, estimates, title)
        explained.append(paragraph)
        numbers[key] = {"methods": {m: {r: _numbers(e) for r, e in v.items()} for m, v in estimates.items()},
                        "explanation": found}
    text = (
        "# Baselines: is it generalization, selection or exploration?\n\n"
        "Generated by `python -m absprob.experiments.studies.baselines` from `data.json` (every number below); "
        "the run's configuration is `config.toml`, its command:\n\n"
        f"```\n{command}\n```\n\n"
        "Each cell: the mean over targets of the per-target mean (the orderings weighing the same), and its 95% "
        "crossed-bootstrap t interval: each ordering's libraries serve every target, so each of "
        f"{RESAMPLING.resamples} resamples draws the targets with replacement and, once for all of them, the "
        "orderings with replacement (a method that reuses no knowledge has none: its executions of a target form "
        "one sample), then the executions within each drawn (target, ordering) cell; the interval is the estimate "
        "± t × standard error at Satterthwaite degrees of freedom, the standard error that of the resampled means "
        "and the degrees of freedom those of the crossed random-effects variance of the targets × orderings table "
        f"of cell means (seed {RESAMPLING.seed}). c_10, c_K: cumulative average of the discounted gains after 10 and K episodes; success: "
        "share of episodes that reached the goal; steps/episode: mean steps of an episode (one that misses the goal "
        "counts its H = 100); greedy W/W*: the exact W of the greedy policy of the final Q over the task's W*.\n\n"
        "Methods: `generalized` (the generalized policy), `L<100δ>` (the paper's libraries, PRQ's softmax), "
        "`-ucb`/`-thompson` (the same policies, another selector), `L<100δ>-oracle` (the library's one member of "
        "the highest exact W on the target; it still chooses between that member and the policy being learned by "
        "the paper's softmax, so it bounds the choice among members, not the choice between reuse and learning), `count_bonus` (Q-learning with the bonus β/√n(s, a), Q starting at "
        "β/(1-γ)), `optimistic` (Q-learning with every Q entry starting at a tuned value), `no_transfer`. β and "
        "the optimistic value were tuned on the source tasks only (docs/decisions.md; `tuning.json`).\n\n"
        + "\n".join(parts) +
        "\n## What explains the generalized policy's lead\n\n"
        "Each experiment's figure shows c_K and the final greedy W/W* of every method with its interval.\n\n"
        "Differences are paired by target (and by ordering when both methods reuse knowledge: the same ordering "
        "draw for both), with the same crossed bootstrap and t interval, its degrees of freedom beside it; p is "
        "the two-sided p-value of that t test (estimate over standard error). The rules, fixed before the run: an "
        "explanation *closes the lead* when generalized minus its best method has an interval reaching 0 or below; "
        "it *narrows the lead* when that residual stays above 0 but its best method beats the best paper library "
        "(interval above 0); otherwise it *does not explain* it. The share closed is 1 - residual / lead. \"Best\" "
        "is the highest mean on these data, a pick that favours the explanations.\n\n"
        + "\n".join(explained) + "\n"
        f"## Configuration\n\n```toml\n{config_text}```\n"
    )
    return text, numbers


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m absprob.experiments.studies.baselines", description=__doc__)
    parser.add_argument("--run", help="a finished run folder to read (its config.toml): writes --folder/data.json")
    parser.add_argument("--folder", default="docs/baselines", help="where data.json, BASELINES.md and figures live")
    parser.add_argument("--command", default="", help="the command of the run, quoted in the document")
    args = parser.parse_args(argv)
    folder = Path(args.folder)
    try:
        if args.run:
            run = reproduce(load_config(Path(args.run) / "config.toml"), args.run, progress=False)
            if run.computed:
                raise ResultsError(f"the run in {args.run} was not finished ({run.computed} cells computed now)")
            write_data(folder / "data.json", collect(run))
        data = load_data(folder / "data.json")
        config_text = (folder / "config.toml").read_text(encoding="utf-8")
        command = args.command or (folder / "command.txt").read_text(encoding="utf-8").strip()
        files.make_folder(folder / "figures", ResultsError, "the figures folder")
        text, numbers = render(data, config_text, command, folder / "figures")
        files.atomic_write(folder / "BASELINES.md", text)
        files.atomic_write(folder / "numbers.json", json.dumps(numbers, indent=1) + "\n")
    except (AbsprobError, OSError) as e:
        print(f"absprob: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
