"""``REPORT.md``: the configuration, run time, figures and a table of the paper's claims
(docs/experiments.md) with the measured numbers and a verdict (holds / does not hold / unclear /
not tested at this scale).

The claims are :class:`~.claims.Claim` records made by one function each
(``transfer_claims.py``, ``source_claims.py``, ``extra_methods.py``); their verdict rules live
in ``verdicts.py``, which also states them in words for the report.
"""

from __future__ import annotations

import dataclasses
import json
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import tomli_w

from ...domains import domain_record
from ...support import files
from ...errors import ResultsError

from ..claims.record import GAIN, READINGS, SUCCESS, Claim
from ..claims.claims_table import claims_section, rules_of_claims, tost_section
from ..run.config import DIFFERENCE, PAPER_LIBRARY_SIZES, PEAK, SLOPE, library_name
from ..run.maps import each_map, map_label, shown_map
from . import extra_methods
from ..stats import readings
from .figures import curves_figure, sizes_figure, source_count_figure, source_count_targets_figure
from ..stats.inference import hierarchical_mean
from ..kinds import KINDS, Experiment
from ..methods import paper_only
from ..claims.measures import FINAL, Measures
from .rliable_section import rliable_section
from .choice_section import choice_section
from ..run.runner import RunSummary
from ..stats.significance import Summary, combine
from ..claims.source_claims import Sources, source_count_claims
from ..claims.pooled_source_claims import Pooled, pooled_source_claims, rules_words
from ..claims.transfer_claims import EARLY, Transfer, transfer_claims
from ..claims.verdicts import NOT_TESTED, doc_link, interval_words, rules_section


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


def library_sizes(run: RunSummary, n: int | None = None) -> dict[str, float]:
    """Per δ, the mean size over the orderings of the library after n sources (default: [sizes] n)."""
    k, n = run.config.knowledge, run.config.sizes.n if n is None else n
    return {library_name(d): float(np.mean([len(run.knowledge.library(o, d, n)) for o in range(k.orderings)]))
            for d in k.deltas}


def library_sizes_per_ordering(run: RunSummary, n: int | None = None) -> dict[str, list[int]]:
    k, n = run.config.knowledge, run.config.sizes.n if n is None else n
    return {library_name(d): [len(run.knowledge.library(o, d, n)) for o in range(k.orderings)] for d in k.deltas}


WHY = "why.md"
"""A hand-written reading of the verdicts kept in the output folder: REPORT.md includes it."""


def _why(out: Path) -> str:
    """The section "Why we differ from the paper" from ``out/why.md`` when the folder has one
    (written by hand from the sensitivity study, so that regenerating the report keeps it)."""
    path = out / WHY
    if not path.is_file():
        return ""
    return "## Why we differ from the paper\n\n" + path.read_text(encoding="utf-8").strip() + "\n\n"


