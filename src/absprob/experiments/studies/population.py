"""The population-of-buildings study (``absprob population``): does the generalized policy beat
the best library on buildings in general, or only on fv2006?

The buildings. Building k of N (k = 1..N) is ``generate.building`` with its size (``cells``)
drawn uniformly from ``[cells_low, cells_high]`` and its layout seed drawn beside it, both
from the seed ``derived_seed(seed, "population/building/k")`` (a digest, the same in every
process). Its 20 source and 10 target goals are drawn by ``generate.building`` itself:
distinct room cells chosen uniformly without replacement, so no two goals share a cell and
the targets are disjoint from the sources. Each building is a map file ``maps/bNN.map`` in
the study folder (name ``population-bNN``).

The runs. Every building is the Fig. 10 experiment on its own map (the knowledge of all its
sources, the libraries L0..L100, LG at the paper scale, no transfer) through
:func:`~.runner.reproduce`, in its folder ``runs/bNN``; its twin ``runs/bNN-c10`` repeats the
same cells for the first ``early`` episodes only. A cell's seed does not depend on its number
of episodes and learning goes episode by episode, so the twin's executions are the first
episodes of the long run's (checked on every cell: the twin's mean c_10 must be the long
run's), which gives each execution's own c_10. All runs share ``records/``; starting the
command again reuses every finished cell. fv2006 with its shipped goals runs the same way as a
reference, outside the population.
"""

from __future__ import annotations

import dataclasses
import json
import os
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from ...support import files
from ...support.checks import ITERATION_SECONDS, LIMITS, STEP_SECONDS, check_range, check_work
from ...domains.navigation import load_map
from ...domains.navigation.generate import MIN_CELLS, building
from ...errors import ParameterError, ResultsError
from ..run.cells import Cell, check_run, derived_seed, implied_work, work_line
from ..run.config import GENERALIZED, GROUPED, NO_TRANSFER, KnowledgeConfig, ReproductionConfig, TransferConfig, scale_config
from ..stats.inference import CROSSED, Resampling
from ..run.runner import Knowledge, compiled, reproduce
from ..run.store import CellResult, Store
from .population_stats import (
    Nested, building_gap, estimate_fields, judging_pair, nested_mean, population_gap, rank_relations, similarity,
    verdict,
)
from .population_report import write_population

SCALES = ("quick", "medium", "paper")
PAPER_METHODS = (GENERALIZED, "L0", "L25", "L50", "L100", NO_TRANSFER)
LIBRARIES = ("L0", "L25", "L50", "L100")
"""The paper's libraries: the best of these on the selection half is the comparator."""
REFERENCE = "fv2006"
STUDY_FILES = ("POPULATION.md", "population.json", "figures/population_gaps.png",
               "figures/population_similarity.png", "records/.gitignore")
STUDY_FOLDERS = ("figures", "records", "runs", "maps")


@dataclass(frozen=True)
class PopulationScale:
    """How much learning each building gets (the knowledge is always the paper's: 20 sources, 4
    orderings, every library)."""

    executions: int
    """Learning runs per method and target, spread evenly over the 4 orderings; a multiple of 8,
    so that each ordering's executions split into two halves of equal size."""
    methods: tuple[str, ...]
    block: int = 25


POPULATION_SCALES = {
    "quick": PopulationScale(8, PAPER_METHODS, block=2),
    "medium": PopulationScale(40, PAPER_METHODS, block=10),
    "paper": PopulationScale(100, (*PAPER_METHODS[:-1], GROUPED, NO_TRANSFER), block=25),
}
"""quick and medium: the paper's methods; paper: the paper's Fig. 10 size (100 executions) with LG."""


