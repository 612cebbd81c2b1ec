"""absprob/Terrain-v0: the illustrative example's tasks as environments."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import absprob  # noqa: F401  (registers the ids)
from absprob.envs import TerrainEnv
from absprob.envs.terrain import AGENT_COLOUR, TERRAIN_COLOURS
from absprob.errors import MapError, ParameterError


@pytest.mark.parametrize("name", ["task1", "task2", "task3", "task4"])
def test_check_env_passes_on_every_shipped_terrain_map(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make("absprob/Terrain-v0", map=name).unwrapped)


def test_the_sandy_path_of_task1_reaches_the_goal_in_two_steps():
    env = gym.make("absprob/Terrain-v0", map="task1")
    obs, info = env.reset(seed=0)
    assert info["cell"] == (0, 0) and info["abstract_state"] == "dirt(X0)" and info["atoms"] == ["dirt(c_0_0)"]
    obs, r, terminated, truncated, info = env.step(1)  # east onto sand
    assert (info["cell"], info["abstract_state"], r, terminated) == ((0, 1), "sand(X0)", 0.0, False)
    obs, r, terminated, truncated, info = env.step(1)  # east onto the goal
    assert (info["cell"], r, terminated, truncated) == ((0, 2), 1.0, True, False)


def test_a_move_into_a_thin_wall_stays_and_success_below_one_splits_the_row():
    env = TerrainEnv(map="task1")
    s = env.task.labels.index((0, 1))
    assert env.P[s][2] == [(1.0, s, 0.0, False)]  # south of (0, 1) is a thin wall
    noisy = TerrainEnv(map="task1", success=0.8)
    landing = noisy.task.labels.index((0, 2))
    assert noisy.P[s][1] == [(pytest.approx(0.2), s, 0.0, False), (0.8, landing, 1.0, True)]  # by state index


def test_rgb_picture_colours_terrains_and_draws_the_agent():
    env = TerrainEnv(map="task3", render_mode="rgb_array", cell_pixels=20)
    env.reset(seed=0)
    image = env.render()
    assert image.shape == (40, 80, 3)
    assert tuple(image[10, 10]) == AGENT_COLOUR  # agent at the top-left cell
    assert tuple(image[10, 30]) == TERRAIN_COLOURS["sand"] and tuple(image[30, 10]) == TERRAIN_COLOURS["grass"]


def test_truncation_at_max_steps():
    env = TerrainEnv(map="task2", max_steps=2)
    env.reset(seed=0)
    assert env.step(0)[3] is False  # north: a wall
    assert env.step(0)[3] is True


@pytest.mark.parametrize("kwargs, error, message", [
    ({"map": "task9"}, MapError, "task9"),
    ({"goal": "T1"}, ParameterError, "goal 'T1' is not a goal of terrain map"),
    ({"success": 0.0}, ParameterError, "success probability"),
    ({"max_steps": 0}, ParameterError, "max_steps = 0"),
    ({"map": 5}, ParameterError, "map = 5 must be a shipped terrain map name"),
])
def test_bad_arguments_give_clear_errors(kwargs, error, message):
    with pytest.raises(error, match=message):
        TerrainEnv(**kwargs)


def test_reset_on_the_goal_or_off_the_grid_is_refused():
    env = TerrainEnv(map="task1")
    with pytest.raises(ParameterError, match=r"cannot start on the goal at \(0, 2\)"):
        env.reset(options={"cell": (0, 2)})
    with pytest.raises(ParameterError, match=r"is not a cell of terrain map task1 \(2 rows x 3 columns\)"):
        env.reset(options={"cell": (5, 5)})
    assert np.array_equal(env.reset(options={"cell": (1, 0)})[1]["cell"], (1, 0))
