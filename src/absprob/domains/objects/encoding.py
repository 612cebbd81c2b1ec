"""A fixed-size vector of an objects state: how many objects show each profile (docs/domains.md).

Every atom of the class is unary or 0-ary, so a state is, up to renaming its constants, the
multiset of its objects' *profiles* (the set of unary predicates an object carries: its type,
a door's state, and which of ``carrying``, ``target``, ``matchesCarried``, ``opensLocked``,
``ahead``, ``reachable`` hold of it) together with its 0-ary atoms. So the count of objects per
profile plus the 0-ary atoms as 0/1 is the abstract state under the object-identity reading,
and the same vector with counts read as present/absent is the existential one: two states
get the same vector exactly when they have the same abstract state. The vector has one entry
per profile the model can produce (:data:`PROFILES`) and is the same on every layout.
(``relational.vocabulary.abstract_atoms`` lists atoms over numbered variables, which cannot
say that two unary atoms are about the same object.)
"""

from __future__ import annotations

from itertools import combinations

import numpy as np

from ...errors import AbsprobError
from ...relational import Atom
from .model import DOOR_STATES, NULLARY, TYPES

FLAGS: dict[str, tuple[str, ...]] = {
    "key": ("carrying", "target", "opensLocked", "ahead", "reachable"),
    "ball": ("carrying", "target", "ahead", "reachable"),
    "box": ("carrying", "target", "ahead", "reachable"),
    "door": ("target", "matchesCarried", "ahead", "reachable"),
    "goal": ("target", "ahead", "reachable"),
}
"""The unary predicates besides its type (and a door's state) that the model gives an object of each type."""


def _profiles() -> tuple[tuple[str, str, frozenset[str]], ...]:
    out: list[tuple[str, str, frozenset[str]]] = []
    for kind in TYPES:
        flags = FLAGS[kind]
        for state in (DOOR_STATES if kind == "door" else ("",)):
            for n in range(len(flags) + 1):
                out.extend((kind, state, frozenset(chosen)) for chosen in combinations(flags, n))
    return tuple(out)


PROFILES = _profiles()
"""(type, door state or "", other predicates): 120 profiles, in a fixed order."""
NAMES = tuple("+".join([kind + (f":{state}" if state else ""), *sorted(flags)]) for kind, state, flags in PROFILES) + NULLARY
"""The name of each entry of the vector: a profile (``door:locked+matchesCarried+reachable``), then the 0-ary atoms."""
SIZE = len(NAMES)
_INDEX = {profile: i for i, profile in enumerate(PROFILES)}
_NULLARY = {name: len(PROFILES) + i for i, name in enumerate(NULLARY)}


def encode(atoms: frozenset[Atom] | set[Atom]) -> np.ndarray:
    """uint8 [SIZE]: the objects per profile, then the 0-ary atoms (1 where one holds)."""
    vector = np.zeros(SIZE, dtype=np.uint8)
    by_object: dict[str, set[str]] = {}
    for atom in atoms:
        if not atom.args:
            vector[_NULLARY[atom.predicate]] = 1
        else:
            by_object.setdefault(atom.args[0], set()).add(atom.predicate)
    for name, predicates in by_object.items():
        kinds = predicates.intersection(TYPES)
        states = predicates.intersection(DOOR_STATES)
        if len(kinds) != 1 or len(states) > 1:
            raise AbsprobError(f"object {name} has the predicates {sorted(predicates)}: an object has one type "
                               "and a door one state")
        kind = kinds.pop()
        state = states.pop() if states else ""
        key = (kind, state, frozenset(predicates - {kind, state}))
        i = _INDEX.get(key)
        if i is None:
            raise AbsprobError(f"object {name} has the profile {sorted(predicates)}, which encoding.PROFILES does not list")
        if vector[i] == 255:
            raise AbsprobError(f"more than 255 objects have the profile {NAMES[i]}")
        vector[i] += 1
    return vector
