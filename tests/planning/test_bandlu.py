"""The compiled banded LU and solves (planning.bandlu) against LAPACK itself: the factors, the
pivots and both solutions the same to the last bit, on a map's systems and on dense bands;
and the planner falls back to LAPACK wherever that cannot be promised."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.planning import bandlu, batch, lapack
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi_multiple, epsilon_greedy
from absprob.planning.batch import TaskBatch
from absprob.planning.evaluation import layout, task_part
from absprob.planning.kernels import system_values
from absprob.tasks.compiled import Task, compile_task
from absprob.domains.navigation.generate import building

needs_match = pytest.mark.skipif(not bandlu.matches_lapack(),
                                 reason="this machine's BLAS rounds otherwise: the planner uses LAPACK (tested below)")


def bits(a):
    a = np.asarray(a)
    return a.view(np.int64) if a.dtype == np.float64 else a


def assert_lapack_bits(band, n, kl, ku, x, y):
    theirs, mine = bandlu._both_ways(band, n, kl, ku, 2 * kl + ku + 1, x, y, lapack.DGBTRF, lapack.DGBTRS)
    assert theirs[0] == mine[0] == 0
    for name, a, b in zip(("factors", "pivots", "V", "C"), theirs[1:], mine[1:]):
        assert np.array_equal(bits(a), bits(b)), name


def task_band(task, matrix):
    lay = layout(task)
    data = system_values(matrix, task_part(task))
    ldab = 2 * lay.kl + lay.ku + 1
    band = np.zeros(ldab * task.n_states)
    band[lay.band_row + ldab * lay.band_col] = data
    return band, lay


@needs_match
@pytest.mark.parametrize("goal", ["S1", "S9", "S20", "T4"])
def test_the_systems_of_fv2006_give_lapacks_bits(goal):
    task = compile_task(Task("fv2006", goal))
    mask = task.registry.action_mask()
    rng = np.random.default_rng(len(goal))
    for k in range(8):  # from the uniform start to nearly deterministic policies
        best = rng.integers(0, mask.shape[1], len(mask)) % np.maximum(mask.sum(axis=1), 1)
        matrix = epsilon_greedy(mask, best, 1.0 if k == 0 else 0.9 ** k)
        band, lay = task_band(task, matrix)
        assert_lapack_bits(band, task.n_states, lay.kl, lay.ku, lay.R_ordered, lay.b0_ordered)


@needs_match
def test_a_generated_building_gives_lapacks_bits(tmp_path):
    path = tmp_path / "b.map"
    path.write_text(building(600, seed=3, sources=1, targets=0))
    task = compile_task(Task(str(path), "S1"))
    mask = task.registry.action_mask()
    band, lay = task_band(task, epsilon_greedy(mask, np.zeros(len(mask), dtype=int), 1.0))
    assert bandlu.unblocked(lay.kl, lay.ku)
    assert_lapack_bits(band, task.n_states, lay.kl, lay.ku, lay.R_ordered, lay.b0_ordered)


@needs_match
@pytest.mark.parametrize("seed", range(6))
def test_dense_bands_with_pivoting_give_lapacks_bits(seed):
    """Every block and remainder length of the kernels, and rows swapped by partial pivoting."""
    rng = np.random.default_rng(seed)
    n, kl, ku = int(rng.integers(30, 90)), int(rng.integers(1, 33)), int(rng.integers(0, 41))
    ldab = 2 * kl + ku + 1
    band = np.zeros(ldab * n)
    for j in range(n):
        for i in range(max(0, j - ku), min(n, j + kl + 1)):
            band[kl + ku + i - j + ldab * j] = rng.standard_normal()
    theirs, mine = bandlu._both_ways(band, n, kl, ku, ldab, rng.standard_normal(n), rng.standard_normal(n),
                                     lapack.DGBTRF, lapack.DGBTRS)
    assert np.any(theirs[2] != np.arange(1, n + 1))  # pivoting happened
    for a, b in zip(theirs, mine):
        assert np.array_equal(bits(a), bits(b))


def test_a_zero_pivot_is_reported_as_lapack_does():
    n, kl, ku = 4, 1, 1
    ldab = 2 * kl + ku + 1
    band = np.zeros(ldab * n)
    for j in range(n):  # the identity with its second column zero
        if j != 1:
            band[kl + ku + ldab * j] = 1.0
    theirs, mine = bandlu._both_ways(band, n, kl, ku, ldab, np.ones(n), np.ones(n), lapack.DGBTRF, lapack.DGBTRS)
    assert theirs[0] == mine[0] == 2


def test_wide_bands_are_left_to_lapack():
    """dgbtrf factorises in blocks when ku > 64 and kl >= 32: not this module's order."""
    assert bandlu.unblocked(20, 20) and bandlu.unblocked(31, 200) and bandlu.unblocked(64, 64)
    assert not bandlu.unblocked(32, 65)


