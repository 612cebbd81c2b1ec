"""Experiment kinds: every kind of experiment a configuration can hold, as one record.

A configuration holds named experiments, each an instance of a kind. The paper's four are
named instances with their own tables: ``10`` and ``12`` (kind ``transfer``, tables
``[fig10]``, ``[fig12]``), ``11`` (kind ``source-count``, ``[fig11]``) and ``sizes`` (kind
``sizes``, ``[sizes]``). A user's experiment is a table ``[experiment.NAME]`` with a ``kind``
key and the fields of that kind's record; ``experiments = [...]`` lists NAME beside the paper's.
Beside the paper's kinds, ``source-count-targets`` is Fig. 11 on many targets, judged by
declared tests with targets and orderings as random effects (claims/pooled_source_claims.py).

A kind knows the record of its table, the checks of that record's form (always: a malformed
table is refused even when the experiment is not run), what it needs of the knowledge (its n
values and methods, checked only for the experiments that are run, as their goals are), the
learning cells it needs (a :class:`Grid`) and the report section that writes its figure and
claims (``module:function``, resolved when the report is written: the report sits above the
configuration). A new kind is one module with its record, its grid and its report section that
calls :func:`register_kind` (docs/experiments.md has a worked example).
"""

from __future__ import annotations

import importlib
import re
from dataclasses import dataclass
from typing import Any, Callable

from ..support.checks import LIMITS, check_range, shown
from ..errors import ParameterError
from .methods import GENERALIZED, GROUPED, NO_TRANSFER


def goal_names(prefix: str, count: int) -> tuple[str, ...]:
    return tuple(f"{prefix}{i}" for i in range(1, count + 1))


def check_int(name: str, value: Any, low: int, high: int | None = None) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or value < low:
        raise ParameterError(f"{name} = {shown(value)} must be an integer >= {low}")
    check_range(name, value, low, high, integer=True)


@dataclass(frozen=True)
class TransferConfig:
    """Fig. 10 / Fig. 12: PRQ-learning on target tasks with the knowledge of n sources."""

    map: str = "fv2006"
    """Map of the target tasks."""
    targets: tuple[str, ...] = goal_names("T", 15)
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
class SourceCountTargetsConfig:
    """Fig. 11 on many targets: c_K on every target named as the number n of source tasks
    grows, judged with targets and orderings as random effects by the tests declared in
    ``[evaluation]`` (``trend``, ``rise_n``, ``decline_n``; docs/decisions.md)."""

    map: str = "fv2006"
    """Map of the target tasks."""
    targets: tuple[str, ...] = goal_names("T", 15)
    """Goal names of the target tasks."""
    n_values: tuple[int, ...] = tuple(range(1, 21))
    executions: int = 100
    """Learning runs per method, n and target, spread evenly over the orderings."""
    episodes: int = 1000
    """K of this experiment: the score is c_1000, as Fig. 11's."""
    methods: tuple[str, ...] = (GENERALIZED, "L25", "L50", "L100")
    """The paper's methods of Fig. 11; another method (LG, say) is drawn beside them, not judged."""


@dataclass(frozen=True)
class SizesConfig:
    """Library sizes after n source tasks, per δ, averaged over the orderings."""

    n: int = 20


@dataclass(frozen=True)
class Grid:
    """The learning cells of an experiment: every method x n x target, ``executions`` each."""

    map: str
    methods: tuple[str, ...]
    ns: tuple[int, ...]
    targets: tuple[str, ...]
    executions: int
    episodes: int


def _check_executions(key: str, executions: int) -> None:
    check_int(f"{key}.executions", executions, 2, LIMITS["executions"][1])  # t intervals need a spread


def _check_methods(key: str, methods: tuple[str, ...]) -> None:
    if not methods:
        raise ParameterError(f"{key}.methods is empty")
    if len(set(methods)) != len(methods):
        raise ParameterError(f"{key}.methods = {shown(list(methods))} repeats a method")


def _check_ns(key: str, ns: tuple[int, ...]) -> None:
    if not ns:
        raise ParameterError(f"{key}.n_values is empty")
    for n in ns:
        check_int(f"{key}.n", n, 1)
    if len(set(ns)) != len(ns):
        raise ParameterError(f"{key}.n_values = {shown(list(ns))} repeats a value")


def _check_transfer(exp: TransferConfig, key: str) -> None:
    _check_executions(key, exp.executions)
    _check_ns(key, (exp.n,))
    _check_targets(key, exp.targets)
    _check_methods(key, exp.methods)


def _check_targets(key: str, targets: tuple[str, ...]) -> None:
    if not targets:
        raise ParameterError(f"{key}.targets is empty")
    if len(set(targets)) != len(targets):
        raise ParameterError(f"{key}.targets = {shown(list(targets))} repeats a goal")


def _check_source_count(exp: SourceCountConfig | SourceCountTargetsConfig, key: str) -> None:
    _check_executions(key, exp.executions)
    _check_ns(key, exp.n_values)
    check_int(f"{key}.episodes", exp.episodes, *LIMITS["episodes"])
    _check_methods(key, exp.methods)


def _check_source_count_targets(exp: SourceCountTargetsConfig, key: str) -> None:
    _check_source_count(exp, key)
    _check_targets(key, exp.targets)


def _check_sizes(exp: SizesConfig, key: str) -> None:
    check_int(f"{key}.n", exp.n, 1)


