"""The abstract atoms of a domain class: one fixed list of what an abstract state can say, read
off the class's definition, so a state becomes a 0/1 vector of the same length and order on
every task and in every process (the registry's ids depend on what a process compiled first).

For vocabularies of unary and 0-ary predicates an abstract state says, per variable, which
predicates hold of it, and which 0-ary atoms hold. The background knowledge fixes which sets
of predicates one object can carry:

* ``ExactlyOne(P)``: each p of P alone (``inRoom(X)``);
* ``EachObjectHasOne(O, Q)``: each o of O with each q of Q (``seeDoor(X) & closeGoal(X)``);
* any other unary predicate alone; each 0-ary predicate (``nearGoal``).

An abstract atom holds in a state when some object carries exactly its predicates. The vector
is the existential reading of the state (which patterns occur, not how often): two states
with the same vector have the same core. A state with an object outside these patterns, or a
class with a predicate of arity 2 or more, is refused: the list would not describe it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable

from ..errors import AbsprobError
from .atoms import Atom
from .background import EachObjectHasOne, ExactlyOne
from .domain_class import DomainClass


@dataclass(frozen=True)
class AbstractAtoms:
    """The abstract atoms of one domain class, in order: ``patterns[i]`` is the set of
    predicates one object carries, or the one 0-ary predicate when ``unary[i]`` is False."""

    domain_class: str
    patterns: tuple[frozenset[str], ...]
    unary: tuple[bool, ...]
    names: tuple[str, ...]

    def __len__(self) -> int:
        return len(self.names)

    def vector(self, state: Iterable[Atom]) -> list[int]:
        """1 where the abstract atom holds in the ground ``state``, else 0 (in ``names``' order)."""
        carried: dict[str, set[str]] = {}
        nullary: set[frozenset[str]] = set()
        for a in state:
            if a.args:
                carried.setdefault(a.args[0], set()).add(a.predicate)
            else:
                nullary.add(frozenset({a.predicate}))
        objects = {frozenset(p) for p in carried.values()}
        known = {p for p, u in zip(self.patterns, self.unary) if u}, {p for p, u in zip(self.patterns, self.unary) if not u}
        unknown = sorted(" & ".join(sorted(p)) for p in (objects - known[0]) | (nullary - known[1]))
        if unknown:
            raise AbsprobError(f"the state holds {unknown[0]!r} of one object, which is no abstract atom of domain "
                               f"class {self.domain_class!r} (its atoms are {', '.join(self.names)})")
        return [int(p in (objects if u else nullary)) for p, u in zip(self.patterns, self.unary)]


def abstract_atoms(domain_class: DomainClass) -> AbstractAtoms:
    """The abstract atoms of ``domain_class`` by the rules of the module docstring, ordered by
    the class's predicate order (its first predicate's, then its second's)."""
    dc = domain_class
    if len(dc.arities) != len(dc.state_predicates):
        raise AbsprobError(f"domain class {dc.name!r} declares no arities, so its abstract atoms cannot be listed")
    arity = dict(zip(dc.state_predicates, dc.arities))
    wide = [p for p, n in arity.items() if n > 1]
    if wide:
        raise AbsprobError(f"domain class {dc.name!r} has predicate {wide[0]} of arity {arity[wide[0]]}: abstract "
                           "atoms are listed for unary and 0-ary vocabularies only")
    patterns: list[tuple[str, ...]] = []
    covered: set[str] = set()
    for rule in dc.background:
        if isinstance(rule, EachObjectHasOne):
            patterns += [(o, q) for o in rule.observed for q in rule.position]
            covered |= set(rule.observed) | set(rule.position)
    for rule in dc.background:
        if isinstance(rule, ExactlyOne):
            patterns += [(p,) for p in rule.predicates if p not in covered]
            covered |= set(rule.predicates)
    patterns += [(p,) for p in dc.state_predicates if p not in covered]
    order = sorted(dict.fromkeys(patterns), key=lambda ps: [dc.rank(p) for p in ps])
    names = tuple(" & ".join(f"{p}(X)" if arity[p] else p for p in ps) for ps in order)
    unary = tuple(bool(arity[ps[0]]) for ps in order)
    return AbstractAtoms(dc.name, tuple(frozenset(ps) for ps in order), unary, names)
