"""The compiled banded LU (planning.bandlu) beside LAPACK's, measured side by side in one run.

    PYTHONPATH=src python benchmarks/bench_bandlu.py [--repeats 9]

1. One task's system filled, factorised and solved for V and C, on fv2006 and on generated
   buildings, by LAPACK's dgbtrf/dgbtrs (called from numba, as the planner did) and by
   planning.bandlu, alternating; medians of the repeats, each of many calls. The results are
   compared bit for bit first.
2. One AbsProb-PI-multiple iteration of 10 fv2006 sources (TaskBatch.evaluate with the
   gradient), with the compiled factorisation on and off.
3. The W of 25 greedy policies (what each learning cell evaluates): evaluate_ground_policy one
   by one against evaluation.ground_values.
4. Whole paper-rule plans (200 iterations) of 2 and 10 fv2006 sources: the loop in Python (one
   compiled call per iteration) against batch.paper_rule_run (the run in one call).
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np
from numba import njit

from absprob.domains.navigation.generate import building
from absprob.learning import LearningConfig
from absprob.learning.run import run_learning
from absprob.planning import bandlu, lapack
from absprob.planning.absprob_pi import epsilon_greedy
from absprob.planning.batch import TaskBatch
from absprob.planning.evaluation import evaluate_ground_policy, ground_values, layout, task_part
from absprob.planning.kernels import system_values
from absprob.tasks.compiled import Task, compile_task


@njit(cache=True)
def _lapack_loop(k, data, band_row, band_col, n, kl, ku, ldab, R, b0, dgbtrf, dgbtrs):
    for _ in range(k):
        band = np.zeros(ldab * n)
        for q in range(data.shape[0]):
            band[band_row[q] + ldab * band_col[q]] = data[q]
        piv = np.empty(n, dtype=np.int32)
        lapack.gbtrf(dgbtrf, band, n, kl, ku, ldab, piv)
        x, y = R.copy(), b0.copy()
        lapack.gbtrs(dgbtrs, np.uint8(lapack.PLAIN), band, n, kl, ku, ldab, piv, x)
        lapack.gbtrs(dgbtrs, np.uint8(lapack.TRANSPOSED), band, n, kl, ku, ldab, piv, y)
    return x, y


@njit(cache=True)
def _compiled_loop(k, data, band_row, band_col, n, kl, ku, ldab, R, b0, l_pos, l_count, u_pos, u_count):
    for _ in range(k):
        band = np.zeros(ldab * n)
        for q in range(data.shape[0]):
            band[band_row[q] + ldab * band_col[q]] = data[q]
        piv = np.empty(n, dtype=np.int32)
        bandlu.factor(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count)
        x, y = R.copy(), b0.copy()
        bandlu.solve(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count, x)
        bandlu.solve_transposed(band, n, kl, ku, ldab, piv, l_pos, l_count, u_pos, u_count, y)
    return x, y


def side_by_side(first, second, repeats: int) -> tuple[float, float]:
    """Medians (seconds) of the two calls, alternating."""
    a, b = [], []
    for _ in range(repeats):
        for out, call in ((a, first), (b, second)):
            start = time.perf_counter()
            call()
            out.append(time.perf_counter() - start)
    return statistics.median(a), statistics.median(b)


def factorisation_rows(repeats: int) -> None:
    cases = [("fv2006 S1", compile_task(Task("fv2006", "S1")))]
    import tempfile
    from pathlib import Path

    folder = Path(tempfile.mkdtemp())
    for cells in (300, 1000):
        path = folder / f"b{cells}.map"
        path.write_text(building(cells, seed=0, sources=1, targets=0))
        cases.append((f"building {cells} cells", compile_task(Task(str(path), "S1"))))
    print("| case | states | kl, ku | LAPACK ms | compiled ms | ratio |")
    print("| --- | --- | --- | --- | --- | --- |")
    for label, task in cases:
        lay = layout(task)
        if not lay.banded:
            print(f"| {label} | {task.n_states} | sparse LU (not banded) | | | |")
            continue
        mask = task.registry.action_mask()
        matrix = epsilon_greedy(mask, np.zeros(len(mask), dtype=int), 1.0)
        data = system_values(matrix, task_part(task))
        n, kl, ku = task.n_states, lay.kl, lay.ku
        ldab = 2 * kl + ku + 1
        common = (data, lay.band_row, lay.band_col, n, kl, ku, ldab, lay.R_ordered, lay.b0_ordered)
        work = bandlu.workspace(n, kl, ku)
        theirs = _lapack_loop(1, *common, lapack.DGBTRF, lapack.DGBTRS)
        mine = _compiled_loop(1, *common, *work)
        same = all(np.array_equal(p.view(np.int64), q.view(np.int64)) for p, q in zip(theirs, mine))
        calls = max(20, int(20000 / n))
        t_lapack, t_mine = side_by_side(lambda: _lapack_loop(calls, *common, lapack.DGBTRF, lapack.DGBTRS),
                                        lambda: _compiled_loop(calls, *common, *work), repeats)
        print(f"| {label} | {n} | {kl}, {ku} | {1e3 * t_lapack / calls:.4f} | {1e3 * t_mine / calls:.4f} | "
              f"{t_lapack / t_mine:.2f}{'' if same else ' (bits differ!)'} |")


def iteration_row(repeats: int) -> None:
    tasks = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 11)]
    batch = TaskBatch(tasks)
    mask = tasks[0].registry.action_mask()
    matrix = epsilon_greedy(mask, np.zeros(len(mask), dtype=int), 1.0)
    compiled = batch.compiled_lu.copy()
    off = np.zeros_like(compiled)

    def run(flags):
        def call():
            batch.compiled_lu = flags
            for _ in range(50):
                batch.evaluate(matrix, 0.05)
        return call

    run(compiled)()
    run(off)()
    t_lapack, t_mine = side_by_side(run(off), run(compiled), repeats)
    batch.compiled_lu = compiled
    print(f"one planner iteration, 10 fv2006 sources: LAPACK {1e3 * t_lapack / 50:.3f} ms, "
          f"compiled {1e3 * t_mine / 50:.3f} ms, ratio {t_lapack / t_mine:.2f}")


def greedy_row(repeats: int) -> None:
    task = compile_task(Task("fv2006", "T1"))
    P = run_learning(task, None, LearningConfig(episodes=200), executions=25, seed=0, threads=1).greedy_move_probabilities()
    ground_values(task, P)
    t_one, t_all = side_by_side(lambda: [evaluate_ground_policy(task, p).W for p in P], lambda: ground_values(task, P),
                                repeats)
    print(f"W of 25 greedy policies (fv2006 T1): one by one {1e3 * t_one / 25:.3f} ms each, "
          f"ground_values {1e3 * t_all / 25:.3f} ms each, ratio {t_one / t_all:.2f}")


def plan_rows(repeats: int) -> None:
    from absprob.planning.absprob_pi import absprob_pi_multiple

    fused = TaskBatch.fused_loop
    for n in (2, 10):
        tasks = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, n + 1)]

        def python_loop():
            TaskBatch.fused_loop = lambda self: False
            try:
                return absprob_pi_multiple(tasks)
            finally:
                TaskBatch.fused_loop = fused

        same = np.array_equal(python_loop().matrix, absprob_pi_multiple(tasks).matrix)
        t_python, t_call = side_by_side(python_loop, lambda: absprob_pi_multiple(tasks), max(3, repeats // 3))
        print(f"a paper-rule plan of {n} fv2006 sources: the loop in Python {1e3 * t_python:.1f} ms, "
              f"one compiled call {1e3 * t_call:.1f} ms, ratio {t_python / t_call:.2f}"
              f"{'' if same else ' (results differ!)'}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    import os

    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores); "
          f"compiled LU gives LAPACK's bits here: {bandlu.matches_lapack()}")
    factorisation_rows(args.repeats)
    iteration_row(args.repeats)
    greedy_row(args.repeats)
    plan_rows(args.repeats)
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
