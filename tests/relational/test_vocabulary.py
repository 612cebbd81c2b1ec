"""The abstract atoms of a domain class (relational/vocabulary.py): one list per class, read
off its definition, and a state's vector is its existential reading."""

from __future__ import annotations

import pytest

from absprob.domains.navigation.model import NAVIGATION
from absprob.domains.terrain.model import TERRAIN
from absprob.errors import AbsprobError
from absprob.relational import Atom, DomainClass, ExactlyOne
from absprob.relational.vocabulary import abstract_atoms
from absprob.tasks.compiled import Task, compile_task


def test_the_navigation_atoms_are_its_background_patterns_in_vocabulary_order():
    assert abstract_atoms(NAVIGATION).names == (
        "inRoom(X)", "inCorridor(X)",
        "seeEmptySpace(X) & closeGoal(X)", "seeEmptySpace(X) & farGoal(X)",
        "seeAdjRoom(X) & closeGoal(X)", "seeAdjRoom(X) & farGoal(X)",
        "seeAdjCorridor(X) & closeGoal(X)", "seeAdjCorridor(X) & farGoal(X)",
        "seeDoor(X) & closeGoal(X)", "seeDoor(X) & farGoal(X)", "nearGoal")
    assert abstract_atoms(TERRAIN).names == ("dirt(X)", "sand(X)", "grass(X)", "rocks(X)")


def test_a_vector_worked_out_by_hand():
    state = {Atom("inCorridor", ("m_1",)), Atom("seeEmptySpace", ("m_2",)), Atom("farGoal", ("m_2",)),
             Atom("seeEmptySpace", ("m_3",)), Atom("farGoal", ("m_3",)), Atom("seeDoor", ("d1",)),
             Atom("closeGoal", ("d1",))}
    assert abstract_atoms(NAVIGATION).vector(state) == [0, 1, 0, 1, 0, 0, 0, 0, 1, 0, 0]


def test_equal_vectors_are_equal_existential_readings():
    """An independent check: the partition of fv2006's states by vector is the partition by the
    core (compile_task's existential reading)."""
    vocabulary = abstract_atoms(NAVIGATION)
    for goal in ("S1", "T1"):
        task = compile_task(Task("fv2006", goal), existential=True)
        by_vector: dict = {}
        for s in range(task.n_states):
            by_vector.setdefault(tuple(vocabulary.vector(task.atoms(s))), set()).add(int(task.sigma[s]))
        assert all(len(ids) == 1 for ids in by_vector.values())
        assert len(by_vector) == len(set(task.sigma.tolist()))


def test_what_the_list_cannot_describe_is_refused():
    with pytest.raises(AbsprobError, match=r"'closeGoal & inRoom & seeDoor' of one object, which is no abstract atom"):
        abstract_atoms(NAVIGATION).vector({Atom("inRoom", ("m",)), Atom("seeDoor", ("m",)), Atom("closeGoal", ("m",))})
    binary = DomainClass(name="pairs", state_predicates=("at", "next"), action_predicates=(), moves=("N",),
                         arities=(1, 2), background=(ExactlyOne(("at",)),))
    with pytest.raises(AbsprobError, match="predicate next of arity 2"):
        abstract_atoms(binary)
    with pytest.raises(AbsprobError, match="declares no arities"):
        abstract_atoms(DomainClass(name="bare", state_predicates=("at",), action_predicates=(), moves=("N",)))
