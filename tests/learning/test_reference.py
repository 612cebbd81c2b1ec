"""Single steps of the reference (and the kernels' softmax and reuse score) against hand-computed
values; tests/learning/test_kernels.py checks whole kernel runs against the reference."""

import math

import numpy as np
import pytest

from absprob.learning import LearningConfig, kernels
from absprob.learning import reference as ref
from absprob.learning.compiled_policies import CompiledPolicies, TaskArrays
from absprob.learning.rng import Xoshiro, seed_states

GAMMA, MU = 0.95, 0.05


def chain(n: int = 4) -> TaskArrays:
    """States 0..n-1 in a row, goal n-1. Move 0 'forward' (s -> s+1), move 1 'stay' (s -> s),
    both deterministic; start in state 0."""
    S, M = n, 2
    ptr, nxt = [0], []
    for s in range(S):
        for m in range(M):
            if s < S - 1:
                nxt.append(s + 1 if m == 0 else s)
            ptr.append(len(nxt))
    moves_ptr = np.array([2 * s if s < S - 1 else 2 * (S - 1) for s in range(S + 1)])
    terminal = np.zeros(S, dtype=bool)
    terminal[-1] = True
    return TaskArrays(
        n_states=S, n_moves=M, R=terminal.astype(float), terminal=terminal,
        b0_cum=np.ones(S), moves_ptr=moves_ptr, moves=np.array([0, 1] * (S - 1)),
        T_ptr=np.array(ptr), T_next=np.array(nxt), T_cum=np.ones(len(nxt)),
    )


def always_forward(n: int = 4) -> CompiledPolicies:
    """One policy with one abstract action per non-goal state covering the move 'forward'."""
    alpha_ptr = np.array([min(s, n - 1) for s in range(n + 1)])
    return CompiledPolicies(
        probabilities=np.ones((1, n - 1)), cumulative=np.ones((1, n - 1)), alpha_ptr=alpha_ptr,
        ground_ptr=np.arange(n), ground_move=np.zeros(n - 1, dtype=int),
    )


class ConstantRng(Xoshiro):
    """Every double drawn is the same number: scripts the ψ and ε coins."""

    def __init__(self, u: float):
        self.u = u

    def random(self) -> float:
        return self.u


def test_q_update_bootstraps_on_the_best_available_move():
    env = chain()
    Q = np.zeros((4, 2))
    Q[1] = [0.5, 0.2]
    Q[0, 0] = 0.1
    r = ref.q_update(env, Q, 0, 0, 1, MU, GAMMA)
    assert r == 0.0
    assert Q[0, 0] == pytest.approx(0.1 + 0.05 * (0.95 * 0.5 - 0.1))  # 0.11875


def test_q_update_does_not_bootstrap_at_the_goal():
    env = chain()
    Q = np.zeros((4, 2))
    Q[3] = [7.0, 7.0]  # values at the goal must be ignored
    Q[2, 0] = 0.2
    r = ref.q_update(env, Q, 2, 0, 3, MU, GAMMA)
    assert r == 1.0
    assert Q[2, 0] == pytest.approx(0.2 + 0.05 * (1.0 - 0.2))  # 0.24


def test_psi_decays_within_a_guided_episode():
    # ψ0 = 1, v = 0.5: ψ = 1, 0.5, 0.25, 0.125 at steps 0..3. Q prefers 'stay', the policy goes
    # forward. With every coin at 0.3 the policy is followed at steps 0 and 1 only, so the agent
    # reaches state 2 and stays; with coins at 0.2 it is also followed at step 2: goal at step 3.
    env, pol = chain(), always_forward()
    config = LearningConfig(horizon=5, psi0=1.0, v=0.5, epsilon=0.0)
    Q = np.zeros((4, 2))
    Q[:3, 1] = 1.0
    ep = ref.pi_guidance(env, pol, 0, Q, config, ConstantRng(0.3))
    assert (ep.gain, ep.steps, ep.reached) == (0.0, 5, False)
    assert Q[0, 0] == pytest.approx(MU * GAMMA * 1.0)  # bootstrapped on Q(1, stay) = 1
    Q = np.zeros((4, 2))
    Q[:3, 1] = 1.0
    ep = ref.pi_guidance(env, pol, 0, Q, config, ConstantRng(0.2))
    assert ep.steps == 3 and ep.reached
    assert ep.gain == pytest.approx(GAMMA**2)  # goal reached on step 3: γ^2
    assert Q[2, 0] == pytest.approx(MU * 1.0)


