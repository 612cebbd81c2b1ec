"""The counts vector of an objects state (domains/objects/encoding.py): by hand on one state, and
one vector per abstract state over the generators' layouts."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.objects import OBJECTS, ground_model, load_map
from absprob.domains.objects.encoding import NAMES, PROFILES, SIZE, encode
from absprob.relational import Atom
from absprob.tasks.compiled import AbstractRegistry, compile_model


def test_a_state_by_hand():
    atoms = {Atom("key", ("key1",)), Atom("opensLocked", ("key1",)), Atom("reachable", ("key1",)),
             Atom("door", ("door1",)), Atom("locked", ("door1",)), Atom("reachable", ("door1",)),
             Atom("door", ("door2",)), Atom("locked", ("door2",)), Atom("reachable", ("door2",)),
             Atom("goal", ("goal1",)), Atom("target", ("goal1",)), Atom("handsFree")}
    vector = encode(atoms)
    assert SIZE == len(NAMES) == len(PROFILES) + 5 == 125
    assert {NAMES[i]: int(vector[i]) for i in np.flatnonzero(vector)} == {
        "key+opensLocked+reachable": 1, "door:locked+reachable": 2, "goal+target": 1, "handsFree": 1}


@pytest.mark.parametrize("env_id", ["MiniGrid-DoorKey-5x5-v0", "MiniGrid-KeyCorridorS3R1-v0", "MiniGrid-LavaGapS5-v0",
                                    "MiniGrid-MultiRoom-N2-S4-v0", "MiniGrid-Unlock-v0"])
def test_one_vector_per_abstract_state(env_id):
    pytest.importorskip("minigrid")
    registry = AbstractRegistry(OBJECTS)
    seen: dict[bytes, int] = {}
    for seed in (0, 1):
        task = compile_model(ground_model(load_map(f"minigrid:{env_id}:{seed}"), "mission"), registry=registry)
        for s in range(task.n_states):
            assert seen.setdefault(encode(task.atoms(s)).tobytes(), int(task.sigma[s])) == int(task.sigma[s])
    assert len(seen) == len(set(seen.values()))


def test_the_shipped_map_and_the_sinks():
    task = compile_model(ground_model(load_map("doorkey-2room"), "mission"))
    done = encode(task.atoms(task.goals[0]))
    assert [NAMES[i] for i in np.flatnonzero(done)] == ["done"]