def transfer_section(context: Context, experiment: Experiment) -> None:
    """Fig. 10 / 12 and a user's transfer experiment: the curves, the c_K and success table,
    the readings, the rliable measures and the claims."""
    config, measures, evaluation, figures = context.config, context.measures, context.config.evaluation, context.figures
    exp_id, title, exp, stem = experiment.name, experiment.title, experiment.record, experiment.stem
    groups, numbers = context.groups[exp_id], context.numbers
    transfer = Transfer.of(paper_only(exp), groups, title, measures, evaluation)
    rows = transfer_claims(transfer)
    data: dict[str, dict[str, Any]] = {"bands": dict(transfer.bands), "table": dict(transfer.table),
                                       "success": dict(transfer.success)}
    more, extra_bands, extra_table, extra_success = extra_methods.transfer_rows(exp, groups, title, data["table"],
                                                                                measures, evaluation)
    data["bands"].update(extra_bands)
    data["table"].update(extra_table)
    data["success"].update(extra_success)
    context.claims.extend(rows + more)
    png = curves_figure(figures / f"{stem}.png", data["bands"],
                        f"{title} analogue: {map_label(exp.map, config.domain)}, n = {exp.n}, mean over {len(exp.targets)} targets",
                        executions=exp.executions, targets=len(exp.targets))
    resampling = evaluation.resampling()
    random = {m: {r: hierarchical_mean(measures.nested(exp_id, m, exp.n, list(exp.targets), r, FINAL), resampling)
                  for r in READINGS} for m in data["table"]}
    numbers[stem] = {
        m: {**dict(zip(("mean", "lo", "hi"), v)), f"c{EARLY}": float(data["bands"][m][0][min(EARLY, len(data["bands"][m][0])) - 1]),
            **dict(zip(("success", "success_lo", "success_hi"), data["success"][m])),
            "random_lo": random[m][GAIN].low, "random_hi": random[m][GAIN].high,
            "success_random_lo": random[m][SUCCESS].low, "success_random_hi": random[m][SUCCESS].high}
        for m, v in data["table"].items()}
    reading_text, reading_numbers = readings.section(exp, groups)
    for m, values in reading_numbers.items():
        numbers[stem][m].update(values)
    table = "\n".join(
        f"| {m} | {v[0]:.4f} | [{random[m][GAIN].low:.4f}, {random[m][GAIN].high:.4f}] | [{v[1]:.4f}, {v[2]:.4f}] | "
        f"{100 * r[0]:.1f}% | [{100 * random[m][SUCCESS].low:.1f}, {100 * random[m][SUCCESS].high:.1f}] | "
        f"[{100 * r[1]:.1f}, {100 * r[2]:.1f}] |" for (m, v), r in zip(data["table"].items(), data["success"].values()))
    context.sections.append(
        f"## {title} analogue\n\n![{title}](figures/{png.name})\n\n"
        f"c_{config.learning.episodes}, the discounted gain, and the success rate (the share of the "
        "episodes that reached the goal), each the mean over targets, with its 95% interval from "
        f"{interval_words(evaluation.design)} and, "
        "labelled fixed effects, the stratified bootstrap of the executions within each target:\n\n"
        "| method | c_K | 95% CI | fixed effects | success | 95% CI | fixed effects |\n"
        f"| --- | --- | --- | --- | --- | --- | --- |\n{table}\n\n" + reading_text)
    choice_text, choice_numbers = choice_section(context.run, exp_id, exp, title, stem, figures)
    if choice_text:
        context.sections.append(choice_text)
    if choice_numbers:
        numbers[f"{stem}_choice"] = choice_numbers
    if context.rliable:
        rliable_text, numbers[f"{stem}_rliable"] = rliable_section(
            paper_only(exp), exp_id, title, measures, evaluation, figures, config.learning.gamma,
            config.knowledge.existential, config.domain)
        context.sections.append(rliable_text)


def source_count_section(context: Context, experiment: Experiment) -> None:
    """Fig. 11 and a user's source-count experiment: c_K over n per method and the claims."""
    config, measures, evaluation = context.config, context.measures, context.config.evaluation
    exp, groups, title = experiment.record, context.groups[experiment.name], experiment.title
    deltas = {library_name(d): d for d in config.knowledge.deltas}
    sources = Sources.of(paper_only(exp), groups, context.run.knowledge, deltas, measures, evaluation,
                         experiment.name, title)
    rows = source_count_claims(sources)
    points = dict(sources.points)
    more, extra_points = extra_methods.source_count_rows(exp, groups, points, measures, evaluation,
                                                         experiment.name, title)
    points.update(extra_points)
    context.claims.extend(rows + more)
    png = source_count_figure(context.figures / f"{experiment.stem}.png", exp.n_values, points, exp.episodes,
                              exp.target, executions=exp.executions, same=sources.same_policies(), title=title)
    context.numbers[experiment.stem] = {m: {"n": list(exp.n_values), "mean": v[0].tolist()} for m, v in points.items()}
    context.sections.append(f"## {title} analogue\n\n![{title}](figures/{png.name})\n")