def test_q_learning_episode_gain_and_horizon():
    env = chain()
    config = LearningConfig(horizon=2, epsilon=0.0)
    Q = np.zeros((4, 2))
    Q[:3, 0] = 1.0  # greedy goes forward: goal after 3 steps, but H = 2 stops it first
    ep = ref.q_learning_episode(env, Q, config, ConstantRng(0.9))
    assert (ep.gain, ep.steps, ep.reached) == (0.0, 2, False)
    ep = ref.q_learning_episode(env, Q, config.replace(horizon=3), ConstantRng(0.9))
    assert (ep.steps, ep.reached) == (3, True) and ep.gain == pytest.approx(GAMMA**2)


def test_greedy_breaks_ties_uniformly():
    env = chain()
    Q = np.zeros((4, 2))
    assert ref.greedy(env, Q, 0, ConstantRng(0.2)) == 0
    assert ref.greedy(env, Q, 0, ConstantRng(0.7)) == 1
    Q[0, 1] = 1e-12
    assert ref.greedy(env, Q, 0, ConstantRng(0.2)) == 1


def kernel_softmax(tau, W):
    p, c = np.empty(len(W)), np.empty(len(W))
    kernels.softmax_cumulative(tau, np.asarray(W, dtype=float), p, c)
    return list(p), list(c)


@pytest.mark.parametrize("softmax", [ref.softmax_cumulative, kernel_softmax])
def test_softmax_with_large_tau_w_is_finite_and_correct(softmax):
    # τW = 1000, 999, 500: exp(1000) overflows, the stable form gives p ∝ 1, e^-1, e^-500
    p, c = softmax(1000.0, [1.0, 0.999, 0.5])
    z = 1 + math.exp(-1) + math.exp(-500)
    assert np.all(np.isfinite(p))
    assert p == pytest.approx([1 / z, math.exp(-1) / z, math.exp(-500) / z], rel=1e-12)
    assert c[-1] == 1.0
    assert softmax(0.0, [0.3, 0.9, 0.1])[0] == pytest.approx([1 / 3] * 3)


@pytest.mark.parametrize("softmax", [ref.softmax_cumulative, kernel_softmax])
def test_softmax_never_draws_an_underflowed_policy(softmax):
    p, c = softmax(1e5, [0.0, 1.0, 0.0])  # e^-100000 = 0 exactly
    assert p == [0.0, 1.0, 0.0]
    assert c == [0.0, 1.0, 1.0]
    rng = Xoshiro(seed_states(0, 1)[0])
    assert {rng.categorical(c, 0, 3) for _ in range(500)} == {1}


def test_w_is_the_running_mean_of_each_policys_gains():
    from tests.learning.test_kernels import fv_task, random_policies

    task, pols = fv_task(), random_policies(2)
    from absprob.learning import compile_policies, task_arrays

    config = LearningConfig(episodes=40, tau0=2.0, delta_tau=0.5)
    trace = ref.prq_learning(task_arrays(task), compile_policies(pols, task), config, Xoshiro(seed_states(4, 1)[0]))
    gains = np.array([e.gain for e in trace.episodes])
    chosen = np.array(trace.chosen)
    assert len(set(trace.chosen)) == 3
    for j in range(config.episodes):
        for k in range(3):
            mine = gains[: j + 1][chosen[: j + 1] == k]
            assert trace.W[j][k] == pytest.approx(mine.mean() if len(mine) else 0.0, abs=1e-15)
        W_before = np.array(trace.W[j - 1]) if j else np.zeros(3)
        tau = config.tau0 + j * config.delta_tau
        expected = np.exp(tau * W_before) / np.exp(tau * W_before).sum()
        np.testing.assert_allclose(trace.probabilities[j], expected, rtol=1e-12)


