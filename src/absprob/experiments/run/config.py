"""The paper's experiments (§VI-B, VI-C; docs/experiments.md) as declared, frozen configurations.

One :class:`ReproductionConfig` holds everything a run depends on: the knowledge building
(source tasks, orderings, planner, δ values), the learning parameters and the named
experiments, each a record of its kind (absprob.experiments.kinds): the paper's Fig. 10, 11, 12
and library sizes in their own tables, a user's own in ``[experiment.NAME]`` tables. Defaults are the paper's; :func:`scale_config`
gives the two scales, ``quick`` (fewer executions, a subset of targets and n, same structure)
and ``paper`` (the full size). Configurations round-trip through TOML; a file with an unknown
key or a value of the wrong type is refused with a message naming the key and its line.
"""

from __future__ import annotations

import dataclasses
import re
import tomllib
import types
from dataclasses import dataclass, field, fields
from pathlib import Path
from typing import Any, Union, cast, get_args, get_origin, get_type_hints

import tomli_w

from ...support import files
from ...domains import check_registers, domain_record, import_configured_module
from ...support.checks import LIMITS, VALUE_LIMITS, check_range, shown
from ...errors import AbsprobError, ConfigError, Location, ParameterError, Problem
from ...tasks.fallback_names import check_fallback
from ...learning import LearningConfig
from ...learning.config import DEFAULT_OMITTED, omitted_at_default
from ...support.memo import memoize
from ...planning.absprob_pi import STEPS, TIES, AbsProbPIConfig
from ...planning.grouping import FULL_TESTS, TEST_ITERATIONS, test_budget
from ..methods import (  # noqa: F401  (the method names, also read from here by the studies and tests)
    COUNT_BONUS,
    GENERALIZED,
    GROUPED,
    NO_TRANSFER,
    OPTIMISTIC,
    Method,
    group_count,
    is_grouped,
    library_name,
    parse_method,
)
from .maps import each_map, map_identity
from ..stats.inference import CROSSED, DESIGNS, Resampling
from ..kinds import (  # noqa: F401  (the paper's experiment records, also read from here)
    KINDS,
    PAPER,
    Declared,
    Experiment,
    SizesConfig,
    SourceCountConfig,
    SourceCountTargetsConfig,
    TransferConfig,
    check_int as _check_int,
    check_user_name,
    goal_names,
    kind_named,
    user_title,
)

EXPERIMENTS = tuple(PAPER)  # "10", "11", "12", "sizes"
SCALES = ("quick", "paper")
DEFAULT_SCALE = "quick"
"""The scale of a run that names none (the command line's, and a configuration file's without ``scale``)."""
PLACEMENT_RULES = ("rooms", "cells")
"""Rules of a random goal placement (absprob.experiments.run.placement)."""
PAPER_DELTAS = (0.0, 0.25, 0.5, 1.0)
PAPER_LIBRARY_SIZES = {0.0: 1, 0.25: 5, 0.5: 11, 1.0: 20}
"""|L0|, |L25|, |L50|, |L100| after 20 source tasks averaged over 4 orderings (paper §VI-C)."""


PLANNER = AbsProbPIConfig()
"""The planner's defaults: the AbsProb-PI settings of ``[knowledge]`` start from them."""


GENERALIZED_ORDERS = ("ordering", "sources")
"""KnowledgeConfig.generalized_order's values."""


