"""Tuning on the SOURCE tasks only, by one protocol for every constant the baselines comparison
sets: the two exploration baselines without transfer, and the three selectors of PRQ-learning on
both sides (the generalized policy, the libraries).

Everything below was fixed before any run (docs/decisions.md, "Tuning that brackets its optimum"):

* **Grids.** Each constant starts on a geometric grid of ratio √10 around its default
  (:data:`GRIDS`: value × √10^k), with 0 in front where 0 is in the constant's domain (0 turns
  the rule off: no bonus, no optimism, a uniform choice for ever, a greedy choice). Whenever
  the best value is the grid's last, the grid is widened by one more value (× √10) and scored,
  up to :data:`MAX_WIDENINGS` times; whenever it is the first and the first is not the domain's
  boundary 0, likewise downwards (÷ √10). The chosen value is then inside its grid, or at the
  domain's boundary 0, which the report says.
* **Scores.** The highest mean c_K wins (ties: the smaller value).
  - ``count_bonus`` (β) and ``optimistic`` (Q0): Q-learning without transfer on every source of
    ``[knowledge] sources``, :data:`EXECUTIONS` executions each.
  - The selectors (``softmax``: Δτ with τ0 the configuration's; ``ucb``: c; ``thompson``: σ):
    two folds of the sources, the first half's knowledge learning the second half's tasks and
    the other way round (:func:`folds`), each fold a Fig. 10 run of the configuration's
    learning with :data:`FOLD_ORDERINGS` orderings and :data:`EXECUTIONS` executions per
    method and task. A value's score for the generalized side is the mean c_K of
    ``generalized-<selector>``, for the library side the mean over every library of
    ``L<100δ>-<selector>`` (one value serves all δ, as ``[baselines] library_*`` holds one).
* **Maps.** The sources are those of ``[knowledge] map``; a map with no source tasks of its own
  (newdomain, Fig. 12's) takes the values tuned on the knowledge's map: its transfer methods
  plan nothing on it either.

Run: ``python -m absprob.experiments.studies.tuning --out FILE.json --work DIR`` (``--scale``,
``--config`` as ``absprob reproduce``). Every execution's seed derives from the root seed and
its identity, never from the value being scored, so the values of a grid are compared on common
random numbers.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import json
import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

from ...support import files
from ...errors import AbsprobError, ParameterError, ResultsError
from ...learning import LearningConfig, run_learning
from ..methods import GENERALIZED, Method, library_name
from ..run.cells import derived_seed
from ..run.config import (
    COUNT_BONUS, OPTIMISTIC, SELECTOR_FIELDS, SELECTOR_SIDES, BaselinesConfig, ReproductionConfig, TransferConfig,
    load_config, scale_config,
)
from ..run.runner import compiled, reproduce
from ..stats.statistics import cumulative_average

RATIO = math.sqrt(10.0)
"""The grids' step: half a decade."""
MAX_WIDENINGS = 6
"""How many values a grid may gain at either end after its first scoring."""
EXECUTIONS = 10
"""Executions per grid value and task: the budget, the same for every constant."""
FOLD_ORDERINGS = 2
"""Orderings of a fold's sources (each ordering's libraries and generalized policy serve every task)."""
SELECTORS = ("softmax", "ucb", "thompson")


@dataclass(frozen=True)
class Grid:
    """A constant's first grid: ``anchor`` × RATIO^k for k in ``powers``, with 0 in front when
    ``zero`` (0 is in the domain: the rule switched off)."""

    anchor: float
    powers: range
    zero: bool

    def values(self) -> list[float]:
        return ([0.0] if self.zero else []) + [_round(self.anchor * 10.0 ** (k / 2)) for k in self.powers]


def _round(value: float) -> float:
    """Six significant digits: the grid's values as written (0.01, not 0.010000000000000002)."""
    return float(f"{value:.6g}")


