"""The paper's experiments (§VI-B, VI-C; docs/experiments.md) as declared, frozen configurations.

One :class:`ReproductionConfig` holds everything a run depends on: the knowledge building
(source tasks, orderings, planner, δ values), the learning parameters and one record per
experiment (Fig. 10, 11, 12, library sizes). Defaults are the paper's; :func:`scale_config`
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

from .. import files
from ..checks import LIMITS, check_range, shown
from ..errors import AbsprobError, ConfigError, Location, ParameterError, Problem
from ..fallback_names import check_fallback
from ..learning import LearningConfig
from ..learning.config import DEFAULT_OMITTED, omitted_at_default
from ..planning.absprob_pi import STEPS, TIES
from .methods import (  # noqa: F401  (the method names, re-exported where they were always read)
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

EXPERIMENTS = ("10", "11", "12", "sizes")
SCALES = ("quick", "paper")
DEFAULT_SCALE = "quick"
"""The scale of a run that names none (the command line's, and a configuration file's without ``scale``)."""
PLACEMENT_RULES = ("rooms", "cells")
"""Rules of a random goal placement (absprob.experiments.placement)."""
PAPER_DELTAS = (0.0, 0.25, 0.5, 1.0)
PAPER_LIBRARY_SIZES = {0.0: 1, 0.25: 5, 0.5: 11, 1.0: 20}
"""|L0|, |L25|, |L50|, |L100| after 20 source tasks averaged over 4 orderings (paper §VI-C)."""


def _goals(prefix: str, count: int) -> tuple[str, ...]:
    return tuple(f"{prefix}{i}" for i in range(1, count + 1))


@dataclass(frozen=True)
class KnowledgeConfig:
    """Knowledge building on the source tasks (paper §VI-B)."""

    map: str = "fv2006"
    """Map of the source tasks (a shipped name or a map file)."""
    sources: tuple[str, ...] = _goals("S", 20)
    """Goal names of the source tasks, S1..S20 of Fig. 8."""
    orderings: int = 4
    """How many random orderings of the sources; the first n of each give the knowledge for n."""
    deltas: tuple[float, ...] = PAPER_DELTAS
    """δ of the libraries (L0, L25, L50, L100)."""
    existential: bool = False
    """The existential reading of abstract states (an option, docs/decisions.md); default object identity."""
    epsilon: float = 0.05
    """ε of AbsProb-PI(-multiple)'s ε-greedy targets."""
    max_iterations: int = 200
    """AbsProb-PI stopping rule: at most this many policy updates."""
    tolerance: float = 1e-9
    """AbsProb-PI stopping rule: smallest improvement of Σ_j W_j that counts."""
    patience: int = 10
    """AbsProb-PI stopping rule: iterations without improvement before stopping."""
    fallback: str = "uniform"
    """What a reused policy does in an abstract state it never saw: "uniform" (the paper's),
    "existential" or "nearest" (docs/transfer.md)."""
    group_share: float = 0.8
    """LG's auto rule: merge while the merged policy keeps this share of each member's own W."""
    ties: str = "class-order"
    """AbsProb-PI's argmax tie rule: "class-order" (lowest abstract-action index) or "reverse"."""
    own_iterations: int | None = None
    """Iteration cap of each source's own AbsProb-PI policy (the libraries' members); unset:
    ``max_iterations``, as the generalized policy."""
    step: str = "paper"
    """AbsProb-PI step rule: "paper" (ρ(i) = 1/(1+i)) or "line-search" (docs/planning.md)."""
    gap_tolerance: float | None = None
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
        if self.ties not in TIES:
            raise ParameterError(f"knowledge.ties = {shown(self.ties)} is not a tie rule (choose from {', '.join(TIES)})")
        if self.own_iterations is not None:
            _check_int("knowledge.own_iterations", self.own_iterations, *LIMITS["max_iterations"])
        if self.gap_tolerance is not None:  # a share of the objective, as --gap-tolerance
            check_range("knowledge.gap_tolerance", self.gap_tolerance, 0.0, 1.0)

    def planner(self, own: bool = False) -> dict[str, Any]:
        """The AbsProb-PI settings (of the sources' own policies when ``own``); a setting at its
        default is left out, so records planned before it existed keep their keys."""
        planner = {f: getattr(self, f) for f in ("epsilon", "max_iterations", "tolerance", "patience")}
        if own and self.own_iterations is not None:
            planner["max_iterations"] = self.own_iterations
        if self.ties != TIES[0]:
            planner["ties"] = self.ties
        if self.step != STEPS[0]:
            planner["step"] = self.step
        if self.gap_tolerance is not None:
            planner["gap_tolerance"] = self.gap_tolerance
        return planner