@dataclass(frozen=True)
class KnowledgeConfig:
    """Knowledge building on the source tasks (paper §VI-B)."""

    map: str = "fv2006"
    """Map of the source tasks (a shipped name or a map file)."""
    sources: tuple[str, ...] = goal_names("S", 20)
    """Goal names of the source tasks, S1..S20 of Fig. 8."""
    orderings: int = 4
    """How many random orderings of the sources; the first n of each give the knowledge for n."""
    deltas: tuple[float, ...] = PAPER_DELTAS
    """δ of the libraries (L0, L25, L50, L100)."""
    existential: bool = False
    """The existential reading of abstract states (an option, docs/decisions.md); default object identity."""
    epsilon: float = PLANNER.epsilon
    """ε of AbsProb-PI(-multiple)'s ε-greedy targets."""
    max_iterations: int = PLANNER.max_iterations
    """AbsProb-PI stopping rule: at most this many policy updates."""
    tolerance: float = PLANNER.tolerance
    """AbsProb-PI stopping rule: smallest improvement of Σ_j W_j that counts."""
    patience: int = PLANNER.patience
    """AbsProb-PI stopping rule: iterations without improvement before stopping."""
    fallback: str = "uniform"
    """What a reused policy does in an abstract state it never saw: "uniform" (the paper's),
    "existential", "nearest", "nearest-strict" or "nearest-blend" (docs/transfer.md)."""
    group_share: float = 0.8
    """LG's auto rule: merge while the merged policy keeps this share of each member's own W."""
    group_test_iterations: int = field(default=TEST_ITERATIONS, metadata={DEFAULT_OMITTED: True})
    """Iteration cap of the plans of LG's merge tests; the final groups are then planned again
    with ``max_iterations`` (LG's rule, docs/decisions.md). 0, or a cap at or above
    ``max_iterations``: each test is the union's full plan, which is also the group's policy
    (an option). Left out of the fingerprint at its default, so that runs without LG keep theirs."""
    generalized_order: str = field(default="ordering", metadata={DEFAULT_OMITTED: True})
    """The order of a generalized policy's tasks in AbsProb-PI-multiple, whose sums over the
    tasks run in it: "ordering" (the ordering's own, the reproduction's) or "sources" (the
    run's order of ``sources``, as LG's unions: a set of sources that several orderings or n
    ask for is planned once; its policy differs from "ordering"'s in the last bits)."""
    ties: str = PLANNER.ties
    """AbsProb-PI's argmax tie rule: "class-order" (lowest abstract-action index) or "reverse"."""
    own_iterations: int | None = None
    """Iteration cap of each source's own AbsProb-PI policy (the libraries' members); unset:
    ``max_iterations``, as the generalized policy."""
    step: str = PLANNER.step
    """AbsProb-PI step rule: "paper" (ρ(i) = 1/(1+i)) or "line-search" (docs/planning.md)."""
    gap_tolerance: float | None = PLANNER.gap_tolerance
    """AbsProb-PI stops when its Frank-Wolfe gap / Σ_j W_j falls below this (0: never); unset: the
    step rule's own default (1e-6 under "line-search", off under "paper")."""

    def check(self) -> None:
        _check_int("knowledge.orderings", self.orderings, *LIMITS["orderings"])
        if not self.sources:
            raise ParameterError("knowledge.sources is empty: at least one source task is needed")
        if len(set(self.sources)) != len(self.sources):
            raise ParameterError(f"knowledge.sources = {shown(list(self.sources))} repeats a goal")
        if not self.deltas:
            raise ParameterError("knowledge.deltas is empty: at least one library is needed")
        for d in self.deltas:
            check_range("knowledge.deltas", d, 0.0, 1.0)
        if len({library_name(d) for d in self.deltas}) != len(self.deltas):
            raise ParameterError(f"knowledge.deltas = {shown(list(self.deltas))} gives two libraries the same name")
        check_range("knowledge.epsilon", self.epsilon, 0.0, 1.0, high_open=True)
        _check_int("knowledge.max_iterations", self.max_iterations, *LIMITS["max_iterations"])
        _check_int("knowledge.patience", self.patience, *LIMITS["patience"])
        check_range("knowledge.tolerance", self.tolerance, 0.0)
        check_fallback(self.fallback, "knowledge.fallback")
        check_range("knowledge.group_share", self.group_share, 0.0, 1.0)
        if self.step not in STEPS:
            raise ParameterError(f"knowledge.step = {shown(self.step)} is not a planner step rule (known: {', '.join(STEPS)})")
        if self.generalized_order not in GENERALIZED_ORDERS:
            raise ParameterError(f"knowledge.generalized_order = {shown(self.generalized_order)} is not an order of the "
                                 f"generalized policies' tasks (choose from {', '.join(GENERALIZED_ORDERS)})")
        if self.ties not in TIES:
            raise ParameterError(f"knowledge.ties = {shown(self.ties)} is not a tie rule (choose from {', '.join(TIES)})")
        if self.own_iterations is not None:
            _check_int("knowledge.own_iterations", self.own_iterations, *LIMITS["max_iterations"])
        if isinstance(self.group_test_iterations, bool) or not isinstance(self.group_test_iterations, int) \
                or not (FULL_TESTS <= self.group_test_iterations <= LIMITS["max_iterations"][1]):
            raise ParameterError(f"knowledge.group_test_iterations = {shown(self.group_test_iterations)} must be "
                                 f"{FULL_TESTS} (each merge test the union's full plan) or an iteration cap from 1 to "
                                 f"{LIMITS['max_iterations'][1]}")
        if self.gap_tolerance is not None:  # a share of the objective, as --gap-tolerance
            check_range("knowledge.gap_tolerance", self.gap_tolerance, 0.0, 1.0)

    def planner(self, own: bool = False, test: bool = False) -> dict[str, Any]:
        """The AbsProb-PI settings (of the sources' own policies when ``own``, of LG's merge
        tests when ``test``); a setting at its default is left out, so records planned before
        it existed keep their keys."""
        planner = {f: getattr(self, f) for f in ("epsilon", "max_iterations", "tolerance", "patience")}
        if own and self.own_iterations is not None:
            planner["max_iterations"] = self.own_iterations
        if test and (budget := self.test_budget()) is not None:
            planner["max_iterations"] = budget
        if self.ties != PLANNER.ties:
            planner["ties"] = self.ties
        if self.step != PLANNER.step:
            planner["step"] = self.step
        if self.gap_tolerance is not None:
            planner["gap_tolerance"] = self.gap_tolerance
        return planner

    def test_budget(self) -> int | None:
        """The iteration cap of LG's merge tests, None when each test is the union's full plan
        (``group_test_iterations`` 0 or at least ``max_iterations``)."""
        return test_budget(self.group_test_iterations, self.max_iterations)

    def planner_config(self, own: bool = False, test: bool = False) -> AbsProbPIConfig:
        """The :class:`AbsProbPIConfig` of :meth:`planner`'s settings."""
        return AbsProbPIConfig(**self.planner(own, test))


