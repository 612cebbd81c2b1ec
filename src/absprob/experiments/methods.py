"""The methods an experiment compares, parsed once from their names into typed records.

A method name is read here and nowhere else. The grammar (docs/experiments.md):

* ``generalized``: the generalized policy of the first n sources;
* ``L<100δ>``: the library built with δ (a δ of ``[knowledge] deltas``);
* ``LG`` / ``LG<k>``: a library of generalized policies (the auto rule, or k groups);
* ``no_transfer``: ε-greedy Q-learning;
* ``count_bonus``, ``optimistic``: Q-learning without transfer with an exploration rule
  (a count-based bonus β/√n(s, a) in the update, every Q entry started at β/(1 - γ); or every Q
  entry started at an optimistic value; β and that value from ``[baselines]``);
* a suffix on ``generalized`` or ``L<100δ>``: ``-ucb`` or ``-thompson`` (PRQ-learning's policy
  selector instead of the configuration's), or, on a library only, ``-oracle``: the library
  reduced to its one member of the highest exact W on the target task.

A :class:`Method` says what it needs of the planning (a generalized policy, a grouping), which
policies it hands to a learning cell and how it changes the learning parameters. Adding a
method means a new ``kind`` here and, when it needs new planning, its job in runner.py.
"""

from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass
from typing import Any, Callable, Protocol, Sequence

from ..support.checks import shown
from ..errors import ParameterError
from ..learning import LearningConfig

GENERALIZED = "generalized"
NO_TRANSFER = "no_transfer"
GROUPED = "LG"
"""A library of generalized policies (docs/decisions.md): "LG" groups the sources by the auto rule, "LG<k>" into k groups."""
COUNT_BONUS = "count_bonus"
OPTIMISTIC = "optimistic"
ORACLE = "oracle"
SUFFIX_SELECTORS = ("ucb", "thompson")
"""Selectors a method name may carry as a suffix (the paper's softmax is the name without one)."""

KINDS = ("generalized", "library", "oracle", "grouped", "no_transfer", "count_bonus", "optimistic")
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


@dataclass(frozen=True)
class Method:
    """One method of a transfer experiment: its name, kind and parameters."""

    name: str
    kind: str
    delta: float | None = None
    """δ of a library (kinds library and oracle)."""
    groups: int | str | None = None
    """LG's groups: "auto" or k."""
    selector: str | None = None
    """PRQ-learning's selector when the name sets one (else the configuration's)."""

    @property
    def paper(self) -> bool:
        """One of the paper's methods (the paper's claims judge only these)."""
        return self.kind in ("generalized", "library", "no_transfer") and self.selector is None

    @property
    def uses_knowledge(self) -> bool:
        return self.kind not in ("no_transfer", "count_bonus", "optimistic")

    @property
    def needs_generalized(self) -> bool:
        return self.kind == "generalized"

    @property
    def needs_grouping(self) -> bool:
        return self.kind == "grouped"

    def learning(self, base: LearningConfig, count_beta: float, optimistic_q_init: float) -> LearningConfig:
        """The learning parameters of this method's cells (``base`` unchanged for the paper's)."""
        if self.selector is not None:
            return base.replace(selector=self.selector)
        if self.kind == "count_bonus":
            # an untried pair starts at β/(1 - γ), the value of earning the largest bonus β at every
            # step: it is never below a tried one (from Q = 0 the bonus would make tried pairs look
            # better than untried ones, and the agent would stop exploring)
            return base.replace(count_bonus=count_beta, q_init=count_beta / (1.0 - base.gamma))
        if self.kind == "optimistic":
            return base.replace(q_init=optimistic_q_init)
        return base

    def policies(self, knowledge: Planned, ordering: int, n: int,
                 best: Callable[[Sequence[dict[str, Any]]], int] | None = None) -> list[dict[str, Any]]:
        """The policies a learning cell reuses; ``best`` picks the oracle's member (the index of
        the highest exact W on the cell's target)."""
        if not self.uses_knowledge:
            return []
        if self.kind == "generalized":
            return [knowledge.generalized[(ordering, n)]]
        if self.kind == "grouped":
            return list(knowledge.grouped[(self.name, ordering, n)]["policies"])
        assert self.delta is not None
        members = [knowledge.own[s] for s in knowledge.library(ordering, self.delta, n)]
        if self.kind == "oracle":
            if best is None:
                raise ValueError(f"{self.name} needs the target task to choose its member")
            return [members[best(members)]]
        return members


def parse_method(name: object, deltas: Sequence[float], n_sources: int, where: str = "methods") -> Method:
    """The record of a method name; a name outside the grammar is one line naming it and ``where``."""
    libraries = {library_name(d): d for d in deltas}
    known = f"{GENERALIZED}, {', '.join(libraries)}, LG, LG<k>, {NO_TRANSFER}, {COUNT_BONUS}, {OPTIMISTIC}; " \
            f"suffix -ucb or -thompson on generalized or a library, -oracle on a library"
    if not isinstance(name, str):
        raise ParameterError(f"{where}: a method name must be a string, got {shown(name)}")
    if name in (NO_TRANSFER, COUNT_BONUS, OPTIMISTIC):
        return Method(name, name)
    if is_grouped(name):
        if name != GROUPED and (len(name) > 8 or int(name[2:]) > n_sources):
            raise ParameterError(f"{where}: {shown(name)} asks for more groups than the {n_sources} "
                                 f"source tasks (LG<k> needs k <= {n_sources})")
        return Method(name, "grouped", groups=group_count(name))
    m = _NAME.fullmatch(name)
    if m is None or (m["delta"] is not None and m["base"] not in libraries):
        raise ParameterError(f"{where}: unknown method {shown(name)} (choose from {known})")
    suffix, library = m["suffix"], m["delta"] is not None
    delta = libraries[m["base"]] if library else None
    if suffix is None:
        return Method(name, "library" if library else "generalized", delta=delta)
    if suffix in SUFFIX_SELECTORS:
        return Method(name, "library" if library else "generalized", delta=delta, selector=suffix)
    if suffix == ORACLE and library:
        return Method(name, "oracle", delta=delta)
    raise ParameterError(f"{where}: unknown method {shown(name)}: the suffix -{suffix} is not one of "
                         f"-ucb, -thompson{', -oracle' if library else ''} (softmax is the name without a suffix)")
