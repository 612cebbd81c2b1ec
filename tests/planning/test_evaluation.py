"""Exact evaluation against values worked out by hand, a dense solve, value iteration and
Monte Carlo rollouts of the grounding."""

import numpy as np
import pytest

from absprob.domains.base import GroundModel
from absprob.errors import ParameterError
from absprob.planning.evaluation import (
    _evaluate, evaluate, evaluate_ground_policy, greedy_moves, move_probabilities, move_values,
    optimal_values, policy_transition,
)
from absprob.tasks.policies import AbstractPolicy
from absprob.relational import Atom, DomainClass
from absprob.tasks.compiled import AbstractRegistry, Task, compile_model, compile_task

CHAIN = DomainClass("chain", ("at", "atGoal"), ("forward", "backward"), ("fwd", "back"))
FWD, BACK = 0, 1


def chain_task(gamma=0.9, two_forward=False):
    """0 -fwd-> 1 -fwd-> 2 (goal, succeeds w.p. 0.8 else stays); back: 0 stays, 1 -> 0.
    With two_forward, state 0 has a second 'forward' atom meaning the back move."""
    at = lambda o: frozenset({Atom("at", (o,))})
    acts0 = [(Atom("forward", ("a",)), FWD), (Atom("backward", ("a",)), BACK)]
    if two_forward:
        acts0.append((Atom("forward", ("z",)), BACK))
    model = GroundModel(
        domain_class=CHAIN, name="chain", labels=(0, 1, 2),
        state_atoms=(at("a"), at("b"), frozenset({Atom("atGoal", ("c",))})),
        actions=(tuple(acts0), ((Atom("forward", ("b",)), FWD), (Atom("backward", ("b",)), BACK)),
                 ()),
        outcomes=((((1, 1.0),), ((0, 1.0),)), (((2, 0.8), (1, 0.2)), ((0, 1.0),)), ((), ())),
        goals=(2,),
    )
    return compile_model(model, gamma, registry=AbstractRegistry(CHAIN))


def chain_matrix(task, p_forward):
    sigma = int(task.sigma[0])
    m = np.zeros((len(task.registry), 2))
    m[sigma] = (p_forward, 1 - p_forward)
    return m


def test_chain_by_hand():
    task = chain_task()
    assert task.sigma[0] == task.sigma[1]  # at(a), at(b) are one abstract state
    ev = evaluate(task, chain_matrix(task, 1.0))
    V1 = 0.72 / 0.82  # V1 = 0.9 (0.8 + 0.2 V1)
    assert ev.V == pytest.approx([0.9 * V1, V1, 1.0], abs=1e-14)
    C1 = 0.95 / 0.82  # C1 = 0.5 + 0.9 C0 + 0.18 C1, C0 = 0.5
    assert ev.C == pytest.approx([0.5, C1, 0.72 * C1], abs=1e-14)
    assert ev.W == pytest.approx((0.9 * V1 + V1) / 2, abs=1e-14)


def test_chain_mixed_policy_against_dense_solve():
    task, p = chain_task(), 0.3
    T = np.array([[1 - p, p, 0], [1 - p, 0.2 * p, 0.8 * p], [0, 0, 0]])  # written by hand
    A = np.eye(3) - 0.9 * T
    ev = evaluate(task, chain_matrix(task, p))
    assert ev.V == pytest.approx(np.linalg.solve(A, [0, 0, 1]), abs=1e-13)
    assert ev.C == pytest.approx(np.linalg.solve(A.T, [0.5, 0.5, 0]), abs=1e-13)
    assert policy_transition(task, move_probabilities(task, chain_matrix(task, p)[task.sigma[[0, 0, 1, 1]], [0, 1, 0, 1]])).toarray() == pytest.approx(T)