@dataclass(frozen=True)
class PlacementConfig:
    """Where the goals are: the shipped goal cells, or a random placement drawn from a seed
    (see :mod:`absprob.experiments.run.placement` for the rule)."""

    seed: int | None = None
    """Unset: the goals of the map files; k: every map's goals drawn anew from seed k."""
    rule: str = field(default="rooms", metadata={DEFAULT_OMITTED: True})
    """How a seed places the goals: ``rooms`` (each room keeps its number of goals) or ``cells``
    (every goal on a distinct cell drawn among all room cells, so which rooms hold goals varies)."""


SELECTOR_FIELDS = {"softmax": "delta_tau", "ucb": "ucb_c", "thompson": "thompson_sd"}
"""The learning field of each selector suffix's constant (``[baselines] <side>_<field>``)."""
SELECTOR_SIDES = ("generalized", "library")
"""The sides whose selectors ``[baselines]`` sets apart: the generalized policy, every library."""


@dataclass(frozen=True)
class BaselinesConfig:
    """The parameters of the exploration baselines without transfer (``count_bonus``,
    ``optimistic``), chosen on source tasks only by :mod:`absprob.experiments.studies.tuning`
    (docs/decisions.md gives the grid, the budget and the command)."""

    count_beta: float = 0.001
    """β of count_bonus: the bonus β/√n(s, a) added to the reward in each Q update."""
    optimistic_q_init: float = 0.25
    """The value every Q entry of optimistic starts at."""
    generalized_delta_tau: float = field(default=0.005, metadata={DEFAULT_OMITTED: True})
    generalized_ucb_c: float = field(default=1.0, metadata={DEFAULT_OMITTED: True})
    generalized_thompson_sd: float = field(default=0.5, metadata={DEFAULT_OMITTED: True})
    """The selectors' constants of ``generalized-softmax`` (Δτ; τ0 stays the configuration's),
    ``generalized-ucb`` (c) and ``generalized-thompson`` (σ); the defaults are LearningConfig's,
    so a configuration that leaves them out runs what it ran before."""
    library_delta_tau: float = field(default=0.005, metadata={DEFAULT_OMITTED: True})
    library_ucb_c: float = field(default=1.0, metadata={DEFAULT_OMITTED: True})
    library_thompson_sd: float = field(default=0.5, metadata={DEFAULT_OMITTED: True})
    """The same for every library ``L<100δ>-softmax``, ``-ucb``, ``-thompson`` (one value for all δ)."""

    def selector_changes(self, side: str, selector: str) -> dict[str, float]:
        """The learning fields a ``side`` ("generalized" or "library") method with the suffix
        ``selector`` takes from here."""
        field_of = SELECTOR_FIELDS[selector]
        return {field_of: float(getattr(self, f"{side}_{field_of}"))}


WINDOWS = ((1, 10), (11, 100), (101, 1000), (1001, 2000))
DIFFERENCE, SLOPE, PEAK = "difference", "slope", "peak"
TRENDS = (DIFFERENCE, SLOPE, PEAK)
"""How a source-count experiment over many targets tests a rise and a decline over n
(claims/pooled_source_claims.py; docs/decisions.md): the mean over the window's largest n minus
over its smallest, a least-squares slope over the window, or the n of the highest value chosen
on half of the orderings and tested on the other half."""


