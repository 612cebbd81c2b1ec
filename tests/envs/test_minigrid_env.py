"""The navigation task's compass moves in a real MiniGrid environment (docs/minigrid.md)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

pytest.importorskip("minigrid")

import gymnasium as gym  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from minigrid.core.grid import Grid  # noqa: E402
from minigrid.core.mission import MissionSpace  # noqa: E402
from minigrid.core.world_object import Door, Goal, Key  # noqa: E402
from minigrid.minigrid_env import MiniGridEnv  # noqa: E402

import absprob  # noqa: E402,F401  (registers the ids; the MiniGrid one as minigrid is installed)
from absprob.envs import AbstractStateObservation  # noqa: E402
from absprob.envs.agents import PolicyGuidedQAgent, run_episode  # noqa: E402
from absprob.envs.minigrid import MiniGridNavigationEnv  # noqa: E402
from absprob.errors import ParameterError  # noqa: E402
from absprob.learning.config import LearningConfig  # noqa: E402


class TwoRooms(MiniGridEnv):
    """Two 2 x 3 rooms, a door at (row 2, col 3) between them, the goal at (1, 5)."""

    def __init__(self, locked: bool = False):
        self.locked = locked
        super().__init__(mission_space=MissionSpace(mission_func=lambda: "get to the goal"), width=7, height=5,
                         max_steps=50)

    def _gen_grid(self, width, height):
        self.grid = Grid(width, height)
        self.grid.wall_rect(0, 0, width, height)
        self.grid.vert_wall(3, 0)
        self.grid.set(3, 2, Door("yellow", is_locked=self.locked))
        self.put_obj(Goal(), 5, 1)
        if self.locked:
            self.put_obj(Key("yellow"), 1, 3)
        self.agent_pos, self.agent_dir = (1, 2), 0
        self.mission = "get to the goal"


def _start(env: MiniGridNavigationEnv, cell, facing: int):
    env.reset(seed=0, options={"cell": cell})
    env.minigrid.agent_dir = facing


def test_a_move_through_a_closed_door_toggles_it_and_lands_beyond():
    env = MiniGridNavigationEnv(TwoRooms(), layout_seed=0)  # observes the ground state
    assert env.navmap.grid[2] == "#..d..#" and [g.cell for g in env.navmap.goals] == [(1, 5)]
    _start(env, (2, 2), facing=0)  # facing east, the door ahead
    door = env.minigrid.grid.get(3, 2)
    assert not door.is_open
    s, reward, terminated, truncated, info = env.step(1)  # E: toggle, forward onto the door, forward
    assert door.is_open
    assert info["cell"] == (2, 4) and s == env.task.labels.index((2, 4))
    assert (info["minigrid_steps"], info["step_count"], reward, terminated) == (3, 3, 0.0, False)
    s, _, _, _, info = env.step(0)  # N: facing east, so one left turn, then forward
    assert info["cell"] == (1, 4) and info["minigrid_steps"] == 2
    s2, _, _, _, info = env.step(0)  # N into the outer wall: MiniGrid refuses the forward
    assert s2 == s and info["minigrid_steps"] == 1 and info["step_count"] == 6
    assert not env.task.avail[s, 0]  # the map gives no N move there either
    _, reward, terminated, truncated, info = env.step(1)  # E onto the goal: right turn, forward
    assert terminated and not truncated and info["step_count"] == 8
    assert reward == pytest.approx(1 - 0.9 * 8 / 50)  # MiniGrid's own reward


def test_a_half_turn_is_two_right_turns_and_facing_costs_nothing():
    env = MiniGridNavigationEnv(TwoRooms())
    _start(env, (2, 2), facing=0)
    _, _, _, _, info = env.step(3)  # W while facing east
    assert info["cell"] == (2, 1) and info["minigrid_steps"] == 3 and env.minigrid.agent_dir == 2
    _, _, _, _, info = env.step(3)  # W again into the wall
    assert info["cell"] == (2, 1) and info["minigrid_steps"] == 1


def test_locked_doors_are_unlocked_and_keys_removed_at_reset():
    env = MiniGridNavigationEnv(TwoRooms(locked=True))
    _start(env, (2, 2), facing=0)
    assert env.minigrid.grid.get(1, 3) is None and not env.minigrid.grid.get(3, 2).is_locked
    _, _, _, _, info = env.step(1)
    assert info["cell"] == (2, 4)
    env.reset(seed=1)
    assert not env.minigrid.grid.get(3, 2).is_open  # a new episode closes the door again


def test_truncation_is_minigrids_in_primitive_steps():
    env = MiniGridNavigationEnv(TwoRooms(), max_steps=2)
    _start(env, (2, 2), facing=2)  # facing west: E needs a half turn, then toggle and forwards
    _, reward, terminated, truncated, info = env.step(1)
    assert truncated and not terminated and reward == 0.0 and info["step_count"] == 2
    assert info["cell"] == (2, 2)


def test_check_env_and_seeded_resets():
    env = MiniGridNavigationEnv("MiniGrid-FourRooms-v0", layout_seed=0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)
    first = [env.reset(seed=7)[0] for _ in range(2)]
    assert first[0] == first[1]
    assert env.navmap.name == "MiniGrid-FourRooms-v0-seed0" and env.task.n_states == 256


def test_the_gymnasium_id_makes_the_wrapper_and_it_passes_check_env():
    env = gym.make("absprob/MiniGridNavigation-v0", env="MiniGrid-MultiRoom-N2-S4-v0", layout_seed=3)
    assert isinstance(env.unwrapped, MiniGridNavigationEnv)
    assert env.unwrapped.navmap.name == "MiniGrid-MultiRoom-N2-S4-v0-seed3"
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped, skip_render_check=True)
    default = gym.make("absprob/MiniGridNavigation-v0")  # the id's defaults: the class's, on FourRooms
    assert default.unwrapped.layout_seed is None and default.unwrapped.start == "minigrid"
    assert default.observation_space == gym.spaces.MultiBinary(11)
    default.reset(seed=4)
    assert default.unwrapped.navmap.name == "MiniGrid-FourRooms-v0-seed4"


def test_minigrids_observation_on_request_changes_nothing_else():
    runs = []
    for obs in (False, True):
        env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0", layout_seed=3, minigrid_obs=obs)
        s, info = env.reset(seed=5)
        rng, trace = np.random.default_rng(0), []
        for _ in range(30):
            s, r, te, tr, info = env.step(int(rng.choice(np.flatnonzero(info["action_mask"]))))
            trace.append((s, r, te, tr, info["step_count"]))
            if te or tr:
                break
        runs.append(trace)
        assert ("minigrid_obs" in info) == obs
    assert runs[0] == runs[1]


def test_the_agent_learns_in_minigrid_and_the_abstract_wrapper_fits():
    env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0", layout_seed=0)
    agent = PolicyGuidedQAgent(env.task, config=LearningConfig(), seed=0)
    gains = [run_episode(env, agent, seed=k) for k in range(20)]
    assert agent.U.sum() == 20 and np.abs(agent.Q).sum() > 0
    assert all(0.0 <= g <= 1.0 for g in gains)
    sid, info = AbstractStateObservation(env).reset(seed=0)
    assert sid == info["abstract_state_id"] == env.task.sigma[info["state"]]


def test_bad_arguments_are_parameter_errors():
    with pytest.raises(ParameterError) as refused:  # the importer's words, with the wrapper's reason
        MiniGridNavigationEnv("MiniGrid-KeyCorridorS3R1-v0")
    assert str(refused.value) == ("MiniGrid-KeyCorridorS3R1-v0 (seed 0) has no goal tile: its mission is 'pick up "
                                  "the purple ball'; MiniGridNavigationEnv needs one to reach, as its episodes end "
                                  "where MiniGrid's do (docs/minigrid.md)")
    with pytest.raises(ParameterError, match="layout_seed = -1"):
        MiniGridNavigationEnv(TwoRooms(), layout_seed=-1)
    env = MiniGridNavigationEnv(TwoRooms())
    with pytest.raises(ParameterError, match="not a free cell"):
        env.reset(options={"cell": (1, 5)})  # the goal
    with pytest.raises(ParameterError, match="is not a free cell"):
        env.reset(options={"cell": (0, 0)})  # a wall
    for bad in ("x", (2,), 3, ([1], [1]), (True, 1), (1.5, 2)):  # refused as the other environments refuse them
        with pytest.raises(ParameterError, match=r"must be a pair of integers \(row, col\)"):
            env.reset(options={"cell": bad})
    for bad in (5, ["cell"], "cell"):
        with pytest.raises(ParameterError, match="must be a dict"):
            env.reset(options=bad)
    with pytest.raises(ParameterError, match="not understood"):
        env.reset(options={"state": 0})
    env.reset(seed=0)
    with pytest.raises(ParameterError, match="action = 4"):
        env.step(4)


def test_a_goal_tile_the_start_cannot_reach_is_refused_as_no_goal():
    class WalledOff(TwoRooms):
        def _gen_grid(self, width, height):
            super()._gen_grid(width, height)
            self.grid.set(3, 2, None)
            self.grid.vert_wall(3, 0)  # the door is a wall: the goal's room is out of reach

    with pytest.raises(ParameterError) as refused:
        MiniGridNavigationEnv(WalledOff())
    assert str(refused.value) == ("WalledOff (seed 0) has no goal tile the agent's start can reach: its mission is "
                                  "'get to the goal'; MiniGridNavigationEnv needs one to reach, as its episodes end "
                                  "where MiniGrid's do (docs/minigrid.md)")


def test_nothing_is_paid_after_the_goal():
    env = MiniGridNavigationEnv(TwoRooms(), layout_seed=0)
    _start(env, (1, 4), 0)  # one cell west of the goal, facing east
    s, reward, terminated, truncated, _ = env.step(1)  # E
    assert terminated and reward > 0 and not truncated
    for move in range(4):  # stepping on, as the navigation environment does: the goal, 0, terminated
        assert env.step(move)[:4] == (s, 0.0, True, False)
