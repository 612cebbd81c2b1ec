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


# -- MiniGrid's task: a layout per reset, MiniGrid's start, the atoms observation ----------------

@pytest.mark.parametrize("kwargs", [{}, {"observation": "dict"}, {"start": "uniform"},
                                    {"layout_seed": 0}, {"layout_seed": 0, "start": "uniform"}])
def test_check_env_on_the_default_and_the_fixed_layout_options(kwargs):
    env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0", **kwargs)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env, skip_render_check=True)


def test_each_reset_seed_is_minigrids_layout_and_start():
    env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N6-v0")
    raw = gym.make("MiniGrid-MultiRoom-N6-v0").unwrapped
    grids = set()
    for seed in range(4):
        obs, info = env.reset(seed=seed)
        raw.reset(seed=seed)
        x, y = (int(v) for v in raw.agent_pos)
        assert info["cell"] == (y, x) and env.minigrid.agent_dir == raw.agent_dir  # MiniGrid's own start
        assert info["layout_seed"] == seed and env.navmap.name == f"MiniGrid-MultiRoom-N6-v0-seed{seed}"
        again, info_again = env.reset(seed=seed)
        assert np.array_equal(obs, again) and info_again["cell"] == info["cell"]
        assert env.minigrid.agent_dir == raw.agent_dir
        grids.add(env.navmap.grid)
    assert len(grids) == 4  # four seeds, four layouts


def test_unseeded_resets_draw_reproducible_layouts():
    def layouts():
        env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N6-v0")
        env.reset(seed=11)
        return [env.reset()[1]["layout_seed"] for _ in range(3)]

    first = layouts()
    assert first == layouts() and len(set(first)) == 3


def test_a_fixed_layout_keeps_its_layout_and_minigrids_start():
    env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N6-v0", layout_seed=2)
    starts = {env.reset(seed=seed)[1]["cell"] for seed in range(5)}
    assert len(starts) == 1 and env.navmap.name == "MiniGrid-MultiRoom-N6-v0-seed2"
    uniform = MiniGridNavigationEnv("MiniGrid-MultiRoom-N6-v0", layout_seed=2, start="uniform")
    assert len({uniform.reset(seed=seed)[1]["cell"] for seed in range(20)}) > 5


def test_the_compiled_moves_are_deterministic():
    env = MiniGridNavigationEnv("MiniGrid-LockedRoom-v0")
    for seed in (0, 1):
        env.reset(seed=seed)
        T = env.task.T
        rows = np.diff(T.indptr)
        assert set(rows.tolist()) == {0, 1} and np.all(T.data == 1.0)