def source_count_targets_section(context: Context, experiment: Experiment) -> None:
    """A source-count experiment over many targets: per method c_K over n on every target and
    the mean over targets with its interval, and the claims decided by the declared tests."""
    config, evaluation = context.config, context.config.evaluation
    exp, title = experiment.record, experiment.title
    deltas = {library_name(d): d for d in config.knowledge.deltas}
    pooled = Pooled(paper_only(exp), context.measures, context.run.knowledge, deltas, evaluation, {}, experiment.name,
                    title)
    context.claims.extend(pooled_source_claims(pooled))
    drawn = dataclasses.replace(pooled, exp=exp)  # the methods beyond the paper's are drawn too, not judged
    curves, numbers = {}, {}
    for m in exp.methods:
        per_target, estimates = drawn.curve(m)
        mean, low, high = (np.array([getattr(e, f) for e in estimates]) for f in ("estimate", "low", "high"))
        curves[m] = (per_target, mean, low, high)
        numbers[m] = {"n": list(exp.n_values), "mean": mean.tolist(), "low": low.tolist(), "high": high.tolist(),
                      "per_target": {t: v.tolist() for t, v in per_target.items()}}
    same = pooled.same_policies()
    png = source_count_targets_figure(context.figures / f"{experiment.stem}.png", exp.n_values, curves, exp.episodes,
                                      f"{title} ({map_label(exp.map, config.domain)})", interval_words(evaluation.design),
                                      executions=exp.executions, same=same)
    context.numbers[experiment.stem] = numbers
    if rules_words(evaluation) not in context.rules:
        context.rules.append(rules_words(evaluation))
    tests = {DIFFERENCE: "the mean over the window's two largest n minus the mean over its two smallest",
             SLOPE: "the least-squares slope over the window's n",
             PEAK: "the n of the highest value chosen on half of the orderings, tested on the other half"}
    context.sections.append(
        f"## {title} analogue\n\n![{title}](figures/{png.name})\n\n"
        f"c_{exp.episodes} over n on each of the {len(exp.targets)} targets and their mean with its 95% interval "
        f"({interval_words(evaluation.design)}). Its claims are decided by tests declared in `[evaluation]` before "
        f"the run: a rise over n in [{evaluation.rise_n[0]}, {evaluation.rise_n[1]}] and L100's decline over n in "
        f"[{evaluation.decline_n[0]}, {evaluation.decline_n[1]}] by `trend = \"{evaluation.trend}\"` "
        f"({tests[evaluation.trend]}), per target and ordering; the best library at each n of \"generalized best "
        "for every n\" is chosen on half of the orderings and tested on the other half.\n")


def sizes_section(context: Context, experiment: Experiment) -> None:
    """The library sizes after n sources beside the paper's, and their claim."""
    run, n, stem = context.run, experiment.record.n, experiment.stem
    sizes = library_sizes(run, n)
    paper = {library_name(d): s for d, s in PAPER_LIBRARY_SIZES.items()}
    context.numbers[stem] = sizes
    png = sizes_figure(context.figures / f"{stem}.png", sizes, paper, n, per_ordering=library_sizes_per_ordering(run, n))
    ok = all(abs(sizes[m] - paper[m]) <= max(1.0, 0.2 * paper[m]) for m in sizes if m in paper)
    comparable = n == 20 and any(m in paper for m in sizes)
    prefix = "" if experiment.name == "sizes" else f"{experiment.title}: "
    context.claims.extend(
        Claim(f"{prefix}library sizes after {n} tasks are 1, 5, 11, 20", experiment.title, reading,
              ", ".join(f"|{m}| = {v:g}" for m, v in sizes.items()),
              ("holds" if ok else "does not hold") if comparable else NOT_TESTED,
              "each mean size within max(1, 20 %) of the paper's" if comparable
              else "the configuration lacks what the claim needs", "largest |size - paper's size|",
              max((abs(sizes[m] - paper[m]) for m in sizes if m in paper), default=float("nan")))
        for reading in READINGS)
    title = "Library sizes" if experiment.name == "sizes" else f"{experiment.title}: library sizes"
    context.sections.append(f"## {title}\n\n![sizes](figures/{png.name})\n")


