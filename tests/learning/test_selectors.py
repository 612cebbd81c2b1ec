"""PRQ-learning's policy selectors (LearningConfig.selector): hand-computed choices, a two-policy
bandit whose right answer is known, and the kernels against the reference for every selector."""

import numpy as np
import pytest
from scipy import stats

from absprob.errors import ParameterError
from absprob.learning import LearningConfig, kernels
from absprob.learning import reference as ref
from absprob.learning.compiled_policies import CompiledPolicies, TaskArrays
from absprob.learning.packs import Buffers, Parameters
from absprob.learning.rng import Xoshiro, normal, seed_states
from absprob.tasks.compiled import Task, compile_task

from .test_kernels import assert_kernel_equals_reference, random_policies

GAMMA = 0.95


def chain(n: int = 4) -> TaskArrays:
    """States 0..n-1 in a row, goal n-1; move 0 'forward' (s -> s+1), move 1 'stay'; start in 0."""
    nxt = [s + 1 if move == 0 else s for s in range(n - 1) for move in (0, 1)]
    terminal = np.zeros(n, dtype=bool)
    terminal[-1] = True
    return TaskArrays(
        n_states=n, n_moves=2, R=terminal.astype(float), terminal=terminal, b0_cum=np.ones(n),
        moves_ptr=np.array([2 * min(s, n - 1) for s in range(n + 1)]), moves=np.array([0, 1] * (n - 1)),
        T_ptr=np.array([min(i, 2 * (n - 1)) for i in range(2 * n + 1)]), T_next=np.array(nxt),
        T_cum=np.ones(len(nxt)),
    )


def forward_and_stay(n: int = 4) -> CompiledPolicies:
    """Two policies, two abstract actions per non-goal state ('forward', 'stay'): policy 0 always
    goes forward (reaches the goal in n-1 steps), policy 1 always stays (never reaches it)."""
    entries = 2 * (n - 1)
    probabilities = np.zeros((2, entries))
    probabilities[0, 0::2] = 1.0
    probabilities[1, 1::2] = 1.0
    cumulative = np.ones((2, entries))
    cumulative[1, 0::2] = 0.0
    return CompiledPolicies(
        probabilities=probabilities, cumulative=cumulative,
        alpha_ptr=np.array([2 * min(s, n - 1) for s in range(n + 1)]),
        ground_ptr=np.arange(entries + 1), ground_move=np.array([0, 1] * (n - 1)),
    )


# The bandit: the forward policy scores γ² every episode, the staying one 0, and π_l moves at
# random (ε = 1, μ = 0: it never learns) within H = 3, so it reaches the goal 1 time in 8.
BANDIT = LearningConfig(episodes=600, horizon=3, epsilon=1.0, mu=0.0, psi0=1.0, v=1.0)


def kernel_run(env: TaskArrays, pols: CompiledPolicies, config: LearningConfig, state: np.ndarray):
    """kernels.prq_learning on hand-built arrays: (chosen, gains, W trace, probabilities, Q)."""
    out = Buffers.allocate(1, env, pols.m, config, record_W=True, record_P=True)
    kernels.prq_learning(env, pols, Parameters.of(config, record_W=True, record_P=True), state.copy(), out, 0)
    return out.chosen[0], out.gains[0], out.W_trace[0], out.P_trace[0], out.Q[0]


@pytest.mark.parametrize("selector, share", [("ucb", 0.95), ("thompson", 0.95), ("softmax", 0.7)])
def test_the_bandit_ends_on_the_policy_that_reaches_the_goal(selector, share):
    """Over the last 200 of 600 episodes, in each of 5 seeded executions, the forward policy is
    chosen at least ``share`` of the time (measured: UCB 0.985-0.99, Thompson 0.995-1; the
    paper's softmax, whose τ has only reached 3 by then, 0.79-0.835)."""
    env, pols = chain(), forward_and_stay()
    config = BANDIT.replace(selector=selector)
    for state in seed_states(7, 5):
        trace = ref.prq_learning(env, pols, config, Xoshiro(state))
        chosen = np.array(trace.chosen)
        assert np.mean(chosen[-200:] == 0) >= share
        assert trace.W[-1][0] == pytest.approx(GAMMA**2) and trace.W[-1][1] == 0.0
        chosen_k, gains, W_trace, P_trace, Q = kernel_run(env, pols, config, state)
        np.testing.assert_array_equal(chosen_k, trace.chosen)
        np.testing.assert_array_equal(gains, [e.gain for e in trace.episodes])
        np.testing.assert_array_equal(W_trace, trace.W)
        np.testing.assert_array_equal(P_trace, trace.probabilities)
        np.testing.assert_array_equal(Q, trace.Q)