@dataclass(frozen=True)
class EvaluationConfig:
    """How the report judges the claims, declared before any run (docs/decisions.md says why
    these defaults). It changes no learning result: it is left out of the fingerprint and of
    the cells' keys, and a stored cell whose windows differ is computed again."""

    windows: tuple[tuple[int, int], ...] = WINDOWS
    """Windows of episodes [a, b] (1-based, inclusive) over which each execution's mean gain and
    success are kept; clipped to an experiment's episodes (a window starting beyond them is dropped)."""
    resamples: int = 2000
    """Bootstrap resamples per interval."""
    level: float = 0.95
    """Confidence level of every interval."""
    seed: int = 2014
    """Seed of the resampling."""
    margin: float = 0.01
    """Equivalence margin of a "cannot be told apart" claim on the discounted gain (TOST)."""
    success_margin: float = 0.02
    """Equivalence margin on the success rate (a share of episodes)."""
    alpha: float = 0.05
    """Level of every test (after Benjamini-Hochberg where a claim makes several comparisons)."""
    design: str = CROSSED
    """How the intervals resample the orderings: ``crossed`` (each ordering's libraries serve
    every target, so one ordering draw is shared by every target of a resample) or ``nested``
    (orderings drawn anew within each target: the reports' rule before 2026-12-24, right where
    each target has orderings of its own)."""
    trend: str = field(default=DIFFERENCE, metadata={DEFAULT_OMITTED: True})
    """The test of "rises to a maximum" and "declines for large n" in a source-count experiment
    over many targets (kind ``source-count-targets``; the one-target Fig. 11 keeps its split-half
    rule): ``difference`` (the mean over the two largest n of the window minus the mean over its
    two smallest, per target and ordering), ``slope`` (the least-squares slope over the window's
    n, per target and ordering) or ``peak`` (the n of the highest value chosen on half of the
    orderings, tested on the other half)."""
    rise_n: tuple[int, int] = field(default=(1, 5), metadata={DEFAULT_OMITTED: True})
    """The window [a, b] of n over which a rise is tested (the experiment's n values inside it)."""
    decline_n: tuple[int, int] = field(default=(12, 20), metadata={DEFAULT_OMITTED: True})
    """The window [a, b] of n over which L100's decline is tested."""

    def __post_init__(self) -> None:
        if self.trend not in TRENDS:
            raise ParameterError(f"evaluation.trend = {shown(self.trend)} is not one of {', '.join(TRENDS)}")
        for name in ("rise_n", "decline_n"):
            w = getattr(self, name)
            if len(w) != 2 or any(isinstance(x, bool) or not isinstance(x, int) for x in w) or not 1 <= w[0] <= w[1]:
                raise ParameterError(f"evaluation.{name} = {shown(list(w))} is not a window [a, b] of n with 1 <= a <= b")
        if self.design not in DESIGNS:
            raise ParameterError(f"evaluation.design = {shown(self.design)} is not one of {', '.join(DESIGNS)}")
        if not self.windows:
            raise ParameterError("evaluation.windows is empty: declare at least one window [a, b]")
        for w in self.windows:
            if len(w) != 2 or any(isinstance(x, bool) or not isinstance(x, int) for x in w) or not 1 <= w[0] <= w[1]:
                raise ParameterError(f"evaluation.windows: {shown(list(w))} is not a window [a, b] of episodes "
                                     "with 1 <= a <= b")
        _check_int("evaluation.resamples", self.resamples, 100, 10**7)
        check_range("evaluation.level", self.level, 0.0, 1.0, low_open=True, high_open=True)
        _check_int("evaluation.seed", self.seed, *LIMITS["seed"])
        check_range("evaluation.margin", self.margin, 0.0, None, low_open=True)
        check_range("evaluation.success_margin", self.success_margin, 0.0, 1.0, low_open=True)
        check_range("evaluation.alpha", self.alpha, 0.0, 0.5, low_open=True, high_open=True)

    def resampling(self) -> Resampling:
        """The inference's resampling of these numbers."""
        return Resampling(self.resamples, self.level, self.seed, self.design)

    def windows_for(self, episodes: int) -> tuple[tuple[int, int], ...]:
        """The windows of an experiment of ``episodes`` episodes: clipped, those beyond dropped."""
        return tuple((a, min(b, episodes)) for a, b in self.windows if a <= episodes)


