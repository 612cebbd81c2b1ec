"""Planning and learning on the objects class through the same compiled tasks: a policy
planned on DoorKey-5x5 and -6x6 layouts, on a DoorKey-8x8 layout it never saw."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.objects import OBJECTS, to_text
from absprob.learning import LearningConfig, run_learning
from absprob.planning import AbsProbPIConfig, absprob_pi_multiple, evaluate
from absprob.relational import AbstractState
from absprob.planning.evaluation import entry_probabilities, move_probabilities, optimal_values, policy_transition
from absprob.tasks import Task, compile_task
from absprob.tasks.compiled import AbstractRegistry

pytest.importorskip("minigrid")
from absprob.domains.objects.minigrid import from_minigrid  # noqa: E402

HORIZON = 640  # MiniGrid's max_steps on DoorKey-8x8 (10 * 8 * 8)


def success_rate(task, matrix, horizon):
    """P(the goal within ``horizon`` moves from b0), exactly: b0 pushed through T_π."""
    T = policy_transition(task, move_probabilities(task, entry_probabilities(task, matrix))).T.tocsr()
    b, goal, reached = task.b0.copy(), task.goals[0], 0.0
    for _ in range(horizon):
        b = T @ b
        reached += b[goal]
        b[goal] = 0.0
    return reached


@pytest.fixture(scope="module")
def planned(tmp_path_factory):
    folder = tmp_path_factory.mktemp("doorkey")
    registry = AbstractRegistry(OBJECTS)

    def task(env_id, seed):
        path = folder / f"{env_id}-{seed}.map"
        path.write_text(to_text(from_minigrid(env_id, seed)))
        return compile_task(Task(str(path), "mission", domain_class="objects"), registry=registry)

    sources = [task("MiniGrid-DoorKey-5x5-v0", 0), task("MiniGrid-DoorKey-5x5-v0", 1),
               task("MiniGrid-DoorKey-6x6-v0", 0), task("MiniGrid-DoorKey-6x6-v0", 1)]
    result = absprob_pi_multiple(sources, AbsProbPIConfig(max_iterations=30))
    return result.policy, task("MiniGrid-DoorKey-8x8-v0", 2)


def test_generalized_policy_beats_uniform_on_doorkey8(planned):
    policy, target = planned
    registry = target.registry
    uniform = registry.action_mask().astype(float)
    uniform /= np.maximum(uniform.sum(axis=1, keepdims=True), 1)
    P = policy.to_matrix(registry)
    covered = np.isin(target.sigma, [registry.id_of(AbstractState(k)) for k in policy.table]).mean()
    assert covered > 0.99  # the sources' abstract states cover DoorKey-8x8's ground states
    W, W_uniform = evaluate(target, P).W, evaluate(target, uniform).W
    W_star = optimal_values(target)[1]
    assert W > 100 * W_uniform and W > 0.4 * W_star  # measured: 0.183 of W* = 0.359; uniform 0.000194
    assert success_rate(target, P, HORIZON) > 0.99 > 0.6 > success_rate(target, uniform, HORIZON)


def test_prq_learning_reuses_it(planned):
    policy, target = planned
    config = LearningConfig(episodes=30)
    reused = run_learning(target, [policy], config, executions=2, seed=1)
    scratch = run_learning(target, None, config, executions=2, seed=1)
    assert reused.gains.mean() > scratch.gains.mean()
