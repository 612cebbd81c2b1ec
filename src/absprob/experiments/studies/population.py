"""The population study (``absprob population``): does the generalized policy beat the best
library on buildings in general, or only on fv2006?

Two families of maps, each reported apart and pooled: generated buildings (below) and layouts
of MiniGrid's public generators (``population_layouts``). ``family`` chooses which are run.

The buildings. Building k of N (k = 1..N) is ``generate.building`` with its size (``cells``)
drawn uniformly from ``[cells_low, cells_high]`` and its layout seed drawn beside it, both
from the seed ``derived_seed(seed, "population/building/k")`` (a digest, the same in every
process). Its 20 source and 10 target goals are drawn by ``generate.building`` itself:
distinct room cells chosen uniformly without replacement, so no two goals share a cell and
the targets are disjoint from the sources. Each building is a map file ``maps/bNN.map`` in
the study folder (name ``population-bNN``).

The runs. Every map is the Fig. 10 experiment on itself (the knowledge of all its sources, the
libraries L0..L100, LG at the paper scale, no transfer) through :func:`~.runner.reproduce`, in
its folder ``runs/bNN`` (``mNN``); its twin ``runs/bNN-c10`` repeats the same cells for the
first ``early`` episodes only, and may add further blocks of executions (the scale's
``early_per_ordering``). A cell's seed does not depend on its number of episodes and learning
goes episode by episode, so the twin's executions are the first episodes of the long run's
(checked on every cell both runs have: the twin's mean c_10 must be the long run's), which
gives each execution's own c_10. All runs share ``records/``; starting the
command again reuses every finished cell. fv2006 with its shipped goals runs the same way as a
reference, outside the population.

The scale's orderings are crossed with the targets (each ordering's libraries serve every
target); half of them choose the best library and the other half judge it
(``population_stats``).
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
from ...planning.grouping import FULL_TESTS, TEST_ITERATIONS, test_budget
from ...domains.navigation.generate import MIN_CELLS, building
from ...domains.navigation.minigrid import require_minigrid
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
from .population_layouts import MINIGRID_GENERATORS, layout_specs, layout_text
from .population_power import PILOTS, executions_needed
from .population_report import write_population

SCALES = ("quick", "medium", "paper")
BUILDINGS, MINIGRID, BOTH = "buildings", "minigrid", "both"
FAMILIES = (BUILDINGS, MINIGRID, BOTH)
"""``--family``: the generated buildings (the default, the study's first family), the MiniGrid
layouts, or both (each reported apart and pooled)."""
PAPER_METHODS = (GENERALIZED, "L0", "L25", "L50", "L100", NO_TRANSFER)
LIBRARIES = ("L0", "L25", "L50", "L100")
"""The paper's libraries: the best of these on the selection half is the comparator."""
REFERENCE = "fv2006"
STUDY_FILES = ("POPULATION.md", "population.json", "figures/population_gaps.png",
               "figures/population_similarity.png", "records/.gitignore")
STUDY_FOLDERS = ("figures", "records", "runs", "maps")


@dataclass(frozen=True)
class PopulationScale:
    """How much learning each building gets (the knowledge is always the paper's: 20 sources and
    every library), in the crossed design: ``orderings`` orderings of the sources, each serving
    every target with ``per_ordering`` executions."""

    orderings: int
    """Random orderings of the sources: an even number, so that half of them choose the best
    library and the other half judge it (``population_stats``)."""
    per_ordering: int
    """Learning runs per method, target and ordering."""
    methods: tuple[str, ...]
    block: int = 25
    """Executions learned in one cell; it divides ``per_ordering``."""
    early_per_ordering: int | None = None
    """Executions per method, target and ordering of the c_early twin; unset: ``per_ordering``.
    At least ``per_ordering`` and a multiple of ``block``, so that the twin's first blocks are
    the long run's (``early_executions``)."""

    def __post_init__(self) -> None:
        if self.orderings < 2 or self.orderings % 2:
            raise ParameterError(f"a population scale needs an even number of orderings (>= 2), got {self.orderings}")
        if self.per_ordering < 1 or self.per_ordering % self.block:
            raise ParameterError(f"the block ({self.block}) must divide the executions per ordering "
                                 f"({self.per_ordering})")
        early = self.early_per_ordering
        if early is not None and (early < self.per_ordering or early % self.block):
            raise ParameterError(f"the c_early twin's executions per ordering ({early}) must be at least the long "
                                 f"run's ({self.per_ordering}) and a multiple of the block ({self.block})")

    @property
    def executions(self) -> int:
        """Learning runs per method and target."""
        return self.orderings * self.per_ordering

    @property
    def early_executions(self) -> int:
        """Learning runs per method and target of the c_early twin. Cells are cut in blocks of
        ``block`` per ordering and a cell's seed is its identity (ordering, target, block index),
        so the twin's blocks 0..per_ordering/block - 1 of each ordering are the long run's own
        blocks, and the further ones are further executions."""
        return self.orderings * (self.early_per_ordering or self.per_ordering)


POPULATION_SCALES = {
    "quick": PopulationScale(4, 2, PAPER_METHODS, block=2),
    "medium": PopulationScale(4, 10, PAPER_METHODS, block=10),
    "paper": PopulationScale(20, 5, (*PAPER_METHODS[:-1], GROUPED, NO_TRANSFER), block=5, early_per_ordering=5),
}
"""quick and medium: the paper's methods on 4 orderings; paper: the paper's Fig. 10 size (100
executions per method and target) as 20 orderings of 5 executions, with LG. The paper scale's
c_10 twin: ``population_power.executions_needed`` of the quick study's components asks 13
judging executions per target of the buildings for a half-width of 0.005 at 30 maps, 2 per
judging ordering, and of the MiniGrid layouts none (their between-layout part alone is wider),
so the long run's 5 are kept (tested)."""


@dataclass(frozen=True)
class PopulationConfig:
    """The study's declared choices, fixed before any run (docs/decisions.md)."""

    buildings: int = 30
    """How many buildings, k = 1..N."""
    family: str = BUILDINGS
    """Which maps: the buildings, the MiniGrid layouts or both (:data:`FAMILIES`)."""
    generators: tuple[tuple[str, int], ...] = MINIGRID_GENERATORS
    """The MiniGrid family: (generator, layouts) in the order of the labels m01..
    (``population_layouts``)."""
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
    """LG's merge tests on plans of at most this many updates, 0 for each test the union's full
    plan (``[knowledge] group_test_iterations``; only the paper scale has LG). Unset: LG's rule
    (``KnowledgeConfig``'s default)."""

    def __post_init__(self) -> None:
        check_range("--buildings", self.buildings, *LIMITS["buildings"], integer=True)
        if self.family not in FAMILIES:
            raise ParameterError(f"--family {self.family!r} is not a population family (choose from {', '.join(FAMILIES)})")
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
            check_range("--group-test-iterations", self.group_test_iterations, 0, LIMITS["max_iterations"][1],
                        integer=True)
            if GROUPED not in POPULATION_SCALES[self.scale].methods:
                raise ParameterError(f"--group-test-iterations sets LG's merge tests, and the {self.scale} scale has no "
                                     "LG: give --scale paper, or leave it out")
            # one key per rule: LG's own budget is the unset option, and a cap no test can reach
            # is the full-plan tests (planning.grouping.test_budget), so equal studies share a folder
            max_iterations = scale_config("paper").knowledge.max_iterations
            if self.group_test_iterations == TEST_ITERATIONS:
                object.__setattr__(self, "group_test_iterations", None)
            elif test_budget(self.group_test_iterations, max_iterations) is None:
                object.__setattr__(self, "group_test_iterations", FULL_TESTS)

    @property
    def learning_scale(self) -> PopulationScale:
        return POPULATION_SCALES[self.scale]

    @property
    def families(self) -> tuple[str, ...]:
        """The families run, in the order they are reported."""
        return (BUILDINGS, MINIGRID) if self.family == BOTH else (self.family,)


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
    texts = {spec.label: building_text(spec, config) for spec in building_specs(config)}
    return _write_maps(texts, out, "building", "another seed, size range or goal count")


def write_layouts(config: PopulationConfig, out: Path) -> dict[str, Path]:
    """label -> the map file of each MiniGrid layout under ``out/maps``, as :func:`write_buildings`."""
    specs = layout_specs(config.seed, config.generators, config.sources + config.targets)
    texts = {spec.label: layout_text(spec, config.seed, config.sources, config.targets) for spec in specs}
    return _write_maps(texts, out, "layout", "another seed, generator list or goal count")


def write_maps(config: PopulationConfig, out: Path) -> dict[str, tuple[str, Path]]:
    """label -> (family, map file) of every map of the families run."""
    maps: dict[str, tuple[str, Path]] = {}
    for family in config.families:
        written = write_buildings(config, out) if family == BUILDINGS else write_layouts(config, out)
        maps.update({label: (family, path) for label, path in written.items()})
    return maps


def _write_maps(texts: Mapping[str, str], out: Path, what: str, why: str) -> dict[str, Path]:
    folder = out / "maps"
    files.make_folder(folder, ResultsError, "the population's maps folder")
    paths = {}
    for label, text in texts.items():
        path = files.inside(out, folder / f"{label}.map")
        if path.exists():
            if files.read_text(path, ResultsError, "a population map") != text:
                raise ResultsError(f"{path} holds another {what} than {label} of this study ({why}): choose another "
                                   "--out", str(path))
        else:
            files.atomic_write(path, text)
        paths[label] = path.resolve()
    return paths


# -- the runs ---------------------------------------------------------------------------------------


@dataclass(frozen=True)
class BuildingRun:
    """One building (or the reference): its label, the long run and its c_early twin."""

    label: str
    config: ReproductionConfig
    early: ReproductionConfig
    reference: bool = False
    family: str = BUILDINGS


def run_config(config: PopulationConfig, knowledge_map: str, targets: tuple[str, ...],
               sources: tuple[str, ...]) -> ReproductionConfig:
    """The Fig. 10 experiment on one map at the study's scale; every other value the paper's."""
    scale = config.learning_scale
    base = scale_config("paper")
    tests = base.knowledge.group_test_iterations if config.group_test_iterations is None else config.group_test_iterations
    return base.replace(
        scale="paper" if config.scale == "paper" else "quick", seed=config.seed, experiments=("10",),
        learning=dataclasses.replace(base.learning, episodes=config.episodes),
        block=scale.block, knowledge=dataclasses.replace(base.knowledge, map=knowledge_map, sources=sources,
                                                         orderings=scale.orderings,
                                                         group_test_iterations=tests),
        fig10=TransferConfig(map=knowledge_map, targets=targets, n=len(sources), executions=scale.executions,
                             methods=scale.methods),
        # not run (experiments = 10 only), but part of the runs' fingerprint: other values here make existing study folders another configuration's
        fig11=dataclasses.replace(base.fig11, map=knowledge_map, target=targets[0], n_values=(len(sources),)),
        fig12=dataclasses.replace(base.fig12, map=knowledge_map, targets=targets, n=len(sources)),
        sizes=dataclasses.replace(base.sizes, n=len(sources)))


def early_twin(config: ReproductionConfig, early: int, executions: int | None = None) -> ReproductionConfig:
    """The long run's cells for the first ``early`` episodes, with ``executions`` per method and
    target (unset: the long run's); the block and the orderings stay, so the twin's first blocks
    of every ordering are the long run's cells (:attr:`PopulationScale.early_executions`)."""
    fig10 = config.fig10 if executions is None else dataclasses.replace(config.fig10, executions=executions)
    return config.replace(learning=dataclasses.replace(config.learning, episodes=early), fig10=fig10)


def study_runs(config: PopulationConfig, maps: Mapping[str, tuple[str, Path]]) -> list[BuildingRun]:
    """The maps' runs (and the reference's), each configuration built, so checked."""
    sources = tuple(f"S{i}" for i in range(1, config.sources + 1))
    targets = tuple(f"T{i}" for i in range(1, config.targets + 1))
    scale = config.learning_scale
    runs = []
    for label, (family, path) in maps.items():
        long = run_config(config, str(path), targets, sources)
        runs.append(BuildingRun(label, long, early_twin(long, config.early, scale.early_executions), family=family))
    if config.reference:
        shipped = KnowledgeConfig()
        long = run_config(config, REFERENCE, TransferConfig().targets, shipped.sources)
        runs.append(BuildingRun(REFERENCE, long, early_twin(long, config.early, scale.early_executions),
                                reference=True))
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
    """Every long cell has its twin, whose mean c_early equals the long cell's mean at that
    episode; the twin's further blocks (more executions than the long run's) have no long cell."""
    K = long_episodes(long)
    twins = {dataclasses.replace(cell, episodes=K): result for cell, result in early.items()}
    last: dict[tuple, int] = {}
    for cell in long:
        if cell not in twins:
            raise ResultsError(f"{where}: the c_{episodes} run lacks the long run's cell {cell.identity}")
        last[_place(cell)] = max(last.get(_place(cell), -1), cell.block)
    for twin, result in twins.items():
        if twin not in long:
            if twin.block <= last.get(_place(twin), -1) or _place(twin) not in last:
                raise ResultsError(f"{where}: the c_{episodes} run has a cell the long run lacks ({twin.identity})")
            continue  # a further block of the twin: executions the long run does not have
        expected = long[twin].mean[episodes - 1]
        if not np.isclose(result.final.mean(), expected, rtol=1e-12, atol=1e-15):
            raise ResultsError(f"{where}: cell {twin.identity} of the c_{episodes} run does not repeat the first "
                               f"{episodes} episodes of the long run (c_{episodes} {result.final.mean()!r} against "
                               f"{expected!r})")


def _place(cell: Cell) -> tuple:
    """A cell without its block: the executions of one method, target and ordering."""
    return cell.experiment, cell.method, cell.n, cell.ordering, cell.target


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
    family: str = BUILDINGS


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
                        long.planning_seconds, long.steps, run.family)