GRIDS = {
    COUNT_BONUS: Grid(0.001, range(-4, 5), zero=True),      # β: 1e-5 .. 0.1
    OPTIMISTIC: Grid(0.25, range(-6, 3), zero=True),        # Q0: 0.00025 .. 2.5
    "softmax": Grid(0.005, range(-4, 5), zero=True),        # Δτ: 0.00005 .. 0.5 (the paper's 0.005)
    "ucb": Grid(1.0, range(-6, 3), zero=True),              # c: 0.001 .. 10 (UCB1's 1)
    "thompson": Grid(0.5, range(-6, 3), zero=False),        # σ: 0.0005 .. 5 (0.5: the model's default)
}
"""The first grid of every constant, anchored at its default (docs/decisions.md)."""
FIELDS = {COUNT_BONUS: "count_beta", OPTIMISTIC: "optimistic_q_init"}
"""The [baselines] key each exploration tuning sets; a selector's is ``<side>_<field>``."""


@dataclass(frozen=True)
class Tuning:
    """One constant's scored grid (in increasing order), the value chosen and where it lies."""

    name: str
    key: str
    grid: tuple[float, ...]
    scores: tuple[float, ...]
    chosen: float
    place: str
    """"inside" (a larger and a smaller value scored lower) or "boundary" (0, the domain's end)."""


def bracket(grid: Grid, score: Callable[[float], float], name: str = "", key: str = "") -> Tuning:
    """Score the first grid, widen it while its best value is at an end that can move, and choose."""
    scored = {v: score(v) for v in grid.values()}
    for _ in range(MAX_WIDENINGS):
        values = sorted(scored)
        best = _best(scored)
        if best == values[-1]:
            wider = _round(best * RATIO)
        elif best == values[0] > 0:
            wider = _round(best / RATIO)
        else:
            break
        scored[wider] = score(wider)
    values = sorted(scored)
    best = _best(scored)
    if best in (values[0], values[-1]) and not (best == 0.0 == values[0]):
        raise ParameterError(f"{name}: the best value {best:g} is still at the end of its grid after {MAX_WIDENINGS} "
                             f"widenings (scores {', '.join(f'{v:g}: {scored[v]:.4f}' for v in values)})")
    return Tuning(name, key, tuple(values), tuple(scored[v] for v in values), best,
                  "boundary" if best == values[0] else "inside")


def _best(scored: dict[float, float]) -> float:
    """The value of the highest score; of equal scores, the smallest value."""
    return min(scored, key=lambda v: (-scored[v], v))


def source_score(config: ReproductionConfig, learning: LearningConfig, label: str, threads: int | None = None) -> float:
    """The mean over the source tasks of c_K, ``EXECUTIONS`` executions each, without transfer."""
    k, finals = config.knowledge, []
    for source in k.sources:
        task = compiled(k.map, source, learning.gamma, k.existential)
        seed = derived_seed(config.seed, f"tuning/{label}/{source}")
        result = run_learning(task, None, learning, executions=EXECUTIONS, seed=seed, threads=threads)
        finals.append(cumulative_average(result.gains, axis=1)[:, -1].mean())
    return float(np.mean(finals))


def exploration_score(config: ReproductionConfig, method: str, value: float, threads: int | None = None) -> float:
    baselines = dataclasses.replace(config.baselines, **{FIELDS[method]: value})
    learning = Method(method, method).learning(config.learning, baselines)
    return source_score(config, learning, f"{method}/{value!r}", threads)


def folds(sources: tuple[str, ...]) -> list[tuple[tuple[str, ...], tuple[str, ...]]]:
    """(knowledge, tasks): the first half of the sources learning the second, then the reverse."""
    if len(sources) < 4:
        raise ParameterError(f"tuning the selectors needs at least 4 source tasks (two folds of 2), got {len(sources)}")
    half = len(sources) // 2
    first, second = sources[:half], sources[half:]
    return [(first, second), (second, first)]


