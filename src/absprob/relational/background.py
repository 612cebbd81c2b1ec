"""Background knowledge B as rules that can be checked on a ground state (paper §II-A).

A domain class states its B with these rule types; :meth:`DomainClass.check` runs them on
every ground state a domain produces, so a domain bug surfaces as an error naming the state
and the rule rather than as a silently wrong abstraction.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Protocol

from .atoms import Atom, atom, is_variable


class Rule(Protocol):
    """A sentence of B; ``violations`` lists, in words, how a state with actions breaks it."""

    def violations(self, state: frozenset[Atom], actions: Iterable[Atom]) -> list[str]: ...


@dataclass(frozen=True)
class ExactlyOne:
    """Exactly one atom of the state has a predicate in ``predicates`` (e.g. location)."""

    predicates: tuple[str, ...]
    name: str = "exactly one of"

    def violations(self, state: frozenset[Atom], actions: Iterable[Atom]) -> list[str]:
        found = sorted(str(a) for a in state if a.predicate in self.predicates)
        if len(found) == 1:
            return []
        return [
            f"{self.name}: expected exactly one atom of {'/'.join(self.predicates)}, "
            f"found {len(found)} ({', '.join(found) or 'none'})"
        ]


@dataclass(frozen=True)
class EachObjectHasOne:
    """Every object of an ``observed`` atom comes with exactly one ``position`` atom about it,
    and no position atom is about an object that is not observed."""

    observed: tuple[str, ...]
    position: tuple[str, ...]
    name: str = "observation has one position"

    def violations(self, state: frozenset[Atom], actions: Iterable[Atom]) -> list[str]:
        seen = {t for a in state if a.predicate in self.observed for t in a.args}
        placed: dict[str, list[str]] = {}
        for a in state:
            if a.predicate in self.position:
                for t in a.args:
                    placed.setdefault(t, []).append(str(a))
        out = []
        for obj in sorted(seen):
            got = placed.get(obj, [])
            if len(got) != 1:
                out.append(
                    f"{self.name}: object {obj} is observed but has {len(got)} position atoms"
                    + (f" ({', '.join(sorted(got))})" if got else "")
                )
        for obj in sorted(set(placed) - seen):
            out.append(f"{self.name}: position atom about {obj}, which is not observed")
        return out


@dataclass(frozen=True)
class Precondition:
    """``action(X..) <- c1(X..) & c2(X..)``: an action atom is available only when the
    condition atoms, under the action's binding, hold in the state."""

    action: Atom
    conditions: tuple[Atom, ...]

    @classmethod
    def parse(cls, text: str) -> "Precondition":
        head, _, body = text.partition("<-")
        return cls(atom(head), tuple(atom(p) for p in body.split("&") if p.strip()))

    def __str__(self) -> str:
        return f"{self.action} <- {' & '.join(str(c) for c in self.conditions)}"

    def violations(self, state: frozenset[Atom], actions: Iterable[Atom]) -> list[str]:
        out = []
        for a in actions:
            if a.predicate != self.action.predicate or len(a.args) != len(self.action.args):
                continue
            theta = {v: t for v, t in zip(self.action.args, a.args) if is_variable(v)}
            needed = [c.substitute(theta) for c in self.conditions]
            missing = [str(c) for c in needed if c not in state]
            if missing:
                out.append(f"precondition {self}: action {a} is available but {', '.join(missing)} does not hold")
        return out


@dataclass(frozen=True)
class ActionsDeclared:
    """Every available action atom is covered by some precondition rule of the class."""

    predicates: tuple[str, ...]

    def violations(self, state: frozenset[Atom], actions: Iterable[Atom]) -> list[str]:
        return [f"action {a} has no precondition in the domain class" for a in actions if a.predicate not in self.predicates]