@dataclass(frozen=True)
class ReproductionConfig:
    """The whole reproduction: what to run and every parameter the results depend on."""

    scale: str = "paper"
    """The scale the configuration started from, quick or paper (a file without ``scale`` is
    read over the quick scale, what the command line runs by default)."""
    seed: int = 2014
    """Root of every seed: orderings and each cell's executions derive from it."""
    experiments: tuple[str, ...] = EXPERIMENTS
    """Which experiments to run: among 10, 11, 12, sizes and the names of ``[experiment.NAME]``."""
    block: int = 25
    """Executions per cell at most (a cell is the unit of work, storage and resumption)."""
    knowledge: KnowledgeConfig = field(default_factory=KnowledgeConfig)
    learning: LearningConfig = field(default_factory=LearningConfig)
    fig10: TransferConfig = field(default_factory=TransferConfig)
    fig11: SourceCountConfig = field(default_factory=SourceCountConfig)
    fig12: TransferConfig = field(default_factory=lambda: TransferConfig(map="newdomain", targets=goal_names("T", 10)))
    sizes: SizesConfig = field(default_factory=SizesConfig)
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    domain: str = field(default="navigation", metadata={DEFAULT_OMITTED: True})
    """The registered domain class of every task (docs/domains.md): ``map`` fields name its
    problems, goal fields its goals. Written only when not the default."""
    domain_module: str | None = None
    domain_module_sha256: str | None = None
    """The SHA-256 of ``domain_module``'s source when the run was made (written in the run's
    config.toml): a resume against a changed file is refused before it is imported. Not part of
    the fingerprint."""
    """A module imported before the configuration is checked (a module name, or a .py file,
    relative to the configuration file's folder), so that its ``register_domain(...)`` (or
    ``register_kind(...)``, ``register_method(...)``) calls make its classes and kinds known.
    Not part of the fingerprint: the records are keyed by the domain class's name and its
    problems' content."""
    baselines: BaselinesConfig = field(default_factory=BaselinesConfig, metadata={DEFAULT_OMITTED: True})
    """Left out of the fingerprint at its defaults (a run at the defaults has the key set of a run
    without baselines, so its stored results resume)."""
    evaluation: EvaluationConfig = field(default_factory=EvaluationConfig)
    experiment: tuple[Declared, ...] = field(default=(), metadata={DEFAULT_OMITTED: True})
    """A user's own experiments beside the paper's, each a table ``[experiment.<name>]`` with its
    ``kind`` (absprob.experiments.kinds); left out when there is none, so fingerprints stay."""

    def __post_init__(self) -> None:
        if self.scale not in SCALES:
            raise ParameterError(f"scale = {shown(self.scale)} is not a scale (choose from {', '.join(SCALES)})")
        _check_int("seed", self.seed, *LIMITS["seed"])
        if self.placement.seed is not None:
            _check_int("placement.seed", self.placement.seed, *LIMITS["seed"])
        if self.placement.rule not in PLACEMENT_RULES:
            raise ParameterError(f"placement.rule = {shown(self.placement.rule)} is not one of "
                                 f"{', '.join(repr(r) for r in PLACEMENT_RULES)}")
        _check_int("block", self.block, *LIMITS["block"])
        _check_domain(self)
        _check_declared(self.experiment)
        names = self.names()
        if not self.experiments:
            raise ParameterError(f"experiments is empty: choose at least one of {', '.join(names)}")
        for name in self.experiments:
            if name not in names:
                raise ParameterError(f"experiments: unknown experiment {shown(name)} (choose from {', '.join(names)})")
        if len(set(self.experiments)) != len(self.experiments):
            raise ParameterError(f"experiments = {shown(list(self.experiments))} repeats an experiment")
        self.knowledge.check()
        n_sources = len(self.knowledge.sources)
        check_range("baselines.count_beta", self.baselines.count_beta, *VALUE_LIMITS["count_bonus"])
        check_range("baselines.optimistic_q_init", self.baselines.optimistic_q_init, *VALUE_LIMITS["q_init"])
        for side in SELECTOR_SIDES:
            for name in SELECTOR_FIELDS.values():
                check_range(f"baselines.{side}_{name}", getattr(self.baselines, f"{side}_{name}"), *VALUE_LIMITS[name],
                            low_open=name == "thompson_sd")
        q_high = VALUE_LIMITS["q_init"][1]
        if self.baselines.count_beta / (1.0 - self.learning.gamma) > q_high:  # count_bonus starts Q at β/(1 - γ)
            raise ParameterError(f"baselines.count_beta = {shown(self.baselines.count_beta)} is too large for "
                                 f"learning.gamma = {self.learning.gamma}: count_bonus starts every Q entry at "
                                 f"β/(1 - γ), which must be at most {q_high:g}")
        for exp in self.named(run_only=False):  # a malformed table is refused, run or not
            exp.kind.check(exp.record, exp.key)
        for exp in self.named():  # what an experiment asks of the knowledge: only when it is run
            for n in exp.kind.ns(exp.record):
                if n > n_sources:
                    raise ParameterError(f"{exp.key}: n = {n} exceeds the {n_sources} source tasks")
            grid = exp.grid(self.learning.episodes)
            methods = [parse_method(m, self.knowledge.deltas, n_sources, f"{exp.key}.methods")
                       for m in (grid.methods if grid is not None else ())]
            if grid is not None and not any(m.paper for m in methods):  # else every cell runs for no verdict
                raise ParameterError(f"{exp.key}.methods = {shown(list(grid.methods))} holds none of the paper's "
                                     "methods (generalized, L<100δ>, no_transfer), which the claims judge and the "
                                     "other methods are compared with: add one")

    def names(self) -> tuple[str, ...]:
        """Every experiment this configuration declares: the paper's, then the user's."""
        return (*EXPERIMENTS, *(d.name for d in self.experiment))

    def named(self, run_only: bool = True) -> list[Experiment]:
        """The experiments, in the order of :data:`EXPERIMENTS` then of the ``[experiment.*]``
        tables: those run (listed in ``experiments``), or all with ``run_only=False``."""
        out = [Experiment(name, KINDS[kind], getattr(self, key), key, title) for name, (key, kind, title) in PAPER.items()]
        out += [Experiment(d.name, KINDS[d.kind], d.record, f"experiment.{d.name}", user_title(d.name))
                for d in self.experiment]  # already in the order of names()
        return [e for e in out if not run_only or e.name in self.experiments]

    def experiment_named(self, name: str) -> Experiment:
        """The experiment of that name (KeyError if the configuration declares none)."""
        for exp in self.named(run_only=False):
            if exp.name == name:
                return exp
        raise KeyError(name)

    def check_goals(self) -> None:
        """Every goal named by the knowledge and by the experiments run exists on its map
        (reads the maps, so not done on construction)."""
        record = domain_record(self.domain)
        named = [("knowledge.sources", self.knowledge.map, self.knowledge.sources)]
        for exp in self.named():
            named += [(f"{exp.key}.{key}", exp.record.map, goals) for key, goals in exp.kind.goals(exp.record)]
        for key, map_name, goals in named:
            problem = record.load(map_name)
            for goal in goals:
                record.check_goal(problem, goal, key)

    def method(self, name: str) -> Method:
        """The record of a method name of this configuration (checked on construction)."""
        return _method(name, tuple(self.knowledge.deltas), len(self.knowledge.sources))

    def cell_learning(self, name: str) -> LearningConfig:
        """The learning parameters of the cells of method ``name``."""
        return self.method(name).learning(self.learning, self.baselines)

    def replace(self, **changes: Any) -> "ReproductionConfig":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        data = _to_plain(self)
        if self.experiment:
            data["experiment"] = {d.name: {"kind": d.kind, **_to_plain(d.record)} for d in self.experiment}
        return data

    def fingerprint(self) -> dict[str, Any]:
        """What the results depend on: everything except the choice of experiments and how
        the report judges them. A map file is there by its label and content hash, not its
        path (absprob.experiments.run.maps), so a moved run folder or map file is the same
        configuration."""
        data = self.to_dict()
        del data["experiments"], data["scale"], data["evaluation"]
        data.pop("domain_module", None)
        data.pop("domain_module_sha256", None)
        return each_map(data, lambda ref: map_identity(ref, self.domain))


