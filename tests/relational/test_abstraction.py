"""The abstraction ξ: canonical under renaming, round-trips through its string, separates."""

from __future__ import annotations

import itertools

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from absprob.errors import AbsprobError
from absprob.relational import Atom, abstract_state, atom, conjunction, core, parse_abstract_state, substitute

NAV_ORDER = ["inRoom", "inCorridor", "seeEmptySpace", "seeAdjRoom", "seeAdjCorridor", "seeDoor",
             "closeGoal", "farGoal", "nearGoal"]
rank = {p: i for i, p in enumerate(NAV_ORDER)}.get


def state(text: str) -> frozenset[Atom]:
    return conjunction(text)


def test_spec_example_string() -> None:
    s = state("inCorridor(c7) & seeEmptySpace(c9) & farGoal(c9) & seeEmptySpace(c8) & closeGoal(c8)")
    assert str(abstract_state(s, rank=rank)) == (
        "inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2)"
    )


def test_object_identity_counts_patterns_existential_does_not() -> None:
    two = state("inRoom(a) & seeEmptySpace(b) & farGoal(b) & seeEmptySpace(c) & farGoal(c)")
    one = state("inRoom(a) & seeEmptySpace(b) & farGoal(b)")
    assert abstract_state(two) != abstract_state(one)
    assert abstract_state(two, existential=True) == abstract_state(one, existential=True)
    assert str(abstract_state(two, existential=True, rank=rank)) == "inRoom(X0) & seeEmptySpace(X1) & farGoal(X1)"


def test_core_of_even_cycle_is_an_edge() -> None:
    # a 6-cycle folds onto one edge only by a simultaneous map: single folds are not enough
    edges = [atom(f"e(v{i},v{(i + 1) % 6})") for i in range(6)]
    cycle = frozenset(edges + [Atom("e", tuple(reversed(e.args))) for e in edges])
    assert str(abstract_state(cycle, existential=True)) == "e(X0,X1) & e(X1,X0)"
    assert len(core(cycle)) == 2
    # a triangle is its own core
    tri = frozenset(atom(x) for x in ["e(a,b)", "e(b,c)", "e(c,a)"])
    assert core(tri) == tri


def test_binary_relations_distinguish_structure() -> None:
    path = state("e(a,b) & e(b,c) & e(c,d)")
    star = state("e(a,b) & e(a,c) & e(a,d)")
    assert abstract_state(path) != abstract_state(star)
    # direction matters
    assert abstract_state(state("e(a,b) & p(a)")) != abstract_state(state("e(a,b) & p(b)"))


def test_zero_arity_atom_and_empty_state() -> None:
    assert str(abstract_state(state("nearGoal & inRoom(r)"), rank=rank)) == "inRoom(X0) & nearGoal"
    assert str(abstract_state([])) == "true"
    assert parse_abstract_state("true") == abstract_state([])


def test_parse_rejects_garbage() -> None:
    with pytest.raises(AbsprobError, match="not an atom"):
        parse_abstract_state("inRoom(X0) & ((")


# -- property tests ------------------------------------------------------------------------

PREDICATES = {"p": 1, "q": 1, "r": 2, "s": 2, "t": 0, "u": 3}
CONSTS = [f"c{i}" for i in range(6)]


@st.composite
def ground_states(draw) -> frozenset[Atom]:
    n = draw(st.integers(1, 9))
    atoms = set()
    for _ in range(n):
        pred = draw(st.sampled_from(sorted(PREDICATES)))
        args = tuple(draw(st.sampled_from(CONSTS)) for _ in range(PREDICATES[pred]))
        atoms.add(Atom(pred, args))
    return frozenset(atoms)


@settings(max_examples=300, deadline=None)
@given(ground_states(), st.permutations(CONSTS), st.booleans())
def test_renaming_constants_never_changes_the_key(s, perm, existential) -> None:
    theta = {c: f"k_{p}" for c, p in zip(CONSTS, perm)}
    renamed = substitute(s, theta)
    assert abstract_state(renamed, existential=existential) == abstract_state(s, existential=existential)


@settings(max_examples=300, deadline=None)
@given(ground_states(), st.booleans())
def test_string_form_round_trips(s, existential) -> None:
    sigma = abstract_state(s, existential=existential, rank=rank)
    assert parse_abstract_state(str(sigma), existential=existential, rank=rank) == sigma
    # the readable form is abstract: every argument is a variable X0, X1, ...
    assert all(t[0] == "X" for a in conjunction(str(sigma)) for t in a.args) if sigma.key else True


def _isomorphic(a: frozenset[Atom], b: frozenset[Atom]) -> bool:
    """Brute force: some bijection of constants maps a onto b (independent of the canonizer)."""
    ca = sorted({t for x in a for t in x.args})
    cb = sorted({t for x in b for t in x.args})
    if len(ca) != len(cb) or len(a) != len(b):
        return False
    return any(substitute(a, dict(zip(ca, perm))) == b for perm in itertools.permutations(cb))


@settings(max_examples=300, deadline=None)
@given(ground_states(), ground_states())
def test_two_states_share_a_key_exactly_when_isomorphic(a, b) -> None:
    assert (abstract_state(a) == abstract_state(b)) == _isomorphic(a, b)


@settings(max_examples=200, deadline=None)
@given(ground_states())
def test_existential_key_is_that_of_the_core(s) -> None:
    c = core(s)
    assert c <= s
    assert abstract_state(s, existential=True) == abstract_state(c)
    # the core is a retract: no atom of it can be dropped by identifying two of its terms
    assert core(c) == c


def test_pathological_symmetric_state_is_refused_in_bounded_time():
    """A complete binary relation makes the individualisation search factorial (without
    a bound, 9 objects never ended); the search is bounded and the refusal names the state's size."""
    import time

    atoms = [Atom("seeDoor", (f"c{i}", f"c{j}")) for i in range(9) for j in range(9) if i != j]
    start = time.perf_counter()
    with pytest.raises(AbsprobError, match="72 atoms over 9 objects is too symmetric"):
        abstract_state(atoms)
    assert time.perf_counter() - start < 30  # about a second on an idle machine