def fold_config(config: ReproductionConfig, knowledge: tuple[str, ...], tasks: tuple[str, ...],
                methods: tuple[str, ...], baselines: BaselinesConfig) -> ReproductionConfig:
    """The Fig. 10 run of one fold: ``knowledge``'s sources, ``tasks`` as targets on the same map."""
    k = config.knowledge
    return config.replace(
        experiments=("10",), baselines=baselines,
        knowledge=dataclasses.replace(k, sources=knowledge, orderings=FOLD_ORDERINGS),
        fig10=TransferConfig(map=k.map, targets=tasks, n=len(knowledge), executions=EXECUTIONS,
                             methods=methods),
        fig11=dataclasses.replace(config.fig11, map=k.map, target=tasks[0], n_values=(len(knowledge),)),
        fig12=dataclasses.replace(config.fig12, map=k.map, targets=tasks, n=len(knowledge)),
        sizes=dataclasses.replace(config.sizes, n=len(knowledge)), block=EXECUTIONS // FOLD_ORDERINGS)


class SelectorScores:
    """The two folds' runs of one selector at one value, both sides at once, cached by value."""

    def __init__(self, config: ReproductionConfig, work: Path, jobs: int, backend: str) -> None:
        self.config, self.work, self.jobs, self.backend = config, work, jobs, backend
        self.cache: dict[tuple[str, float], dict[str, float]] = {}

    def methods(self, selector: str) -> dict[str, tuple[str, ...]]:
        libraries = tuple(f"{library_name(d)}-{selector}" for d in self.config.knowledge.deltas)
        return {"generalized": (f"generalized-{selector}",), "library": libraries}

    def scores(self, selector: str, value: float) -> dict[str, float]:
        if (selector, value) not in self.cache:
            sides = self.methods(selector)
            field = SELECTOR_FIELDS[selector]
            baselines = dataclasses.replace(self.config.baselines,
                                            **{f"{side}_{field}": value for side in SELECTOR_SIDES})
            per_method: dict[str, list[float]] = {}
            for i, (knowledge, tasks) in enumerate(folds(self.config.knowledge.sources)):
                # the paper's generalized policy beside (a run holds one of the paper's methods): the same
                # cells at every value, so its records are computed once
                run_config = fold_config(self.config, knowledge, tasks,
                                         (GENERALIZED,) + sides["generalized"] + sides["library"], baselines)
                run = reproduce(run_config, self.work / "runs" / f"{selector}-{value!r}-fold{i + 1}",
                                backend=self.backend, jobs=self.jobs, progress=False, records=self.work / "records")
                for cell, result in run.results.items():
                    per_method.setdefault(cell.method, []).extend(result.final.tolist())
            means = {m: float(np.mean(v)) for m, v in per_method.items()}
            self.cache[selector, value] = {side: float(np.mean([means[m] for m in names]))
                                           for side, names in sides.items()}
        return self.cache[selector, value]


def tune_all(config: ReproductionConfig, work: Path, jobs: int = 1, backend: str = "loky",
             threads: int | None = None, log: Callable[[str], None] = print) -> list[Tuning]:
    """Every constant's tuning: the exploration baselines, then each selector on each side."""
    out = []
    for method in (COUNT_BONUS, OPTIMISTIC):
        t = bracket(GRIDS[method], functools.partial(_exploration, config, method, threads), method,
                    f"baselines.{FIELDS[method]}")
        log(_line(t))
        out.append(t)
    selector_runs = SelectorScores(config, work, jobs, backend)
    for selector in SELECTORS:
        for side in SELECTOR_SIDES:
            t = bracket(GRIDS[selector], functools.partial(_side_score, selector_runs, selector, side),
                        f"{side}-{selector}", f"baselines.{side}_{SELECTOR_FIELDS[selector]}")
            log(_line(t))
            out.append(t)
    return out


def _exploration(config: ReproductionConfig, method: str, threads: int | None, value: float) -> float:
    return exploration_score(config, method, value, threads)


def _side_score(runs: SelectorScores, selector: str, side: str, value: float) -> float:
    return runs.scores(selector, value)[side]


def _line(t: Tuning) -> str:
    return (f"{t.name}: " + ", ".join(f"{v:g} -> {s:.4f}" for v, s in zip(t.grid, t.scores))
            + f"; chosen {t.chosen:g} ({t.place})")


def baselines_table(tunings: list[Tuning]) -> str:
    """The ``[baselines]`` table of the chosen values (TOML), for a configuration."""
    return "[baselines]\n" + "".join(f"{t.key.split('.', 1)[1]} = {t.chosen!r}\n" for t in tunings)


def section(data: dict) -> str:
    """The tuning's section of BASELINES.md, from a tuning.json alone: per constant its grid, the
    chosen value with its score and those of its two neighbours, and where the value lies."""
    rows = []
    for t in data["tunings"]:
        grid, scores = t["grid"], t["scores"]
        i = grid.index(t["chosen"])
        below = f"{grid[i - 1]:g}: {scores[i - 1]:.4f}" if i > 0 else "(none: 0 is the domain's end)"
        above = f"{grid[i + 1]:g}: {scores[i + 1]:.4f}"
        rows.append(f"| {t['name']} | `{t['key']}` | {len(grid)} values, {grid[0]:g} to {grid[-1]:g} | "
                    f"**{t['chosen']:g}**: {scores[i]:.4f} | {below} | {above} | {t['place']} |")
    off = [t["name"] for t in data["tunings"] if t["place"] == "boundary"]
    named = " and ".join(", ".join(off).rsplit(", ", 1))
    note = (f" For {named} the best value is 0, the rule switched off: no value above 0 scored higher, "
            "so the tuned method is Q-learning without it (no_transfer's learning, under its own seeds)."
            if off else "")
    return ("## Tuning\n\n"
            f"Every constant was tuned on {data['map']}'s {len(data['sources'])} source tasks only, by the rule declared "
            f"before the run (docs/decisions.md, \"Tuning that brackets its optimum\"): {data['rule']}. The exploration "
            f"baselines learned each source without transfer, {data['executions']} executions of K = {data['episodes']}; "
            f"the selectors learned on {len(data['folds'])} folds of the sources (half the knowledge, the other half the "
            f"tasks), {data['fold_orderings']} orderings, {data['executions']} executions per method and task. "
            f"{data['other_maps'][0].upper()}{data['other_maps'][1:]}. Q-learning without transfer scored "
            f"{data['no_transfer_score']:.4f} on the same sources.{note}\n\n"
            "| constant | key | grid scored | chosen: mean c_K | next below | next above | place |\n"
            "| --- | --- | --- | --- | --- | --- | --- |\n" + "\n".join(rows) + "\n")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m absprob.experiments.studies.tuning", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", required=True, help="the JSON file of the grids, scores and chosen values")
    parser.add_argument("--work", required=True, help="a folder for the selectors' fold runs and their records")
    parser.add_argument("--scale", choices=("quick", "paper"), default="paper")
    parser.add_argument("--config", help="a reproduction configuration (TOML); its sources and learning apply")
    parser.add_argument("--jobs", type=int, default=1, help="worker processes of the fold runs")
    parser.add_argument("--threads", type=int, help="numba threads (results do not depend on it)")
    args = parser.parse_args(argv)
    start = time.perf_counter()
    try:
        files.check_writable(args.out, "--out")
        config = load_config(args.config, scale_config(args.scale)) if args.config else scale_config(args.scale)
        work = Path(args.work)
        files.make_folder(work, ResultsError, "--work")
        tunings = tune_all(config, work, args.jobs, threads=args.threads)
        reference = source_score(config, config.learning, "no_transfer", args.threads)
    except AbsprobError as e:
        print(f"absprob: error: {e}", file=sys.stderr)
        return 2
    data = {"map": config.knowledge.map, "sources": list(config.knowledge.sources), "executions": EXECUTIONS,
            "episodes": config.learning.episodes, "fold_orderings": FOLD_ORDERINGS,
            "folds": [{"knowledge": list(k), "tasks": list(t)} for k, t in folds(config.knowledge.sources)],
            "ratio": RATIO, "max_widenings": MAX_WIDENINGS,
            "rule": "highest mean c_K over the tuning tasks; ties: the smaller value; a grid is widened by one value "
                    "(x or / sqrt(10)) while its best value is at an end other than 0",
            "other_maps": "a map without source tasks of its own (newdomain) takes these values",
            "no_transfer_score": reference, "seconds": round(time.perf_counter() - start, 1),
            "tunings": [{"name": t.name, "key": t.key, "grid": list(t.grid), "scores": list(t.scores),
                         "chosen": t.chosen, "place": t.place} for t in tunings]}
    files.atomic_write(args.out, json.dumps(data, indent=1) + "\n")
    print(f"no_transfer (for reference, not tuned): {reference:.4f}")
    print(baselines_table(tunings), end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