@dataclass(frozen=True)
class TransferConfig:
    """Fig. 10 / Fig. 12: PRQ-learning on target tasks with the knowledge of n sources."""

    map: str = "fv2006"
    """Map of the target tasks."""
    targets: tuple[str, ...] = _goals("T", 15)
    """Goal names of the target tasks."""
    n: int = 20
    """How many source tasks give the knowledge."""
    executions: int = 100
    """Learning runs per method and target, spread evenly over the orderings."""
    methods: tuple[str, ...] = (GENERALIZED, "L0", "L25", "L50", "L100", GROUPED, NO_TRANSFER)
    """Policy sets compared: generalized, a library name (L<100δ>), LG or LG<k> (a library of
    generalized policies, an extra method beside the paper's), or no_transfer."""


@dataclass(frozen=True)
class SourceCountConfig:
    """Fig. 11: c_K on one target as the number n of source tasks grows."""

    map: str = "fv2006"
    target: str = "T1"
    """The target task (the paper does not say which; decision: T1)."""
    n_values: tuple[int, ...] = tuple(range(1, 21))
    executions: int = 100
    episodes: int = 1000
    """K of this experiment: the score is c_1000."""
    methods: tuple[str, ...] = (GENERALIZED, "L25", "L50", "L100", GROUPED)


@dataclass(frozen=True)
class PlacementConfig:
    """Where the goals are: the shipped goal cells, or a random placement drawn from a seed
    (see :mod:`absprob.experiments.placement` for the rule)."""

    seed: int | None = None
    """Unset: the goals of the map files; k: every map's goals drawn anew from seed k."""
    rule: str = field(default="rooms", metadata={DEFAULT_OMITTED: True})
    """How a seed places the goals: ``rooms`` (each room keeps its number of goals) or ``cells``
    (every goal on a distinct cell drawn among all room cells, so which rooms hold goals varies)."""


@dataclass(frozen=True)
class BaselinesConfig:
    """The parameters of the exploration baselines without transfer (``count_bonus``,
    ``optimistic``), chosen on source tasks only by :mod:`absprob.experiments.tuning`
    (docs/decisions.md gives the grid, the budget and the command)."""

    count_beta: float = 0.001
    """β of count_bonus: the bonus β/√n(s, a) added to the reward in each Q update."""
    optimistic_q_init: float = 0.25
    """The value every Q entry of optimistic starts at."""


@dataclass(frozen=True)
class SizesConfig:
    """Library sizes after n source tasks, per δ, averaged over the orderings."""

    n: int = 20


