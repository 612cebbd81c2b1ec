"""The compiled iteration (planning.batch) against the per-task path: V, C, W, Σ_j G_j and the
occupancy, and whole planner runs, the same to the last bit."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi_multiple, epsilon_greedy, gradient
from absprob.planning.batch import TaskBatch
from absprob.planning.evaluation import evaluate_matrix, layout
from absprob.tasks.compiled import Task, compile_task

from ..interrupting import interrupted_call


def random_policy(mask, seed):
    weights = np.random.default_rng(seed).random(mask.shape) * mask
    total = weights.sum(axis=1, keepdims=True)
    return np.divide(weights, total, out=np.zeros(mask.shape), where=total > 0)


def per_task(tasks, matrix, epsilon):
    evaluations = [evaluate_matrix(t, matrix) for t in tasks]
    G, occupancy = np.zeros(matrix.shape), np.zeros(len(matrix))
    for task, evaluation in zip(tasks, evaluations):
        G_j, occupancy_j = gradient(task, matrix, evaluation, epsilon)
        G += G_j
        occupancy += occupancy_j
    return evaluations, G, occupancy


def assert_same(tasks, matrix, epsilon=0.05):
    expected, G, occupancy = per_task(tasks, matrix, epsilon)
    batch = TaskBatch(tasks)
    for fused in (epsilon, None):  # the gradient in the same call as the solves, or after them
        got = batch.evaluate(matrix, fused)
        for e, g in zip(expected, got):
            assert np.array_equal(e.V, g.V) and np.array_equal(e.C, g.C) and e.W == g.W
        G_b, occupancy_b = batch.gradient(matrix, got, epsilon)
        assert np.array_equal(G_b, G) and np.array_equal(occupancy_b, occupancy)
        assert sum(e.W for e in got) == sum(e.W for e in expected)


@pytest.fixture(scope="module")
def fv2006():
    return [compile_task(Task("fv2006", g)) for g in ("S1", "S7", "S12", "S3")]


@pytest.fixture(scope="module")
def terrain():
    return [compile_task(Task(f"task{i}", "goal", domain_class="terrain")) for i in (1, 2)]


@pytest.mark.parametrize("seed", [0, 1])
def test_one_iteration_is_the_per_task_numbers_on_fv2006(fv2006, seed):
    mask = fv2006[0].registry.action_mask()
    matrix = random_policy(mask, seed) if seed else epsilon_greedy(mask, np.zeros(len(mask), dtype=int), 1.0)
    assert_same(fv2006, matrix)


def test_one_iteration_is_the_per_task_numbers_on_terrain(terrain):
    assert_same(terrain, random_policy(terrain[0].registry.action_mask(), 3), epsilon=0.1)


def test_a_task_given_to_superlu_is_solved_as_on_the_per_task_path():
    # a task whose layout takes SuperLU (as large buildings do) beside a banded one
    sparse, banded = (compile_task(Task(f"task{i}", "goal", 0.9, "terrain")) for i in (1, 2))
    layout.cache[sparse] = dataclasses.replace(layout(sparse), banded=False)  # type: ignore[attr-defined]
    assert not layout(sparse).banded and layout(banded).banded
    assert_same([banded, sparse], random_policy(sparse.registry.action_mask(), 4))


@pytest.mark.parametrize("step", ["paper", "line-search"])
def test_planner_runs_are_the_same_to_the_bit(fv2006, step):
    config = AbsProbPIConfig(max_iterations=12, step=step)
    compiled = absprob_pi_multiple(fv2006, config)
    reference = absprob_pi_multiple(fv2006, config, iteration="per-task")
    assert np.array_equal(compiled.trace, reference.trace) and np.array_equal(compiled.matrix, reference.matrix)
    assert compiled.W == reference.W and compiled.gap == reference.gap and compiled.iterations == reference.iterations
    assert compiled.policy == reference.policy


def test_an_unknown_iteration_is_refused(fv2006):
    with pytest.raises(ParameterError, match="iteration = 'threads' is not a planner iteration"):
        absprob_pi_multiple(fv2006, iteration="threads")


def test_first_use_notice_only_when_the_kernel_cache_is_cold(monkeypatch):
    import io

    from absprob.planning import batch

    for cached, shown in ((False, True), (True, False)):
        monkeypatch.setattr(batch, "kernels_cached", lambda cached=cached: cached)
        stream = io.StringIO()
        assert batch.first_use_notice(stream) is shown
        assert (batch.NOTICE in stream.getvalue()) is shown


def test_the_kernel_is_cached_once_it_ran(fv2006):
    from absprob.planning import batch

    absprob_pi_multiple(fv2006[:1], AbsProbPIConfig(max_iterations=1))
    assert batch.iteration.signatures and batch.kernels_cached()  # cache=True wrote (or read) numba's index


def _same_result(a, b):
    assert np.array_equal(a.matrix, b.matrix) and np.array_equal(a.trace, b.trace)
    assert a.W == b.W and a.iterations == b.iterations and a.converged == b.converged and a.stop == b.stop
    assert a.gap == b.gap and a.policy.to_dict() == b.policy.to_dict()


@pytest.mark.parametrize("config", [AbsProbPIConfig(), AbsProbPIConfig(ties="reverse", max_iterations=60),
                                    AbsProbPIConfig(tolerance=1e-3, patience=3), AbsProbPIConfig(epsilon=0.2, max_iterations=40)])
def test_the_compiled_paper_rule_loop_is_the_python_loop_to_the_bit(fv2006, monkeypatch, config):
    """The paper rule's whole run in one compiled call (batch.paper_rule_run) against the
    loop of absprob_pi_multiple, each iteration its own call: everything it returns."""
    if not TaskBatch(fv2006).fused_loop():
        pytest.skip("this machine's BLAS sums a dot product otherwise: the Python loop is the only one")
    fused = absprob_pi_multiple(fv2006, config)
    monkeypatch.setattr(TaskBatch, "fused_loop", lambda self: False)
    looped = absprob_pi_multiple(fv2006, config)
    _same_result(fused, looped)
    if config.patience == 3:
        assert fused.stop == "patience" and fused.converged


def test_the_compiled_loop_is_not_used_for_sparse_tasks_or_the_line_search(tmp_path):
    from absprob.domains.navigation.generate import building

    path = tmp_path / "big.map"
    path.write_text(building(5000, seed=0, sources=1, targets=0))
    big = compile_task(Task(str(path), "S1"))
    assert not TaskBatch([big]).fused_loop()
    tasks = [compile_task(Task("fv2006", g)) for g in ("S4", "S9")]
    line = absprob_pi_multiple(tasks, AbsProbPIConfig(step="line-search", max_iterations=12))
    per_task = absprob_pi_multiple(tasks, AbsProbPIConfig(step="line-search", max_iterations=12), iteration="per-task")
    _same_result(line, per_task)


def test_ctrl_c_stops_the_compiled_paper_rule_loop_at_its_next_iteration():
    """A run of ten million iterations (hours) interrupted by a SIGALRM handler that raises
    KeyboardInterrupt, as Ctrl-C's does: the compiled loop asks CPython for pending signals
    between iterations, so the run ends with a KeyboardInterrupt (not numba's SystemError)
    long before the timeout."""
    done = interrupted_call(
        "from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi_multiple\n"
        "from absprob.tasks.compiled import Task, compile_task\n"
        "tasks = [compile_task(Task('fv2006', g, 0.95)) for g in ('S1', 'S2')]\n"
        "absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=5))  # compiled (or read from the cache) first\n",
        "absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=10_000_000, gap_tolerance=0.0, patience=10_000_000))",
        "print('interrupted')", timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.strip() == "interrupted"
