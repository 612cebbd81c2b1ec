"""The abstraction ξ: ground state -> abstract state, canonical under renaming (paper §II-B).

Every constant is replaced by a variable and the result brought to a canonical form, so two
ground states that differ only by a renaming of constants get the same key. The canonical
form is found by colour refinement of the constants followed by an individualisation search
that keeps the smallest labelling; this is generic (any set of atoms of any arity) and exact.

Two readings of the variables (docs/decisions.md):

* object identity (default): distinct constants become distinct variables, so the abstract
  state records how often each pattern occurs;
* existential: variables need not denote distinct objects, so the abstract state is the
  *core* of the conjunction (no atom can be dropped by identifying variables) and records
  which patterns occur, not how often.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Iterable

from ..errors import AbsprobError
from .atoms import Atom, conjunction, terms

MAX_SEARCH_NODES = 2_000
"""Bound of the individualisation search: the states of the shipped domain classes need a few
nodes; a pathological conjunction (e.g. a complete binary relation) would need factorially many."""

Rank = Callable[[str], int]


def _alphabetical(predicate: str) -> int:
    return 0


@dataclass(frozen=True)
class AbstractState:
    """A canonical conjunction of atoms over variables X0, X1, ...

    ``key`` is the hashable identity; ``str()`` is the readable form, which
    :func:`parse_abstract_state` turns back into the same key.
    """

    key: tuple[Atom, ...]

    def __str__(self) -> str:
        return " & ".join(str(a) for a in self.key) if self.key else "true"

    @property
    def atoms(self) -> frozenset[Atom]:
        return frozenset(self.key)

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(sorted(terms(self.key), key=lambda v: int(v[1:])))


def _relabel(signature: dict[str, tuple]) -> dict[str, int]:
    """Map signatures to their rank among the distinct signatures (a label-invariant colouring)."""
    order = {sig: i for i, sig in enumerate(sorted(set(signature.values())))}
    return {c: order[s] for c, s in signature.items()}


class _Structure:
    """The atoms of one state indexed by constant, with the predicate ranks fixed."""

    def __init__(self, atoms: Iterable[Atom], rank: Rank):
        self.atoms = tuple(atoms)
        self.rank = rank
        self.consts = sorted(terms(self.atoms))
        self.occurrences: dict[str, list[tuple[Atom, int]]] = {c: [] for c in self.consts}
        for a in self.atoms:
            for i, t in enumerate(a.args):
                self.occurrences[t].append((a, i))
        # constants that only appear in unary atoms are interchangeable when equally coloured
        self.unary_only = {
            c for c, occ in self.occurrences.items() if all(len(a.args) == 1 for a, _ in occ)
        }

    def initial_colours(self) -> dict[str, int]:
        sig = {
            c: tuple(sorted((self.rank(a.predicate), a.predicate, i, len(a.args)) for a, i in occ))
            for c, occ in self.occurrences.items()
        }
        return _relabel(sig)

    def refine(self, colour: dict[str, int]) -> dict[str, int]:
        """Colour refinement (1-dimensional Weisfeiler-Leman) until the partition is stable."""
        classes = len(set(colour.values()))
        while True:
            sig = {
                c: (
                    colour[c],
                    tuple(
                        sorted(
                            (self.rank(a.predicate), a.predicate, i, tuple(colour[t] for t in a.args))
                            for a, i in occ
                        )
                    ),
                )
                for c, occ in self.occurrences.items()
            }
            colour = _relabel(sig)
            new_classes = len(set(colour.values()))
            if new_classes == classes:
                return colour
            classes = new_classes

    def leaf(self, colour: dict[str, int]) -> tuple[tuple, ...]:
        """The sortable form of the conjunction once every constant has its own colour."""
        out = []
        for a in self.atoms:
            idx = tuple(colour[t] for t in a.args)
            out.append((min(idx) if idx else len(self.consts), self.rank(a.predicate), a.predicate, idx))
        out.sort()
        return tuple(out)

    def canonical_leaf(self) -> tuple[tuple, ...]:
        best: list[tuple] = []
        budget = [MAX_SEARCH_NODES]

        def search(colour: dict[str, int]) -> None:
            budget[0] -= 1
            if budget[0] < 0:
                raise AbsprobError(
                    f"the abstract state of {len(self.atoms)} atoms over {len(self.consts)} objects is too "
                    f"symmetric to bring to its canonical form within {MAX_SEARCH_NODES} search steps")
            colour = self.refine(colour)
            by_colour: dict[int, list[str]] = {}
            for c, k in colour.items():
                by_colour.setdefault(k, []).append(c)
            cell = next((by_colour[k] for k in sorted(by_colour) if len(by_colour[k]) > 1), None)
            if cell is None:
                form = self.leaf(colour)
                if not best or form < best[0]:
                    best[:] = [form]
                return
            # unary-only constants of one colour are interchangeable: one branch suffices
            branches = cell[:1] if all(c in self.unary_only for c in cell) else sorted(cell)
            for chosen in branches:
                split = {c: (2 * k + (0 if c != chosen else -1)) for c, k in colour.items()}
                search(_relabel({c: (v,) for c, v in split.items()}))

        try:
            search(self.initial_colours())
        except RecursionError:
            raise AbsprobError(f"the abstract state of {len(self.atoms)} atoms over {len(self.consts)} objects "
                               "is too large to bring to its canonical form") from None
        return best[0] if best else ()


def _render(form: tuple[tuple, ...]) -> tuple[Atom, ...]:
    return tuple(Atom(pred, tuple(f"X{i}" for i in idx)) for _, _, pred, idx in form)


def _fold(atoms: frozenset[Atom]) -> frozenset[Atom] | None:
    """One step toward the core: a term whose identification with another loses no atom."""
    ts = sorted(terms(atoms))
    for a in ts:
        for b in ts:
            if a != b:
                mapped = frozenset(x.substitute({a: b}) for x in atoms)
                if mapped <= atoms:
                    return mapped
    return None


def _proper_endomorphism(atoms: frozenset[Atom]) -> frozenset[Atom] | None:
    """A homomorphism of the conjunction into itself that is not onto its terms, if any.

    Backtracking over term images; needed only where single folds are not enough
    (relations of arity > 1, e.g. cycles). Unary vocabularies never get here.
    """
    ts = sorted(terms(atoms))
    by_term: dict[str, list[Atom]] = {t: [] for t in ts}
    for x in atoms:
        for t in set(x.args):
            by_term[t].append(x)
    for avoid in ts:
        targets = [t for t in ts if t != avoid]
        image: dict[str, str] = {}

        def consistent(term: str) -> bool:
            for x in by_term[term]:
                if all(t in image for t in x.args) and x.substitute(image) not in atoms:
                    return False
            return True

        def assign(i: int) -> bool:
            if i == len(ts):
                return True
            for t in targets:
                image[ts[i]] = t
                if consistent(ts[i]) and assign(i + 1):
                    return True
                del image[ts[i]]
            return False

        if assign(0):
            return frozenset(x.substitute(image) for x in atoms)
    return None


def core(atoms: Iterable[Atom]) -> frozenset[Atom]:
    """The core of a conjunction read existentially: the smallest equivalent sub-conjunction."""
    current = frozenset(atoms)
    while True:
        smaller = _fold(current)
        if smaller is None and any(len(a.args) > 1 for a in current):
            smaller = _proper_endomorphism(current)
        if smaller is None:
            return current
        current = smaller


def abstract_state(
    atoms: Iterable[Atom], *, existential: bool = False, rank: Rank | None = None
) -> AbstractState:
    """ξ(s): the canonical abstract state of a ground state (any set of atoms).

    ``rank`` orders predicates in the readable form (a domain class passes its vocabulary
    order so that ``inRoom(X0)`` comes first); it never changes which states share a key.
    """
    atoms = frozenset(atoms)
    if existential:
        atoms = core(atoms)
    rank = rank or _alphabetical
    shape = _unary_shape(atoms)
    if shape is not None:
        cached = _UNARY_CACHE.get((shape, rank))
        if cached is not None:
            return cached
    structure = _Structure(sorted(atoms), rank)
    result = AbstractState(_render(structure.canonical_leaf()))
    if shape is not None and len(_UNARY_CACHE) < 100_000:
        _UNARY_CACHE[(shape, rank)] = result
    return result


# Isomorphism classes of states with unary and 0-ary atoms only are fixed by the multiset of
# the constants' predicate sets, a renaming-invariant key; caching on it spares the search for
# the thousands of such states a navigation map has.
_UNARY_CACHE: dict[tuple, AbstractState] = {}


def _unary_shape(atoms: frozenset[Atom]) -> tuple | None:
    by_term: dict[str, list[str]] = {}
    nullary = []
    for a in atoms:
        if not a.args:
            nullary.append(a.predicate)
        elif len(a.args) == 1:
            by_term.setdefault(a.args[0], []).append(a.predicate)
        else:
            return None
    return tuple(sorted(tuple(sorted(ps)) for ps in by_term.values())), tuple(sorted(nullary))


def parse_abstract_state(
    text: str, *, existential: bool = False, rank: Rank | None = None
) -> AbstractState:
    """Read the string form back; the result is canonicalised again, so any renaming of the
    variables (or any order of the atoms) gives the same key as the canonical string."""
    if text.strip() == "true":
        return AbstractState(())
    atoms = conjunction(text)
    # variables play the part of constants during canonicalisation
    return abstract_state(atoms, existential=existential, rank=rank)
