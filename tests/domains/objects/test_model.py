"""The objects class on hand-made layouts, against values worked out by hand."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.objects.dynamics import World
from absprob.planning import evaluate
from absprob.planning.evaluation import entry_probabilities, move_probabilities, optimal_values
from absprob.tasks import Task, compile_task
from absprob.tasks.compiled import AbstractRegistry
from absprob.domains.objects import OBJECTS

GAMMA = 0.95
WIDTH = 6  # of doorkey-2room: ######/#k#..#/#.D..#/#^#.G#/######, key (1,1), door (2,2), goal (3,4)
KEY, DOOR = 1 * WIDTH + 1, 2 * WIDTH + 2
LOCKED, OPEN, CARRIED = 2, 0, -1


@pytest.fixture(scope="module")
def doorkey():
    return compile_task(Task("doorkey-2room", "mission", domain_class="objects"), registry=AbstractRegistry(OBJECTS))


def pose(task, r, c, d, door, key):
    """The ground state of the agent at (r, c) facing d (0 E, 1 S, 2 W, 3 N)."""
    return task.state_of(World(r * WIDTH + c, d, (door,), (key, DOOR)))


# The shortest path, by hand: forward (onto (2,1), facing the key), pickup, right (facing the
# door), toggle (unlock: open), forward (into the door), forward, forward (to (2,4)), right
# (facing the goal below), forward: 9 moves.
PATH = [  # (pose, the abstract state there, the abstract action a deterministic policy takes)
    ((3, 1, 3, LOCKED, KEY), "key(X0) & opensLocked(X0) & reachable(X0) & door(X1) & locked(X1) & reachable(X1) & "
                             "goal(X2) & target(X2) & handsFree & aheadFree", "forward"),
    ((2, 1, 3, LOCKED, KEY), "key(X0) & opensLocked(X0) & ahead(X0) & door(X1) & locked(X1) & reachable(X1) & "
                             "goal(X2) & target(X2) & handsFree", "pickup"),
    ((2, 1, 3, LOCKED, CARRIED), "key(X0) & carrying(X0) & door(X1) & locked(X1) & matchesCarried(X1) & "
                                 "reachable(X1) & goal(X2) & target(X2) & aheadFree", "approach"),
    ((2, 1, 0, LOCKED, CARRIED), "key(X0) & carrying(X0) & door(X1) & locked(X1) & matchesCarried(X1) & "
                                 "ahead(X1) & goal(X2) & target(X2)", "toggle"),
    ((2, 1, 0, OPEN, CARRIED), "key(X0) & carrying(X0) & door(X1) & open(X1) & ahead(X1) & goal(X2) & target(X2) & "
                               "reachable(X2)", "approach"),
    ((2, 2, 0, OPEN, CARRIED), "key(X0) & carrying(X0) & door(X1) & open(X1) & reachable(X1) & goal(X2) & "
                               "target(X2) & reachable(X2) & aheadFree", "forward"),
    ((2, 3, 0, OPEN, CARRIED), "key(X0) & carrying(X0) & door(X1) & open(X1) & reachable(X1) & goal(X2) & "
                               "target(X2) & reachable(X2) & aheadFree", "forward"),
    ((2, 4, 0, OPEN, CARRIED), "key(X0) & carrying(X0) & door(X1) & open(X1) & reachable(X1) & goal(X2) & "
                               "target(X2) & reachable(X2)", "right"),
    ((2, 4, 1, OPEN, CARRIED), "key(X0) & carrying(X0) & door(X1) & open(X1) & reachable(X1) & goal(X2) & "
                               "target(X2) & ahead(X2) & reachable(X2)", "forward"),
]


def test_abstract_states_along_the_path(doorkey):
    for p, expected, _ in PATH:
        assert str(doorkey.abstract_state(pose(doorkey, *p))) == expected, p
    assert doorkey.b0[pose(doorkey, *PATH[0][0])] == 1.0  # b0: MiniGrid's start
    assert str(doorkey.abstract_state(doorkey.goals[0])) == "done"


def test_the_path_policy_has_W_gamma_to_the_9(doorkey):
    """A deterministic abstract policy along the path: each choice grounds to one move (at the
    start both approaches mean forward), so W = γ^9, which is W* too."""
    reg = doorkey.registry
    matrix = reg.action_mask().astype(float)
    matrix /= np.maximum(matrix.sum(axis=1, keepdims=True), 1)
    for p, _, alpha in PATH:
        row = np.zeros(len(OBJECTS.action_predicates))
        row[OBJECTS.alpha_index(alpha)] = 1.0
        matrix[doorkey.sigma[pose(doorkey, *p)]] = row
    assert evaluate(doorkey, matrix).W == pytest.approx(GAMMA ** 9, abs=1e-12)
    assert optimal_values(doorkey)[1] == pytest.approx(GAMMA ** 9, abs=1e-12)


def test_uniform_policy_moves_by_hand(doorkey):
    """Uniform over A_ab(σ), then over each α's ground actions: at the start approach(key) and
    approach(door) both mean forward, so forward has 1/4 + 1/4; in the door cell facing east
    approach(door) and approach(goal) both mean forward (2/5); one step on, approach(door)
    means left, approach(goal) forward: 1/5 + 1/10 each."""
    reg = doorkey.registry
    uniform = reg.action_mask().astype(float)
    uniform /= np.maximum(uniform.sum(axis=1, keepdims=True), 1)
    P = move_probabilities(doorkey, entry_probabilities(doorkey, uniform))
    #                       left  right forward pickup drop  toggle
    expected = {PATH[0][0]: [1 / 4, 1 / 4, 1 / 2, 0, 0, 0],
                PATH[5][0]: [1 / 5, 1 / 5, 2 / 5, 0, 1 / 5, 0],
                PATH[6][0]: [3 / 10, 1 / 5, 3 / 10, 0, 1 / 5, 0],
                PATH[4][0]: [1 / 5, 1 / 5, 2 / 5, 0, 0, 1 / 5]}
    for p, row in expected.items():
        np.testing.assert_allclose(P[pose(doorkey, *p)], row, atol=1e-15, err_msg=str(p))


def test_moves_without_effect_are_not_offered(doorkey):
    s = pose(doorkey, 3, 1, 3, LOCKED, KEY)  # facing floor: no pickup, drop or toggle
    assert sorted(m for _, m in doorkey.model.actions[s]) == [0, 1, 2, 2, 2]
    s = pose(doorkey, 2, 1, 0, LOCKED, KEY)  # facing the locked door without its key: toggle does nothing
    assert not doorkey.avail[s, 5] and not doorkey.avail[s, 2]


LAVA = """grid
#####
#>VG#
#...#
#####
goal mission reach
"""


def test_lava_is_a_sink_worth_nothing(tmp_path):
    """Forward from the start steps into the lava; around it: right, forward, left, forward,
    forward, left, forward = 7 moves to the goal tile (W* = γ^7)."""
    path = tmp_path / "lava.map"
    path.write_text(LAVA)
    task = compile_task(Task(str(path), "mission", domain_class="objects"), registry=AbstractRegistry(OBJECTS))
    lava = task.state_of("lava")
    start = int(np.flatnonzero(task.b0)[0])
    assert task.T[start * 6 + 2].toarray().ravel()[lava] == 1.0
    assert str(task.abstract_state(lava)) == "inLava" and not task.terminal[lava]
    assert str(task.abstract_state(start)) == "goal(X0) & target(X0) & reachable(X0) & handsFree & lavaAhead"
    V, W = optimal_values(task)
    assert W == pytest.approx(GAMMA ** 7, abs=1e-12) and V[lava] == 0.0


MISSIONS = """grid
#####
#>bc#
#####
object b box red contains k
object k key green
object c door green locked
goal carry carry k
goal open open c
"""


def test_carry_and_open_missions_by_hand(tmp_path):
    """The key lies in the box: carry it by toggle (the box gives way to the key), pickup:
    γ^2; open the door by toggle, pickup, forward, toggle (unlock): γ^4. Picking up the box
    instead leads nowhere (its contents appear only where it is toggled)."""
    path = tmp_path / "missions.map"
    path.write_text(MISSIONS)
    carry = compile_task(Task(str(path), "carry", domain_class="objects"), registry=AbstractRegistry(OBJECTS))
    assert optimal_values(carry)[1] == pytest.approx(GAMMA ** 2, abs=1e-12)
    start = int(np.flatnonzero(carry.b0)[0])
    assert str(carry.abstract_state(start)) == "box(X0) & ahead(X0) & door(X1) & locked(X1) & handsFree"
    opening = compile_task(Task(str(path), "open", domain_class="objects"), registry=carry.registry)
    assert optimal_values(opening)[1] == pytest.approx(GAMMA ** 4, abs=1e-12)
