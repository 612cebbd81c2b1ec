"""The compiled planner step (planning.kernels) against the numpy expressions it replaced: the
same numbers to the last bit, on fv2006 and on a generated building, for random policies."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.navigation.generate import building
from absprob.planning.absprob_pi import epsilon_greedy, gradient
from absprob.planning.evaluation import _evaluate, move_probabilities_unchecked, evaluate_matrix, layout
from absprob.tasks.compiled import Task, compile_task


def numpy_gradient(task, matrix, evaluation, epsilon):
    """absprob_pi.gradient written with NumPy bincounts: an independent twin of the compiled loops."""
    lay = layout(task)
    n_sigma, n_alpha = matrix.shape
    S, E = task.n_states, len(task.alpha_id)
    move_value = task.T @ evaluation.V
    q = np.bincount(lay.ground_entry, move_value[lay.ground_flat], minlength=E) / lay.entry_size
    entry_sigma = task.sigma[lay.entry_state]
    pi = matrix[entry_sigma, task.alpha_id]
    k = np.diff(task.alpha_ptr)
    sum_q = np.bincount(lay.entry_state, q, minlength=S)
    expected_q = np.bincount(lay.entry_state, pi * q, minlength=S)
    s = lay.entry_state
    delta = task.gamma * ((1.0 - epsilon) * q + epsilon * sum_q[s] / k[s] - expected_q[s])
    acting = ~task.terminal
    weight = np.where(acting[s], evaluation.C[s], 0.0) * delta
    G = np.bincount(entry_sigma * n_alpha + task.alpha_id, weight, minlength=n_sigma * n_alpha)
    occupancy = np.bincount(task.sigma, np.where(acting, evaluation.C, 0.0), minlength=n_sigma)
    return G.reshape(n_sigma, n_alpha), occupancy


def random_policy(task, seed):
    """An ε-soft-looking random policy matrix over the task's registry (rows on A_ab(σ))."""
    mask = task.registry.action_mask()
    weights = np.random.default_rng(seed).random(mask.shape) * mask
    total = weights.sum(axis=1, keepdims=True)
    return np.divide(weights, total, out=np.zeros(mask.shape), where=total > 0)


@pytest.fixture(scope="module")
def tasks(tmp_path_factory):
    path = tmp_path_factory.mktemp("maps") / "b.map"
    path.write_text(building(400, seed=3, sources=2, targets=0))
    out = [compile_task(Task("fv2006", "S1")), compile_task(Task("fv2006", "S7")), compile_task(Task(str(path), "S1"))]
    return out


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_evaluation_and_gradient_are_the_numpy_numbers_to_the_bit(tasks, seed):
    for task in tasks:
        matrix = random_policy(task, seed) if seed else epsilon_greedy(task.registry.action_mask(),
                                                                       np.zeros(len(task.registry.action_mask()), dtype=int), 1.0)
        lay = layout(task)
        expected = _evaluate(task, move_probabilities_unchecked(task, matrix[task.sigma[lay.entry_state], task.alpha_id]))
        got = evaluate_matrix(task, matrix)
        assert np.array_equal(got.V, expected.V) and np.array_equal(got.C, expected.C) and got.W == expected.W
        for banded in (True, False):  # both solvers from the same system values
            other = _evaluate(task, move_probabilities_unchecked(task, matrix[task.sigma[lay.entry_state], task.alpha_id]), banded)
            assert np.allclose(other.V, expected.V, rtol=1e-10, atol=1e-14)
        G, occupancy = gradient(task, matrix, got, 0.05)
        G_ref, occupancy_ref = numpy_gradient(task, matrix, got, 0.05)
        assert np.array_equal(G, G_ref) and np.array_equal(occupancy, occupancy_ref)
        assert np.any(G != 0)