@dataclass(frozen=True)
class PopulationConfig:
    """The study's declared choices, fixed before any run (docs/decisions.md)."""

    buildings: int = 30
    """How many buildings, k = 1..N."""
    scale: str = "quick"
    """quick, medium or paper (:data:`POPULATION_SCALES`)."""
    seed: int = 2014
    """Root of the buildings' draws and of every run's seeds (the reproduction's root seed)."""
    cells_low: int = 200
    cells_high: int = 600
    """Each building's size (room and corridor cells asked of ``generate.building``) is drawn
    uniformly from [cells_low, cells_high]; fv2006 has 286 ground states."""
    sources: int = 20
    targets: int = 10
    episodes: int = 2000
    """K of every learning run (the paper's); the score c_K is read at its end."""
    early: int = 10
    """c_early, the early score beside c_K (the paper's Figs. 10 and 12 read c_10)."""
    reference: bool = True
    """Also run fv2006 with its shipped goals (outside the population)."""
    resampling: Resampling = field(default_factory=lambda: Resampling(design=CROSSED))
    """The bootstrap of every interval (2000 resamples, 95 %, seed 2014). Its design is crossed: within
    a building each ordering's libraries serve every target, so a building's gap has the crossed
    bootstrap's t interval; the population gap over buildings is nested whatever the design (targets
    and orderings belong to one building: ``population_stats``'s docstring)."""
    group_test_iterations: int | None = None
    """LG's merge tests on plans of at most this many updates (``[knowledge]
    group_test_iterations``, an option; only the paper scale has LG). Unset: LG's rule."""

    def __post_init__(self) -> None:
        check_range("--buildings", self.buildings, *LIMITS["buildings"], integer=True)
        if self.scale not in SCALES:
            raise ParameterError(f"--scale {self.scale!r} is not a population scale (choose from {', '.join(SCALES)})")
        check_range("population seed", self.seed, *LIMITS["seed"], integer=True)
        check_range("population cells_low", self.cells_low, MIN_CELLS, 10**5, integer=True)
        check_range("population cells_high", self.cells_high, self.cells_low, 10**5, integer=True)
        check_range("population sources", self.sources, 2, 1000, integer=True)
        check_range("population targets", self.targets, 1, 1000, integer=True)
        check_range("population episodes", self.episodes, 2, LIMITS["episodes"][1], integer=True)
        check_range("population early", self.early, 1, self.episodes - 1, integer=True)
        if self.group_test_iterations is not None:
            check_range("--group-test-iterations", self.group_test_iterations, *LIMITS["max_iterations"], integer=True)
            if GROUPED not in POPULATION_SCALES[self.scale].methods:
                raise ParameterError(f"--group-test-iterations sets LG's merge tests, and the {self.scale} scale has no "
                                     "LG: give --scale paper, or leave it out")

    @property
    def learning_scale(self) -> PopulationScale:
        return POPULATION_SCALES[self.scale]


# -- the buildings ---------------------------------------------------------------------------------


@dataclass(frozen=True)
class BuildingSpec:
    """Building k of the study: its label (``bNN``), map name, size and layout seed."""

    label: str
    name: str
    cells: int
    layout_seed: int


def building_specs(config: PopulationConfig) -> list[BuildingSpec]:
    """The N buildings of the rule in the module docstring."""
    width = max(2, len(str(config.buildings)))
    specs = []
    for k in range(1, config.buildings + 1):
        rng = np.random.default_rng(derived_seed(config.seed, f"population/building/{k}"))
        cells = int(rng.integers(config.cells_low, config.cells_high + 1))
        layout = int(rng.integers(0, 2**63 - 1))
        label = f"b{k:0{width}d}"
        specs.append(BuildingSpec(label, f"population-{label}", cells, layout))
    return specs


def building_text(spec: BuildingSpec, config: PopulationConfig) -> str:
    """The map file of a building: a comment naming the rule, then ``generate.building``'s text."""
    head = [f"; building {spec.label} of the population study (absprob.experiments.population): "
            f"generate.building(cells={spec.cells}, seed={spec.layout_seed},",
            f"; sources={config.sources}, targets={config.targets}); goals on distinct room cells drawn uniformly", ""]
    return "\n".join(head) + "\n" + building(spec.cells, spec.layout_seed, config.sources, config.targets, spec.name)


