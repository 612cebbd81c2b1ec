"""The sensitivity study (``absprob sensitivity``): do the verdicts depend on our own choices?

Runs are the baseline configuration, each variant changed one at a time (``--vary KEY=V1,V2``
on any field of any section, checked by the configuration's own validators), and N random goal
placements (``[placement] seed = 1..N``). Every run goes through :func:`~.runner.reproduce`
into its own folder ``runs/<name>`` (its REPORT.md, summary.json, config.toml), and all runs
share one records folder ``records/``: planning and cell records are keyed by their full
inputs, so a variant that changes only ``[learning]`` re-plans nothing, a variant of the own
policies only re-runs the library cells, and a second invocation reuses everything. The
study's ``SENSITIVITY.md`` is written from the runs' ``summary.json`` files.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re
import time
import tomllib
from collections import Counter
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping, Sequence

import tomli_w

from ...support import files
from ...support.checks import ITERATION_SECONDS, STEP_SECONDS, check_work, cut, shown
from ...errors import AbsprobError, FileFormatError, ParameterError
from ..run.cells import check_run, implied_work, work_line
from ..claims.record import read_claims
from ..run.config import ConfigReader, PlacementConfig, ReproductionConfig
from ..run.config import load_config
from ..claims.deciding import deciding_values
from ..stats.factorial import design
from . import effects
from .factorial_study import factorial_section, placement_section
from ..report.figures import sensitivity_figure
from ..report.document import write_report
from ..run.runner import reproduce
from ..run.lock import FolderLock
from ..run.store import Store
from ..claims.verdicts import NOT_TESTED, VERDICTS
from ..kinds import paper_of_kind, stem

MARK = {"holds": "✓", "does not hold": "✗", "unclear": "?", NOT_TESTED: "n/t"}
BASELINE = "baseline"
NOT_VARIED = ("scale", "experiments")  # labels, not inputs of any result
DEFAULT_VARIANTS = (
    "learning.ties=first",
    "learning.reuse_score=average,undiscounted",
    "learning.q_init=1.0",
    "learning.delta_tau=0.05",
    "knowledge.ties=reverse",
    "knowledge.own_iterations=1000",
    "knowledge.epsilon=0.01",
    "knowledge.existential=true",
    "knowledge.step=line-search",
)
"""Every switch of an unforced choice (docs/decisions.md); one whose field this version does not
have is left out of the default study, and SENSITIVITY.md says so."""
PLACEMENT_FIG11_N = (1, 2, 3, 5, 8, 12, 16, 20)
"""Fig. 11's n values in the placement runs by default (the study's one budget knob, option
``--placement-fig11``): the baseline and the variants keep the scale's n values, but a placement
re-plans every generalized policy, whose cost grows with Σ n, and re-runs every Fig. 11 cell."""


@dataclass(frozen=True)
class Run:
    """One run of the study: its name (also its folder under ``runs/``), what kind of run, the
    changed key and value text for a variant, and its configuration."""

    name: str
    kind: str  # "baseline" | "variant" | "factorial" | "placement"
    config: ReproductionConfig
    key: str = ""
    value: str = ""
    point: tuple[tuple[str, str], ...] = ()
    """A factorial design point: every factor's level (the baseline's when the study has a design)."""


# -- building the runs ---------------------------------------------------------------------------


def split_values(text: str) -> list[str]:
    """``V1,V2`` split on the commas outside brackets and quotes (a value may be a TOML list)."""
    out, depth, quote, current = [], 0, "", ""
    for ch in text:
        if quote:
            quote = "" if ch == quote else quote
        elif ch in "\"'":
            quote = ch
        elif ch in "[{":
            depth += 1
        elif ch in "]}":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append(current.strip())
            current = ""
            continue
        current += ch
    out.append(current.strip())
    return out


def _toml_value(text: str) -> Any:
    """A value as TOML reads it (``1.0``, ``true``, ``"x"``, ``[1, 2]``), or else the bare string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except (tomllib.TOMLDecodeError, ValueError, RecursionError):  # e.g. 5000 digits, or 10000 brackets
        return text


