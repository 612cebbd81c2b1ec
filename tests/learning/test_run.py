"""run_learning: it learns, transfer helps where it must, bad input fails early and clearly."""

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.experiments.stats.statistics import cumulative_average, mean_ci
from absprob.learning import LearningConfig, run_learning
from absprob.planning import evaluate_ground_policy, optimal_values
from absprob.tasks.policies import AbstractPolicy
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


def test_q_init_shows_in_every_entry_no_step_touched():
    task = fv_task()
    r = run_learning(task, None, LearningConfig(episodes=1, q_init=0.25), executions=2, seed=0)
    for i in range(2):
        moved = r.Q[i] != 0.25
        assert 0 < moved.sum() <= r.steps[i, 0]  # at most one entry changes per step
        assert not moved[task.terminal].any() and not moved[~task.avail].any()
    r = run_learning(task, None, LearningConfig(episodes=1, q_init=1), executions=1, seed=0)  # an int is a number
    assert r.Q.dtype == np.float64 and (r.Q[0][task.terminal] == 1.0).all()


def test_reuse_scores_of_a_first_episode_follow_their_definitions():
    # the first episode is the same whatever the score (all W_k start at 0); navigation rewards
    # 1 on arrival only, so Σ r = [reached], the mean is [reached]/steps, the gain γ^(steps-1)
    task, pols = fv_task(), random_policies(2)
    runs = {rule: run_learning(task, pols, LearningConfig(episodes=20, reuse_score=rule, tau0=5.0, delta_tau=1.0),
                               executions=6, seed=8, record=("W",))
            for rule in ("discounted", "average", "undiscounted")}
    base = runs["discounted"]
    steps, reached = base.steps[:, 0], base.reached[:, 0]
    assert reached.any() and (steps > 1).all()
    gain = np.where(reached, 0.95 ** (steps - 1.0), 0.0)
    expected = {"discounted": gain, "average": reached / steps, "undiscounted": reached * 1.0}
    for rule, r in runs.items():
        np.testing.assert_array_equal(r.gains[:, 0], base.gains[:, 0])
        np.testing.assert_allclose(r.gains[:, 0], gain, rtol=1e-12)  # gains stay discounted
        first_W = r.W_trace[np.arange(6), 0, r.chosen[:, 0]]
        np.testing.assert_allclose(first_W, expected[rule], rtol=1e-12)
        on_goal = r.reached & (r.steps > 1)
        np.testing.assert_allclose(r.gains[on_goal], 0.95 ** (r.steps[on_goal] - 1.0), rtol=1e-12)
    assert not np.array_equal(runs["undiscounted"].W_trace, base.W_trace)  # γ < 1: they differ
    assert not np.array_equal(runs["undiscounted"].chosen, base.chosen)  # and so do the choices


def test_first_tie_rule_changes_learning_and_the_final_greedy_policy():
    task = fv_task()
    config = LearningConfig(episodes=30)  # Q moves off 0 only once the goal has been reached
    first = run_learning(task, None, config.replace(ties="first"), executions=2, seed=0)
    random = run_learning(task, None, config, executions=2, seed=0)
    assert not np.array_equal(first.Q, random.Q) and not np.array_equal(first.steps, random.steps)
    P = first.greedy_move_probabilities()[0]
    acting = ~task.terminal
    np.testing.assert_array_equal(P[acting].sum(axis=1), 1.0)
    untouched = (first.Q[0] == 0).all(axis=1) & acting
    s = int(np.flatnonzero(untouched)[0])
    lowest = int(np.flatnonzero(task.avail[s])[0])
    assert P[s, lowest] == 1.0 and P[s].sum() == 1.0


@pytest.mark.parametrize("selector", ["softmax", "ucb", "thompson"])
def test_recording_the_choice_probabilities_leaves_the_learning_bit_for_bit(selector):
    # recording only writes the probabilities the kernel computes anyway: no draw more or less
    task = fv_task("T2")
    policies = random_policies(3, seed=4)
    config = LearningConfig(episodes=60, tau0=0.5, delta_tau=0.05, selector=selector)
    bare = run_learning(task, policies, config, executions=5, seed=9)
    recorded = run_learning(task, policies, config, executions=5, seed=9, record=("probabilities",))
    for name, array in bare.arrays().items():
        np.testing.assert_array_equal(recorded.arrays()[name], array, err_msg=name)
    np.testing.assert_array_equal(recorded.Q, bare.Q)
    assert bare.probabilities is None and recorded.probabilities.shape == (5, 60, 4)
    np.testing.assert_allclose(recorded.probabilities.sum(axis=2), 1.0, rtol=0, atol=1e-12)