def write_buildings(config: PopulationConfig, out: Path) -> dict[str, Path]:
    """label -> the map file of each building under ``out/maps`` (written once; a file there that
    holds another text is refused, not replaced)."""
    folder = out / "maps"
    files.make_folder(folder, ResultsError, "the population's maps folder")
    paths = {}
    for spec in building_specs(config):
        path = files.inside(out, folder / f"{spec.label}.map")
        text = building_text(spec, config)
        if path.exists():
            if files.read_text(path, ResultsError, "a population map") != text:
                raise ResultsError(f"{path} holds another building than {spec.label} of this study (another seed, "
                                   "size range or goal count): choose another --out", str(path))
        else:
            files.atomic_write(path, text)
        paths[spec.label] = path.resolve()
    return paths


# -- the runs ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BuildingRun:
    """One building (or the reference): its label, the long run and its c_early twin."""

    label: str
    config: ReproductionConfig
    early: ReproductionConfig
    reference: bool = False


def run_config(config: PopulationConfig, knowledge_map: str, targets: tuple[str, ...],
               sources: tuple[str, ...]) -> ReproductionConfig:
    """The Fig. 10 experiment on one map at the study's scale; every other value the paper's."""
    scale = config.learning_scale
    base = scale_config("paper")
    return base.replace(
        scale="paper" if config.scale == "paper" else "quick", seed=config.seed, experiments=("10",),
        learning=dataclasses.replace(base.learning, episodes=config.episodes),
        block=scale.block, knowledge=dataclasses.replace(base.knowledge, map=knowledge_map, sources=sources,
                                                         group_test_iterations=config.group_test_iterations),
        fig10=TransferConfig(map=knowledge_map, targets=targets, n=len(sources), executions=scale.executions,
                             methods=scale.methods),
        # not run (experiments = 10 only), but part of the runs' fingerprint: other values here make existing study folders another configuration's
        fig11=dataclasses.replace(base.fig11, map=knowledge_map, target=targets[0], n_values=(len(sources),)),
        fig12=dataclasses.replace(base.fig12, map=knowledge_map, targets=targets, n=len(sources)),
        sizes=dataclasses.replace(base.sizes, n=len(sources)))


def early_twin(config: ReproductionConfig, early: int) -> ReproductionConfig:
    return config.replace(learning=dataclasses.replace(config.learning, episodes=early))


def study_runs(config: PopulationConfig, maps: Mapping[str, Path]) -> list[BuildingRun]:
    """The buildings' runs (and the reference's), each configuration built, so checked."""
    sources = tuple(f"S{i}" for i in range(1, config.sources + 1))
    targets = tuple(f"T{i}" for i in range(1, config.targets + 1))
    runs = []
    for label, path in maps.items():
        long = run_config(config, str(path), targets, sources)
        runs.append(BuildingRun(label, long, early_twin(long, config.early)))
    if config.reference:
        shipped = KnowledgeConfig()
        long = run_config(config, REFERENCE, TransferConfig().targets, shipped.sources)
        runs.append(BuildingRun(REFERENCE, long, early_twin(long, config.early), reference=True))
    for run in runs:
        run.config.check_goals()
    return runs


def execution_values(results: Mapping[Cell, CellResult], what: str = "final") -> dict[str, dict[str, list[np.ndarray]]]:
    """method -> target -> one array per ordering of each execution's value (``final``: its c_K,
    ``success``: its share of episodes that reached the goal), blocks in order."""
    blocks: dict[tuple[str, str, int], list[tuple[int, np.ndarray]]] = {}
    for cell, result in results.items():
        blocks.setdefault((cell.method, cell.target, cell.ordering), []).append((cell.block, getattr(result, what)))
    out: dict[str, dict[str, list[np.ndarray]]] = {}
    for (method, target, ordering), parts in sorted(blocks.items()):
        arrays = out.setdefault(method, {}).setdefault(target, [])
        if ordering != len(arrays):
            raise ResultsError(f"{method} on {target}: ordering {len(arrays)} has no cells")
        arrays.append(np.concatenate([a for _, a in sorted(parts, key=lambda p: p[0])]).astype(np.float64))
    return out