def _configured(base: ReproductionConfig, changes: Sequence[tuple[str, str]], option: str) -> ReproductionConfig:
    """``base`` with every (key, value text) of ``changes`` set, built (so checked) by the
    configuration's validators; a bad value is one :class:`ParameterError` line naming it."""
    data: dict[str, Any] = {}
    for key, text in changes:
        inner = data
        *sections, name = key.split(".")
        for section in sections:
            inner = inner.setdefault(section, {})
        inner[name] = _toml_value(text)
    try:
        reader = ConfigReader("", option)
        return ReproductionConfig(**reader.merge(base, data, ""))
    except FileFormatError as e:
        raise ParameterError(f"{option} {cut('+'.join(f'{k}={t}' for k, t in changes))}: {e.problems[0].message}") from None
    except AbsprobError as e:
        raise ParameterError(f"{option} {cut('+'.join(f'{k}={t}' for k, t in changes))}: {e}") from None


def parse_item(item: str, option: str = "--vary") -> tuple[str, list[str]]:
    """``KEY=V1,V2`` as (key, value texts); refuses a malformed item, a label key or an empty value."""
    key, sep, values = item.partition("=")
    key = key.strip()
    if not sep or not key or not values.strip():
        raise ParameterError(f"{option} {shown(item)}: expected KEY=V1,V2 (e.g. learning.ties=first)")
    if key in NOT_VARIED:
        raise ParameterError(f"{option} {cut(key)}: {cut(key)} is a label, not an input of the results")
    if key == "domain_module":  # code to run: named once, on the command line or in the baseline
        raise ParameterError(f"{option} {cut(key)}: the module is not varied (name it once with --domain-module)")
    texts = split_values(values)
    if any(not text for text in texts):
        raise ParameterError(f"{option} {cut(item)}: an empty value")
    return key, texts


MAX_RUNS = 10_000
"""The most runs a study may hold (each is a configuration built and checked before the first starts)."""


def check_design(base: ReproductionConfig, vary_items: Sequence[str], factorial_items: Sequence[str], placements: int,
                 allow_long: bool = False, workers: int = 1) -> int:
    """The number of runs a study of these items implies, counted from the items before any
    configuration is built: refused past :data:`MAX_RUNS`, and when that many runs of the
    baseline's work pass the one-hour rule without ``allow_long`` (the baseline alone first, so
    a run too long by itself is named as such). Returns the count."""
    check_run(base, f"run {BASELINE}", allow_long, workers)
    points = 1
    for item in factorial_items:
        points *= len(parse_item(item, "--factorial")[1])
        if points > MAX_RUNS:
            break
    runs = points + sum(len(parse_item(item)[1]) for item in vary_items) + placements
    what = (f"the study's {runs:,} runs" if runs <= MAX_RUNS else f"the study's more than {MAX_RUNS:,} runs")
    if runs > MAX_RUNS:
        raise ParameterError(f"{what} are too many (at most {MAX_RUNS:,}, each a configuration built and checked "
                             "first): fewer levels or values")
    steps, iterations, _ = implied_work(base)
    check_work(runs * (steps * STEP_SECONDS + iterations * ITERATION_SECONDS),
               f"{what}, each about as much work as the baseline's", allow_long, workers)
    return runs


def vary(base: ReproductionConfig, item: str) -> list[Run]:
    """The runs of one ``--vary KEY=V1,V2`` item, each validated by building its configuration.
    A bad key or value is one :class:`ParameterError` line naming the item."""
    key, texts = parse_item(item)
    return [Run(f"{key}={text}", "variant", _configured(base, [(key, text)], "--vary"), key, text) for text in texts]