def test_the_planner_falls_back_to_lapack_where_the_bits_differ(monkeypatch):
    """If this machine's BLAS rounded otherwise, TaskBatch uses LAPACK for every task, and a
    planner run is the same either way here."""
    tasks = [compile_task(Task("fv2006", g)) for g in ("S2", "S5")]
    config = AbsProbPIConfig(max_iterations=15)
    here = absprob_pi_multiple(tasks, config)
    monkeypatch.setattr(bandlu, "matches_lapack", lambda: False)
    assert not TaskBatch(tasks).compiled_lu.any()
    fallback = absprob_pi_multiple(tasks, config)
    assert np.array_equal(here.matrix, fallback.matrix) and here.W == fallback.W
    assert np.array_equal(here.trace, fallback.trace)


def test_matches_lapack_fails_when_a_bit_differs(monkeypatch):
    """The self-check compares bits: a solve that is off in its last place fails it."""
    real = bandlu._both_ways

    def off_by_one_ulp(*args):
        theirs, mine = real(*args)
        x = mine[3].copy()
        x[0] = np.nextafter(x[0], np.inf)
        return theirs, (*mine[:3], x, mine[4])

    monkeypatch.setattr(bandlu, "_both_ways", off_by_one_ulp)
    assert bandlu.matches_lapack.__wrapped__() is False


def test_the_batch_uses_the_compiled_factorisation_where_it_matches():
    tasks = [compile_task(Task("fv2006", g)) for g in ("S2", "S5")]
    assert TaskBatch(tasks).compiled_lu.tolist() == [bandlu.matches_lapack()] * 2
    assert batch.iteration is not None


def greedy_policies(task, n, seed):
    from absprob.learning import LearningConfig
    from absprob.learning.run import run_learning

    return run_learning(task, None, LearningConfig(episodes=150), executions=n, seed=seed, threads=1).greedy_move_probabilities()


@pytest.mark.parametrize("goal", ["T2", "T11"])
def test_ground_values_are_evaluate_ground_policy_to_the_bit(goal):
    from absprob.planning.evaluation import evaluate_ground_policy, ground_values

    task = compile_task(Task("fv2006", goal))
    P = greedy_policies(task, 12, seed=len(goal))
    expected = np.array([evaluate_ground_policy(task, p).W for p in P])
    assert np.array_equal(bits(ground_values(task, P)), bits(expected))


def test_ground_values_falls_back_to_lapack_where_the_bits_could_differ(monkeypatch):
    from absprob.planning.evaluation import evaluate_ground_policy, ground_values

    task = compile_task(Task("fv2006", "T3"))
    P = greedy_policies(task, 4, seed=0)
    monkeypatch.setattr(bandlu, "matches_lapack", lambda: False)
    assert np.array_equal(ground_values(task, P), [evaluate_ground_policy(task, p).W for p in P])
    assert ground_values(task, P[:0]).shape == (0,)


def test_ground_values_refuses_what_evaluate_ground_policy_refuses():
    from absprob.errors import ParameterError
    from absprob.planning.evaluation import ground_values

    task = compile_task(Task("fv2006", "T3"))
    P = greedy_policies(task, 3, seed=1)
    with pytest.raises(ParameterError, match="shape"):
        ground_values(task, P[0])
    bad = P.copy()
    row = int(np.flatnonzero(~task.terminal & task.avail.any(axis=1))[0])
    bad[2, row] *= 0.5  # the third policy's row sums to 0.5
    with pytest.raises(ParameterError, match="sum to 0.5"):
        ground_values(task, bad)
    bad = P.copy()
    bad[1, row, int(np.flatnonzero(task.avail[row])[0])] = np.nan
    with pytest.raises(ParameterError, match="finite"):
        ground_values(task, bad)


def test_ddot_is_numpys_dot_here():
    """The dot product the compiled planner loop takes for W = b0·V (checked per process;
    where it differs the planner keeps its Python loop)."""
    if not bandlu.dot_matches_numpy():
        pytest.skip("this machine's BLAS sums a dot product otherwise")
    rng = np.random.default_rng(5)
    for n in (1, 15, 16, 17, 286, 1000):
        x, y = rng.standard_normal(n), rng.random(n)
        assert bandlu.ddot(x, y) == float(x @ y)