def check_twin(long: Mapping[Cell, CellResult], early: Mapping[Cell, CellResult], episodes: int, where: str) -> None:
    """Every twin cell's mean c_early equals the long cell's mean at that episode."""
    for cell, result in early.items():
        twin = dataclasses.replace(cell, episodes=long_episodes(long))
        if twin not in long:
            raise ResultsError(f"{where}: the c_{episodes} run has a cell the long run lacks ({cell.identity})")
        expected = long[twin].mean[episodes - 1]
        if not np.isclose(result.final.mean(), expected, rtol=1e-12, atol=1e-15):
            raise ResultsError(f"{where}: cell {cell.identity} of the c_{episodes} run does not repeat the first "
                               f"{episodes} episodes of the long run (c_{episodes} {result.final.mean()!r} against "
                               f"{expected!r})")


def long_episodes(results: Mapping[Cell, CellResult]) -> int:
    return next(iter(results)).episodes


@dataclass
class BuildingData:
    """What the analysis needs of one building: per quantity, method -> target -> orderings'
    per-execution arrays; the knowledge (for the similarity measures) and the run's time."""

    label: str
    config: ReproductionConfig
    values: dict[str, dict[str, dict[str, list[np.ndarray]]]]
    knowledge: Knowledge
    seconds: float
    computed: int
    reused: int
    reference: bool = False
    planning_seconds: float = 0.0
    """Of ``seconds``, the long run's time until its policies were planned or loaded."""
    steps: int = 0
    """Environment steps of the long run's cells (computed or read back)."""


def run_building(run: BuildingRun, out: Path, early: int, backend: str, jobs: int, address: str | None,
                 progress: bool) -> BuildingData:
    records = out / "records"
    long = reproduce(run.config, out / "runs" / run.label, backend=backend, jobs=jobs, address=address,
                     progress=progress, records=records)
    short = reproduce(run.early, out / "runs" / f"{run.label}-c{early}", backend=backend, jobs=jobs, address=address,
                      progress=progress, records=records)
    check_twin(long.results, short.results, early, f"building {run.label}")
    K = run.config.learning.episodes
    values = {f"c_{early}": execution_values(short.results), f"c_{K}": execution_values(long.results),
              "success": execution_values(long.results, "success")}
    return BuildingData(run.label, long.config, values, long.knowledge, long.seconds + short.seconds,
                        long.computed + short.computed, long.reused + short.reused, run.reference,
                        long.planning_seconds, long.steps)


def run_population(config: PopulationConfig, out: str | Path, backend: str = "loky", jobs: int = 1,
                   address: str | None = None, progress: bool = True, allow_long: bool = False,
                   command: str = "") -> Path:
    """Write the buildings, run (or resume) every building, analyse and write POPULATION.md."""
    out = Path(out)
    start, load = time.perf_counter(), _load()
    files.check_replaceable(out, STUDY_FILES, STUDY_FOLDERS)
    files.make_folder(out, ResultsError, "the population study's folder")
    maps = write_buildings(config, out)
    runs = study_runs(config, maps)
    for run in runs:  # every run before the first: a long one would stop the study half-way
        check_run(run.config, f"building {run.label}", allow_long, jobs)
    check_work(sum(_work_seconds(r.config) + _work_seconds(r.early) for r in runs),
               f"the population study ({config.buildings} buildings{' and fv2006' if config.reference else ''} at the "
               f"{config.scale} scale)", allow_long, jobs)
    for run in runs:  # claim every folder first: one holding another configuration stops the study now
        Store(files.inside(out, out / "runs" / run.label), run.config.fingerprint()).close()
        Store(files.inside(out, out / "runs" / f"{run.label}-c{config.early}"), run.early.fingerprint()).close()
    files.make_folder(out / "records", ResultsError, "the records folder")
    files.atomic_write(out / "records" / ".gitignore", "# the study's raw records: rebuilt by the study itself\n*\n")
    print(f"{len(runs)} buildings, each with a c_{config.early} twin; the first: {work_line(runs[0].config)}", flush=True)
    done = []
    for i, run in enumerate(runs, 1):
        print(f"[{i}/{len(runs)}] {run.label}", flush=True)
        done.append(run_building(run, out, config.early, backend, jobs, address, progress))
    data = analyse(config, done, time.perf_counter() - start, command, [load, _load()])
    files.atomic_write(out / "population.json", json.dumps(data, indent=1, allow_nan=False) + "\n")
    return write_population(data, out)


