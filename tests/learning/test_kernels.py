"""The numba kernels against the plain-Python reference, and their determinism."""

import functools
import os
import subprocess
import sys

import numpy as np
import pytest
from scipy import stats

from absprob.learning import LearningConfig, compile_policies, run_learning, task_arrays
from absprob.learning import reference as ref
from absprob.learning.rng import Xoshiro, seed_states
from absprob.tasks.policies import AbstractPolicy
from absprob.tasks.compiled import Task, compile_task


@functools.lru_cache(maxsize=None)
def fv_task(goal: str = "T1"):
    return compile_task(Task("fv2006", goal))


def random_policies(m: int, seed: int = 0) -> list[AbstractPolicy]:
    """m random abstract policies over the abstract states of the fv2006 task, drawn in the order
    of the states' readable keys: the registry's ids (and its size) depend on what earlier tests
    registered, and the policies must not."""
    task = fv_task()
    registry = task.registry
    by_key = sorted({int(s) for s in task.sigma}, key=lambda s: registry.state(s).key)
    mask = registry.action_mask()[by_key]
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(m):
        matrix = mask * rng.random(mask.shape)
        out.append(AbstractPolicy.from_matrix(registry, _rows(registry, by_key, matrix / matrix.sum(axis=1, keepdims=True)),
                                              rows=by_key))
    return out


def _rows(registry, ids: list[int], rows: np.ndarray) -> np.ndarray:
    """A matrix over every registry id holding ``rows`` at ``ids`` (zeros elsewhere)."""
    full = np.zeros((len(registry), rows.shape[1]))
    full[ids] = rows
    return full


def assert_kernel_equals_reference(task, pols, config, seed=11, executions=2):
    """run_learning's kernel and the plain-Python reference give the same episodes, choices,
    reuse scores, probabilities and Q tables, execution by execution; returns the kernel's run."""
    result = run_learning(task, pols, config, executions=executions, seed=seed, record=("W", "probabilities"))
    env, compiled = task_arrays(task), compile_policies(pols, task)
    for i, state in enumerate(seed_states(seed, executions)):
        trace = ref.prq_learning(env, compiled, config, Xoshiro(state))
        np.testing.assert_array_equal(result.gains[i], [e.gain for e in trace.episodes])
        np.testing.assert_array_equal(result.steps[i], [e.steps for e in trace.episodes])
        np.testing.assert_array_equal(result.reached[i], [e.reached for e in trace.episodes])
        np.testing.assert_array_equal(result.chosen[i], trace.chosen)
        np.testing.assert_array_equal(result.W_trace[i], trace.W)
        np.testing.assert_array_equal(result.probabilities[i], trace.probabilities)
        np.testing.assert_array_equal(result.Q[i], trace.Q)
    return result


@pytest.mark.parametrize(
    "m, changes",
    [(0, {}), (1, {}), (3, {"tau0": 5.0, "delta_tau": 0.5}), (2, {"psi0": 0.5, "v": 0.8, "epsilon": 0.3}),
     # every value of every switch (docs/decisions.md, Learning), alone and together
     (0, {"ties": "first"}), (3, {"ties": "first", "tau0": 5.0, "delta_tau": 0.5}),
     (3, {"reuse_score": "average", "tau0": 20.0, "delta_tau": 0.5}),
     (3, {"reuse_score": "undiscounted", "tau0": 5.0, "delta_tau": 0.5}),
     (0, {"q_init": 0.5}), (2, {"q_init": -0.25, "ties": "first", "reuse_score": "average", "tau0": 5.0}),
     # the exploration baselines: a count-based bonus, optimistic initial values, with transfer and a selector too
     (0, {"count_bonus": 0.1}), (0, {"q_init": 1.0}), (2, {"count_bonus": 0.1, "q_init": 2.0, "tau0": 5.0}),
     (2, {"count_bonus": 0.03, "selector": "ucb"}),
     (3, {"count_bonus": 0.3, "ties": "first", "selector": "thompson"})],
)
def test_kernel_trajectories_equal_the_reference_exactly(m, changes):
    result = assert_kernel_equals_reference(fv_task(), random_policies(m), LearningConfig(episodes=30, **changes))
    if m == 0:
        assert (result.chosen == 0).all()  # without transfer every episode is π_l


