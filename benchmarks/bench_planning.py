"""Planning benchmark: AbsProb-PI-multiple on the 20 fv2006 source tasks (target: <= 1 s on
one core), W per task beside the task's own AbsProb-PI policy and W*, and library sizes per δ
over 4 seeded orderings beside the paper's 1, 5, 11, 20.

    PYTHONPATH=src python benchmarks/bench_planning.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

import numpy as np

from absprob.domains.navigation import load_map
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi_multiple
from absprob.planning.evaluation import optimal_values
from absprob.planning.library import build_library, plan_own_policies
from absprob.planning.evaluation import evaluate
from absprob.tasks import Task, compile_task

PAPER_SIZES = {0.0: 1, 0.25: 5, 0.5: 11, 1.0: 20}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    goals = [g.name for g in load_map("fv2006").goals_by_role("source")]
    tasks = [compile_task(Task("fv2006", g)) for g in goals]
    absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=1))  # warm every task layout outside the timing
    times = []
    for _ in range(args.repeats):
        start = time.perf_counter()
        result = absprob_pi_multiple(tasks)
        times.append(time.perf_counter() - start)
    print(f"AbsProb-PI-multiple, 20 fv2006 source tasks: median {statistics.median(times):.3f} s over "
          f"{args.repeats} runs (min {min(times):.3f}, max {max(times):.3f}); {result.iterations} iterations, "
          f"converged={result.converged}; sum of W: start {result.trace[0]:.6f}, stop {result.objective:.6f}")
    own = plan_own_policies(tasks)
    print(f"\n{'task':<12} {'W generalized':>14} {'W own':>9} {'W*':>9} {'gen/W*':>7} {'own/W*':>7}")
    for task, W, pi in zip(tasks, result.W, own):
        w_own, w_star = evaluate(task, pi).W, optimal_values(task)[1]
        print(f"{task.name:<12} {W:>14.4f} {w_own:>9.4f} {w_star:>9.4f} {W / w_star:>7.3f} {w_own / w_star:>7.3f}")
    print("\nlibrary sizes after 20 source tasks, 4 orderings (seeds 0-3)")
    print(f"{'delta':>6} {'sizes':>16} {'mean':>6} {'paper':>6}")
    for delta, paper in PAPER_SIZES.items():
        sizes = []
        for seed in range(4):
            order = np.random.default_rng(seed).permutation(len(tasks))
            res = build_library([tasks[i] for i in order], delta, own_policies=[own[i] for i in order])
            sizes.append(len(res))
        print(f"{delta:>6.2f} {str(sizes):>16} {np.mean(sizes):>6.2f} {paper:>6}")


if __name__ == "__main__":
    main()
