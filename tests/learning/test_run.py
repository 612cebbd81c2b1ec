"""run_learning: it learns, transfer helps where it must, bad input fails early and clearly."""

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.experiments.statistics import cumulative_average, mean_ci
from absprob.learning import LearningConfig, run_learning
from absprob.planning import evaluate_ground_policy, optimal_values
from absprob.policies import AbstractPolicy
from absprob.relational import DomainClass
from tests.learning.test_kernels import fv_task, random_policies


def test_no_transfer_greedy_policy_approaches_the_optimum():
    task = fv_task("T1")
    _, W_star = optimal_values(task)
    early = run_learning(task, None, LearningConfig(episodes=100), executions=4, seed=1)
    late = run_learning(task, None, LearningConfig(episodes=10000), executions=4, seed=1)
    W_early = [evaluate_ground_policy(task, p).W for p in early.greedy_move_probabilities()]
    W_late = [evaluate_ground_policy(task, p).W for p in late.greedy_move_probabilities()]
    assert max(W_late) <= W_star + 1e-9
    assert np.mean(W_late) > 0.9 * W_star
    assert np.mean(W_late) > np.mean(W_early) + 0.1 * W_star


def test_transfer_from_the_same_goal_beats_no_transfer_early():
    # the target's goal is the source's goal (S1 on fv2006): its AbsProb-PI policy must help
    from absprob.planning.absprob_pi import absprob_pi

    task = fv_task("S1")
    policy = absprob_pi(task).policy
    config = LearningConfig(episodes=100)
    c_transfer = cumulative_average(run_learning(task, [policy], config, executions=20, seed=2).gains)[:, -1]
    c_none = cumulative_average(run_learning(task, None, config, executions=20, seed=2).gains)[:, -1]
    _, lo, _ = mean_ci(c_transfer)
    _, _, hi = mean_ci(c_none)
    assert lo > hi


def test_choice_probabilities_start_uniform_and_favour_the_best_policy():
    task = fv_task("S1")
    from absprob.planning.absprob_pi import absprob_pi

    good = absprob_pi(task).policy
    bad = random_policies(1, seed=3)[0]
    r = run_learning(task, [bad, good], LearningConfig(episodes=600), executions=4, seed=5,
                     record=("W", "probabilities"))
    np.testing.assert_allclose(r.probabilities[:, 0], 1 / 3)
    np.testing.assert_array_equal(r.W_trace[:, -1], r.W)
    assert r.U.sum(axis=1).tolist() == [600] * 4
    late = r.chosen[:, -200:]
    assert (late == 1).mean() > (late == 0).mean()


def test_greedy_move_probabilities_split_ties_over_available_moves():
    task = fv_task()
    r = run_learning(task, None, LearningConfig(episodes=1), executions=1, seed=0)
    P = r.greedy_move_probabilities()[0]
    acting = ~task.terminal
    np.testing.assert_allclose(P[acting].sum(axis=1), 1.0)
    assert (P[~task.avail] == 0).all() and (P[task.terminal] == 0).all()
    untouched = (r.Q[0] == 0).all(axis=1) & acting
    s = int(np.flatnonzero(untouched)[0])
    np.testing.assert_allclose(P[s][task.avail[s]], 1 / task.avail[s].sum())


def test_policy_of_another_domain_class_is_refused():
    other = DomainClass("terrain", ("dirt",), ("N",), ("N",))
    policy = AbstractPolicy(other, {})
    with pytest.raises(ParameterError, match="policy 0 is of domain class 'terrain'.*'navigation'"):
        run_learning(fv_task(), [policy], LearningConfig(episodes=1))


@pytest.mark.parametrize(
    "kwargs, message",
    [({"executions": 0}, "executions = 0"), ({"seed": -1}, "seed = -1"), ({"threads": 0}, "threads = 0"),
     ({"threads": 10**6}, "threads = 1000000"), ({"record": ("Q",)}, "record = 'Q'"),
     ({"config": LearningConfig(gamma=0.9)}, "gamma = 0.9")],
)
def test_bad_arguments_name_the_argument_and_value(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        run_learning(fv_task(), None, **{"config": LearningConfig(episodes=1), **kwargs})


def test_policy_probabilities_must_sum_to_one():
    registry = fv_task().registry
    matrix = registry.action_mask() * 0.3
    policy = AbstractPolicy.from_matrix(registry, matrix)
    with pytest.raises(ParameterError, match="policy 0: probabilities over A_ab of .* sum to"):
        run_learning(fv_task(), [policy], LearningConfig(episodes=1))
