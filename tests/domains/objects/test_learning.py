"""PRQ-learning on the objects class: the compiled kernel against the plain-Python reference
(absprob.learning.reference) on the shipped 2-room DoorKey map, the same seed and so the same
random numbers (issue 33, item 5; tests/learning/test_kernels.py does this on fv2006)."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.objects import OBJECTS
from absprob.learning import LearningConfig, compile_policies, run_learning, task_arrays
from absprob.learning import reference as ref
from absprob.learning.rng import Xoshiro, seed_states
from absprob.tasks import Task, compile_task
from absprob.tasks.compiled import AbstractRegistry
from absprob.tasks.policies import AbstractPolicy

from tests.learning.test_kernels import assert_kernel_equals_reference

from .test_model import PATH, pose


@pytest.fixture(scope="module")
def doorkey():
    return compile_task(Task("doorkey-2room", "mission", domain_class="objects"), registry=AbstractRegistry(OBJECTS))


def policies(task) -> list[AbstractPolicy]:
    """The path policy of test_model (one abstract action per state on the 9-move path, uniform
    over A_ab(σ) elsewhere) and the uniform abstract policy, over the task's abstract states."""
    reg = task.registry
    rows = sorted({int(s) for s in task.sigma})
    uniform = reg.action_mask().astype(float)
    uniform /= np.maximum(uniform.sum(axis=1, keepdims=True), 1)
    path = uniform.copy()
    for p, _, alpha in PATH:
        row = np.zeros(len(OBJECTS.action_predicates))
        row[OBJECTS.alpha_index(alpha)] = 1.0
        path[task.sigma[pose(task, *p)]] = row
    return [AbstractPolicy.from_matrix(reg, path, rows=rows), AbstractPolicy.from_matrix(reg, uniform, rows=rows)]


@pytest.mark.parametrize("m, episodes", [(0, 1), (1, 1), (2, 1), (2, 5)])
def test_prq_learning_episodes_equal_the_reference(doorkey, m, episodes):
    """K episodes (one, or five), with no policy (Q-learning), the path policy, and both: the
    kernel's gains, steps, goal reached, chosen policy, W_k, probabilities and Q equal the
    reference's exactly, execution by execution."""
    config = LearningConfig(episodes=episodes, horizon=50, tau0=1.0, delta_tau=0.5)
    result = assert_kernel_equals_reference(doorkey, policies(doorkey)[:m], config, seed=7, executions=3)
    assert result.gains.shape == (3, episodes)


def test_one_guided_episode_follows_the_path(doorkey):
    """UCB1 tries the path policy first (no draw); ψ0 = 1 and v = 1: π-guidance follows it at
    every step, so the one episode takes the 9 moves of the shortest path and its gain is γ^8
    (the reward of the 9th move, Σ γ^h r_h from h = 0), in the kernel and in the reference alike."""
    pols = policies(doorkey)[:1]
    config = LearningConfig(episodes=1, horizon=50, psi0=1.0, v=1.0, selector="ucb")
    result = run_learning(doorkey, pols, config, executions=1, seed=3, threads=1)
    trace = ref.prq_learning(task_arrays(doorkey), compile_policies(pols, doorkey), config,
                             Xoshiro(seed_states(3, 1)[0]))
    assert result.chosen[0, 0] == trace.chosen[0] == 0
    assert result.steps[0, 0] == trace.episodes[0].steps == 9
    assert result.reached[0, 0] and trace.episodes[0].reached
    assert result.gains[0, 0] == trace.episodes[0].gain == pytest.approx(0.95 ** 8, abs=1e-12)
