"""The methods an experiment compares: kinds of method as registered records, and each method
name read once into the record of its kind.

A method name is read here and nowhere else. The shipped kinds and their names
(docs/experiments.md):

* ``generalized``: the generalized policy of the first n sources;
* ``library``, ``L<100δ>``: the library built with δ (a δ of ``[knowledge] deltas``);
* ``grouped``, ``LG`` / ``LG<k>``: a library of generalized policies (the auto rule, or k groups);
* ``no_transfer``: ε-greedy Q-learning;
* ``count_bonus``, ``optimistic``: Q-learning without transfer with an exploration rule
  (a count-based bonus β/√n(s, a) in the update, every Q entry started at β/(1 - γ); or every Q
  entry started at an optimistic value; β and that value from ``[baselines]``);
* a suffix on ``generalized`` or ``L<100δ>``: ``-softmax``, ``-ucb`` or ``-thompson``
  (PRQ-learning's policy selector instead of the configuration's, with its constant from
  ``[baselines]``: Δτ, UCB1's c, Thompson's σ, one value for the generalized policy and one for
  every library), or, on a library only (kind ``oracle``),
  ``-oracle``: the library reduced to its one member of the highest exact W on the target task.

A :class:`MethodKind` says how its names read, what its methods need of the planning (the
sources' own policies, a generalized policy, a grouping), which policies they hand to a
learning cell and how they change the learning parameters. A new kind is one module that calls
:func:`register_method` (docs/experiments.md has a worked example); a configuration names its
methods in an experiment's ``methods``.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any, Callable, Protocol, Sequence

from ..errors import ParameterError
from ..learning import LearningConfig
from ..support.checks import shown

GENERALIZED = "generalized"
NO_TRANSFER = "no_transfer"
GROUPED = "LG"
"""A library of generalized policies (docs/decisions.md): "LG" groups the sources by the auto rule, "LG<k>" into k groups."""
COUNT_BONUS = "count_bonus"
OPTIMISTIC = "optimistic"
ORACLE = "oracle"
SUFFIX_SELECTORS = ("softmax", "ucb", "thompson")
"""Selectors a method name may carry as a suffix, each with its constant from ``[baselines]``
(``-softmax``: the softmax with ``[baselines] <side>_delta_tau``); the paper's softmax, with the
configuration's τ schedule, is the name without one."""

NONE, SOURCES, GENERALIZED_POLICY, GROUPING = "none", "sources", "generalized", "grouping"
PLANS = (NONE, SOURCES, GENERALIZED_POLICY, GROUPING)
"""What a kind's methods need of the planning: nothing (no knowledge is reused), the sources' own
policies (a library), the generalized policy of the first n sources, or a grouping of them."""

_NAME = re.compile(r"(?P<base>generalized|L(?P<delta>0|[1-9][0-9]*))(-(?P<suffix>[a-z]+))?")


def library_name(delta: float) -> str:
    """L0, L25, L50, L100: the paper's label of the library built with δ."""
    return f"L{round(100 * delta)}"


def is_grouped(method: str) -> bool:
    """LG or LG<k> (k >= 1): a library of generalized policies, an extra method beside the paper's."""
    return re.fullmatch(r"LG([1-9][0-9]*)?", method) is not None


def group_count(method: str) -> int | str:
    """"auto" for LG, k for LG<k>."""
    return "auto" if method == GROUPED else int(method[2:])


def is_paper(method: str) -> bool:
    """One of the paper's methods: generalized, a library L<100δ> with the configuration's
    selector, or no_transfer (the paper's claims judge only these; parse_method checks the rest)."""
    return method in (GENERALIZED, NO_TRANSFER) or re.fullmatch(r"L(0|[1-9][0-9]*)", method) is not None


def paper_only(exp: Any) -> Any:
    """The experiment record with the extra methods left out (what the paper's claims judge)."""
    return dataclasses.replace(exp, methods=tuple(m for m in exp.methods if is_paper(m)))


class Planned(Protocol):
    """What a method reads of the planning results (runner.Knowledge)."""

    own: dict[str, dict[str, Any]]
    generalized: dict[tuple[int, int], dict[str, Any]]
    grouped: dict[tuple[str, int, int], dict[str, Any]]

    def library(self, ordering: int, delta: float, n: int) -> list[str]: ...


class Baselines(Protocol):
    """The parameters of the exploration baselines (run.config.BaselinesConfig)."""

    @property
    def count_beta(self) -> float: ...

    def selector_changes(self, side: str, selector: str) -> dict[str, float]: ...

    @property
    def optimistic_q_init(self) -> float: ...


Best = Callable[[Sequence[dict[str, Any]]], int]
"""The index of the member of the highest exact W on a cell's target (the oracle's choice)."""


@dataclass(frozen=True)
class NameContext:
    """What the names of a configuration are read against: its libraries' δ and its sources."""

    deltas: tuple[float, ...]
    n_sources: int
    where: str

    @property
    def libraries(self) -> dict[str, float]:
        """L<100δ> -> δ."""
        return {library_name(d): d for d in self.deltas}