@dataclass(frozen=True)
class ExperimentKind:
    """One kind of experiment: its table's record and what the runner and the report ask of it."""

    name: str
    record: type
    check: Callable[[Any, str], None]
    """The record's form, ``(record, table key)``: raises ParameterError naming the key."""
    ns: Callable[[Any], tuple[int, ...]]
    """The numbers of source tasks whose knowledge it reads (each <= the number of sources)."""
    goals: Callable[[Any], tuple[tuple[str, tuple[str, ...]], ...]]
    """(field, goal names) that must exist on the record's ``map``."""
    grid: Callable[[Any, int], Grid | None]
    """Its learning cells, given the configuration's episodes; None: it learns nothing."""
    section: str | Callable[..., None]
    """Its report section, called as ``section(context, experiment)`` (report.Context): the
    function, or ``module:function`` resolved when the report is written."""
    figures: tuple[str, ...] = ("",)
    """The suffixes of the figures its section writes, ``figures/<stem><suffix>.png``."""
    reads_choice: bool = False
    """Whether its report section reads the cells' choice probabilities (a cell of a method that
    reuses policies stored without them is then computed again)."""

    def report_section(self) -> Callable[..., None]:
        if callable(self.section):
            return self.section
        module, _, function = self.section.partition(":")
        return getattr(importlib.import_module(module), function)


KINDS: dict[str, ExperimentKind] = {kind.name: kind for kind in (
    ExperimentKind("transfer", TransferConfig, _check_transfer, lambda e: (e.n,),
                   lambda e: (("targets", e.targets),),
                   lambda e, episodes: Grid(e.map, e.methods, (e.n,), e.targets, e.executions, episodes),
                   "absprob.experiments.report.document:transfer_section", ("", "_iqm", "_profile", "_improvement", "_choice"),
                   reads_choice=True),
    ExperimentKind("source-count", SourceCountConfig, _check_source_count, lambda e: e.n_values,
                   lambda e: (("target", (e.target,)),),
                   lambda e, episodes: Grid(e.map, e.methods, e.n_values, (e.target,), e.executions, e.episodes),
                   "absprob.experiments.report.document:source_count_section"),
    ExperimentKind("source-count-targets", SourceCountTargetsConfig, _check_source_count_targets, lambda e: e.n_values,
                   lambda e: (("targets", e.targets),),
                   lambda e, episodes: Grid(e.map, e.methods, e.n_values, e.targets, e.executions, e.episodes),
                   "absprob.experiments.report.document:source_count_targets_section"),
    ExperimentKind("sizes", SizesConfig, _check_sizes, lambda e: (e.n,), lambda e: (), lambda e, episodes: None,
                   "absprob.experiments.report.document:sizes_section"),
)}
"""The kinds, in the order the report writes their sections."""


def register_kind(kind: ExperimentKind) -> ExperimentKind:
    """Make a kind known to the configurations read from now on (its ``name`` is the
    ``kind`` of an ``[experiment.NAME]`` table); a name already taken is refused."""
    if not isinstance(kind, ExperimentKind):
        raise ParameterError(f"register_kind: {shown(kind)} is not an ExperimentKind")
    if kind.name in KINDS and KINDS[kind.name] is not kind:
        raise ParameterError(f"register_kind: an experiment kind {kind.name!r} is registered already")
    KINDS[kind.name] = kind
    return kind

PAPER = {"10": ("fig10", "transfer", "Fig. 10"), "11": ("fig11", "source-count", "Fig. 11"),
         "12": ("fig12", "transfer", "Fig. 12"), "sizes": ("sizes", "sizes", "sizes")}
"""The paper's experiments: name -> (table, kind, title)."""


def paper_of_kind(kind: str) -> list[tuple[str, str, str]]:
    """(name, table, title) of the paper's experiments of that kind, in the report's order."""
    return [(name, table, title) for name, (table, k, title) in PAPER.items() if k == kind]

USER_NAME = re.compile(r"[a-z][a-z0-9-]{0,39}")
"""A user's experiment name: it names the cells' folder, the figures and summary.json's entry."""
RESERVED = ("claims", "experiment", "experiments")


@dataclass(frozen=True)
class Declared:
    """A user's experiment: the table ``[experiment.<name>]`` read as the record of its kind."""

    name: str
    kind: str
    record: Any


@dataclass(frozen=True)
class Experiment:
    """One named experiment of a configuration, the paper's or a user's."""

    name: str
    """As in ``experiments = [...]`` and in each cell's ``experiment``."""
    kind: ExperimentKind
    record: Any
    key: str
    """Its TOML table (``fig10``, ``experiment.<name>``), which error messages name."""
    title: str
    """Its name in the report; the report's claims start with it."""

    @property
    def stem(self) -> str:
        """The name of its cells' folder and of its figures and summary.json entry."""
        return stem(self.name)

    def grid(self, episodes: int) -> Grid | None:
        return self.kind.grid(self.record, episodes)


def stem(name: str) -> str:
    """``fig10`` for the paper's numbered experiments, the name itself otherwise."""
    return f"fig{name}" if name in PAPER and name != "sizes" else name


def user_title(name: str) -> str:
    """The report's title of a user's experiment (its last word is the name, as Fig. 10's is 10)."""
    return f"Experiment {name}"


def kind_named(name: Any, where: str) -> ExperimentKind:
    if not isinstance(name, str) or name not in KINDS:
        raise ParameterError(f"{where} = {shown(name)} is not an experiment kind (known: {', '.join(KINDS)})")
    return KINDS[name]


def check_user_name(name: str, where: str) -> None:
    """A user's experiment name: lower-case letters, digits and '-', none of the paper's names,
    tables or figure stems."""
    if not USER_NAME.fullmatch(name) or name in RESERVED or name.startswith("fig") or name in PAPER:
        raise ParameterError(f"{where}: {shown(name)} cannot name an experiment (lower-case letters, digits and '-', "
                             f"starting with a letter, at most 40; not {', '.join(PAPER)}, not fig..., "
                             f"not {', '.join(RESERVED)})")
