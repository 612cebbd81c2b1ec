"""Compiling stays exact through its fast paths: the arrays of every task of the shipped
maps and of a generated building against digests recorded before the fast paths (the per-map
layout of the navigation model, B's verdict and ξ once per shape), and against the slow paths
themselves (``cell_atoms`` for every cell; the full check and abstraction of every state)."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest

from absprob.domains.navigation import NAVIGATION, cell_atoms, ground_model, load_map
from absprob.domains.navigation.generate import building
from absprob.relational import Atom, DomainClass, ExactlyOne, Precondition
from absprob.relational.domain_class import _invariant
from absprob.tasks.compiled import AbstractRegistry, Task, compile_task

ARRAYS = ("R", "b0", "terminal", "avail", "sigma", "alpha_ptr", "alpha_id", "ground_ptr", "ground_move")


def digest(task) -> str:
    """Every array of a compiled task, its labels and its ground model (atoms as text)."""
    h = hashlib.sha256()
    for name in ARRAYS:
        a = np.ascontiguousarray(getattr(task, name))
        h.update(f"{name}{a.dtype}{a.shape}".encode())
        h.update(a.tobytes())
    for a in (task.T.indptr, task.T.indices, task.T.data):
        h.update(f"{a.dtype}{a.shape}".encode())
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(repr((task.labels, task.T.shape)).encode())
    m = task.model
    h.update(repr([sorted(map(str, s)) for s in m.state_atoms]).encode())
    h.update(repr([[(str(a), k) for a, k in acts] for acts in m.actions]).encode())
    h.update(repr((m.outcomes, m.goals, m.b0, m.name)).encode())
    return h.hexdigest()


def compile_all(map_name: str, existential: bool) -> str:
    """One digest of every task of a map compiled in goal order into one registry, and of the registry."""
    goals = [g.name for g in load_map(map_name).goals]
    registry = AbstractRegistry(NAVIGATION, existential)
    h = hashlib.sha256()
    for g in goals:
        h.update(digest(compile_task(Task(map_name, g), existential=existential, registry=registry)).encode())
    h.update(repr([(str(registry.state(i)), registry.actions(i)) for i in range(len(registry))]).encode())
    return h.hexdigest()[:24]


# recorded with the slow paths alone (every state checked and abstracted on its own); the same
# with PYTHONHASHSEED=7
DIGESTS = {
    ("fv2006", False): "9440ef59698af3ba8f0a800c",
    ("fv2006", True): "02a4b7d94e068de851923fcf",
    ("newdomain", False): "0f42e1225e5066d0f7fdbaae",
    ("newdomain", True): "f59ba4ca826fef1484dca335",
    ("building", False): "0360d7265a8708b062406d80",
    ("building", True): "b2a424e7bdb23cbba440af7d",
}


@pytest.fixture(scope="module")
def building_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("maps") / "building1000.map"
    path.write_text(building(1000, seed=3, sources=20, targets=0))
    return str(path)


@pytest.mark.parametrize("existential", [False, True])
@pytest.mark.parametrize("name", ["fv2006", "newdomain", "building"])
def test_compiled_arrays_match_the_recorded_digests(name, existential, building_file):
    assert compile_all(building_file if name == "building" else name, existential) == DIGESTS[name, existential]


@pytest.mark.parametrize("existential", [False, True])
@pytest.mark.parametrize("name", ["fv2006", "building"])
def test_shapes_change_nothing(name, existential, building_file, monkeypatch):
    """With no shape (every state checked and abstracted on its own) the arrays are the same."""
    map_name = building_file if name == "building" else name
    fast = compile_all(map_name, existential)
    monkeypatch.setattr(DomainClass, "shape", lambda self, state, actions: None)
    assert compile_all(map_name, existential) == fast


@pytest.mark.parametrize("name", ["fv2006", "building"])
def test_ground_model_is_cell_atoms_of_every_cell(name, building_file):
    navmap = load_map(building_file if name == "building" else name)
    for goal in navmap.goals[:4]:
        model = ground_model(navmap, goal)
        assert model.labels == navmap.cells
        for cell, atoms, acts in zip(navmap.cells, model.state_atoms, model.actions):
            assert (atoms, acts) == cell_atoms(navmap, cell, goal.cell)
        index = {c: i for i, c in enumerate(navmap.cells)}
        for cell, outcomes in zip(navmap.cells, model.outcomes):
            expected = [()] * 4
            if cell != goal.cell:
                for move, landing in navmap.neighbours(cell):
                    expected[move] = ((index[landing], 0.95), (index[cell], 1.0 - 0.95))
            assert outcomes == tuple(expected)
    certain = ground_model(navmap, navmap.goals[0], success=1.0)  # outcomes are kept per success probability
    assert all(len(o) == 1 and o[0][1] == 1.0 for row in certain.outcomes for o in row if o)


def test_shape_is_renaming_invariant_and_refused_where_it_could_mislead():
    a = frozenset({Atom("inRoom", ("m1",)), Atom("seeDoor", ("d1",)), Atom("farGoal", ("d1",)), Atom("nearGoal")})
    b = frozenset({Atom("inRoom", ("m9",)), Atom("seeDoor", ("d4",)), Atom("farGoal", ("d4",)), Atom("nearGoal")})
    act_a, act_b = [Atom("goToDoorAwayGoal", ("d1",))], [Atom("goToDoorAwayGoal", ("d4",))]
    assert NAVIGATION.shape(a, act_a) == NAVIGATION.shape(b, act_b) is not None
    assert NAVIGATION.shape(a, act_a) != NAVIGATION.shape(a, [Atom("goToDoorAwayGoal", ("m1",))])
    assert NAVIGATION.shape(a, act_a) != NAVIGATION.shape(a, act_a * 2)
    assert NAVIGATION.shape(a | {Atom("link", ("m1", "d1"))}, act_a) is None  # binary atoms: no shape
    assert _invariant(Precondition.parse("go(X) <- at(X)")) and not _invariant(Precondition.parse("go(X) <- at(d1)"))
    odd = DomainClass("odd", ("at",), ("go",), ("N",), background=(ExactlyOne(("at",)), Precondition.parse("go(d1) <- at(d1)")))
    assert odd.shape(frozenset({Atom("at", ("d1",))}), [Atom("go", ("d1",))]) is None