def test_the_observation_is_the_same_on_every_layout_and_in_a_fresh_process():
    import json
    import subprocess
    import sys

    env = MiniGridNavigationEnv("MiniGrid-FourRooms-v0")
    shapes = set()
    for env_id in ("MiniGrid-MultiRoom-N6-v0", "MiniGrid-LockedRoom-v0", "MiniGrid-FourRooms-v0"):
        other = MiniGridNavigationEnv(env_id)  # compiles other layouts first: the registry's ids grow
        for seed in range(3):
            shapes.add(other.reset(seed=seed)[0].shape)
    obs, info = env.reset(seed=7)
    assert shapes == {(11,)} and env.observation_space == gym.spaces.MultiBinary(11)
    assert env.atom_names[0] == "inRoom(X)" and obs[0] == 1  # FourRooms has rooms only
    code = ("import json; from absprob.envs.minigrid import MiniGridNavigationEnv as E; "
            "e = E('MiniGrid-FourRooms-v0'); o, i = e.reset(seed=7); "
            "print(json.dumps([list(e.atom_names), o.tolist(), list(i['cell'])]))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert json.loads(out) == [list(env.atom_names), obs.tolist(), list(info["cell"])]


def test_the_dict_observation_holds_minigrids_image():
    env = MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0", observation="dict")
    obs, _ = env.reset(seed=1)
    assert np.array_equal(obs["image"], env.minigrid.gen_obs()["image"]) and obs["atoms"].shape == (11,)
    obs, *_ = env.step(int(np.flatnonzero(env.action_masks())[0]))
    assert np.array_equal(obs["image"], env.minigrid.gen_obs()["image"])


def test_lava_is_masked_and_walking_into_it_ends_the_episode_as_in_minigrid():
    env = MiniGridNavigationEnv("MiniGrid-LavaCrossingS9N1-v0")
    obs, info = env.reset(seed=0)
    assert info["cell"] == (1, 1) and env.navmap.grid[2] == "#d#######"  # a lava row with one gap
    _, _, _, _, info = env.step(1)  # E along the top row
    assert info["cell"] == (1, 2) and env.minigrid.grid.get(2, 2).type == "lava"
    assert not env.action_masks()[2] and info["action_mask"][2] == 0  # S is lava: masked as a wall
    obs, reward, terminated, truncated, info = env.step(2)  # taken anyway: MiniGrid's lava
    assert (reward, terminated, truncated, info["lava"], info["cell"]) == (0.0, True, False, True, (1, 2))
    assert tuple(int(v) for v in env.minigrid.agent_pos) == (2, 2)  # the agent stands in the lava
    after = env.step(1)
    assert after[1:4] == (0.0, True, False) and after[4]["lava"] and after[4]["minigrid_steps"] == 0
    assert not env.reset(seed=0)[1]["lava"]


def test_action_masks_through_gym_make_and_a_wrapper_stack():
    from gymnasium.wrappers import RecordEpisodeStatistics, TimeLimit

    from absprob.envs import AbstractAtomsObservation

    env = RecordEpisodeStatistics(TimeLimit(gym.make("absprob/MiniGridNavigation-v0",
                                                     env="MiniGrid-MultiRoom-N6-v0"), max_episode_steps=40))
    obs, info = env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(40):
        mask = env.get_wrapper_attr("action_masks")()  # as sb3-contrib's MaskablePPO asks
        assert mask.dtype == bool and np.array_equal(mask, env.unwrapped.action_masks())
        assert np.array_equal(mask, info["action_mask"].astype(bool))
        assert np.array_equal(mask, env.unwrapped.task.avail[env.unwrapped.s])
        obs, _, terminated, truncated, info = env.step(int(rng.choice(np.flatnonzero(mask))))
        if terminated or truncated:
            break
    fixed = AbstractAtomsObservation(TimeLimit(MiniGridNavigationEnv("MiniGrid-MultiRoom-N6-v0", layout_seed=1),
                                               max_episode_steps=20))
    obs, info = fixed.reset(seed=0)
    assert fixed.observation_space == gym.spaces.MultiBinary(11) and fixed.atom_names == fixed.unwrapped.atom_names
    assert np.array_equal(obs, fixed.unwrapped.vocabulary.vector(fixed.unwrapped.task.atoms(fixed.unwrapped.s)))
    assert np.array_equal(fixed.get_wrapper_attr("action_masks")(), info["action_mask"].astype(bool))


def test_the_atoms_wrapper_on_the_navigation_env_and_its_refusals():
    from absprob.envs import AbstractAtomsObservation

    env = AbstractAtomsObservation(gym.make("absprob/FV2006-v0"))
    obs, info = env.reset(seed=0)
    task = env.unwrapped.task
    assert obs.tolist() == env.vocabulary.vector(task.atoms(env.unwrapped.s)) and obs.dtype == np.int8
    assert sorted(info["atoms"]) == sorted(str(a) for a in task.atoms(env.unwrapped.s))
    with pytest.raises(ParameterError, match="AbstractAtomsObservation needs the ground state as the observation"):
        AbstractAtomsObservation(MiniGridNavigationEnv("MiniGrid-MultiRoom-N2-S4-v0"))
    with pytest.raises(ParameterError, match="needs an absprob environment"):
        AbstractAtomsObservation(gym.make("CartPole-v1"))


class GapStart(TwoRooms):
    """TwoRooms with an opening for a door (a gap, a door of the map) and the agent on it."""

    def _gen_grid(self, width, height):
        super()._gen_grid(width, height)
        self.grid.set(3, 2, None)
        self.agent_pos, self.agent_dir = (3, 2), 2  # on the gap, facing west


def test_a_start_on_a_gap_is_the_approach_cell_the_agent_faces():
    env = MiniGridNavigationEnv(GapStart(), layout_seed=0)
    assert env.navmap.door_at((2, 3)) is not None
    _, info = env.reset(seed=0)
    assert info["cell"] == (2, 2) and tuple(env.minigrid.agent_pos) == (2, 2)


@pytest.mark.parametrize("kwargs, words", [
    ({"start": "random"}, "start = 'random' must be 'minigrid'"),
    ({"observation": "image"}, "observation = 'image' must be 'atoms', 'state' or 'dict'"),
    ({"observation": "state"}, "observation = 'state' needs a fixed layout_seed"),
    ({"layout_seed": 1.5}, "layout_seed = 1.5 must be a whole number"),
])
def test_bad_options_are_one_line_parameter_errors(kwargs, words):
    with pytest.raises(ParameterError) as refused:
        MiniGridNavigationEnv(TwoRooms(), **kwargs)
    assert words in str(refused.value) and "\n" not in str(refused.value)


def test_the_abstract_state_id_wrapper_refuses_a_layout_per_reset():
    # its ids come from the task of the layout it was wrapped on; a new layout per reset has a
    # new task, so the ground-state wrapper is refused and the atoms observation named instead
    with pytest.raises(ParameterError, match=r"AbstractStateObservation needs the ground state as the observation "
                                             r"\(Discrete\), got MultiBinary\(11\): on a layout per reset use "
                                             r"AbstractAtomsObservation"):
        AbstractStateObservation(MiniGridNavigationEnv("MiniGrid-FourRooms-v0"))
    fixed = AbstractStateObservation(MiniGridNavigationEnv("MiniGrid-FourRooms-v0", layout_seed=0))
    obs, info = fixed.reset(seed=0)
    assert obs == info["abstract_state_id"] and fixed.observation_space.contains(obs)
