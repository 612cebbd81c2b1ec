"""The line-search rule's second-order step: the Hessian against finite differences of
Σ_j W_j, the many-column solve against the evaluation's, and the damped step on hand-worked
cases."""

import dataclasses

import numpy as np
import pytest

import absprob.planning.evaluation as evaluation_module
from absprob.planning.evaluation import _evaluate, move_probabilities_unchecked, solve_columns, evaluate, layout
from absprob.planning.newton import _basis, hessian, newton_step
from absprob.tasks.compiled import Task, compile_task


@pytest.fixture(scope="module")
def tasks():
    return [compile_task(Task("fv2006", g)) for g in ("S1", "S7")]


def random_policy(mask, seed):
    rng = np.random.default_rng(seed)
    pi = np.where(mask, rng.random(mask.shape) + 0.1, 0.0)
    return pi / np.maximum(pi.sum(axis=1, keepdims=True), 1e-300)


def test_hessian_matches_second_differences_of_the_objective(tasks):
    mask = tasks[0].registry.action_mask()
    visited = np.unique(np.concatenate([t.sigma[~t.terminal] for t in tasks]))
    # the policy's rows drawn in the order of the states' readable keys, not of their ids: the
    # ids (and the size of the mask) depend on what earlier tests registered, and the
    # second differences' truncation error depends on the policy
    by_key = sorted(visited, key=lambda s: tasks[0].registry.state(int(s)).key)
    pi = np.zeros(mask.shape)
    pi[by_key] = random_policy(mask[by_key], 5)
    chosen = np.zeros(mask.shape, dtype=bool)
    chosen[visited] = mask[visited]
    rows, cols = np.nonzero(chosen)
    variables = -np.ones(mask.shape, dtype=np.int64)
    variables[rows, cols] = np.arange(len(rows))
    H = sum(hessian(t, pi, evaluate(t, pi), variables) for t in tasks)
    assert H.shape == (len(rows), len(rows)) and np.allclose(H, H.T)

    def W(x):  # Σ_j W_j with π moved by x on the chosen entries (T_π is linear in π, rows need not sum to 1)
        moved = pi.copy()
        moved[rows, cols] += x
        return sum(_evaluate(t, move_probabilities_unchecked(t, moved[t.sigma[layout(t).entry_state], t.alpha_id])).W for t in tasks)

    rng = np.random.default_rng(6)
    h = 2.5e-5  # truncation error O(h^2): about 1e-5 relative at h = 1e-4, 16 times less here; rounding about 1e-7
    for _ in range(3):
        a, b = rng.standard_normal(len(rows)), rng.standard_normal(len(rows))
        bilinear = (W(h * (a + b)) - W(h * (a - b)) - W(-h * (a - b)) + W(-h * (a + b))) / (4 * h * h)
        assert a @ H @ b == pytest.approx(bilinear, rel=1e-5)


@pytest.mark.parametrize("banded", [True, False])
def test_many_column_solve_agrees_with_the_evaluation(tasks, monkeypatch, banded):
    task = tasks[0]
    lay = dataclasses.replace(layout(task), banded=banded)  # both solvers on one task
    monkeypatch.setattr(evaluation_module, "layout", lambda t: lay)
    pi = random_policy(task.registry.action_mask(), 2)
    P = move_probabilities_unchecked(task, pi[task.sigma[lay.entry_state], task.alpha_id])
    reference = _evaluate(task, P, banded=banded)
    other = np.random.default_rng(0).random(task.n_states)
    X = solve_columns(task, P, np.column_stack([task.R, other]))
    assert np.allclose(X[:, 0], reference.V, rtol=1e-12, atol=1e-14)
    assert X[:, 1] @ task.b0 == pytest.approx(reference.C @ other, rel=1e-12)


def test_newton_step_on_one_abstract_state_by_hand():
    # one σ with two actions, g = (1, -1), H = -2 I, occupancy 1: the model 2 d1 - 2 d1² (d2 = -d1)
    # peaks at d1 = 0.5 as τ -> 0, and at d1 = 0.5 / (1 + τ_rel) for τ = 2 τ_rel
    g, H, group, scale = np.array([1.0, -1.0]), -2.0 * np.eye(2), np.array([0, 0]), np.ones(2)
    d = newton_step(g, H, np.array([0.5, 0.5]), group, scale, 1e-12, {})
    assert d == pytest.approx([0.5, -0.5])
    d = newton_step(g, H, np.array([0.5, 0.5]), group, scale, 1.0, {})
    assert d == pytest.approx([0.25, -0.25])
    # from μ = (0.8, 0.2) the free step would leave μ2 = -0.3: it is dropped, all mass onto α1
    d = newton_step(g, H, np.array([0.8, 0.2]), group, scale, 1e-12, {})
    assert d == pytest.approx([0.2, -0.2])


def test_newton_step_stays_on_the_simplices_and_its_model_rises():
    rng = np.random.default_rng(1)
    group = np.repeat(np.arange(4), [2, 3, 4, 3])
    n = len(group)
    A = rng.standard_normal((n, n))
    H = A @ A.T * 0.3 - 2.0 * np.eye(n)  # indefinite
    g = rng.standard_normal(n)
    mu = rng.random(n) * (rng.random(n) < 0.7)
    mu /= np.bincount(group, mu)[group]
    scale = rng.random(4)[group] + 0.5
    for tau_rel in (1e-8, 1e-2, 1.0, 1e3):  # H is indefinite: small τ_rel needs the shift
        d = newton_step(g, H, mu, group, scale, tau_rel, {})
        assert np.all(mu + d >= 0)
        assert np.allclose(np.bincount(group, d), 0.0, atol=1e-12)
        assert g @ d + 0.5 * d @ H @ d > 0
    small = newton_step(g, H, mu, group, scale, 1e6, {})
    assert np.abs(small).max() < 1e-4  # heavy damping: a short step


def test_hessian_on_a_basis_is_the_projected_hessian(tasks):
    mask = tasks[0].registry.action_mask()
    pi = random_policy(mask, 8)
    task = tasks[1]
    chosen = np.zeros(mask.shape, dtype=bool)
    sigmas = np.unique(task.sigma[~task.terminal])
    chosen[sigmas] = mask[sigmas]
    rows, cols = np.nonzero(chosen)
    variables = -np.ones(mask.shape, dtype=np.int64)
    variables[rows, cols] = np.arange(len(rows))
    N, _ = _basis(np.ones(len(rows), dtype=bool), rows)
    multi = np.bincount(rows)[rows] >= 2  # abstract states with two or more actions: f - 1 columns each
    assert N.shape[1] == multi.sum() - len(np.unique(rows[multi]))
    assert np.allclose(N.T @ N.toarray(), np.eye(N.shape[1])) and np.allclose(np.bincount(rows, N.toarray()[:, 0]), 0)
    e = evaluate(task, pi)
    full = hessian(task, pi, e, variables)
    assert hessian(task, pi, e, variables, N) == pytest.approx(N.T @ (N.T @ full).T, rel=1e-10, abs=1e-12)


def test_newton_step_on_a_convex_model_goes_to_the_vertex():
    # H = +2 I: g·d + ½ dᵀHd = 2 d1 + 2 d1² grows without bound, so the shift makes the model
    # concave only just, the step overshoots and the dropped coordinate leaves the vertex (1, 0)
    d = newton_step(np.array([1.0, -1.0]), 2.0 * np.eye(2), np.array([0.5, 0.5]), np.array([0, 0]), np.ones(2), 1e-6, {})
    assert d == pytest.approx([0.5, -0.5])