def factorial_runs(base: ReproductionConfig, items: Sequence[str]) -> tuple[dict[str, tuple[str, ...]], list[Run]]:
    """The levels of ``--factorial KEY=V1,V2 ...`` (each factor's reference level first: the one
    that leaves the baseline unchanged, which must be among them) and the runs of every design
    point but the baseline's, each configuration built (so checked) here."""
    levels: dict[str, tuple[str, ...]] = {}
    for item in items:
        key, texts = parse_item(item, "--factorial")
        if key in levels:
            raise ParameterError(f"--factorial {cut(key)} is given twice")
        if len(texts) < 2:
            raise ParameterError(f"--factorial {cut(item)}: a factor needs two or more levels")
        configs = [_configured(base, [(key, t)], "--factorial") for t in texts]
        if any(a == b for i, a in enumerate(configs) for b in configs[i + 1:]):
            raise ParameterError(f"--factorial {cut(item)}: two levels give the same configuration")
        reference = [t for t, c in zip(texts, configs) if c == base]
        if not reference:
            raise ParameterError(f"--factorial {cut(item)}: no level is the baseline's own value; include it "
                                 "(the reference level the effects are measured from)")
        levels[key] = (reference[0], *(t for t in texts if t != reference[0]))
    runs = []
    for point in design(levels):
        changes = [(k, v) for k, v in point.items() if v != levels[k][0]]
        if changes:
            runs.append(Run("factorial:" + "+".join(f"{k}={v}" for k, v in changes), "factorial",
                            _configured(base, changes, "--factorial"), "+".join(k for k, _ in changes),
                            "+".join(v for _, v in changes), tuple(point.items())))
    return levels, runs


def has_field(config: ReproductionConfig, key: str) -> bool:
    """Whether ``key`` (``section.field`` or a top-level field) names a field of this version."""
    obj: Any = config
    for part in key.split("."):
        if not dataclasses.is_dataclass(obj) or part not in {f.name for f in fields(obj)}:
            return False
        obj = getattr(obj, part)
    return True


def default_variants(base: ReproductionConfig) -> tuple[list[Run], list[str]]:
    """The runs of :data:`DEFAULT_VARIANTS` whose field exists here, and the items left out (a
    field this version lacks, or a value its validator refuses: each said in SENSITIVITY.md)."""
    runs, skipped = [], []
    for item in DEFAULT_VARIANTS:
        if not has_field(base, item.partition("=")[0]):
            skipped.append(f"{item} (no such field in this version)")
            continue
        try:
            runs += vary(base, item)
        except ParameterError as e:
            skipped.append(f"{item} (refused: {e})")
    return runs, skipped


def placement_config(base: ReproductionConfig, seed: int, fig11_n: Sequence[int] | None = PLACEMENT_FIG11_N,
                     rule: str = "rooms") -> ReproductionConfig:
    """The baseline with goals placed by ``seed`` and Fig. 11 at those of the baseline's n values
    that are in ``fig11_n`` (all of them when ``fig11_n`` is None or keeps fewer than three)."""
    ns = tuple(n for n in base.fig11.n_values if fig11_n is None or n in fig11_n)
    fig11 = dataclasses.replace(base.fig11, n_values=ns if len(ns) >= 3 else base.fig11.n_values)
    return base.replace(placement=PlacementConfig(seed=seed, rule=rule), fig11=fig11)


def study_runs(base: ReproductionConfig, items: Sequence[str] | None, placements: int,
               fig11_n: Sequence[int] | None = PLACEMENT_FIG11_N, factorial: Sequence[Run] = (),
               rule: str = "rooms", levels: Mapping[str, Sequence[str]] | None = None) -> tuple[list[Run], list[str]]:
    """The baseline, the variants (``items``, or the default set when None), the factorial design
    points (:func:`factorial_runs`) and the placements (drawn by ``rule``, Fig. 11 at ``fig11_n``,
    see :func:`placement_config`); every configuration is built (so checked) here, before any work."""
    if isinstance(placements, bool) or not isinstance(placements, int) or placements < 0:
        raise ParameterError(f"--placements = {placements!r} must be an integer >= 0")
    if base.placement.seed is not None:
        raise ParameterError("the baseline configuration has a [placement] seed: the study's baseline is the shipped goals")
    reference = tuple((k, v[0]) for k, v in (levels or {}).items())  # the baseline's design point
    runs = [Run(BASELINE, "baseline", base, point=reference)]
    skipped: list[str] = []
    if items is None:
        variants, skipped = default_variants(base)
    else:
        variants = [run for item in items for run in vary(base, item)]
    names = Counter(r.name for r in variants)
    if repeated := [n for n, c in names.items() if c > 1]:
        raise ParameterError(f"--vary {cut(repeated[0])} is given twice")
    runs += variants
    runs += factorial
    prefix = "placement" if rule == "rooms" else f"placement-{rule}"
    runs += [Run(f"{prefix}-{k}", "placement", placement_config(base, k, fig11_n, rule), "placement.seed", str(k))
             for k in range(1, placements + 1)]
    for run in runs:
        try:
            run.config.check_goals()
        except ParameterError as e:  # a goal a variant names: the option that named it is said
            option = {"variant": "--vary", "factorial": "--factorial"}.get(run.kind)
            if option is None:
                raise
            raise ParameterError(f"{option} {cut(run.name)}: {e}") from None
    return runs, skipped


