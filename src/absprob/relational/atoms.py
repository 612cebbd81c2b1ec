"""Terms, atoms and ground states of a relational alphabet (paper §II-A).

Terms are plain strings: a *variable* starts with an upper-case letter (``X0``), a *constant*
with anything else (``d1``, ``m_5_6``). An atom is ``p(t1,...,tn)``; a ground state is a
frozenset of ground atoms, atoms not in the set being false. Strings keep the hot paths
(abstraction of thousands of states) cheap and make every object printable as written in the
paper.
"""

from __future__ import annotations

import re
from typing import Iterable, Mapping, NamedTuple

from ..errors import AbsprobError

_NAME = r"[A-Za-z][A-Za-z0-9_]*"
_TERM = r"[A-Za-z0-9_][A-Za-z0-9_]*"
_ATOM_RE = re.compile(rf"^\s*({_NAME})\s*(?:\(\s*({_TERM}(?:\s*,\s*{_TERM})*)?\s*\))?\s*$")


def is_variable(term: str) -> bool:
    """Variables start with an upper-case letter (Prolog convention, as in the paper)."""
    return term[:1].isupper()


class Atom(NamedTuple):
    """``predicate(args...)``; arity 0 atoms print without parentheses (``nearGoal``)."""

    predicate: str
    args: tuple[str, ...] = ()

    def __str__(self) -> str:
        if not self.args:
            return self.predicate
        return f"{self.predicate}({','.join(self.args)})"

    @property
    def arity(self) -> int:
        return len(self.args)

    @property
    def is_ground(self) -> bool:
        return not any(is_variable(t) for t in self.args)

    def substitute(self, theta: Mapping[str, str]) -> "Atom":
        """Apply a substitution {term: term}; terms not in theta stay as they are."""
        return Atom(self.predicate, tuple(theta.get(t, t) for t in self.args))


GroundState = frozenset  # frozenset[Atom]; an alias so signatures read like the paper


def atom(text: str) -> Atom:
    """Parse ``p(a,b)`` or ``p``; raises AbsprobError naming the text if it is not an atom."""
    match = _ATOM_RE.match(text)
    if match is None:
        shown = text if len(text) <= 80 else text[:77] + "..."
        raise AbsprobError(f"not an atom: {shown!r} (expected predicate or predicate(t1,...,tn))")
    args = match.group(2)
    terms = tuple(t.strip() for t in args.split(",")) if args else ()
    return Atom(match.group(1), terms)


def conjunction(text: str) -> frozenset[Atom]:
    """Parse ``a1 & a2 & ...`` (also accepts ``∧``) into a set of atoms."""
    parts = [p for p in re.split(r"&|∧", text) if p.strip()]
    if not parts:
        raise AbsprobError(f"not a conjunction of atoms: {text[:80]!r}")
    return frozenset(atom(p) for p in parts)


def constants(atoms: Iterable[Atom]) -> set[str]:
    """All constants occurring in the atoms."""
    return {t for a in atoms for t in a.args if not is_variable(t)}


def terms(atoms: Iterable[Atom]) -> set[str]:
    """All terms (constants and variables) occurring in the atoms."""
    return {t for a in atoms for t in a.args}


def substitute(atoms: Iterable[Atom], theta: Mapping[str, str]) -> frozenset[Atom]:
    """Apply a substitution θ to a conjunction."""
    return frozenset(a.substitute(theta) for a in atoms)