@dataclass
class Context:
    """What the report's sections read (the run, its groups and measures) and what they add to
    (claims, sections of REPORT.md, numbers of summary.json)."""

    run: RunSummary
    groups: dict[str, dict[tuple[str, int, str], Group]]
    measures: Measures
    figures: Path
    rliable: bool
    claims: list[Claim]
    sections: list[str]
    numbers: dict[str, Any]
    rules: list[str] = dataclasses.field(default_factory=list)
    """Words a kind adds to "How a verdict is decided" for the rules of its own claims."""

    @property
    def config(self) -> Any:
        return self.run.config


def write_report(run: RunSummary, out: str | Path, rliable: bool = True) -> Path:
    """Figures and REPORT.md under ``out``; also ``summary.json`` with every number shown.
    ``rliable=False`` leaves out the rliable measures (their bootstrap takes seconds per method:
    a study of many runs that reads only the verdicts can skip it)."""
    out = Path(out)
    figures = out / "figures"
    files.make_folder(figures, ResultsError, "the figures folder")
    config = run.config
    context = Context(run, aggregate(run), Measures(run.results), figures, rliable, [], [], {})
    for kind in KINDS.values():  # the sections by kind (transfer, source count, sizes), each in the config's order
        section = kind.report_section()
        for exp in config.named():
            if exp.kind is kind:
                section(context, exp)
    claims, sections, numbers, evaluation = context.claims, context.sections, context.numbers, config.evaluation
    k = config.knowledge
    fig10_targets = list(config.fig10.targets) if "10" in config.experiments and config.fig10.map == k.map else []
    map_figure = domain_record(config.domain).map_figure  # unset for a class without pictures of its problems
    maps = [map_figure(figures / "fig8_map.png", k.map, list(k.sources) + fig10_targets)] if map_figure else []
    if "12" in config.experiments and map_figure is not None:
        maps.append(map_figure(figures / "fig9_map.png", config.fig12.map, list(config.fig12.targets)))
    numbers["claims"] = [c.to_dict() for c in claims]
    files.atomic_write(out / "summary.json", json.dumps(numbers, indent=1, default=float) + "\n")
    text = (
        "# Reproduction of Koga, Freire & Costa (2014), §VI\n\n"
        f"Scale: `{config.scale}`; experiments: {', '.join(config.experiments)}.\n"
        f"Run time: {run.seconds:.1f} s ({run.computed} cells computed, {run.reused} reused from earlier runs; "
        f"{run.steps:,} environment steps in all stored cells).\n\n"
        f"## Claims of the paper\n\nThe claims of the paper's §VI ({doc_link('experiments.md', out)} lists them); "
        "\"How a verdict is decided\" below gives the rule of each verdict.\n\n"
        + claims_section(claims, evaluation.design) + "\n" + tost_section(claims) + rules_section(out, evaluation) + "".join(context.rules) + "\n"
        + rules_of_claims(claims) + _why(out) + "\n".join(sections) +
        "\n## Maps\n\n" + "\n".join(f"![{p.stem}](figures/{p.name})" for p in maps) +
        "\n\nBlue squares: source goals; green squares: target goals (each labelled with its name).\n\n"
        + configuration_section(run, out)
    )
    path = out / "REPORT.md"
    files.atomic_write(path, text)
    return path


def configuration_section(run: RunSummary, out: Path) -> str:
    """The configuration as given (as the run's config.toml holds it), a map file named by its
    path relative to the run folder: the report names no map by its absolute path."""
    given = run.config if run.given is None else run.given
    data = each_map(given.to_dict(), lambda ref: shown_map(ref, out, given.domain))
    note = ("" if data == given.to_dict() else
            "\nMap files are named relative to this folder (config.toml names them as given).\n")
    return f"## Configuration\n\n```toml\n{tomli_w.dumps(data)}```\n{note}"