# -- running -------------------------------------------------------------------------------------


def folder_name(name: str) -> str:
    return re.sub(r"[^\w.=+-]", "_", name)


def run_study(runs: Sequence[Run], out: str | Path, backend: str = "loky", jobs: int = 1, address: str | None = None,
              progress: bool = True, skipped: Sequence[str] = (), command: str = "",
              levels: Mapping[str, Sequence[str]] | None = None) -> Path:
    """Run (or resume) every run under ``out/runs`` with shared ``out/records``; write SENSITIVITY.md
    (with the factorial section when ``levels`` names the design of the factorial runs). The
    study's folder is locked for the whole study: a second study on it is refused at once."""
    out = Path(out)
    with FolderLock(out):
        return _run_study(runs, out, backend, jobs, address, progress, skipped, command, levels)


def _run_study(runs: Sequence[Run], out: Path, backend: str, jobs: int, address: str | None, progress: bool,
               skipped: Sequence[str], command: str, levels: Mapping[str, Sequence[str]] | None) -> Path:
    start = time.perf_counter()
    files.check_replaceable(out, ("SENSITIVITY.md", "sensitivity.json", "figures/sensitivity.png", "records/.gitignore"),
                            ("figures", "records", "runs"))
    for run in runs:  # claim every run's folder first: one holding another configuration stops the study now
        Store(files.inside(out, out / "runs" / folder_name(run.name)), run.config.fingerprint())
    (out / "records").mkdir(parents=True, exist_ok=True)
    files.atomic_write(out / "records" / ".gitignore", "# the study's raw records: large, and rebuilt by the study itself\n*\n")
    done = []
    for i, run in enumerate(runs, 1):
        folder = out / "runs" / folder_name(run.name)
        print(f"[{i}/{len(runs)}] {run.name}: {work_line(run.config)}", flush=True)
        summary = reproduce(run.config, folder, backend=backend, jobs=jobs, address=address, progress=progress,
                            records=out / "records")
        write_report(summary, folder, rliable=False)  # the study reads verdicts, not the rliable measures
        done.append({"name": run.name, "kind": run.kind, "key": run.key, "value": run.value,
                     "folder": str(folder.relative_to(out)), "seconds": summary.seconds,
                     "computed": summary.computed, "reused": summary.reused,
                     "planning_seconds": summary.planning_seconds,
                     "numbers": json.loads((folder / "summary.json").read_text(encoding="utf-8")),
                     **({"point": dict(run.point)} if run.point else {}), "deciding": deciding_values(summary)})
    seconds = time.perf_counter() - start
    scale = runs[0].config.scale if runs else ""
    path = write_sensitivity(done, out, seconds, scale, runs[0].config.learning.episodes, skipped, command, levels)
    print(run_time_line(done, seconds), flush=True)
    return path


def run_time_line(done: Sequence[Mapping[str, Any]], seconds: float) -> str:
    """The study's run-time line (SENSITIVITY.md has it too)."""
    computed, reused = sum(r["computed"] for r in done), sum(r["reused"] for r in done)
    return (f"Total run time (this invocation): {seconds:.1f} s for {len(done)} runs ({computed} cells computed, "
            f"{reused} reused from earlier runs or shared with another run of the study).")


# -- the study's report ----------------------------------------------------------------------------


def _rows(run: Mapping[str, Any]) -> list[tuple[str, str, str, str, float | None]]:
    """(claim, measured, verdict, decider, value) of each claim of one run's summary.json."""
    return [(c.key, c.measured, c.verdict, c.decider, c.value if math.isfinite(c.value) else None)
            for c in read_claims(run["numbers"])]