def run_population(config: PopulationConfig, out: str | Path, backend: str = "loky", jobs: int = 1,
                   address: str | None = None, progress: bool = True, allow_long: bool = False,
                   command: str = "") -> Path:
    """Write the maps, run (or resume) every map's runs, analyse and write POPULATION.md."""
    out = Path(out)
    start, load = time.perf_counter(), _load()
    if MINIGRID in config.families:
        require_minigrid()  # before any folder is made: the one-line install hint
    files.check_replaceable(out, STUDY_FILES, STUDY_FOLDERS)
    files.make_folder(out, ResultsError, "the population study's folder")
    maps = write_maps(config, out)
    runs = study_runs(config, maps)
    for run in runs:  # every run before the first: a long one would stop the study half-way
        check_run(run.config, f"building {run.label}", allow_long, jobs)
    check_work(sum(_work_seconds(r.config) + _work_seconds(r.early) for r in runs),
               f"the population study ({_maps_text(config)}{' and fv2006' if config.reference else ''} at the "
               f"{config.scale} scale)", allow_long, jobs)
    for run in runs:  # claim every folder first: one holding another configuration stops the study now
        Store(files.inside(out, out / "runs" / run.label), run.config.fingerprint()).close()
        Store(files.inside(out, out / "runs" / f"{run.label}-c{config.early}"), run.early.fingerprint()).close()
    files.make_folder(out / "records", ResultsError, "the records folder")
    files.atomic_write(out / "records" / ".gitignore", "# the study's raw records: rebuilt by the study itself\n*\n")
    print(f"{len(runs)} maps, each with a c_{config.early} twin; the first: {work_line(runs[0].config)}", flush=True)
    done = []
    for i, run in enumerate(runs, 1):
        print(f"[{i}/{len(runs)}] {run.label}", flush=True)
        done.append(run_building(run, out, config.early, backend, jobs, address, progress))
    data = analyse(config, done, time.perf_counter() - start, command, [load, _load()])
    files.atomic_write(out / "population.json", json.dumps(data, indent=1, allow_nan=False) + "\n")
    return write_population(data, out)


