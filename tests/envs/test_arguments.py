"""The environments check their arguments as the command line checks its options: types,
ranges, reset options, actions, and the order of reset and step."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from absprob.support.checks import CELL_PIXELS
from absprob.envs import NavigationEnv, TerrainEnv
from absprob.envs.tabular import ResetNeeded
from absprob.errors import AbsprobError, ParameterError


@pytest.fixture(scope="module")
def nav() -> NavigationEnv:
    return NavigationEnv(map="fv2006", goal="S1")


@pytest.fixture(scope="module")
def terrain() -> TerrainEnv:
    return TerrainEnv(map="task1")


def test_cell_pixels_has_the_command_lines_bound():
    assert CELL_PIXELS == (3, 1000)
    from absprob.cli import main

    assert main(["map", "show", "fv2006", "--cell-pixels", "1001"]) == 1  # the same constant
    for env, low in ((NavigationEnv, 3), (TerrainEnv, 4)):
        for bad in (3000, 10**6, low - 1, 8.0, True):
            with pytest.raises(ParameterError, match=f"cell_pixels = {bad!r} must be a whole number between {low} and 1000"):
                env(cell_pixels=bad)
    assert NavigationEnv(cell_pixels=1000).cell_pixels == 1000  # the bound itself is allowed


def test_a_picture_beyond_the_machines_memory_is_refused(monkeypatch):
    monkeypatch.setattr("absprob.support.checks.physical_memory", lambda: 10**8)  # 100 MB
    with pytest.raises(ParameterError, match=r"an rgb_array picture of 21 x 24 cells at cell_pixels = 200 needs about"):
        NavigationEnv(cell_pixels=200)  # 504 cells x 200² pixels x 9 bytes = 181 MB
    NavigationEnv(cell_pixels=100)  # 45 MB: fits


@pytest.mark.parametrize("mode", ["rgb", "RGB_ARRAY", 1, np.array([1, 2]), ["ansi"]])
def test_render_mode_must_be_one_of_the_modes(mode):
    with pytest.raises(ParameterError, match=r"^render_mode = .* is not supported \(the modes are "):
        NavigationEnv(map="fv2006", goal="S1", render_mode=mode)


@pytest.mark.parametrize("value", ["no", "yes", 2, 0, 1, None, 1.0])
def test_existential_must_be_a_bool(value):
    with pytest.raises(ParameterError, match=f"existential = {value!r} must be True or False"):
        NavigationEnv(existential=value)


def test_existential_accepts_true_and_numpy_bools():
    assert NavigationEnv(existential=True).task.registry.existential is True
    assert NavigationEnv(existential=np.bool_(False)).task.registry.existential is False


@pytest.mark.parametrize("cell", ["11", (1.9, 1.2), (1.0, 2.0), (True, 2), [1], (1, 2, 3), 5, None, b"\x01\x02"])
def test_reset_cell_must_be_a_pair_of_integers(nav, cell):
    with pytest.raises(ParameterError, match=r"reset option cell = .* must be a pair of integers \(row, col\)"):
        nav.reset(options={"cell": cell})


@pytest.mark.parametrize("cell", [(1, 2), [1, 2], (np.int64(1), np.int32(2)), np.array([1, 2])])
def test_reset_cell_as_a_pair_of_integers_in_any_form(nav, cell):
    obs, info = nav.reset(options={"cell": cell})
    assert info["cell"] == (1, 2) and nav.task.labels[obs] == (1, 2)


@pytest.mark.parametrize("cell", [(0, 0), (-1, 2), (1, 2000)])
def test_reset_cell_must_lie_on_a_free_cell_of_the_map(nav, cell):
    with pytest.raises(ParameterError, match="is not a room or corridor cell of map fv2006"):
        nav.reset(options={"cell": cell})


@pytest.mark.parametrize("options", [[], 5, "cell", ((("cell", (1, 2)),)), {"cell", "state"}])
def test_reset_options_must_be_a_dict(nav, terrain, options):
    for env in (nav, terrain):
        with pytest.raises(ParameterError, match="reset options = .* must be a dict"):
            env.reset(options=options)


@pytest.mark.parametrize("options", [{"start": 3}, {"cell": (1, 2), "state": 3}, {"Cell": (1, 2)}])
def test_unknown_or_too_many_reset_keys_are_refused(nav, options):
    with pytest.raises(ParameterError, match="reset options .* are not understood"):
        nav.reset(options=options)


def test_empty_or_no_options_draw_from_b0(nav):
    a, _ = nav.reset(seed=3, options={})
    b, _ = nav.reset(seed=3)
    assert a == b


@pytest.mark.parametrize("action", [True, False, np.bool_(True), 1.0, 1.5, "1", None, -1, 4, np.array([1])])
def test_actions_must_be_integer_moves(nav, terrain, action):
    for env in (nav, terrain):
        env.reset(seed=0)
        with pytest.raises(ParameterError, match=r"action = .* is not a move 0-3 \(N, E, S, W\)"):
            env.step(action)


@pytest.mark.parametrize("action", [1, np.int64(1), np.int8(1), np.array(1)])
def test_integer_actions_in_any_form(nav, action):
    nav.reset(seed=0, options={"cell": (2, 2)})
    obs, *_ = nav.step(action)
    assert nav.last_action == 1


@pytest.mark.parametrize("make", [lambda: NavigationEnv(goal="S1"), lambda: TerrainEnv()])
def test_step_before_reset_is_refused_as_gymnasium_does(make):
    env = make()
    with pytest.raises(ResetNeeded, match=r"cannot call step\(\) before reset\(\)") as info:
        env.step(0)
    assert isinstance(info.value, gym.error.ResetNeeded) and isinstance(info.value, AbsprobError)
    env.reset(seed=0)
    env.step(0)  # after a reset it steps


def test_step_before_reset_through_gym_make_is_gymnasiums_own_error():
    env = gym.make("absprob/Navigation-v0", goal="S1")
    with pytest.raises(gym.error.ResetNeeded):
        env.step(0)


def test_a_failed_first_reset_leaves_the_env_unreset():
    env = NavigationEnv(goal="S1")
    with pytest.raises(ParameterError):
        env.reset(options={"cell": (0, 0)})
    with pytest.raises(ResetNeeded):
        env.step(0)