@pytest.mark.parametrize("ties", ["random", "first"])
def test_long_kernel_runs_equal_the_reference_exactly(ties):
    """The kernel's episode loop spells out greedy (a count, then a second scan for the drawn
    tie): hundreds of episodes from tied Q values, with and without guidance, as the reference."""
    task = fv_task()
    pols = random_policies(2, seed=3)
    config = LearningConfig(episodes=300, ties=ties, q_init=0.25, tau0=1.0, delta_tau=0.05)
    result = run_learning(task, pols, config, executions=1, seed=5)
    trace = ref.prq_learning(task_arrays(task), compile_policies(pols, task), config, Xoshiro(seed_states(5, 1)[0]))
    np.testing.assert_array_equal(result.gains[0], [e.gain for e in trace.episodes])
    np.testing.assert_array_equal(result.chosen[0], trace.chosen)
    np.testing.assert_array_equal(result.Q[0], trace.Q)
    assert set(trace.chosen) == {0, 1, 2}


def test_mean_curves_agree_within_confidence_intervals():
    # independent streams: reference with seed 1, kernel with seed 2, 16 executions each
    task = fv_task()
    pols = random_policies(1)
    config = LearningConfig(episodes=60)
    env, compiled = task_arrays(task), compile_policies(pols, task)
    ref_c = np.array([
        np.mean([e.gain for e in ref.prq_learning(env, compiled, config, Xoshiro(st)).episodes])
        for st in seed_states(1, 16)
    ])
    ker_c = run_learning(task, pols, config, executions=16, seed=2).gains.mean(axis=1)
    assert stats.ttest_ind(ref_c, ker_c).pvalue > 0.001


def test_same_seed_same_results_whatever_the_thread_count():
    task, pols = fv_task(), random_policies(2)
    config = LearningConfig(episodes=200)
    one = run_learning(task, pols, config, executions=5, seed=3, threads=1)
    two = run_learning(task, pols, config, executions=5, seed=3, threads=2)
    again = run_learning(task, pols, config, executions=5, seed=3)
    for other in (two, again):
        for name in ("gains", "steps", "reached", "chosen", "Q", "W", "U"):
            np.testing.assert_array_equal(getattr(one, name), getattr(other, name))
    fewer = run_learning(task, pols, config, executions=2, seed=3, threads=2)
    np.testing.assert_array_equal(fewer.gains, one.gains[:2])  # execution i never depends on N
    assert not np.array_equal(run_learning(task, pols, config, executions=5, seed=4).gains, one.gains)


def test_grounding_draws_follow_the_policy_and_the_ground_actions():
    task = fv_task()
    (policy,) = random_policies(1, seed=5)
    compiled = compile_policies([policy], task)
    sizes = np.diff(task.alpha_ptr)
    s = int(np.argmax(sizes * 10 + [np.diff(task.ground_ptr[a:b + 1]).max(initial=0)
                                    for a, b in zip(task.alpha_ptr[:-1], task.alpha_ptr[1:])]))
    lo, hi = task.alpha_ptr[s], task.alpha_ptr[s + 1]
    assert hi - lo >= 2
    expected = np.zeros(task.n_moves)  # Σ_α π(ξ(s), α) Σ_{a ∈ A_α(s)} [move(a) = m] / |A_α(s)|
    for e in range(lo, hi):
        moves = task.ground_move[task.ground_ptr[e]:task.ground_ptr[e + 1]]
        for mv in moves:
            expected[mv] += compiled.probabilities[0, e] / len(moves)
    n = 20000
    rng = Xoshiro(seed_states(9, 1)[0])
    draws = [ref.grounding(compiled, 0, s, rng) for _ in range(n)]
    observed = np.bincount(draws, minlength=task.n_moves)
    used = expected > 0
    assert observed[~used].sum() == 0
    assert stats.chisquare(observed[used], expected[used] * n).pvalue > 1e-3


def test_fresh_process_imports_and_runs(tmp_path):
    code = (
        "from absprob.tasks import Task, compile_task\n"
        "from absprob.learning import LearningConfig, run_learning\n"
        "r = run_learning(compile_task(Task('fv2006', 'T1')), None, LearningConfig(episodes=20), 2, seed=0)\n"
        "print(r.gains.shape, repr(float(r.gains.sum())))\n"
    )
    env = {**os.environ, "PYTHONPATH": os.path.join(os.path.dirname(__file__), "..", "..", "src")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.returncode == 0, out.stderr
    here = run_learning(fv_task(), None, LearningConfig(episodes=20), 2, seed=0)
    assert out.stdout.split() == ["(2,", "20)", repr(float(here.gains.sum()))]
