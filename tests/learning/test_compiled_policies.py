import numpy as np
import pytest

from absprob.learning import compile_policies, task_arrays
from absprob.learning.compiled_policies import _cumulative
from tests.learning.test_kernels import fv_task, random_policies


def test_cumulative_by_hand():
    p = np.array([0.2, 0.8, 0.0, 0.5, 0.5, 0.0, 1.0, 0.0, 0.0, 3.0, 1.0])
    ptr = np.array([0, 2, 2, 6, 7, 9, 11])  # segments: 2, empty, 4, 1, 2 (all zero), 2 (unnormalised)
    expected = [0.2, 1.0, 0.0, 0.5, 1.0, 1.0, 1.0, 0.0, 0.0, 0.75, 1.0]
    np.testing.assert_array_equal(_cumulative(p, ptr), expected)


def test_task_arrays_reproduce_the_task():
    task = fv_task()
    env = task_arrays(task)
    for s in range(task.n_states):
        np.testing.assert_array_equal(env.moves[env.moves_ptr[s]:env.moves_ptr[s + 1]], np.flatnonzero(task.avail[s]))
    dense = task.T.toarray()
    for row in range(task.n_states * task.n_moves):
        lo, hi = env.T_ptr[row], env.T_ptr[row + 1]
        probs = np.diff(np.concatenate([[0.0], env.T_cum[lo:hi]]))
        np.testing.assert_allclose(probs, dense[row, env.T_next[lo:hi]])
        assert hi == lo or env.T_cum[hi - 1] == 1.0
    assert env.b0_cum[-1] == 1.0


def test_compiled_policies_are_the_entry_probabilities():
    task = fv_task()
    pols = random_policies(2)
    compiled = compile_policies(pols, task)
    assert compiled.m == 2
    for k, pol in enumerate(pols):
        np.testing.assert_array_equal(compiled.probabilities[k], pol.entry_probabilities(task))
    assert compile_policies([], task).m == 0


def test_existential_mismatch_is_refused():
    from absprob.errors import ParameterError
    from absprob.tasks.compiled import Task, compile_task

    task = compile_task(Task("fv2006", "T1"), existential=True)
    with pytest.raises(ParameterError, match="policy 0 uses existential=False abstraction.*existential=True"):
        compile_policies(random_policies(1), task)


def test_task_arrays_are_laid_out_once_per_task():
    from absprob.tasks.compiled import Task, compile_task

    task = compile_task(Task("fv2006", "T3"))
    first = task_arrays(task)
    assert task_arrays(task) is first  # the kernels only read them: one layout per task
    other = compile_task(Task("fv2006", "T4"))
    assert task_arrays(other) is not first and task_arrays(other).n_states == first.n_states


def test_rows_assembled_are_the_compiled_policies_and_learn_the_same():
    from absprob.errors import ParameterError
    from absprob.learning import LearningConfig, run_learning
    from absprob.learning.compiled_policies import assemble, policy_rows

    task = fv_task()
    pols = random_policies(3, seed=5)
    whole = compile_policies(pols, task)
    parts = assemble([policy_rows(p, task, k) for k, p in enumerate(pols)], task)
    for name in ("probabilities", "cumulative", "alpha_ptr", "ground_ptr", "ground_move"):
        assert np.array_equal(getattr(parts, name), getattr(whole, name)), name
    config = LearningConfig(episodes=30)
    a = run_learning(task, pols, config, executions=2, seed=3)
    b = run_learning(task, parts, config, executions=2, seed=3)
    assert np.array_equal(a.gains, b.gains) and np.array_equal(a.Q, b.Q) and np.array_equal(a.chosen, b.chosen)
    with pytest.raises(ParameterError, match="the compiled policies are not of task fv2006:S1"):
        run_learning(fv_task("S1"), parts, config)