# -- scales ------------------------------------------------------------------------------------


def scale_config(scale: str) -> ReproductionConfig:
    """The ``paper`` scale (the paper's §VI-B and §VI-C in full) or the ``quick`` one (same structure, smaller)."""
    if scale == "paper":
        return ReproductionConfig(scale="paper")
    if scale == "quick":
        # the paper's methods only: LG's grouping plans many unions and would more than double
        # the quick run (27 s against 64 s measured side by side); add "LG" to methods to have it
        transfer = tuple(m for m in TransferConfig.methods if m != GROUPED)
        return ReproductionConfig(
            scale="quick",
            block=10,
            fig10=TransferConfig(targets=("T1", "T4", "T8", "T12"), executions=20, methods=transfer),
            fig11=SourceCountConfig(n_values=(1, 5, 20), executions=20,
                                    methods=tuple(m for m in SourceCountConfig.methods if m != GROUPED)),
            fig12=TransferConfig(map="newdomain", targets=("T1", "T5", "T9"), executions=20, methods=transfer),
        )
    raise ParameterError(f"unknown scale {scale!r} (choose from {', '.join(SCALES)})")


# -- TOML --------------------------------------------------------------------------------------


def save_config(config: ReproductionConfig, path: str | Path) -> None:
    """Write the configuration as TOML (atomic)."""
    files.atomic_write(path, config_toml(config))


def config_toml(config: ReproductionConfig) -> str:
    return tomli_w.dumps(config.to_dict())


def load_config(path: str | Path, base: ReproductionConfig | None = None) -> ReproductionConfig:
    """Read a TOML configuration; missing keys keep the values of ``base``, or else of the
    scale the file names (``scale``; without it the quick scale, the command line's default)."""
    path = Path(path)
    text = files.read_text(path, ConfigError, "the configuration file", files.MAX_CONFIG_BYTES, bom=True)
    return parse_config(text, str(path), base)


MODULE_KEYS = frozenset({"domain", "domain_module", "domain_module_sha256", "experiment", "experiments"})
"""The top-level keys a configuration's ``domain_module`` may give a meaning to (a domain class,
an experiment's kind); the other tables are checked before it is imported."""


