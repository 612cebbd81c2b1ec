"""Atoms, actions and dynamics of the navigation domain class, checked against hand work.

Goal S1 of fv2006 is the cell (1, 1). Distances are Manhattan; ties count as far.
"""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.navigation import NAVIGATION, cell_atoms, ground_model, load_map
from absprob.relational import conjunction
from absprob.tasks.compiled import compile_model

FV = load_map("fv2006")
S1 = FV.goal("S1").cell


def atoms_and_actions(cell, goal=S1):
    atoms, actions = cell_atoms(FV, cell, goal)
    return atoms, {str(a): "NESW"[m] for a, m in actions}


def test_corridor_cell_next_to_a_door() -> None:
    # (5,5): corridor; north is door d2 (4,5) into room cell (3,5); dist to goal 8
    atoms, actions = atoms_and_actions((5, 5))
    assert atoms == conjunction(
        "inCorridor(m_5_5) & seeAdjRoom(m_3_5) & closeGoal(m_3_5)"  # dist 6 < 8
        " & seeEmptySpace(m_5_6) & farGoal(m_5_6)"  # dist 9
        " & seeEmptySpace(m_6_5) & farGoal(m_6_5)"  # dist 9
    )
    assert actions == {"goToRoomAppGoal(m_3_5)": "N", "goToEmptyAwayGoal(m_5_6)": "E", "goToEmptyAwayGoal(m_6_5)": "S"}


def test_door_two_steps_away_around_a_corner() -> None:
    # (7,5): door d7 is (8,4), approached from (8,5) just south; dist(d7) = 10 = dist(c): a tie, far
    atoms, actions = atoms_and_actions((7, 5))
    assert atoms == conjunction(
        "inCorridor(m_7_5) & seeEmptySpace(m_6_5) & closeGoal(m_6_5)"
        " & seeEmptySpace(m_7_6) & farGoal(m_7_6) & seeEmptySpace(m_8_5) & farGoal(m_8_5)"
        " & seeDoor(d7) & farGoal(d7)"
    )
    # the door action and the empty-space action mean the same primitive move
    assert actions["goToDoorAwayGoal(d7)"] == actions["goToEmptyAwayGoal(m_8_5)"] == "S"
    assert str(NAVIGATION.abstract(atoms)) == (
        "inCorridor(X0) & seeEmptySpace(X1) & closeGoal(X1) & seeEmptySpace(X2) & farGoal(X2)"
        " & seeEmptySpace(X3) & farGoal(X3) & seeDoor(X4) & farGoal(X4)"
    )


def test_door_two_steps_away_straight() -> None:
    # (6,5) sees d2 (4,5) straight north through its approach cell (5,5)
    atoms, actions = atoms_and_actions((6, 5))
    assert {"seeDoor(d2)", "closeGoal(d2)"} <= {str(a) for a in atoms}  # dist(d2) = 7 < 9
    assert actions["goToDoorAppGoal(d2)"] == "N"


def test_room_cell_near_the_goal() -> None:
    atoms, actions = atoms_and_actions((1, 2))
    assert atoms == conjunction(
        "inRoom(m_1_2) & seeEmptySpace(m_1_1) & closeGoal(m_1_1) & seeEmptySpace(m_1_3) & farGoal(m_1_3)"
        " & seeEmptySpace(m_2_2) & farGoal(m_2_2) & nearGoal"
    )
    assert actions == {"goToEmptyAppGoal(m_1_1)": "W", "goToEmptyAwayGoal(m_1_3)": "E", "goToEmptyAwayGoal(m_2_2)": "S"}
    # distance 5 is not near
    far_atoms, _ = atoms_and_actions((3, 4))
    assert "nearGoal" not in {str(a) for a in far_atoms}


def test_room_to_room_door_crossing() -> None:
    # d1 (2,17) joins room 2 (cols 13-16) and room 3 (cols 18-22)
    atoms, actions = atoms_and_actions((2, 16))
    assert {"seeAdjRoom(m_2_18)", "farGoal(m_2_18)"} <= {str(a) for a in atoms}
    assert actions["goToRoomAwayGoal(m_2_18)"] == "E"
    model = ground_model(FV, "S1")
    s, t = FV.cells.index((2, 16)), FV.cells.index((2, 18))
    assert model.outcomes[s][1] == ((t, 0.95), (s, pytest.approx(0.05)))
    # from the other side, heading west towards the goal, the same door is approached
    atoms, actions = atoms_and_actions((2, 18))
    assert actions["goToRoomAppGoal(m_2_16)"] == "W"


def test_goal_is_absorbing_and_rewarded() -> None:
    task = compile_model(ground_model(FV, "S1"))
    g = task.state_of(S1)
    assert task.terminal[g] and task.R[g] == 1.0 and task.R.sum() == 1.0
    assert task.T[g * 4:(g + 1) * 4].nnz == 0
    assert task.b0[g] == 0.0 and np.isclose(task.b0.sum(), 1.0)
    assert np.allclose(task.b0[~task.terminal], 1.0 / 285)


def test_success_probability_is_checked() -> None:
    from absprob.errors import ParameterError

    with pytest.raises(ParameterError, match="success probability = 0"):
        ground_model(FV, "S1", success=0)