def verdict_table(run: Mapping[str, Any]) -> dict[str, str]:
    """claim → verdict of one run (from its summary.json numbers)."""
    return {c[0]: c[2] for c in _rows(run)}


def count_verdicts(tables: Sequence[Mapping[str, str]]) -> dict[str, Counter]:
    """Per claim, how many of the tables (one per placement) give each verdict; a claim a table
    lacks is not counted for it."""
    out: dict[str, Counter] = {}
    for table in tables:
        for claim, verdict in table.items():
            if verdict not in VERDICTS:
                raise ParameterError(f"claim {claim!r}: unknown verdict {verdict!r}")
            out.setdefault(claim, Counter())[verdict] += 1
    return out


def _num(x: Any) -> str:
    return "n/a" if x is None else f"{x:.4g}"


def write_sensitivity(done: Sequence[Mapping[str, Any]], out: Path, seconds: float, scale: str, episodes: int,
                      skipped: Sequence[str] = (), command: str = "",
                      levels: Mapping[str, Sequence[str]] | None = None) -> Path:
    """SENSITIVITY.md (and its figure) from the finished runs."""
    data: dict[str, Any] = {"seconds": seconds, "scale": scale, "episodes": episodes, "command": command,
                            "skipped": list(skipped), "runs": list(done)}
    if levels:
        data["factorial"] = {"levels": {k: list(v) for k, v in levels.items()}}
    files.atomic_write(out / "sensitivity.json", json.dumps(data, indent=1) + "\n")  # the data first: kept if the report fails
    figures = out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    baseline = next(r for r in done if r["kind"] == "baseline")
    variants = [r for r in done if r["kind"] == "variant"]
    placements = [r for r in done if r["kind"] == "placement"]
    single = [r for r in done if r["kind"] == "factorial" and "+" not in r["key"]]  # one factor moved
    short = _short_names(done)
    tables = {r["name"]: verdict_table(r) for r in done}
    lines = _head(done, seconds, scale, command, skipped)
    lines += _runs_section(done, baseline, short)
    lines += _verdicts_section(done, baseline, short, tables)
    lines += _methods_sections(done, baseline, short, figures, episodes)
    evaluation = _baseline_config(out, baseline).evaluation
    lines += _changes_section(baseline, [*variants, *single], evaluation)
    if levels:
        lines += factorial_section(done, levels, evaluation)
    if placements:
        lines += _placements_section(placements, baseline, tables)
    if not levels:
        lines += _nested_factorial(out)
    path = out / "SENSITIVITY.md"
    files.atomic_write(path, "\n".join(lines) + "\n\n## Baseline configuration\n\n```toml\n"
                       + _baseline_toml(out, baseline) + "```\n")
    return path


def _short_names(done: Sequence[Mapping[str, Any]]) -> dict[str, str]:
    """The column name of every run: base, p<seed> for a placement, v<i> or f<i> (its place
    among the runs) for a variant or a factorial run."""
    letter = {"variant": "v", "factorial": "f"}
    return {r["name"]: ("base" if r["kind"] == "baseline" else f"p{r['value']}" if r["kind"] == "placement"
                        else f"{letter[r['kind']]}{i}") for i, r in enumerate(done)}


def _planning_timed(done: Sequence[Mapping[str, Any]]) -> bool:
    """Every run has its planning time (the runs table then has a column for it)."""
    return all("planning_seconds" in r for r in done)


def _head(done: Sequence[Mapping[str, Any]], seconds: float, scale: str, command: str,
          skipped: Sequence[str]) -> list[str]:
    """The title, the command, the times and the default variants left out."""
    lines = [f"# Sensitivity of the verdicts (scale `{scale}`)", ""]
    if command:
        lines += [f"Command: `{command}`", ""]
    lines += [run_time_line(done, seconds), ""]
    if _planning_timed(done):
        lines += [f"Planning (every policy planned, or read back from the shared records): "
                  f"{sum(r['planning_seconds'] for r in done):.1f} s of it, per run in the table below.", ""]
    if skipped:
        lines += ["Default variants left out: " + "; ".join(skipped) + ".", ""]
    return lines


