"""One AbsProb-PI-multiple iteration (every task's evaluation and Σ_j G_j at one policy): the
per-task path (a Python call per task for LAPACK) against the compiled one (planning.batch),
side by side in one process, on fv2006 with 1, 5 and 20 sources and on a generated
3,000-cell building with 5 sources. Each repeat times ``--iterations`` iterations of each
path, the two paths alternating, so that both see the same load; the table gives the median
wall time per iteration, per task and iteration, and the ratio of the medians (per-task /
compiled), in wall time and in this process's CPU time (the steadier of the two on a loaded
machine). Both paths' numbers are checked equal to the bit first.

    PYTHONPATH=src python benchmarks/bench_iteration.py [--repeats 9] [--iterations 20] [--runs 3]
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from absprob.domains.navigation import load_map
from absprob.domains.navigation.generate import building
from absprob.planning.absprob_pi import absprob_pi_multiple, epsilon_greedy, gradient
from absprob.planning.batch import TaskBatch
from absprob.planning.evaluation import evaluate_matrix, layout
from absprob.tasks.compiled import Task, compile_task

EPSILON = 0.05


def per_task(tasks, matrix):
    evaluations = [evaluate_matrix(t, matrix) for t in tasks]
    G, occupancy = np.zeros(matrix.shape), np.zeros(len(matrix))
    for task, evaluation in zip(tasks, evaluations):
        G_j, occupancy_j = gradient(task, matrix, evaluation, EPSILON)
        G += G_j
        occupancy += occupancy_j
    return evaluations, G


def compiled(batch, matrix):
    evaluations = batch.evaluate(matrix, EPSILON)
    return evaluations, batch.gradient(matrix, evaluations, EPSILON)[0]


def policy(mask):
    """The policy after the planner's first update from uniform: ε-greedy on a fixed α*."""
    best = np.argmax(mask * np.random.default_rng(0).random(mask.shape), axis=1)
    return epsilon_greedy(mask, best, EPSILON)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=9)
    parser.add_argument("--iterations", type=int, default=20)
    parser.add_argument("--runs", type=int, default=3)
    args = parser.parse_args()
    fv = [compile_task(Task("fv2006", g.name)) for g in load_map("fv2006").goals_by_role("source")]
    cases = [(f"fv2006 n={n}", fv[:n]) for n in (1, 5, 20)]
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "building3000.map"
        path.write_text(building(3000, seed=0, sources=5, targets=0))
        cases.append(("building 3000 n=5", [compile_task(Task(str(path), f"S{i}")) for i in range(1, 6)]))
        print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores)")
        print(f"\n{'case':<19} {'solver':<7} {'per-task ms':>12} {'compiled ms':>12} {'ms per task':>15} {'ratio':>6} "
              f"{'CPU ratio':>9}")
        for label, tasks in cases:
            mask = tasks[0].registry.action_mask()
            matrix = policy(mask)
            batch = TaskBatch(tasks)
            old, new = per_task(tasks, matrix), compiled(batch, matrix)  # also compiles outside the timing
            assert all(np.array_equal(a.V, b.V) and np.array_equal(a.C, b.C) and a.W == b.W for a, b in zip(old[0], new[0]))
            assert np.array_equal(old[1], new[1])
            times: dict[str, list[float]] = {"per-task": [], "compiled": []}
            cpu: dict[str, list[float]] = {"per-task": [], "compiled": []}
            for _ in range(args.repeats):
                for name, run in (("per-task", lambda: per_task(tasks, matrix)), ("compiled", lambda: compiled(batch, matrix))):
                    start, start_cpu = time.perf_counter(), time.process_time()
                    for _ in range(args.iterations):
                        run()
                    times[name].append((time.perf_counter() - start) / args.iterations)
                    cpu[name].append((time.process_time() - start_cpu) / args.iterations)
            a, b = statistics.median(times["per-task"]), statistics.median(times["compiled"])
            cpu_ratio = statistics.median(cpu["per-task"]) / statistics.median(cpu["compiled"])
            solver = "banded" if all(layout(t).banded for t in tasks) else "splu"
            print(f"{label:<19} {solver:<7} {a * 1e3:>12.3f} {b * 1e3:>12.3f} "
                  f"{a * 1e3 / len(tasks):>7.3f}/{b * 1e3 / len(tasks):<7.3f} {a / b:>6.2f} {cpu_ratio:>9.2f}")
    runs: dict[str, list[float]] = {"per-task": [], "compiled": []}
    for _ in range(args.runs):
        for name in runs:
            start = time.perf_counter()
            result = absprob_pi_multiple(fv, iteration=name)
            runs[name].append(time.perf_counter() - start)
    a, b = statistics.median(runs["per-task"]), statistics.median(runs["compiled"])
    print(f"\nAbsProb-PI-multiple, 20 fv2006 sources, {result.iterations} iterations: per-task {a:.3f} s, "
          f"compiled {b:.3f} s (medians of {args.runs}), ratio {a / b:.2f}")
    print(f"\nload average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