def _work_seconds(config: ReproductionConfig) -> float:
    """A run's implied work on one core (its learning steps and planning iterations at most)."""
    steps, iterations, _ = implied_work(config)
    return steps * STEP_SECONDS + iterations * ITERATION_SECONDS


def _load() -> float | None:
    """The machine's load average over the last minute (None where the system has none)."""
    try:
        return os.getloadavg()[0]
    except (AttributeError, OSError):
        return None


def plain(value: Any) -> Any:
    """JSON-ready copies of numpy scalars and arrays (NaN as None)."""
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return [plain(v) for v in value.tolist()]
    if isinstance(value, (np.floating, float)):
        return None if not np.isfinite(value) else float(value)
    if isinstance(value, np.integer):
        return int(value)
    return value


GAP_QUANTITIES = 2
"""The first two quantities (c_early, c_K) are related to the similarity measures; the third
(the success share) is the other reading of "rewards", reported beside them."""


def analyse(config: Any, done: Sequence[Any], seconds: float, command: str = "",
            load: Sequence[float | None] = (None, None)) -> dict[str, Any]:
    """Every number POPULATION.md shows, from the finished buildings (BuildingData)."""
    resampling = config.resampling
    quantities = list(done[0].values)
    buildings, reference = [], None
    pairs: dict[str, dict[str, tuple[Nested, Nested]]] = {q: {} for q in quantities}
    for b in done:
        k = b.config.knowledge
        navmap = load_map(k.map)
        row: dict[str, Any] = {
            "label": b.label, "map": navmap.name, "rows": len(navmap.grid), "columns": len(navmap.grid[0]),
            "rooms": len(navmap.rooms), "states": compiled(k.map, k.sources[0], b.config.learning.gamma,
                                                           k.existential).n_states,
            "targets": len(b.config.fig10.targets), "seconds": b.seconds, "computed": b.computed, "reused": b.reused,
            "planning_seconds": b.planning_seconds, "steps": b.steps,
            "means": {q: {m: nested_mean(v) for m, v in b.values[q].items()} for q in quantities},
            "gaps": {q: building_gap(b.values[q], LIBRARIES, resampling) for q in quantities},
            **similarity(b.config, b.knowledge)}
        if b.reference:
            reference = row
            continue
        buildings.append(row)
        for q in quantities:
            pairs[q][b.label] = judging_pair(b.values[q], row["gaps"][q]["chosen"])
    population = {}
    for q in quantities:
        est = estimate_fields(population_gap(pairs[q], resampling))
        est["verdict"] = verdict(est["low"], est["high"])
        est["above"] = sum(1 for r in buildings if r["gaps"][q]["low"] > 0)
        est["below"] = sum(1 for r in buildings if r["gaps"][q]["high"] < 0)
        population[q] = est
    gap_names = quantities[:GAP_QUANTITIES]
    relations = rank_relations(
        {q: [r["gaps"][q]["estimate"] for r in buildings] for q in gap_names},
        {"unseen_share": [r["unseen_share_mean"] for r in buildings],
         "cross_evaluation": [r["cross_evaluation"] for r in buildings]}) if len(buildings) >= 3 else []
    scale = POPULATION_SCALES[config.scale]
    first = done[0].config
    return plain({
        "command": command, "seconds": seconds, "load": list(load), "cpus": os.cpu_count(), "quantities": quantities,
        "config": {"buildings": config.buildings, "scale": config.scale, "seed": config.seed,
                   "cells": [config.cells_low, config.cells_high], "sources": config.sources,
                   "targets": config.targets, "early": config.early, "executions": scale.executions,
                   "methods": list(scale.methods), "orderings": first.knowledge.orderings,
                   "episodes": first.learning.episodes, "libraries": list(LIBRARIES),
                   "resampling": {"resamples": resampling.resamples, "level": resampling.level,
                                  "seed": resampling.seed, "design": resampling.design},
                   # only when set: a study at LG's own rule has no such key
                   **({} if config.group_test_iterations is None else
                      {"group_test_iterations": config.group_test_iterations})},
        "buildings": buildings, "reference": reference, "population": population, "relations": relations})

__all__ = ["PopulationConfig", "building_specs", "run_population", "study_runs"]
