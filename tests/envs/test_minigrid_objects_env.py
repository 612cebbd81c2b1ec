"""MiniGrid as the objects class's task (MiniGridObjectsEnv): MiniGrid's steps with the model
stepped beside them, MiniGrid's reward and ends, masks, the counts observation and acting by a
policy."""

from __future__ import annotations

from collections import deque

import numpy as np
import pytest

pytest.importorskip("minigrid")

import gymnasium as gym  # noqa: E402
from gymnasium.utils.env_checker import check_env  # noqa: E402
from gymnasium.wrappers import RecordEpisodeStatistics, TimeLimit  # noqa: E402

import absprob  # noqa: E402,F401  (registers the ids; the MiniGrid ones as minigrid is installed)
from absprob.domains.objects.minigrid import from_minigrid  # noqa: E402
from absprob.domains.objects.problem import to_text  # noqa: E402
from absprob.envs.minigrid_objects import MiniGridObjectsEnv, ModelDisagrees  # noqa: E402
from absprob.errors import ParameterError  # noqa: E402
from absprob.planning.evaluation import entry_probabilities, move_probabilities  # noqa: E402
from absprob.tasks.policies import AbstractPolicy  # noqa: E402
from absprob.domains.objects import OBJECTS  # noqa: E402


def _distance(task) -> int:
    """Moves from b0 to the goal, by breadth-first search over the model's rows."""
    M, T = task.n_moves, task.T
    start, goal = int(np.flatnonzero(task.b0)[0]), task.goals[0]
    seen, queue = {start: 0}, deque([start])
    while queue:
        s = queue.popleft()
        for a in range(M):
            for t in T.indices[T.indptr[s * M + a]:T.indptr[s * M + a + 1]]:
                if int(t) not in seen:
                    seen[int(t)] = seen[s] + 1
                    queue.append(int(t))
    return seen[goal]


def _shortest_actions(task, goal: int | None = None) -> list[int]:
    """A shortest action sequence from b0 to ``goal`` (default the goal; breadth-first search, parents kept)."""
    M, T = task.n_moves, task.T
    start = int(np.flatnonzero(task.b0)[0])
    goal = task.goals[0] if goal is None else goal
    parent: dict[int, tuple[int, int]] = {start: (-1, -1)}
    queue = deque([start])
    while queue and goal not in parent:
        s = queue.popleft()
        for a in range(M):
            for t in T.indices[T.indptr[s * M + a]:T.indptr[s * M + a + 1]]:
                if int(t) not in parent:
                    parent[int(t)] = (s, a)
                    queue.append(int(t))
    actions, s = [], goal
    while parent[s][0] >= 0:
        s, a = parent[s]
        actions.append(a)
    return actions[::-1]


@pytest.mark.parametrize("env_id", ["MiniGrid-DoorKey-5x5-v0", "MiniGrid-Unlock-v0", "MiniGrid-KeyCorridorS3R1-v0",
                                    "MiniGrid-LavaGapS5-v0"])
def test_a_shortest_path_ends_with_minigrids_reward(env_id):
    """The model's shortest path, played in MiniGrid: every step agrees (the env checks it), the
    last one ends MiniGrid's episode with its reward 1 - 0.9 * steps / max_steps."""
    env = MiniGridObjectsEnv(env_id, layout_seed=2)
    s, info = env.reset()
    actions = _shortest_actions(env.task)
    assert len(actions) == _distance(env.task) > 3
    for t, a in enumerate(actions):
        assert env.action_masks()[a]
        s, reward, terminated, truncated, info = env.step(a)
        assert terminated == (t == len(actions) - 1) and not truncated
    assert s == env.task.goals[0] and info["step_count"] == len(actions) and not info["lava"]
    assert reward == pytest.approx(1 - 0.9 * len(actions) / env.minigrid.max_steps)
    assert env.step(0)[1:4] == (0.0, True, False)  # after the end nothing is paid
    assert env.action_masks().all()


def test_lava_ends_the_episode_unpaid():
    env = MiniGridObjectsEnv("MiniGrid-LavaGapS5-v0", layout_seed=0)
    env.reset()
    actions = _shortest_actions(env.task, env.task.labels.index("lava"))
    for a in actions:
        _, reward, terminated, _, info = env.step(a)
    assert (reward, terminated, info["lava"]) == (0.0, True, True)


def test_a_masked_action_costs_a_step_and_changes_nothing():
    env = MiniGridObjectsEnv("MiniGrid-DoorKey-5x5-v0", layout_seed=0)
    s, info = env.reset()
    mask = env.action_masks()
    assert mask[0] and mask[1] and not mask.all() and (info["action_mask"] == mask).all()
    a = int(np.flatnonzero(~mask)[0])
    s2, reward, terminated, truncated, info = env.step(a)
    assert (s2, reward, terminated, info["step_count"]) == (s, 0.0, False, 1)