# -- the switches of LearningConfig: ties, reuse_score, q_init --------------------------------------


def three_moves() -> TaskArrays:
    """State 0 has moves 0, 1, 2 (each to the goal, state 1); the goal has none."""
    terminal = np.array([False, True])
    return TaskArrays(
        n_states=2, n_moves=3, R=terminal.astype(float), terminal=terminal, b0_cum=np.array([1.0, 1.0]),
        moves_ptr=np.array([0, 3, 3]), moves=np.array([0, 1, 2]),
        T_ptr=np.array([0, 1, 2, 3, 3, 3, 3]), T_next=np.array([1, 1, 1]), T_cum=np.ones(3),
    )


@pytest.mark.parametrize("Q0, first", [([0.2, 0.5, 0.5], 1), ([0.5, 0.5, 0.5], 0), ([0.1, 0.3, 0.7], 2),
                                       ([-1.0, -1.0, -3.0], 0)])
def test_first_tie_rule_picks_the_lowest_tied_move_without_a_draw(Q0, first):
    env = three_moves()
    Q = np.zeros((2, 3))
    Q[0] = Q0
    rng = Xoshiro(seed_states(0, 1)[0])
    before = list(rng.s)
    assert ref.greedy(env, Q, 0, rng, ties="first") == first
    assert rng.s == before  # the tie costs no draw


def test_random_tie_rule_draws_among_the_tied_moves_only():
    env = three_moves()
    Q = np.zeros((2, 3))
    Q[0] = [0.2, 0.5, 0.5]
    picks = {ref.greedy(env, Q, 0, ConstantRng(u)) for u in (0.1, 0.4, 0.6, 0.9)}
    assert picks == {1, 2}


def test_first_tie_rule_reaches_epsilon_greedy_and_leaves_the_q_max_alone():
    # ε coin 0.7 > ε: the exploit branch; 'stay' and 'forward' tie at 0, 'first' takes forward (0)
    env = chain()
    config = LearningConfig(horizon=3, epsilon=0.5, ties="first")
    ep = ref.q_learning_episode(env, np.zeros((4, 2)), config, ConstantRng(0.7))
    assert (ep.steps, ep.reached) == (3, True)
    ep = ref.q_learning_episode(env, np.zeros((4, 2)), config.replace(ties="random"), ConstantRng(0.7))
    assert (ep.steps, ep.reached) == (3, False)  # the tie draw 0.7 picks 'stay' every time
    Q = np.zeros((4, 2))
    Q[1] = [0.4, 0.4]
    ref.q_update(env, Q, 0, 0, 1, MU, GAMMA)
    assert Q[0, 0] == MU * GAMMA * 0.4  # the max of a tie is the tied value, whatever the rule


def test_q_init_starts_every_entry_and_the_goal_is_never_read():
    env = chain()
    config = LearningConfig(episodes=1, horizon=10, epsilon=0.0, q_init=0.5)
    trace = ref.prq_learning(env, always_forward(), config, ConstantRng(0.2))  # π_0 chosen, followed to the goal
    assert trace.chosen == [0] and trace.episodes[0].steps == 3
    # forward from 0, 1, 2: Q(s, forward) += μ(γ·max Q(s+1) − Q); the goal step has no bootstrap
    expected = 0.5 + MU * (GAMMA * 0.5 - 0.5)
    assert trace.Q[0, 0] == expected and trace.Q[1, 0] == expected
    assert trace.Q[2, 0] == 0.5 + MU * (1.0 - 0.5)
    assert (trace.Q[:3, 1] == 0.5).all() and (trace.Q[3] == 0.5).all()  # 'stay' untouched, goal untouched
    Q = np.full((4, 2), 0.5)
    Q[3] = [1e6, 1e6]
    r = ref.q_update(env, Q, 2, 0, 3, MU, GAMMA)
    assert r == 1.0 and Q[2, 0] == 0.5 + MU * (1.0 - 0.5)  # the goal's Q is never used


