"""The Gymnasium face of navigation tasks: API conformance, dynamics against the map, info,
rendering; and the drawing helpers of absprob.domains.navigation.render it uses."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import absprob.envs
from absprob.domains.navigation import render
from absprob.domains.navigation import NAVIGATION, load_map
from absprob.envs import NavigationEnv
from absprob.errors import AbsprobError, MapError, ParameterError
from absprob.relational import atom

HOUSE = """\
; two rooms and a corridor
name house
###########
#....#....#
#....d....#
#....#....#
###d####d##
#:::::::::#
###########
source S1 1 1
target T1 3 8
"""


@pytest.fixture(scope="module")
def env_s1() -> NavigationEnv:
    return NavigationEnv(map="fv2006", goal="S1")


@pytest.fixture()
def house_path(tmp_path):
    path = tmp_path / "house.map"
    path.write_text(HOUSE)
    return path


def _strict_check(env) -> None:
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # any gymnasium checker warning fails the test
        check_env(env.unwrapped)


@pytest.mark.parametrize("env_id", sorted(absprob.envs.ENV_IDS))
def test_check_env_passes_on_every_registered_id(env_id):
    _strict_check(gym.make(env_id))


def test_check_env_passes_on_a_user_map(house_path):
    env = gym.make("absprob/Navigation-v0", map=str(house_path), goal="T1", render_mode="rgb_array")
    _strict_check(env)
    assert env.observation_space.n == 33


def test_module_prefixed_id_registers_on_make():
    env = gym.make("absprob.envs:absprob/NewDomain-v0")
    assert env.unwrapped.navmap.name == "newdomain" and env.observation_space.n == 663


def test_same_seed_gives_same_trajectory():
    actions = np.random.default_rng(3).integers(0, 4, size=150)

    def trajectory(seed):
        env = gym.make("absprob/FV2006-v0", goal="T4")
        obs, info = env.reset(seed=seed)
        out = [(obs, info["cell"])]
        for a in actions:
            obs, reward, terminated, truncated, info = env.step(int(a))
            out.append((obs, reward, terminated, truncated, info["cell"]))
            if terminated or truncated:
                obs, info = env.reset()
                out.append((obs, info["cell"]))
        return out

    assert trajectory(11) == trajectory(11)
    starts = {trajectory(seed)[0] for seed in range(5)}
    assert len(starts) > 1  # the seed does reach the start draw


def test_reset_draws_from_b0_uniform_over_non_goal_cells(env_s1):
    counts = np.zeros(env_s1.task.n_states)
    env_s1.reset(seed=0)
    for _ in range(5000):
        counts[env_s1.reset()[0]] += 1
    goal = env_s1.task.labels.index((1, 1))
    assert counts[goal] == 0
    assert np.count_nonzero(counts) == 285
    assert counts.max() < 5 * 5000 / 285  # no state drawn far more often than uniform


def test_move_into_a_wall_leaves_the_agent_in_place(env_s1):
    obs, info = env_s1.reset(seed=1, options={"cell": (1, 22)})  # the NE corner of room 3
    assert info["action_mask"].tolist() == [0, 0, 1, 1]
    for move in (0, 1) * 10:
        nxt, reward, terminated, truncated, info = env_s1.step(move)
        assert (nxt, reward, terminated, truncated, info["cell"]) == (obs, 0.0, False, False, (1, 22))


def test_available_move_succeeds_with_probability_095(env_s1):
    env_s1.reset(seed=5)
    start, target = (5, 5), (3, 5)  # N through door (4, 5)
    moved = 0
    for _ in range(4000):
        env_s1.reset(options={"cell": start})
        _, _, _, _, info = env_s1.step(0)
        assert info["cell"] in (start, target)
        moved += info["cell"] == target
    assert abs(moved / 4000 - 0.95) < 0.015  # 4.4 standard deviations


def test_reaching_the_goal_terminates_with_reward_1(env_s1):
    env_s1.reset(seed=2, options={"cell": (1, 2)})
    rewards = []
    for _ in range(50):
        obs, reward, terminated, truncated, info = env_s1.step(3)  # W onto the goal (1, 1)
        rewards.append(reward)
        if terminated:
            break
    assert terminated and not truncated
    assert rewards[-1] == 1.0 and sum(rewards) == 1.0
    assert info["cell"] == (1, 1) and obs == env_s1.task.labels.index((1, 1))


def test_truncation_at_max_steps():
    env = NavigationEnv(map="fv2006", goal="S1", max_steps=3)
    env.reset(seed=0, options={"cell": (19, 22)})
    flags = [env.step(1)[3] for _ in range(3)]  # E is a wall: never terminates
    assert flags == [False, False, True]
    env.reset()
    assert env.step(1)[3] is False  # reset restarts the count


def test_P_follows_the_map_doors_as_passages(env_s1):
    navmap, task = env_s1.navmap, env_s1.task
    goal = task.labels.index((1, 1))
    for s, cell in enumerate(task.labels):
        landing = dict(navmap.neighbours(cell))  # independent of task.T
        for a in range(4):
            row = env_s1.P[s][a]
            assert sum(p for p, *_ in row) == pytest.approx(1.0)
            if s == goal or a not in landing:
                assert row == [(1.0, s, 0.0, s == goal)]
                continue
            t = task.labels.index(landing[a])
            expected = sorted([(0.95, t, float(t == goal), t == goal), (0.05, s, 0.0, False)], key=lambda x: x[1])
            assert [(pytest.approx(p), n, r, d) for p, n, r, d in row] == expected


def test_P_matches_task_T(env_s1):
    task = env_s1.task
    T = task.T.toarray()
    for s in range(task.n_states):
        for a in range(4):
            if task.avail[s, a] and not task.terminal[s]:
                dense = np.zeros(task.n_states)
                for p, t, _, _ in env_s1.P[s][a]:
                    dense[t] += p
                np.testing.assert_allclose(dense, T[s * 4 + a])


def test_action_mask_matches_avail_and_the_map(env_s1):
    goal = env_s1.task.labels.index((1, 1))
    for s, cell in enumerate(env_s1.task.labels):
        if s == goal:
            continue
        _, info = env_s1.reset(options={"state": s})
        assert info["action_mask"].dtype == np.int8
        assert info["action_mask"].tolist() == env_s1.task.avail[s].astype(int).tolist()
        assert {m for m, _ in env_s1.navmap.neighbours(cell)} == set(np.flatnonzero(info["action_mask"]))


def test_info_at_a_known_cell(env_s1):
    _, info = env_s1.reset(options={"cell": (5, 5)})
    # worked out by hand: goal S1 at (1, 1), dist 8; door (4, 5) leads to (3, 5) at dist 6;
    # corridor cells (5, 6) and (6, 5) at dist 9; no door two cells away; not near the goal
    expected = ["closeGoal(m_3_5)", "farGoal(m_5_6)", "farGoal(m_6_5)", "inCorridor(m_5_5)",
                "seeAdjRoom(m_3_5)", "seeEmptySpace(m_5_6)", "seeEmptySpace(m_6_5)"]
    assert info["atoms"] == expected
    assert info["cell"] == (5, 5)
    assert info["action_mask"].tolist() == [1, 1, 1, 0]
    by_hand = NAVIGATION.abstract(frozenset(atom(a) for a in expected))
    assert NAVIGATION.parse_abstract(info["abstract_state"]).key == by_hand.key
    assert info["abstract_state"].count("seeEmptySpace(") == 2


def test_info_is_a_fresh_copy(env_s1):
    _, info = env_s1.reset(options={"cell": (5, 5)})
    info["atoms"].clear()
    info["action_mask"][:] = 9
    _, again = env_s1.reset(options={"cell": (5, 5)})
    assert len(again["atoms"]) == 7 and again["action_mask"].tolist() == [1, 1, 1, 0]


def test_ansi_render_marks_agent_and_goal():
    env = NavigationEnv(map="fv2006", goal="S1", render_mode="ansi")
    env.reset(seed=0, options={"cell": (5, 5)})
    text = env.render()
    lines = text.splitlines()
    assert isinstance(text, str) and len(lines) == 22
    assert lines[5][5] == "A" and lines[1][1] == "G"
    assert sum(line.count("A") for line in lines[:21]) == 1
    assert lines[1] == "#G....#.....#....#.....#"


def test_rgb_render_shape_and_colours():
    env = NavigationEnv(map="fv2006", goal="T1", render_mode="rgb_array", cell_pixels=10)
    env.reset(seed=0, options={"cell": (14, 3)})
    image = env.render()
    assert image.shape == (210, 240, 3) and image.dtype == np.uint8

    def centre(r, c):
        return tuple(image[r * 10 + 5, c * 10 + 5])

    assert centre(14, 3) == render.AGENT_COLOUR
    assert centre(1, 5) == render.GOAL_COLOURS["target"]
    assert centre(0, 0) == render.KIND_COLOURS["#"]
    assert centre(2, 2) == render.KIND_COLOURS["."]
    assert centre(5, 5) == render.KIND_COLOURS[":"]
    assert centre(4, 5) == render.KIND_COLOURS["d"]
    assert tuple(image[14 * 10, 3 * 10]) == render.KIND_COLOURS[":"]  # the disc leaves the corner


def test_render_without_mode_warns_and_returns_none(env_s1):
    with pytest.warns(UserWarning, match="render mode"):
        assert env_s1.render() is None


@pytest.mark.parametrize(
    "kwargs, error, message",
    [
        ({"max_steps": 0}, ParameterError, "max_steps = 0 must be a whole number of at least 1"),
        ({"render_mode": "window"}, ParameterError, "render_mode = 'window' is not supported"),
        ({"goal": "X9"}, ParameterError, "unknown goal 'X9' on map fv2006"),
        ({"map": "no/such.map"}, MapError, "no such map file or shipped map name: no/such.map"),
        ({"map": 3}, ParameterError, "map = 3 must be a shipped map name or a map file path"),
    ],
)
def test_bad_arguments_give_clear_errors(kwargs, error, message):
    with pytest.raises(error, match=message.replace("(", r"\(").replace(")", r"\)")):
        NavigationEnv(**kwargs)


def test_bad_actions_and_reset_options(env_s1):
    env_s1.reset(seed=0)
    with pytest.raises(ParameterError, match="action = 4 is not a move 0-3"):
        env_s1.step(4)
    with pytest.raises(ParameterError, match=r"reset option cell = \(0, 0\) is not a room or corridor cell"):
        env_s1.reset(options={"cell": (0, 0)})
    with pytest.raises(ParameterError, match="cannot start on the goal S1 at"):
        env_s1.reset(options={"cell": (1, 1)})
    with pytest.raises(ParameterError, match="reset options"):
        env_s1.reset(options={"start": 3})


def test_map_text_marks_cells():
    navmap = load_map("fv2006")
    text = render.map_text(navmap, {(1, 1): "x", (20, 23): "y"}).splitlines()
    assert text[1].startswith("#x") and text[20].endswith("#y")
    assert text[2:20] == list(navmap.grid[2:20])
    with pytest.raises(ParameterError, match="must be one character"):
        render.map_text(navmap, {(1, 1): "xy"})


def test_map_rgb_fills_and_marker_shapes():
    navmap = load_map("fv2006")
    image = render.map_rgb(navmap, fills={(1, 1): (1, 2, 3)},
                           markers={(2, 2): ((9, 9, 9), "N"), (2, 3): ((8, 8, 8), "E")}, cell_pixels=20)
    assert tuple(image[25, 25]) == (1, 2, 3)
    north = image[40:60, 40:60, 0] == 9
    assert north[3, 10] and not north[3, 3] and north[16, 3]  # tip up, wide base
    east = image[40:60, 60:80, 0] == 8
    assert east[10, 16] and not east[3, 16] and east[3, 3]  # tip right
    for bad, message in [({(1, 1): ((0, 0, 0), "star")}, "unknown marker shape 'star'"),
                         ({(1, 1): (0, 0, 300)}, "must be three integers 0-255"),
                         ({(30, 1): (0, 0, 0)}, "marker cell (30, 1) is outside map fv2006")]:
        with pytest.raises(ParameterError, match=message.replace("(", r"\(").replace(")", r"\)")):
            render.map_rgb(navmap, markers=bad)
    with pytest.raises(ParameterError, match="cell_pixels = 2"):
        render.map_rgb(navmap, cell_pixels=2)


def test_save_png_round_trip_and_unwritable_path(tmp_path):
    from matplotlib import image as mpimg

    picture = render.map_rgb(load_map("fv2006"), cell_pixels=4)
    render.save_png(picture, tmp_path / "m.png")
    back = mpimg.imread(tmp_path / "m.png")
    assert back.shape[:2] == (84, 96)
    np.testing.assert_array_equal((back[..., :3] * 255).round().astype(np.uint8), picture)
    with pytest.raises(AbsprobError, match=r"cannot write .*m\.png: No such file"):
        render.save_png(picture, tmp_path / "no" / "dir" / "m.png")


@pytest.mark.parametrize("options", [{"cell": "ab"}, {"cell": 5}, {"cell": (1, 2, 3)}, {"state": True}, {"state": 2.0}])
def test_reset_options_of_the_wrong_type_give_clear_errors(env_s1, options):
    (name, value), = options.items()
    with pytest.raises(ParameterError, match=f"reset option {name} = "):
        env_s1.reset(options=options)


def test_cell_pixels_is_checked_when_the_env_is_built() -> None:
    from absprob.envs.navigation import NavigationEnv
    from absprob.errors import ParameterError

    with pytest.raises(ParameterError, match="cell_pixels = 0 must be a whole number between 3 and 1000"):
        NavigationEnv(cell_pixels=0)


def test_trajectory_is_unchanged_by_the_shared_tabular_env():
    # numbers produced by NavigationEnv when it did not share TabularTaskEnv: same seed, same
    # actions, same observations
    env = gym.make("absprob/Navigation-v0", map="fv2006", goal="S1")
    obs, _ = env.reset(seed=123)
    seq = [obs]
    for a in np.random.default_rng(5).integers(0, 4, size=300):
        obs, _, terminated, truncated, _ = env.step(int(a))
        seq.append(obs)
        if terminated or truncated:
            obs, _ = env.reset()
            seq.append(-obs)
    assert seq[:12] == [195, 217, 216, 194, 193, 194, 216, 216, 217, 216, 194, 195] and sum(seq) == 42356


def test_gym_make_refuses_a_map_past_the_memory_bound_before_parsing_it(tmp_path, monkeypatch):
    """A 2000 x 2000 map is refused on its estimate, in one line, as `absprob learn` refuses it;
    the map is never parsed (load_map is not called)."""
    side = 2000
    rows = ["#" * side] + ["#" + "." * (side - 2) + "#"] * (side - 2) + ["#" * side]
    path = tmp_path / "huge.map"
    path.write_text("\n".join(rows) + "\ntarget T1 1 1\n", encoding="utf-8")
    import absprob.envs.navigation as navigation

    monkeypatch.setattr(navigation, "load_map", lambda *a: pytest.fail("the map was parsed"))
    with pytest.raises(ParameterError) as e:
        gym.make("absprob/Navigation-v0", map=str(path), goal="T1")
    assert "\n" not in str(e.value) and "of memory" in str(e.value) and "more than the bound of" in str(e.value)
    with pytest.raises(ParameterError, match="more than the bound of the 1.0 MiB of max_memory"):
        NavigationEnv("fv2006", max_memory="1M")