@dataclass(frozen=True)
class Method:
    """One method of a transfer experiment: its name, the name of its kind and its parameters."""

    name: str
    kind: str
    delta: float | None = None
    """δ of a library (kinds library and oracle)."""
    groups: int | str | None = None
    """LG's groups: "auto" or k."""
    selector: str | None = None
    """PRQ-learning's selector when the name sets one (else the configuration's)."""

    @property
    def record(self) -> "MethodKind":
        return method_kind(self.kind)

    @property
    def paper(self) -> bool:
        """One of the paper's methods (the paper's claims judge only these)."""
        return self.record.paper and self.selector is None

    @property
    def uses_knowledge(self) -> bool:
        return self.record.plans != NONE

    @property
    def needs_generalized(self) -> bool:
        return self.record.plans == GENERALIZED_POLICY

    @property
    def needs_grouping(self) -> bool:
        return self.record.plans == GROUPING

    def learning(self, base: LearningConfig, baselines: Baselines) -> LearningConfig:
        """The learning parameters of this method's cells (``base`` unchanged for the paper's)."""
        if self.selector is not None:
            side = "library" if self.delta is not None else "generalized"
            return base.replace(selector=self.selector, **baselines.selector_changes(side, self.selector))
        return self.record.learning(self, base, baselines)

    def policies(self, knowledge: Planned, ordering: int, n: int, best: Best | None = None) -> list[dict[str, Any]]:
        """The policies a learning cell reuses; ``best`` picks the oracle's member."""
        return self.record.policies(self, knowledge, ordering, n, best)


def _unchanged(method: Method, base: LearningConfig, baselines: Baselines) -> LearningConfig:
    return base


def _nothing(method: Method, knowledge: Planned, ordering: int, n: int, best: Best | None) -> list[dict[str, Any]]:
    return []


