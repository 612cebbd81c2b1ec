"""The back-off floor (docs/transfer.md): ``nearest-strict`` and ``nearest-blend`` never lower W
below the paper's uniform back-off by more than 0.01 on a sample of the development set of
benchmarks/backoff_floor.py, where ``nearest`` does, and ``nearest-blend`` raises some targets
there; and the rules on hand-made pairs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from absprob.domains import domain_class
from absprob.planning import evaluate
from absprob.planning.fallback import with_fallback
from absprob.tasks.compiled import Task, compile_task
from absprob.tasks.fallback import BLEND, counterparts, embedded, same_objects
from absprob.tasks.policies import AbstractPolicy

NAV = domain_class("navigation")
ACTIONS = NAV.abstract_actions


def sigma(text: str) -> tuple:
    return NAV.parse_abstract(text).key


# LavaCrossingS9N3 seed 24, cell (4, 5): a one-cell-wide strip between two doors, goal near; the
# free cell closer to the goal is a dead end
STRIP = sigma("inRoom(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
              "& seeDoor(X3) & farGoal(X3) & seeDoor(X4) & farGoal(X4) & nearGoal")
# its nearest seen state: a free cell where the strip has its second door
OPEN = sigma("inRoom(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
             "& seeEmptySpace(X3) & farGoal(X3) & seeDoor(X4) & farGoal(X4) & nearGoal")


def test_the_strict_rule_refuses_a_match_with_an_object_of_another_kind():
    towards = np.zeros(len(ACTIONS))
    towards[[ACTIONS.index(a) for a in ("goToDoorAwayGoal", "goToEmptyAppGoal", "goToEmptyAwayGoal")]] = [0.017, 0.966, 0.017]
    assert counterparts(STRIP, OPEN) and counterparts(OPEN, STRIP)  # the door and the cell share farGoal
    assert not same_objects(STRIP, OPEN)  # two doors against one
    assert same_objects(STRIP, STRIP)
    loose = AbstractPolicy(NAV, {OPEN: towards}, fallback="nearest").fallback_lookup().resolve(STRIP)
    strict = AbstractPolicy(NAV, {OPEN: towards}, fallback="nearest-strict").fallback_lookup().resolve(STRIP)
    assert loose[1] == "nearest"
    np.testing.assert_array_equal(loose[0], towards)
    assert strict[1] == "uniform"
    np.testing.assert_array_equal(strict[0], [1 / 3 if p > 0 else 0.0 for p in towards])


# a corridor cell with a free cell towards the goal, one away and a door towards the goal; WALLED
# with one more free cell away from the goal (WALLED is it with a wall there)
WALLED = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
               "& seeDoor(X3) & closeGoal(X3) & nearGoal")
WIDER = sigma("inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2) "
              "& seeEmptySpace(X3) & farGoal(X3) & seeDoor(X4) & closeGoal(X4) & nearGoal")


def test_the_blend_rule_mixes_an_embedding_match_with_uniform_and_refuses_others():
    assert embedded(WALLED, WIDER) and not embedded(WIDER, WALLED)
    assert not embedded(STRIP, OPEN)  # a door of STRIP would be a free cell of OPEN
    door = np.zeros(len(ACTIONS))
    door[[ACTIONS.index(a) for a in ("goToDoorAppGoal", "goToEmptyAppGoal", "goToEmptyAwayGoal")]] = [0.96, 0.02, 0.02]
    p, how = AbstractPolicy(NAV, {WIDER: door}, fallback="nearest-blend").fallback_lookup().resolve(WALLED)
    assert how == "nearest" and BLEND == 0.1
    np.testing.assert_allclose(p, 0.1 * door + 0.9 * np.where(door > 0, 1 / 3, 0.0), rtol=0, atol=1e-15)
    towards = np.zeros(len(ACTIONS))
    towards[[ACTIONS.index(a) for a in ("goToDoorAwayGoal", "goToEmptyAppGoal", "goToEmptyAwayGoal")]] = [0.017, 0.966, 0.017]
    p, how = AbstractPolicy(NAV, {OPEN: towards}, fallback="nearest-blend").fallback_lookup().resolve(STRIP)
    assert how == "uniform"


# development-set layouts (seeds 0-49) where nearest lowered a target by more than 0.01
SAMPLE = [("MiniGrid-FourRooms-v0", 31), ("MiniGrid-LavaCrossingS9N3-v0", 24),
          ("MiniGrid-SimpleCrossingS9N2-v0", 35), ("MiniGrid-MultiRoom-N4-S5-v1", 11)]


def test_the_default_floor_holds_on_a_sample(tmp_path: Path):
    pytest.importorskip("minigrid")
    from absprob.domains.navigation.generate import building
    from absprob.domains.navigation.minigrid import import_minigrid
    from absprob.planning import absprob_pi_multiple
    from absprob.domains.navigation import load_map

    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    generalized = absprob_pi_multiple(sources).policy
    strict = with_fallback(generalized, sources, "nearest-strict")
    loose = with_fallback(generalized, sources, "nearest")
    blend = with_fallback(generalized, sources, "nearest-blend")
    paths = []
    for env_id, seed in SAMPLE:
        paths.append(tmp_path / f"{env_id}-{seed}.map")
        paths[-1].write_text(import_minigrid(env_id, seed, 10))
    paths.append(tmp_path / "b140s37.map")
    paths[-1].write_text(building(140, 37, sources=0, targets=10))
    worst_strict, worst_loose, worst_blend = [], [], []
    for path in paths:
        for goal in load_map(str(path)).goals:
            task = compile_task(Task(str(path), goal.name))
            u = evaluate(task, generalized).W
            worst_strict.append(u - evaluate(task, strict).W)
            worst_loose.append(u - evaluate(task, loose).W)
            worst_blend.append(u - evaluate(task, blend).W)
    assert max(worst_strict) <= 0.01
    assert max(worst_blend) <= 0.01
    assert sum(d < -0.01 for d in worst_blend) >= 10  # and raises targets by more than 0.01 (measured: 14 of 54)
    assert max(worst_loose) > 0.05  # the sample is one nearest fails on