@dataclass(frozen=True)
class ReproductionConfig:
    """The whole reproduction: what to run and every parameter the results depend on."""

    scale: str = "paper"
    """The scale the configuration started from, quick or paper (a file without ``scale`` is
    read over the quick scale, what the command line runs by default)."""
    seed: int = 2014
    """Root of every seed: orderings and each cell's executions derive from it."""
    experiments: tuple[str, ...] = EXPERIMENTS
    """Which experiments to run: 10, 11, 12, sizes."""
    block: int = 25
    """Executions per cell at most (a cell is the unit of work, storage and resumption)."""
    knowledge: KnowledgeConfig = field(default_factory=KnowledgeConfig)
    learning: LearningConfig = field(default_factory=LearningConfig)
    fig10: TransferConfig = field(default_factory=TransferConfig)
    fig11: SourceCountConfig = field(default_factory=SourceCountConfig)
    fig12: TransferConfig = field(default_factory=lambda: TransferConfig(map="newdomain", targets=_goals("T", 10)))
    sizes: SizesConfig = field(default_factory=SizesConfig)
    placement: PlacementConfig = field(default_factory=PlacementConfig)
    domain: str = field(default="navigation", metadata={DEFAULT_OMITTED: True})
    """The registered domain class of every task (docs/domains.md): ``map`` fields name its
    problems, goal fields its goals. Written only when not the default."""
    baselines: BaselinesConfig = field(default_factory=BaselinesConfig, metadata={DEFAULT_OMITTED: True})
    """Left out of the fingerprint at its defaults, so folders of earlier runs stay valid."""

    def __post_init__(self) -> None:
        if self.scale not in SCALES:
            raise ParameterError(f"scale = {self.scale!r} is not a scale (choose from {', '.join(SCALES)})")
        _check_int("seed", self.seed, *LIMITS["seed"])
        if self.placement.seed is not None:
            _check_int("placement.seed", self.placement.seed, *LIMITS["seed"])
        if self.placement.rule not in PLACEMENT_RULES:
            raise ParameterError(f"placement.rule = {shown(self.placement.rule)} is not one of "
                                 f"{', '.join(repr(r) for r in PLACEMENT_RULES)}")
        _check_int("block", self.block, *LIMITS["block"])
        _check_domain(self)
        if not self.experiments:
            raise ParameterError(f"experiments is empty: choose at least one of {', '.join(EXPERIMENTS)}")
        for name in self.experiments:
            if name not in EXPERIMENTS:
                raise ParameterError(f"experiments: unknown experiment {shown(name)} (choose from {', '.join(EXPERIMENTS)})")
        if len(set(self.experiments)) != len(self.experiments):
            raise ParameterError(f"experiments = {shown(list(self.experiments))} repeats an experiment")
        self.knowledge.check()
        n_sources = len(self.knowledge.sources)
        check_range("baselines.count_beta", self.baselines.count_beta, 0.0)
        check_range("baselines.optimistic_q_init", self.baselines.optimistic_q_init)
        for key in ("fig10", "fig11", "fig12"):
            exp = getattr(self, key)
            _check_int(f"{key}.executions", exp.executions, 2, LIMITS["executions"][1])  # t intervals need a spread
            ns = exp.n_values if key == "fig11" else (exp.n,)
            if not ns:
                raise ParameterError(f"{key}.n_values is empty")
            for n in ns:
                _check_int(f"{key}.n", n, 1)
                if n > n_sources:
                    raise ParameterError(f"{key}: n = {n} exceeds the {n_sources} source tasks")
            if len(set(ns)) != len(ns):
                raise ParameterError(f"{key}.n_values = {shown(list(ns))} repeats a value")
            if key == "fig11":
                _check_int("fig11.episodes", exp.episodes, *LIMITS["episodes"])
            elif not exp.targets:
                raise ParameterError(f"{key}.targets is empty")
            elif len(set(exp.targets)) != len(exp.targets):
                raise ParameterError(f"{key}.targets = {shown(list(exp.targets))} repeats a goal")
            if not exp.methods:
                raise ParameterError(f"{key}.methods is empty")
            if len(set(exp.methods)) != len(exp.methods):
                raise ParameterError(f"{key}.methods = {shown(list(exp.methods))} repeats a method")
            for method in exp.methods:
                parse_method(method, self.knowledge.deltas, n_sources, f"{key}.methods")
        _check_int("sizes.n", self.sizes.n, 1)
        if self.sizes.n > n_sources:
            raise ParameterError(f"sizes: n = {self.sizes.n} exceeds the {n_sources} source tasks")

    def check_goals(self) -> None:
        """Every goal named exists on its map (reads the maps, so not done on construction)."""
        from ..domains import domain_record

        record = domain_record(self.domain)
        named = [("knowledge.sources", self.knowledge.map, self.knowledge.sources)]
        for key in ("fig10", "fig12"):
            if key[3:] in self.experiments:
                named.append((f"{key}.targets", getattr(self, key).map, getattr(self, key).targets))
        if "11" in self.experiments:
            named.append(("fig11.target", self.fig11.map, (self.fig11.target,)))
        for key, map_name, goals in named:
            problem = record.load(map_name)
            for goal in goals:
                record.check_goal(problem, goal, key)

    def method(self, name: str) -> Method:
        """The record of a method name of this configuration (checked on construction)."""
        return parse_method(name, self.knowledge.deltas, len(self.knowledge.sources))

    def cell_learning(self, name: str) -> LearningConfig:
        """The learning parameters of the cells of method ``name``."""
        return self.method(name).learning(self.learning, self.baselines.count_beta, self.baselines.optimistic_q_init)

    def replace(self, **changes: Any) -> "ReproductionConfig":
        return dataclasses.replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return _to_plain(self)

    def fingerprint(self) -> dict[str, Any]:
        """What the results depend on: everything except the choice of experiments."""
        data = self.to_dict()
        del data["experiments"], data["scale"]
        return data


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
        reader.fail("scale", f"scale = {scale!r} is not a scale (choose from {', '.join(SCALES)})")
    if base is None:
        base = scale_config(scale)
    elif scale != base.scale:  # the file's other keys would be read over the other scale's values
        reader.fail("scale", f"scale = {scale!r} here, but the configuration is read over the {base.scale} scale "
                             "(--scale): drop one of the two")
    values = reader.merge(base, data, "")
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


def _check_domain(config: ReproductionConfig) -> None:
    """A registered domain class; goal placement moves navigation goals only."""
    from ..domains import domain_record

    if not isinstance(config.domain, str):
        raise ParameterError(f"domain = {shown(config.domain)} must be the name of a registered domain class")
    try:
        domain_record(config.domain)
    except ParameterError as e:
        raise ParameterError(f"domain = {shown(config.domain)}: {e}") from None
    if config.placement.seed is not None and config.domain != "navigation":
        raise ParameterError(f"placement.seed moves the goals of navigation maps; domain = {shown(config.domain)} "
                             "has none to move (leave placement.seed unset)")


def _check_int(name: str, value: Any, low: int, high: int | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ParameterError(f"{name} = {shown(value)} must be an integer >= {low}")
    check_range(name, value, low, high, integer=True)
