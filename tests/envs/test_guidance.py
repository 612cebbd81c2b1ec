"""AbstractPolicyGuide: the abstract policy's move distribution at the env's state (checked by
hand at one state of fv2006), the mask of its support (never empty, opened after open_after
steps), and every bad argument named; none of it imports torch."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from absprob.envs import NavigationEnv, TerrainEnv
from absprob.envs.guidance import AbstractPolicyGuide, move_distribution
from absprob.errors import ParameterError
from absprob.tasks.policies import AbstractPolicy

DATA = Path(__file__).resolve().parents[1] / "data"
CELL = (2, 9)
"""A cell of fv2006 (goal T1) with three abstract actions, grounded by hand from the map: the
door away from the goal by S; an empty space toward the goal by N or W; one away from it by E or S."""


@pytest.fixture(scope="module")
def hand_policy():
    """At CELL's abstract state: door away from the goal 0.2, empty space toward the goal 0.8,
    empty space away 0; every other abstract state its uniform fallback."""
    task = NavigationEnv("fv2006", "T1").task
    s = task.state_of(CELL)
    names = task.domain_class.abstract_actions
    row = np.zeros(len(names))
    row[names.index("goToDoorAwayGoal")] = 0.2
    row[names.index("goToEmptyAppGoal")] = 0.8
    matrix = np.zeros((len(task.registry), len(names)))
    matrix[task.sigma[s]] = row
    return AbstractPolicy.from_matrix(task.registry, matrix, rows=[int(task.sigma[s])])


@pytest.fixture(scope="module")
def planned():
    """AbsProb-PI-multiple on fv2006's S1-S5, 15 iterations (a committed file)."""
    return AbstractPolicy.load(DATA / "plan-fv2006-S1-S5-15-iterations.json")


def guide_at(policy, cell=CELL, **kwargs):
    env = AbstractPolicyGuide(NavigationEnv("fv2006", "T1"), policy, **kwargs)
    _, info = env.reset(seed=0, options={"cell": cell})
    return env, info


def test_the_entries_of_the_hand_checked_state_are_those_read_off_the_map():
    task = NavigationEnv("fv2006", "T1").task
    s = task.state_of(CELL)
    names = task.domain_class.abstract_actions
    entries = {names[task.alpha_id[e]]: sorted(set(task.ground_move[task.ground_ptr[e]:task.ground_ptr[e + 1]].tolist()))
               for e in range(task.alpha_ptr[s], task.alpha_ptr[s + 1])}
    assert entries == {"goToDoorAwayGoal": [2], "goToEmptyAppGoal": [0, 3], "goToEmptyAwayGoal": [1, 2]}


def test_the_distribution_and_the_mask_at_the_hand_checked_state(hand_policy):
    env, info = guide_at(hand_policy)
    # N: 0.8 / 2, E: 0, S: 0.2 (the door, its one move), W: 0.8 / 2
    np.testing.assert_allclose(env.move_distribution(), [0.4, 0.0, 0.2, 0.4], atol=1e-12)
    assert env.action_masks().tolist() == [True, False, True, True]
    assert info["policy_mask"].tolist() == [True, False, True, True]
    assert guide_at(hand_policy, min_probability=0.3)[0].action_masks().tolist() == [True, False, False, True]
    # above every move's probability: the most probable moves (N and W tie)
    assert guide_at(hand_policy, min_probability=0.9)[0].action_masks().tolist() == [True, False, False, True]


def test_the_distribution_is_move_distribution_s_row_and_sums_to_one(planned):
    env, _ = guide_at(planned)
    table = move_distribution(planned, env.unwrapped.task)
    rng = np.random.default_rng(0)
    for _ in range(40):
        s = env.unwrapped.s
        p = env.move_distribution()
        np.testing.assert_array_equal(p, table[s])
        assert p.sum() == pytest.approx(1.0) and not p[~env.unwrapped.task.avail[s]].any()
        _, _, terminated, truncated, info = env.step(int(rng.choice(4, p=p)))
        assert info["policy_mask"].tolist() == env.action_masks().tolist()
        if terminated or truncated:
            env.reset(seed=1)


@pytest.mark.parametrize("min_probability", [0.0, 0.05, 0.3, 0.99])
def test_the_mask_is_never_empty_and_inside_the_env_s_mask(planned, min_probability):
    env, _ = guide_at(planned, min_probability=min_probability)
    task = env.unwrapped.task
    support_sizes = []
    for s in range(task.n_states):
        env.unwrapped.s = s
        mask = env.action_masks()
        assert mask.any()
        if task.terminal[s]:  # the goal: no move of the policy, the env's mask (or every move)
            own = task.avail[s]
            assert mask.tolist() == (own if own.any() else np.ones(4, bool)).tolist()
            continue
        assert not (mask & ~task.avail[s]).any()
        support_sizes.append(int(mask.sum()))
    if min_probability >= 0.05:  # the policy leaves moves out somewhere
        assert sum(support_sizes) < task.avail[~task.terminal].sum()


def test_the_mask_opens_after_open_after_steps(planned):
    env, _ = guide_at(planned, min_probability=0.3, open_after=3)
    closed = 0
    for step in range(6):
        own = env.unwrapped.action_masks()
        if step < 3:
            closed += env.action_masks().tolist() != own.tolist()
        else:
            assert env.action_masks().tolist() == own.tolist()
        env.step(int(np.flatnonzero(env.action_masks())[0]))
    assert env.steps == 6
    assert closed  # before opening, the policy's mask differed from the env's somewhere


def test_a_layout_per_reset_gets_its_own_table(planned):
    pytest.importorskip("minigrid")
    from absprob.envs.minigrid import MiniGridNavigationEnv

    env = AbstractPolicyGuide(MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0"), planned, cached=2)
    seen = {}
    for seed in (0, 1, 2, 0):  # seed 0's table dropped (2 kept) and computed again
        env.reset(seed=seed)
        task = env.unwrapped.task
        np.testing.assert_array_equal(env.move_distribution(), move_distribution(planned, task)[env.unwrapped.s])
        seen.setdefault(seed, env.move_distribution())
        np.testing.assert_array_equal(env.move_distribution(), seen[seed])


def test_bad_arguments_are_named(planned):
    nav = NavigationEnv("fv2006", "T1")
    for kwargs, name in (({"min_probability": 1.0}, "min_probability"), ({"min_probability": -0.1}, "min_probability"),
                         ({"open_after": -1}, "open_after"), ({"open_after": 2.5}, "open_after"),
                         ({"cached": 0}, "cached")):
        with pytest.raises(ParameterError, match=name):
            AbstractPolicyGuide(nav, planned, **kwargs)
    with pytest.raises(ParameterError, match="policy"):
        AbstractPolicyGuide(nav, {"not": "a policy"})
    terrain = TerrainEnv()
    with pytest.raises(Exception, match="navigation"):  # a policy of another domain class
        AbstractPolicyGuide(terrain, planned)


def test_importing_the_envs_and_the_guide_leaves_torch_out():
    code = "import sys, absprob, absprob.envs, absprob.envs.guidance; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