def _runs_section(done: Sequence[Mapping[str, Any]], baseline: Mapping[str, Any], short: Mapping[str, str]) -> list[str]:
    """One row per run: its column name, what it changed, its folder, time and cells."""
    planning = _planning_timed(done)
    lines = ["## Runs", "", "| column | run | changed | folder | time (s) | cells computed | reused |"
             + (" planning (s) |" if planning else ""), "| --- | --- | --- | --- | --- | --- | --- |"
             + (" --- |" if planning else "")]
    for r in done:
        changed = "—" if r["kind"] == "baseline" else ", ".join(
            f"`{k} = {v}`" for k, v in zip(r["key"].split("+"), r["value"].split("+")))
        if r["kind"] == "placement" and _fig11_n(r) != _fig11_n(baseline):
            changed += f" (Fig. 11 at n = {', '.join(map(str, _fig11_n(r)))})"
        lines.append(f"| {short[r['name']]} | {r['name']} | {changed} | `{r['folder']}` | {r['seconds']:.1f} | "
                     f"{r['computed']} | {r['reused']} |" + (f" {r['planning_seconds']:.2f} |" if planning else ""))
    return lines


def _verdicts_section(done: Sequence[Mapping[str, Any]], baseline: Mapping[str, Any], short: Mapping[str, str],
                      tables: Mapping[str, Mapping[str, str]]) -> list[str]:
    """Every claim of the baseline, its verdict in every run."""
    lines = ["", "## Verdicts", "", "✓ holds, ✗ does not hold, ? unclear, n/t not tested at this scale; the columns are the runs above.", "",
             "| claim | " + " | ".join(short[r["name"]] for r in done) + " |",
             "| --- |" + " --- |" * len(done)]
    for claim in (c[0] for c in _rows(baseline)):
        lines.append(f"| {claim} | " + " | ".join(MARK.get(tables[r["name"]].get(claim, ""), "—") for r in done) + " |")
    return lines


def _methods_sections(done: Sequence[Mapping[str, Any]], baseline: Mapping[str, Any], short: Mapping[str, str],
                      figures: Path, episodes: int) -> list[str]:
    """Per figure of the baseline among Figs. 10 and 12, c_10 / c_K of every method in every run;
    then the figure of c_K per run with its intervals."""
    lines: list[str] = []
    panels: dict[str, dict[str, dict[str, tuple]]] = {}
    for fig, title in ((stem(name), title) for name, _, title in paper_of_kind("transfer")):
        if fig not in baseline["numbers"]:
            continue
        methods = list(baseline["numbers"][fig])
        lines += ["", f"## {title}: c_10 / c_{episodes} per method", "",
                  "| run | " + " | ".join(methods) + " |", "| --- |" + " --- |" * len(methods)]
        for r in done:
            table = r["numbers"].get(fig, {})
            lines.append(f"| {r['name']} | " + " | ".join(
                f"{table[m]['c10']:.4f} / {table[m]['mean']:.4f}" if m in table else "—" for m in methods) + " |")
            for m in methods:
                if m in table:
                    panels.setdefault(title, {}).setdefault(m, {})[short[r["name"]]] = (
                        table[m]["mean"], table[m]["lo"], table[m]["hi"])
    if panels:
        names = {short[r["name"]]: r["name"] if r["kind"] == "baseline" else f"{short[r['name']]}: {r['name']}"
                 for r in done}
        png = sensitivity_figure(figures / "sensitivity.png", panels, [short[r["name"]] for r in done], episodes,
                                 names=names)
        lines += ["", f"![c_{episodes} per run](figures/{png.name})", "",
                  f"c_{episodes} of each method per run (one row per run, named as in the runs table) with its stratified "
                  "bootstrap 95% CI."]
    return lines