def test_move_probabilities_split_over_ground_actions():
    task = chain_task(two_forward=True)
    entry = chain_matrix(task, 0.6)[task.sigma[[0, 0, 1, 1]], [0, 1, 0, 1]]
    P = move_probabilities(task, entry)
    # state 0: forward covers {fwd, back} (1/2 each), backward = back
    assert P[0] == pytest.approx([0.3, 0.7])
    assert P[1] == pytest.approx([0.6, 0.4])
    assert P[2] == pytest.approx([0.0, 0.0])  # the goal does not act


@pytest.fixture(scope="module")
def s1():
    return compile_task(Task("fv2006", "S1"))


def test_banded_and_sparse_lu_agree(s1):
    P = move_probabilities(s1, AbstractPolicy(s1.domain_class).entry_probabilities(s1))
    a, b = _evaluate(s1, P, banded=True), _evaluate(s1, P, banded=False)
    assert np.abs(a.V - b.V).max() < 1e-13 and np.abs(a.C - b.C).max() < 1e-13
    assert a.V[s1.terminal] == pytest.approx(1.0)


def test_optimal_values_against_value_iteration(s1):
    V_star, W_star = optimal_values(s1)
    V = np.zeros(s1.n_states)
    for _ in range(1500):
        best = move_values(s1, V).max(axis=1)
        V = np.where(s1.terminal, 1.0, 0.95 * np.where(np.isfinite(best), best, 0.0))
    assert np.abs(V - V_star).max() < 1e-12
    assert W_star == pytest.approx(s1.b0 @ V)
    g = greedy_moves(s1, V_star)
    assert g[s1.terminal][0] == -1 and np.all(s1.avail[np.flatnonzero(g >= 0), g[g >= 0]])
    assert evaluate(s1, AbstractPolicy(s1.domain_class)).W < W_star


@pytest.mark.parametrize("sweeps", [1, 5, 1500])
def test_a_warm_start_gives_the_same_optimum(s1, sweeps):
    """Policy iteration from value iteration's greedy policy (after 1, 5 or up to 1500 sweeps)
    settles on the optimum that the cold start finds; the default is the cold start."""
    V_cold, W_cold = optimal_values(s1)
    V_warm, W_warm = optimal_values(s1, warm_start=sweeps)
    assert np.abs(V_warm - V_cold).max() < 1e-12 and W_warm == pytest.approx(W_cold, abs=1e-12)
    assert np.array_equal(optimal_values(s1, warm_start=0)[0], V_cold)


def test_a_warm_start_cuts_the_solves(s1, monkeypatch):
    """fv2006 S1's cold start needs one linear solve per improvement step; value iteration that
    settles needs none (its fixed point is V*), and a few sweeps that do not settle leave the
    policy iteration fewer steps."""
    import absprob.planning.evaluation as evaluation

    calls = []
    solve = evaluation._evaluate
    monkeypatch.setattr(evaluation, "_evaluate", lambda *a, **k: calls.append(1) or solve(*a, **k))
    optimal_values(s1)
    cold, calls[:] = len(calls), []
    optimal_values(s1, warm_start=1500)
    assert calls == []
    optimal_values(s1, warm_start=5)
    assert 1 <= len(calls) < cold


@pytest.mark.parametrize("bad", [-1, 1.5, True, "10"])
def test_warm_start_must_be_a_count_of_sweeps(s1, bad):
    with pytest.raises(ParameterError, match="warm_start"):
        optimal_values(s1, warm_start=bad)