def test_ucb_tries_each_option_once_in_order_then_takes_the_upper_bound():
    trace = ref.prq_learning(chain(), forward_and_stay(), BANDIT.replace(episodes=3, selector="ucb"),
                             Xoshiro(seed_states(0, 1)[0]))
    assert trace.chosen == [0, 1, 2]
    assert trace.probabilities == [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
    # bounds 0.5 + sqrt(2 ln 10 / 2) = 2.017 against 0.2 + sqrt(2 ln 10 / 8) = 0.959
    assert ref.ucb_choice([0.5, 0.2], [2, 8], 10) == 0
    # the less tried option wins: 0.6 + sqrt(2 ln 100 / 90) = 0.920 < 0.5 + sqrt(2 ln 100 / 10) = 1.460
    assert ref.ucb_choice([0.6, 0.5], [90, 10], 100) == 1
    assert ref.ucb_choice([0.3, 0.3], [5, 5], 10) == 0  # a tie: the lowest index
    assert ref.ucb_choice([0.9, 0.1], [0, 0], 0) == 0


class ScriptedNormals:
    """normal() returns the given values in turn."""

    def __init__(self, values):
        self.values = list(values)

    def normal(self) -> float:
        return self.values.pop(0)


def test_thompson_draws_from_the_stated_gaussian_posterior():
    # prior N(0.5, 0.5²), noise sd 0.5: U = 0 gives N(0.5, 0.25); U = 3 scores of mean 0.8 give
    # precision 4 + 12 = 16, mean (0.5·4 + 3·0.8·4) / 16 = 0.725, sd 1/4
    assert ref.thompson_choice([0.0, 0.8], [0, 3], ScriptedNormals([0.0, 0.0])) == 1  # 0.5 < 0.725
    assert ref.thompson_choice([0.0, 0.8], [0, 3], ScriptedNormals([1.0, 1.0])) == 0  # 1.0 > 0.975
    assert ref.thompson_choice([0.0, 0.8], [0, 3], ScriptedNormals([0.9, 1.0])) == 1  # 0.95 < 0.975
    assert ref.thompson_choice([0.4], [7], ScriptedNormals([])) == 0  # one option: no draw


def test_thompson_draws_two_doubles_per_option_and_ucb_none():
    state = seed_states(3, 1)[0]
    rng, count = Xoshiro(state), Xoshiro(state)
    ref.thompson_choice([0.1, 0.2, 0.3], [1, 2, 3], rng)
    for _ in range(6):
        count.random()
    assert rng.s == count.s
    # with one option (no transfer) neither selector draws: the run is the softmax's draw for draw
    env = chain()
    none = CompiledPolicies(probabilities=np.zeros((0, 6)), cumulative=np.zeros((0, 6)),
                            alpha_ptr=forward_and_stay().alpha_ptr, ground_ptr=np.arange(7),
                            ground_move=np.array([0, 1] * 3))
    config = LearningConfig(episodes=20, horizon=5, epsilon=0.5, mu=0.5)
    base = ref.prq_learning(env, none, config, Xoshiro(state))
    for selector in ("ucb", "thompson"):
        other = ref.prq_learning(env, none, config.replace(selector=selector), Xoshiro(state))
        np.testing.assert_array_equal(other.Q, base.Q)
        assert [e.gain for e in other.episodes] == [e.gain for e in base.episodes]


def test_normal_draws_equal_in_kernel_and_reference_and_are_standard():
    state = seed_states(9, 1)[0]
    py, nb = Xoshiro(state), state.copy()
    draws = [py.normal() for _ in range(2000)]
    assert draws == [normal(nb) for _ in range(2000)]
    assert stats.kstest(draws, "norm").pvalue > 0.001


@pytest.mark.parametrize("W, U, t", [([0.2, 0.7, 0.1], [3, 9, 1], 13), ([0.0, 0.0], [0, 4], 4),
                                     ([0.35, 0.35, 0.6], [10, 10, 40], 60)])
@pytest.mark.parametrize("c, sd", [(1.0, 0.5), (0.1, 0.05), (3.0, 2.0)])
def test_kernel_choices_equal_the_reference(W, U, t, c, sd):
    assert kernels.ucb_choice(np.array(W), np.array(U), t, c) == ref.ucb_choice(W, U, t, c)
    for state in seed_states(2, 20):
        nb = state.copy()
        assert (kernels.thompson_choice(np.array(W), np.array(U), nb, sd)
                == ref.thompson_choice(W, U, Xoshiro(state), sd))
        py = Xoshiro(state)
        ref.thompson_choice(W, U, py, sd)
        assert [int(w) for w in nb] == py.s


def test_ucb_c_scales_the_bonus():
    # c = 0 after each option once: the greedy choice on W
    assert ref.ucb_choice([0.6, 0.5], [90, 10], 100, 0.0) == 0
    # c = 0.2: 0.6 + 0.2·sqrt(2 ln 100 / 90) = 0.664 against 0.5 + 0.2·sqrt(2 ln 100 / 10) = 0.692
    assert ref.ucb_choice([0.6, 0.5], [90, 10], 100, 0.2) == 1
    # c = 0.1: 0.632 against 0.596
    assert ref.ucb_choice([0.6, 0.5], [90, 10], 100, 0.1) == 0


def test_thompson_sd_sets_both_the_prior_and_the_noise():
    # σ = 0.1, U = 3 scores of mean 0.8: precision (1 + 3)/0.01 = 400, mean (0.5 + 2.4)/4 = 0.725,
    # sd 1/20; with U = 0: N(0.5, 0.1²)
    assert ref.thompson_choice([0.0, 0.8], [0, 3], ScriptedNormals([2.0, 0.0]), 0.1) == 1  # 0.7 < 0.725
    assert ref.thompson_choice([0.0, 0.8], [0, 3], ScriptedNormals([2.0, -0.6]), 0.1) == 0  # 0.7 > 0.695
    # the default σ is the paper-less constant 0.5 of the model before the parameter existed
    assert ref.thompson_choice([0.0, 0.8], [0, 3], ScriptedNormals([0.9, 1.0])) == 1


def test_selector_constants_are_checked_and_left_out_of_the_record_at_their_defaults():
    assert {"ucb_c", "thompson_sd"}.isdisjoint(LearningConfig(selector="ucb").to_dict())
    d = LearningConfig(selector="ucb", ucb_c=0.3, thompson_sd=0.2).to_dict()
    assert d["ucb_c"] == 0.3 and d["thompson_sd"] == 0.2
    with pytest.raises(ParameterError, match="ucb_c = -1"):
        LearningConfig(ucb_c=-1.0)
    with pytest.raises(ParameterError, match=r"thompson_sd = 0(\.0)? must be > 0"):
        LearningConfig(thompson_sd=0.0)


@pytest.mark.parametrize("selector", ["ucb", "thompson"])
@pytest.mark.parametrize("m, changes", [(0, {}), (1, {}), (3, {"ties": "first", "reuse_score": "average"}),
                                        (2, {"q_init": 0.5, "epsilon": 0.3, "reuse_score": "undiscounted"}),
                                        (3, {"ucb_c": 0.05, "thompson_sd": 0.03})])
def test_kernel_trajectories_equal_the_reference_for_every_selector(selector, m, changes):
    config = LearningConfig(episodes=40, selector=selector, **changes)
    result = assert_kernel_equals_reference(compile_task(Task("fv2006", "T1")), random_policies(m), config)
    if m:
        assert set(result.chosen.ravel()) == set(range(m + 1))


def test_a_bad_selector_is_refused_naming_the_choices():
    with pytest.raises(ParameterError) as e:
        LearningConfig(selector="greedy")
    assert str(e.value) == "selector = 'greedy' is not one of 'softmax', 'ucb', 'thompson'"
    assert "\n" not in str(e.value)
    with pytest.raises(ParameterError, match="selector = 3 is not one of"):
        LearningConfig(selector=3)  # type: ignore[arg-type]


def test_the_selector_is_left_out_of_the_record_at_its_default():
    assert "selector" not in LearningConfig().to_dict()
    assert set(LearningConfig().to_dict()) == {"episodes", "horizon", "mu", "gamma", "epsilon", "psi0", "v",
                                               "tau0", "delta_tau", "ties", "reuse_score", "q_init"}
    d = LearningConfig(selector="thompson").to_dict()
    assert d["selector"] == "thompson" and LearningConfig(**d) == LearningConfig(selector="thompson")