@dataclass(frozen=True)
class MethodKind:
    """One kind of method: how its names read and what its cells do.

    ``read(name, context)`` is the :class:`Method` of a name of this kind, None for a name of
    another kind (a name of this kind that is malformed is a ParameterError naming
    ``context.where``); ``grammar`` says in a few words how its names are written (the message
    of an unknown name lists every kind's). ``policies(method, knowledge, ordering, n, best)``
    is what a cell reuses, drawn from what ``plans`` asks of the planning; ``learning(method,
    base, baselines)`` its learning parameters."""

    name: str
    read: Callable[[str, NameContext], Method | None]
    grammar: str
    plans: str = NONE
    policies: Callable[[Method, Planned, int, int, Best | None], list[dict[str, Any]]] = _nothing
    learning: Callable[[Method, LearningConfig, Baselines], LearningConfig] = _unchanged
    paper: bool = False
    """One of the paper's methods (with the configuration's selector): the paper's claims judge these."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"method kind name = {shown(self.name)} must be an identifier (letters, digits, _)")
        if self.plans not in PLANS:
            raise ParameterError(f"method kind {self.name!r}: plans = {shown(self.plans)} is not one of "
                                 f"{', '.join(PLANS)}")
        if self.plans == NONE and self.policies is not _nothing:
            raise ParameterError(f"method kind {self.name!r} plans nothing, so it has no policies to reuse "
                                 f"(set plans to one of {', '.join(PLANS[1:])})")
        for hook in ("read", "policies", "learning"):
            if not callable(getattr(self, hook)):
                raise ParameterError(f"method kind {self.name!r}: {hook} must be callable")


# -- the shipped kinds -------------------------------------------------------------------------


def _exact(name: str, context: NameContext, kind: str) -> Method | None:
    return Method(name, kind) if name == kind else None


def _read_grouped(name: str, context: NameContext) -> Method | None:
    if not is_grouped(name):
        return None
    if name != GROUPED and (len(name) > 8 or int(name[2:]) > context.n_sources):
        raise ParameterError(f"{context.where}: {shown(name)} asks for more groups than the {context.n_sources} "
                             f"source tasks (LG<k> needs k <= {context.n_sources})")
    return Method(name, "grouped", groups=group_count(name))


def _read_suffixed(name: str, context: NameContext, library: bool) -> Method | None:
    """generalized and L<100δ>, with or without a suffix; a suffix of neither kind is refused."""
    m = _NAME.fullmatch(name)
    if m is None or (m["delta"] is not None) != library:
        return None
    libraries = context.libraries
    if library and m["base"] not in libraries:
        return None
    delta = libraries[m["base"]] if library else None
    suffix = m["suffix"]
    if suffix is None:
        return Method(name, "library" if library else GENERALIZED, delta=delta)
    if suffix in SUFFIX_SELECTORS:
        return Method(name, "library" if library else GENERALIZED, delta=delta, selector=suffix)
    if suffix == ORACLE and library:
        return None  # the oracle kind's
    raise ParameterError(f"{context.where}: unknown method {shown(name)}: the suffix -{suffix} is not one of "
                         f"-softmax, -ucb, -thompson{', -oracle' if library else ''} (the paper's softmax is the name without "
                         "a suffix)")


def _read_oracle(name: str, context: NameContext) -> Method | None:
    m = _NAME.fullmatch(name)
    if m is None or m["delta"] is None or m["suffix"] != ORACLE or m["base"] not in context.libraries:
        return None
    return Method(name, ORACLE, delta=context.libraries[m["base"]])


def _members(method: Method, knowledge: Planned, ordering: int, n: int) -> list[dict[str, Any]]:
    assert method.delta is not None
    return [knowledge.own[s] for s in knowledge.library(ordering, method.delta, n)]


def _oracle_policies(method: Method, knowledge: Planned, ordering: int, n: int, best: Best | None) -> list[dict[str, Any]]:
    members = _members(method, knowledge, ordering, n)
    if best is None:
        raise ValueError(f"{method.name} needs the target task to choose its member")
    return [members[best(members)]]


def _count_bonus(method: Method, base: LearningConfig, baselines: Baselines) -> LearningConfig:
    # an untried pair starts at β/(1 - γ), the value of earning the largest bonus β at every
    # step: it is never below a tried one (from Q = 0 the bonus would make tried pairs look
    # better than untried ones, and the agent would stop exploring)
    beta = baselines.count_beta
    return base.replace(count_bonus=beta, q_init=beta / (1.0 - base.gamma))


def _optimistic(method: Method, base: LearningConfig, baselines: Baselines) -> LearningConfig:
    return base.replace(q_init=baselines.optimistic_q_init)


_SHIPPED = (
    MethodKind(GENERALIZED, lambda name, c: _read_suffixed(name, c, library=False),
               f"{GENERALIZED} (suffix -ucb or -thompson)", GENERALIZED_POLICY,
               lambda m, k, o, n, best: [k.generalized[(o, n)]], paper=True),
    MethodKind("library", lambda name, c: _read_suffixed(name, c, library=True),
               "L<100δ> of [knowledge] deltas (suffix -ucb or -thompson)", SOURCES,
               lambda m, k, o, n, best: _members(m, k, o, n), paper=True),
    MethodKind(ORACLE, _read_oracle, "L<100δ>-oracle", SOURCES, _oracle_policies),
    MethodKind("grouped", _read_grouped, "LG, LG<k>", GROUPING,
               lambda m, k, o, n, best: list(k.grouped[(m.name, o, n)]["policies"])),
    MethodKind(NO_TRANSFER, lambda name, c: _exact(name, c, NO_TRANSFER), NO_TRANSFER, paper=True),
    MethodKind(COUNT_BONUS, lambda name, c: _exact(name, c, COUNT_BONUS), COUNT_BONUS, learning=_count_bonus),
    MethodKind(OPTIMISTIC, lambda name, c: _exact(name, c, OPTIMISTIC), OPTIMISTIC, learning=_optimistic),
)
METHOD_KINDS: dict[str, MethodKind] = {kind.name: kind for kind in _SHIPPED}
"""The kinds of method, by name, in the order a name is tried against them."""


def register_method(kind: MethodKind) -> MethodKind:
    """Make a kind of method known to the configurations read from now on; a name already taken
    is refused, and a name one of the known kinds reads already stays theirs (kinds are tried in
    the order they were registered)."""
    if not isinstance(kind, MethodKind):
        raise ParameterError(f"register_method: {shown(kind)} is not a MethodKind")
    if kind.name in METHOD_KINDS and METHOD_KINDS[kind.name] is not kind:
        raise ParameterError(f"register_method: a method kind {kind.name!r} is registered already")
    METHOD_KINDS[kind.name] = kind
    return kind


def method_kind(name: str) -> MethodKind:
    """The record of a kind of method (KeyError when none is registered by that name)."""
    return METHOD_KINDS[name]


def parse_method(name: object, deltas: Sequence[float], n_sources: int, where: str = "methods") -> Method:
    """The record of a method name; a name of no kind is one line naming it and ``where``."""
    if not isinstance(name, str):
        raise ParameterError(f"{where}: a method name must be a string, got {shown(name)}")
    context = NameContext(tuple(deltas), n_sources, where)
    for kind in METHOD_KINDS.values():
        method = kind.read(name, context)
        if method is not None:
            if method.kind != kind.name or method.name != name:
                raise ParameterError(f"method kind {kind.name!r} read {shown(name)} as {shown(method)}: a kind's "
                                     f"read gives a Method of that name and of its own kind")
            return method
    raise ParameterError(f"{where}: unknown method {shown(name)} (choose from {_known(context)})")


def _known(context: NameContext) -> str:
    """The names a configuration can use: its libraries spelt out, then each kind's grammar."""
    shipped = f"{GENERALIZED}, {', '.join(context.libraries)}, LG, LG<k>, {NO_TRANSFER}, {COUNT_BONUS}, " \
              f"{OPTIMISTIC}; suffix -ucb or -thompson on generalized or a library, -oracle on a library"
    extra = [kind.grammar for kind in METHOD_KINDS.values() if kind not in _SHIPPED]
    return shipped + "".join(f"; {g}" for g in extra)