def parse_config(text: str, path: str = "<config>", base: ReproductionConfig | None = None) -> ReproductionConfig:
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        line = int(m.group(1)) if (m := re.search(r"line (\d+)", str(e))) else 0
        raise ConfigError([Problem(Location(path, line), f"not valid TOML: {e}")]) from None
    except RecursionError:
        raise ConfigError("not valid TOML here: arrays or tables nested too deeply", path) from None
    except ValueError as e:  # e.g. an integer literal beyond Python's digit limit
        raise ConfigError(f"not valid TOML here: {e}", path) from None
    reader = ConfigReader(text, path)
    scale = data.get("scale", DEFAULT_SCALE if base is None else base.scale)
    if not isinstance(scale, str) or scale not in SCALES:
        reader.fail("scale", f"scale = {shown(scale)} is not a scale (choose from {', '.join(SCALES)})")
    if base is None:
        base = scale_config(scale)
    elif scale != base.scale:  # the file's other keys would be read over the other scale's values
        reader.fail("scale", f"scale = {shown(scale)} here, but the configuration is read over the {base.scale} scale "
                             "(--scale): drop one of the two")
    module = data.get("domain_module")
    if module is not None:  # it may register the domain class, experiment or method kinds, so
        # the keys that do not depend on it are checked first: no code runs for a file refused
        reader.merge(base, {k: v for k, v in data.items() if k not in MODULE_KEYS}, "")
        if not isinstance(module, str):
            reader.fail("domain_module", f"domain_module must be a string, got {_type_name(module)} {shown(module)}")
        try:
            digest = data.get("domain_module_sha256")
            if digest is not None and not (isinstance(digest, str) and re.fullmatch(r"[0-9a-f]{64}", digest)):
                reader.fail("domain_module_sha256", f"domain_module_sha256 = {shown(digest)} must be a SHA-256 in hex")
            data["domain_module"] = import_configured_module(module, "domain_module",
                                                             Path(path).parent if path != "<config>" else None, digest)
        except ParameterError as e:
            reader.fail("domain_module", str(e))
    declared = data.pop("experiment", None)
    values = reader.merge(base, data, "")
    if declared is not None:
        values["experiment"] = reader.declared(declared, base.experiment)
    try:
        return _build(ReproductionConfig, values)
    except AbsprobError as e:  # a range check: point at the key when it can be found
        raise ConfigError([Problem(reader.where(_key_of(str(e))), str(e))]) from None


class ConfigReader:
    """Merges TOML data over a base configuration, checking keys and types."""

    def __init__(self, text: str, path: str):
        self.lines = files.split_lines(text)
        self.path = path

    def where(self, dotted: str) -> Location:
        """Line of ``key =`` inside its ``[table]`` (0 if not found)."""
        *tables, key = dotted.split(".") if dotted else [""]
        table = ".".join(tables)
        current = ""
        for number, line in enumerate(self.lines, 1):
            stripped = line.strip()
            if m := re.match(r"\[\[?\s*([\w.]+)\s*\]", stripped):
                current = m.group(1)
            elif current == table and re.match(rf"{re.escape(key)}\s*=", stripped):
                return Location(self.path, number)
            elif not table and key and current == "" and stripped.startswith(f"[{key}]"):
                return Location(self.path, number)
        for number, line in enumerate(self.lines, 1):  # a table header of that name
            if re.match(rf"\[\[?\s*{re.escape(dotted)}\s*\]", line.strip()):
                return Location(self.path, number)
        return Location(self.path)

    def fail(self, dotted: str, message: str) -> None:
        raise ConfigError([Problem(self.where(dotted), message)])

    def merge(self, base: Any, data: dict, prefix: str) -> dict[str, Any]:
        hints = get_type_hints(type(base))
        names = [f.name for f in fields(base)]
        out: dict[str, Any] = {name: getattr(base, name) for name in names}
        for key, value in data.items():
            dotted = f"{prefix}{key}"
            if key not in names:
                self.fail(dotted, f"unknown key {shown(dotted)} (known keys here: {', '.join(names)})")
            kind = hints[key]
            if dataclasses.is_dataclass(kind):
                if not isinstance(value, dict):
                    self.fail(dotted, f"{dotted} must be a table [{dotted}], got {_type_name(value)}")
                merged = self.merge(getattr(base, key), value, dotted + ".")
                try:
                    out[key] = _build(cast(type, kind), merged)
                except AbsprobError as e:  # a range check of the nested record
                    name = _key_of(str(e))
                    name = name if name.startswith(dotted + ".") else f"{dotted}.{name}"
                    self.fail(name, f"{dotted}: {e}" if not str(e).startswith(dotted) else str(e))
            else:
                out[key] = self.value(dotted, value, kind)
        return out

    def declared(self, data: Any, base: tuple[Declared, ...]) -> tuple[Declared, ...]:
        """The ``[experiment.<name>]`` tables, each read over the base's experiment of that
        name and kind, or over its kind's defaults; the base's others are kept."""
        if not isinstance(data, dict):
            self.fail("experiment", f"experiment must be tables [experiment.NAME], got {_type_name(data)}")
        out = {d.name: d for d in base}
        for name, table in data.items():
            dotted = f"experiment.{name}"
            try:
                check_user_name(name, dotted)
            except ParameterError as e:
                self.fail(dotted, str(e))
            if not isinstance(table, dict):
                self.fail(dotted, f"{dotted} must be a table [{dotted}], got {_type_name(table)}")
            if "kind" not in table:
                self.fail(dotted, f"{dotted} has no kind (known kinds: {', '.join(KINDS)})")
            table = dict(table)
            try:
                kind = kind_named(table.pop("kind"), f"{dotted}.kind")
            except ParameterError as e:
                self.fail(f"{dotted}.kind", str(e))
            old = out.get(name)
            start = old.record if old is not None and old.kind == kind.name else kind.record()
            out[name] = Declared(name, kind.name, _build(kind.record, self.merge(start, table, dotted + ".")))
        return tuple(out.values())

    def value(self, dotted: str, value: Any, kind: Any) -> Any:
        if get_origin(kind) in (Union, types.UnionType):  # "X | None": TOML has no None, so X
            kind = next(k for k in get_args(kind) if k is not type(None))
        if get_origin(kind) is tuple:
            item = get_args(kind)[0]
            if not isinstance(value, list):
                self.fail(dotted, f"{dotted} must be a list of {_kind_name(item)}, got {_type_name(value)} {shown(value)}")
            return tuple(self.value(f"{dotted}", v, item) for v in value)
        ok = {
            int: isinstance(value, int) and not isinstance(value, bool),
            float: isinstance(value, (int, float)) and not isinstance(value, bool),
            bool: isinstance(value, bool),
            str: isinstance(value, str),
        }[kind]
        if not ok:
            self.fail(dotted, f"{dotted} must be {_kind_name(kind)}, got {_type_name(value)} {shown(value)}")
        return float(value) if kind is float else value