def test_monte_carlo_rollouts_of_the_grounding(s1):
    rng = np.random.default_rng(7)
    entry = rng.random(len(s1.alpha_id)) + 0.05  # a random stochastic policy per (s, α) entry
    sums = np.bincount(np.repeat(np.arange(s1.n_states), np.diff(s1.alpha_ptr)), entry)
    entry /= np.repeat(sums, np.diff(s1.alpha_ptr))
    start = s1.state_of((2, 3))  # next to the goal (1, 1)
    T_cum = np.cumsum(s1.T.toarray(), axis=1)
    entry_cum = np.cumsum(entry)
    M, n = s1.n_moves, 3000
    s, steps = np.full(n, start), np.zeros(n, dtype=int)  # all rollouts side by side, one step at a time
    for _ in range(300):
        going = np.flatnonzero(~s1.terminal[s])
        if not going.size:
            break
        here = s[going]
        lo, hi = s1.alpha_ptr[here], s1.alpha_ptr[here + 1]
        below = np.where(lo > 0, entry_cum[np.maximum(lo - 1, 0)], 0.0)
        e = np.minimum(np.searchsorted(entry_cum, below + rng.random(going.size), side="right"), hi - 1)  # α ~ π(ξ(s), ·)
        first, count = s1.ground_ptr[e], s1.ground_ptr[e + 1] - s1.ground_ptr[e]
        m = s1.ground_move[first + (rng.random(going.size) * count).astype(int)]  # a ∈ A_α(s), uniform
        rows = T_cum[here * M + m]
        s[going] = np.minimum((rows < rng.random(going.size)[:, None]).sum(axis=1), s1.n_states - 1)  # s' ~ T(s, a, ·)
        steps[going] += 1
    gains = np.where(s1.terminal[s], 0.95 ** steps, 0.0)  # V(s0) = E[γ^τ]
    exact = evaluate_ground_policy(s1, move_probabilities(s1, entry)).V[start]
    assert abs(np.mean(gains) - exact) < 4 * np.std(gains) / np.sqrt(n) + 1e-3


def test_bad_move_probabilities_are_refused(s1):
    S, M = s1.n_states, s1.n_moves
    with pytest.raises(ParameterError, match=r"shape \(286, 4\)"):
        evaluate_ground_policy(s1, np.zeros((S, M + 1)))
    P = move_probabilities(s1, AbstractPolicy(s1.domain_class).entry_probabilities(s1))
    bad = P.copy()
    bad[5] *= 2
    with pytest.raises(ParameterError, match="sum to 2"):
        evaluate_ground_policy(s1, bad)
    bad = P.copy()
    bad[5, np.flatnonzero(s1.avail[5])[0]] = -0.1
    with pytest.raises(ParameterError, match="-0.1"):
        policy_transition(s1, bad)
    bad = P.copy()
    s, m = np.argwhere(~s1.avail & ~s1.terminal[:, None])[0]
    bad[s, m] = 0.5
    with pytest.raises(ParameterError, match="not available"):
        evaluate_ground_policy(s1, bad)
    with pytest.raises(ParameterError, match="entry probabilities"):
        move_probabilities(s1, np.ones(3))
    with pytest.raises(ParameterError, match="policy matrix"):
        evaluate(s1, np.ones((2, 2)))
    with pytest.raises(ParameterError, match="sum to"):
        evaluate(s1, np.ones((len(s1.registry), len(s1.domain_class.abstract_actions))))


def test_solver_is_chosen_by_cost(tmp_path):
    # the shipped maps keep the banded LU (so the reproduction's numbers are those of before the
    # choice by cost); a 5,000-cell building, where banded LU measured 5-60x slower, takes splu
    from absprob.domains.navigation.generate import building
    from absprob.planning.evaluation import layout

    for name, goal in (("fv2006", "S1"), ("newdomain", "T1")):
        assert layout(compile_task(Task(name, goal))).banded
    path = tmp_path / "big.map"
    path.write_text(building(5000, seed=0, sources=1, targets=0))
    task = compile_task(Task(str(path), "S1"))
    assert not layout(task).banded
    P = np.zeros((task.n_states, task.n_moves))
    P[np.arange(task.n_states), np.argmax(task.avail, axis=1)] = 1.0
    from absprob.planning.evaluation import _evaluate

    a, b = _evaluate(task, P, banded=True), _evaluate(task, P, banded=False)
    assert np.allclose(a.V, b.V, atol=1e-10) and np.allclose(a.C, b.C, atol=1e-10)