def _placements_section(placements: Sequence[Mapping[str, Any]], baseline: Mapping[str, Any],
                        tables: Mapping[str, Mapping[str, str]]) -> list[str]:
    """Per claim, how many placements give each verdict and the range of its deciding quantity;
    then the placements' own section."""
    counts = count_verdicts([tables[r["name"]] for r in placements])
    lines = ["", f"## Over {len(placements)} random goal placements", "",
             "| claim | baseline | holds | does not hold | unclear | not tested | deciding quantity (min, max) |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for claim in (c[0] for c in _rows(baseline)):
        c = counts.get(claim, Counter())
        values = [x[4] for r in placements for x in _rows(r) if x[0] == claim and x[4] is not None]
        span = f"{min(values):.4g}, {max(values):.4g}" if values else "n/a"
        lines.append(f"| {claim} | {tables[BASELINE].get(claim, '—')} | {c['holds']} | {c['does not hold']} | "
                     f"{c['unclear']} | {c[NOT_TESTED]} | {span} |")
    return lines + placement_section(placements, baseline)


NESTED_FACTORIAL = "factorial"
"""A factorial study run into this sub-folder of a one-at-a-time study (another configuration,
e.g. more orderings) has its design's tables in the outer SENSITIVITY.md too."""


def _nested_factorial(out: Path) -> list[str]:
    """The factorial section of the study in ``out/factorial`` (read from its sensitivity.json),
    or nothing when the folder has none."""
    path = out / NESTED_FACTORIAL / "sensitivity.json"
    if not path.is_file():
        return []
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        inner = next(r for r in data["runs"] if r["kind"] == "baseline")
        evaluation = _baseline_config(out / NESTED_FACTORIAL, inner).evaluation
        section = factorial_section(data["runs"], data["factorial"]["levels"], evaluation)
    except (ValueError, KeyError, TypeError, StopIteration) as error:
        raise FileFormatError(f"{path}: not a factorial study's sensitivity.json ({error!r})") from None
    section[1] += f" (the study in [`{NESTED_FACTORIAL}/`]({NESTED_FACTORIAL}/SENSITIVITY.md))"
    return section


def _changes_section(baseline: Mapping[str, Any], variants: Sequence[Mapping[str, Any]], evaluation: Any) -> list[str]:
    """Per claim with per-target pairs, every variant's change of every pair against the
    baseline with its crossed interval and outcome (:mod:`.effects`); the claims without such
    pairs are named."""
    claims = list(baseline.get("deciding", {}))
    if not variants:
        return []
    lines = ["", "## How far each variant moves each claim", "",
             effects.rule_sentence(effects.margins_text(evaluation), "the variant's value of the pair minus the "
                                   "baseline's, per target and ordering (the cells share their seeds: common random "
                                   "numbers)"),
             "A verdict that differs from the baseline's in the verdicts table is not by itself a change: only these "
             "intervals say whether a choice moves a claim.", ""]
    rows = {c[0]: c for c in _rows(baseline)}
    left = [c for c in rows if c not in claims]
    if left:
        lines += ["Without per-target pairs (an episode number, a share of tests, a library size, Fig. 11, an extra "
                  "method's row), so shown by their verdicts only: " + "; ".join(left) + ".", ""]
    for claim in claims:
        changes = effects.variant_changes(baseline, variants, claim, effects.thresholds(claim, evaluation))
        if not changes:
            continue
        _, _, verdict, decider, value = rows.get(claim, (claim, "", "—", "", None))
        lines += [f"### {claim}", "", f"Baseline: {verdict} ({decider}: {_num(value)}, on "
                  f"{effects.decisive_pair(baseline, claim)}).", ""]
        lines += effects.table(changes, "variant") + ["", effects.summary(changes), ""]
    return lines


def _fig11_n(run: Mapping[str, Any]) -> list[int]:
    methods = run["numbers"].get("fig11", {})
    return next(iter(methods.values()))["n"] if methods else []


def _baseline_toml(out: Path, baseline: Mapping[str, Any]) -> str:
    """The baseline's configuration; without the [evaluation] table when its claims are plain
    rows ``[claim, measured, verdict, decider, value]``, whose verdicts take no [evaluation] setting."""
    data = _baseline_config(out, baseline).to_dict()
    if all(isinstance(c, list) for c in baseline["numbers"]["claims"]):
        data.pop("evaluation", None)
    return tomli_w.dumps(data)


def _baseline_config(out: Path, baseline: Mapping[str, Any]) -> ReproductionConfig:
    return load_config(out / baseline["folder"] / "config.toml")