def _key_of(message: str) -> str:
    """The dotted key a range-check message starts with ("fig10.n = 30 ...")."""
    m = re.match(r"([\w.]+)", message)
    return m.group(1) if m else ""


def _build(kind: type, values: dict[str, Any]) -> Any:
    return kind(**values)


def _to_plain(obj: Any) -> Any:
    if dataclasses.is_dataclass(obj):  # an unset (None) field is left out: TOML has no None;
        # so is one marked to be left out at its default (the keys of older records stay)
        return {f.name: _to_plain(getattr(obj, f.name)) for f in fields(obj)
                if getattr(obj, f.name) is not None and not omitted_at_default(obj, f.name)}
    if isinstance(obj, (tuple, list)):
        return [_to_plain(v) for v in obj]
    return obj


def _kind_name(kind: Any) -> str:
    return {int: "an integer", float: "a number", bool: "true or false", str: "a string"}.get(kind, str(kind))


def _type_name(value: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string", list: "a list",
            dict: "a table"}.get(type(value), type(value).__name__)


def _check_declared(declared: Any) -> None:
    """A user's experiments as built in Python: Declared records of known kinds, distinct names."""
    if not isinstance(declared, tuple) or not all(isinstance(d, Declared) for d in declared):
        raise ParameterError("experiment must be a tuple of Declared records (absprob.experiments.kinds)")
    for d in declared:
        check_user_name(d.name, f"experiment.{d.name}")
        kind = kind_named(d.kind, f"experiment.{d.name}.kind")
        if not isinstance(d.record, kind.record):
            raise ParameterError(f"experiment.{d.name}: a {d.kind} experiment holds a {kind.record.__name__}, "
                                 f"got {type(d.record).__name__}")
    if len({d.name for d in declared}) != len(declared):
        raise ParameterError(f"experiment: {shown([d.name for d in declared])} names an experiment twice")


def _check_domain(config: ReproductionConfig) -> None:
    """A registered domain class; goal placement moves navigation goals only."""
    if not isinstance(config.domain, str):
        raise ParameterError(f"domain = {shown(config.domain)} must be the name of a registered domain class")
    if config.domain_module is not None:
        import_configured_module(config.domain_module, "domain_module", sha256=config.domain_module_sha256)
        check_registers(config.domain_module, config.domain, "domain_module")
    try:
        domain_record(config.domain)
    except ParameterError as e:
        raise ParameterError(f"domain = {shown(config.domain)}: {e}") from None
    if config.placement.seed is not None and domain_record(config.domain).place_goals is None:
        raise ParameterError(f"placement.seed moves the goals of navigation maps; domain = {shown(config.domain)} "
                             "has none to move (leave placement.seed unset)")


@memoize(maxsize=256)
def _method(name: str, deltas: tuple[float, ...], n_sources: int) -> Method:
    """parse_method once per name and knowledge (a run asks for each cell's method; Method is frozen)."""
    return parse_method(name, deltas, n_sources)