@pytest.mark.parametrize("rule, expected", [("discounted", GAMMA**2), ("average", 1 / 3), ("undiscounted", 1.0)])
def test_reuse_score_on_a_hand_computed_episode(rule, expected):
    # π_0 goes forward 0 -> 1 -> 2 -> goal: rewards 0, 0, 1 in 3 steps, gain γ², Σ r = 1, mean 1/3
    env = chain()
    config = LearningConfig(episodes=1, horizon=10, reuse_score=rule)
    trace = ref.prq_learning(env, always_forward(), config, ConstantRng(0.2))
    (ep,) = trace.episodes
    assert trace.chosen == [0] and (ep.steps, ep.reached, ep.total) == (3, True, 1.0)
    assert ep.gain == pytest.approx(GAMMA**2)  # the reported gain is discounted whatever the rule
    assert ref.reuse_score(ep, rule) == pytest.approx(expected, rel=1e-15)
    assert trace.W[0] == [pytest.approx(expected, rel=1e-15), 0.0]
    assert ref.reuse_score(ref.Episode(0.0, 0, False, 0.0), "average") == 0.0  # no step: no division


@pytest.mark.parametrize("rule", [kernels.DISCOUNTED, kernels.AVERAGE, kernels.UNDISCOUNTED])
def test_kernel_reuse_score_matches_the_reference(rule):
    name = ("discounted", "average", "undiscounted")[rule]
    for ep in (ref.Episode(0.9025, 3, True, 1.0), ref.Episode(0.0, 7, False, 0.0), ref.Episode(0.0, 0, False, 0.0)):
        assert kernels.reuse_score(rule, ep.gain, ep.total, ep.steps) == ref.reuse_score(ep, name)


def test_count_bonus_on_a_hand_worked_update():
    # chain 0 -> 1 -> 2 (goal); Q starts at 0.5 everywhere, μ = 0.5, γ = 0.9, β = 0.2.
    # first update of (0, forward): n = 1, target 0 + 0.2/1 + 0.9·0.5 = 0.65, Q = 0.5 + 0.5·0.15 = 0.575;
    # second: n = 2, target 0 + 0.2/√2 + 0.45 = 0.591421..., Q = 0.575 + 0.5·(0.591421... - 0.575);
    # into the goal: n = 1, target 1 + 0.2 (no bootstrap), Q(1, forward) = 0.5 + 0.5·0.7 = 0.85
    from absprob.learning.compiled_policies import TaskArrays
    from absprob.learning.reference import q_update

    terminal = np.array([False, False, True])
    env = TaskArrays(n_states=3, n_moves=1, R=terminal.astype(float), terminal=terminal, b0_cum=np.array([1.0, 1, 1]),
                     moves_ptr=np.array([0, 1, 2, 2]), moves=np.array([0, 0]), T_ptr=np.array([0, 1, 2, 2]),
                     T_next=np.array([1, 2]), T_cum=np.ones(2))
    Q, counts = np.full((3, 1), 0.5), np.zeros((3, 1), dtype=np.int64)
    assert q_update(env, Q, 0, 0, 1, 0.5, 0.9, 0.2, counts) == 0.0
    assert Q[0, 0] == pytest.approx(0.575, abs=1e-15)
    q_update(env, Q, 0, 0, 1, 0.5, 0.9, 0.2, counts)
    assert Q[0, 0] == pytest.approx(0.575 + 0.5 * (0.2 / 2**0.5 + 0.45 - 0.575), abs=1e-15)
    assert q_update(env, Q, 1, 0, 2, 0.5, 0.9, 0.2, counts) == 1.0  # the reported reward has no bonus
    assert Q[1, 0] == pytest.approx(0.85, abs=1e-15) and counts.tolist() == [[2], [1], [0]]
    plain = np.full((3, 1), 0.5)
    q_update(env, plain, 0, 0, 1, 0.5, 0.9)  # β = 0: the plain update, nothing counted
    assert plain[0, 0] == pytest.approx(0.5 + 0.5 * (0.45 - 0.5), abs=1e-15)