def test_a_difference_between_minigrid_and_the_model_is_an_error():
    env = MiniGridObjectsEnv("MiniGrid-DoorKey-5x5-v0", layout_seed=0)
    env.reset()
    env.minigrid.agent_dir = (env.minigrid.agent_dir + 2) % 4  # MiniGrid turned behind the model's back
    with pytest.raises(ModelDisagrees, match="facing"):
        env.step(0)


def test_the_step_limit_is_minigrids():
    env = MiniGridObjectsEnv("MiniGrid-DoorKey-5x5-v0", max_steps=3)
    env.reset(seed=1)
    ends = [env.step(0)[2:4] for _ in range(3)]
    assert ends == [(False, False), (False, False), (False, True)]


def test_layout_seeds_are_the_teams():
    env = MiniGridObjectsEnv("MiniGrid-DoorKey-6x6-v0")
    _, info = env.reset(seed=7)
    assert info["layout_seed"] == 7
    assert to_text(env.problem).split("\n")[2:] == to_text(from_minigrid("MiniGrid-DoorKey-6x6-v0", 7)).split("\n")[2:]
    drawn = [env.reset(seed=123)[1]["layout_seed"] for _ in range(2)]
    assert drawn[0] == drawn[1] and 0 <= drawn[0] <= 99  # a held-out seed seeds the draw, not the layout
    with pytest.raises(ParameterError, match="layout_seed = 100"):
        MiniGridObjectsEnv("MiniGrid-DoorKey-6x6-v0", layout_seed=100)
    with pytest.raises(ParameterError, match="needs a fixed layout_seed"):
        MiniGridObjectsEnv("MiniGrid-DoorKey-6x6-v0", observation="state")


def test_an_unmapped_mission_is_refused():
    with pytest.raises(ParameterError, match=r"Fetch.*its mission"):
        MiniGridObjectsEnv("MiniGrid-Fetch-5x5-N2-v0")


def test_counts_are_the_abstract_state_on_every_layout():
    """Two states show the same counts exactly when they have the same abstract state, over
    three layouts of one env (one registry)."""
    env = MiniGridObjectsEnv("MiniGrid-DoorKey-6x6-v0")
    by_vector: dict[bytes, int] = {}
    for seed in (0, 1, 2):
        env.reset(seed=seed)
        table, sigma = env.compiled.counts, env.task.sigma
        assert table.shape == (env.task.n_states, len(env.observation_names))
        for s in range(env.task.n_states):
            assert by_vector.setdefault(table[s].tobytes(), int(sigma[s])) == int(sigma[s])
    assert len(by_vector) == len(set(by_vector.values())) > 30


def test_move_probabilities_are_the_grounding_the_planner_evaluates():
    env = MiniGridObjectsEnv("MiniGrid-DoorKey-5x5-v0", layout_seed=0)
    rng = np.random.default_rng(0)
    registry, task = env.registry, env.task
    matrix = rng.random((len(registry), len(OBJECTS.abstract_actions))) * registry.action_mask()
    matrix /= np.maximum(matrix.sum(axis=1, keepdims=True), 1e-300)
    policy = AbstractPolicy.from_matrix(registry, matrix)
    expected = move_probabilities(task, entry_probabilities(task, policy))
    env.reset()
    for _ in range(40):
        p = env.move_probabilities(policy)
        assert p == pytest.approx(expected[env.s], abs=1e-12)
        _, _, terminated, truncated, _ = env.step(int(rng.choice(6, p=p)))
        if terminated or truncated:
            break


def test_check_env_and_masks_through_gym_make_and_wrappers():
    check_env(MiniGridObjectsEnv("MiniGrid-DoorKey-5x5-v0"), skip_render_check=True)
    check_env(MiniGridObjectsEnv("MiniGrid-Unlock-v0", layout_seed=3), skip_render_check=True)
    env = RecordEpisodeStatistics(TimeLimit(gym.make("absprob/MiniGridObjects-v0", env="MiniGrid-DoorKey-5x5-v0"), 50))
    assert isinstance(env.unwrapped, MiniGridObjectsEnv)
    env.reset(seed=4)
    masks = env.get_wrapper_attr("action_masks")  # how sb3's vector envs reach MaskablePPO's method
    assert masks().dtype == bool and masks().shape == (6,) and (masks() == env.unwrapped.action_masks()).all()