def _maps_text(config: PopulationConfig) -> str:
    parts = {BUILDINGS: f"{config.buildings} buildings",
             MINIGRID: f"{sum(n for _, n in config.generators)} MiniGrid layouts"}
    return " and ".join(parts[f] for f in config.families)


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
    """Every number POPULATION.md shows, from the finished maps' runs (BuildingData): each
    family's population gap and, with two families, the pooled one over all their maps."""
    resampling = config.resampling
    quantities = list(done[0].values)
    buildings, reference = [], None
    pairs: dict[str, dict[str, tuple[Nested, Nested]]] = {q: {} for q in quantities}
    for b in done:
        k = b.config.knowledge
        navmap = load_map(k.map)
        row: dict[str, Any] = {
            "label": b.label, "family": b.family, "map": navmap.name, "rows": len(navmap.grid),
            "columns": len(navmap.grid[0]), "rooms": len(navmap.rooms),
            "states": compiled(k.map, k.sources[0], b.config.learning.gamma, k.existential).n_states,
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
    families = {f: population_rows([r for r in buildings if r["family"] == f], pairs, quantities, resampling)
                for f in config.families}
    population = (population_rows(buildings, pairs, quantities, resampling) if len(families) > 1
                  else families[config.families[0]])
    relations = relations_of(buildings, config.families, quantities[:GAP_QUANTITIES])
    scale = POPULATION_SCALES[config.scale]
    first = done[0].config
    power = {f: executions_needed(PILOTS[f], sum(1 for r in buildings if r["family"] == f), config.targets,
                                  scale.orderings // 2, scale.block, scale.per_ordering) for f in config.families}
    return plain({
        "command": command, "seconds": seconds, "load": list(load), "cpus": os.cpu_count(), "quantities": quantities,
        "config": {"buildings": config.buildings, "family": config.family, "families": list(config.families),
                   "scale": config.scale, "seed": config.seed,
                   "cells": [config.cells_low, config.cells_high], "sources": config.sources,
                   "targets": config.targets, "early": config.early, "executions": scale.executions,
                   "per_ordering": scale.per_ordering, "early_executions": scale.early_executions,
                   "split": "ordering", "block": scale.block,
                   "methods": list(scale.methods), "orderings": first.knowledge.orderings,
                   "episodes": first.learning.episodes, "libraries": list(LIBRARIES),
                   "resampling": {"resamples": resampling.resamples, "level": resampling.level,
                                  "seed": resampling.seed, "design": resampling.design},
                   # only with the MiniGrid family: a study of buildings alone has no such key
                   **({"generators": [list(g) for g in config.generators]} if MINIGRID in config.families else {}),
                   # only when set: a study at LG's own rule has no such key
                   **({} if config.group_test_iterations is None else
                      {"group_test_iterations": config.group_test_iterations})},
        "buildings": buildings, "reference": reference, "population": population, "families": families,
        "power": power, "relations": relations})


def relations_of(rows: Sequence[Mapping[str, Any]], families: Sequence[str], gaps: Sequence[str]) -> list[dict[str, Any]]:
    """Spearman's ρ of each gap against each similarity measure over the maps (at least 3); with
    two families, over each family's maps and over all of them, each row naming its group (a
    pooled ρ alone would mix the families' difference in both, BH within each group's tests)."""
    groups = [(f, [r for r in rows if r["family"] == f]) for f in families]
    if len(groups) > 1:
        groups.append(("pooled", list(rows)))
    out = []
    for name, group in groups:
        if len(group) < 3:
            continue
        found = rank_relations({q: [r["gaps"][q]["estimate"] for r in group] for q in gaps},
                               {"unseen_share": [r["unseen_share_mean"] for r in group],
                                "cross_evaluation": [r["cross_evaluation"] for r in group]})
        out += [{**r, "family": name} if len(groups) > 1 else r for r in found]
    return out


def population_rows(rows: Sequence[Mapping[str, Any]], pairs: Mapping[str, Mapping[str, tuple[Nested, Nested]]],
                    quantities: Sequence[str], resampling: Resampling) -> dict[str, Any]:
    """Per quantity the population gap over ``rows``' maps (units resampled, then targets, then
    executions), its verdict, and how many of the maps' own intervals lie above and below 0."""
    out = {}
    for q in quantities:
        est = estimate_fields(population_gap({r["label"]: pairs[q][r["label"]] for r in rows}, resampling))
        est["verdict"] = verdict(est["low"], est["high"])
        est["above"] = sum(1 for r in rows if r["gaps"][q]["low"] > 0)
        est["below"] = sum(1 for r in rows if r["gaps"][q]["high"] < 0)
        out[q] = est
    return out

__all__ = ["PopulationConfig", "building_specs", "run_population", "study_runs"]
