"""How planning and learning time grow with the number of sources, targets, executions and the
building's size, on seeded generated buildings (domains/navigation/generate.py), and what a
cluster of N workers would take for a population study built from these costs.

    PYTHONPATH=src python benchmarks/bench_growth.py [--sizes 300,1000,3000,10000] [--sources 1,5,20,100]
        [--iterations 10] [--episodes 2000] [--executions 5] [--repeats 3]

Every time is this process's CPU time (time.process_time, one thread), the median over
``--repeats``: on a shared machine CPU time is steadier than wall time and is what a worker
of a cluster would spend. Planning: one AbsProb-PI-multiple iteration over n sources (the
planner runs at most ``max_iterations`` = 200 of them, so a plan costs at most 200 × this),
on a building of 1,000 cells for n up to 100, and with 5 sources for the sizes. Learning: one
execution of Q-learning (PRQ-learning's cost per step is within 20 % of it, docs/learning.md)
of ``--episodes`` episodes on target T1 of each size (``--executions`` in one call, as a cell
runs its block); its cost grows as targets × executions
× episodes × steps per episode, each factor measured or counted, not assumed.

The population estimate: a study of B buildings at the paper's scale has, per building, the
paper scale's cells (1,100) and planning (own policies, 80 generalized policies, LG's unions);
the per-cell costs measured here give the CPU seconds, spread over N workers with no
speed-up assumed beyond N (each building's cells are independent; the planning of one
building is a chain of rounds, so a building never finishes sooner than its planning alone).
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from absprob.domains.navigation.generate import building
from absprob.experiments.run.cells import all_cells, implied_work
from absprob.experiments.run.config import scale_config
from absprob.learning import LearningConfig, run_learning
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi_multiple
from absprob.tasks.compiled import Task, compile_task


def cpu(function, repeats: int) -> float:
    """Median CPU seconds of ``function()`` over ``repeats`` (after one untimed call)."""
    function()
    times = []
    for _ in range(repeats):
        start = time.process_time()
        function()
        times.append(time.process_time() - start)
    return statistics.median(times)


def plan_iteration(tasks, iterations: int, repeats: int) -> float:
    """CPU seconds of one AbsProb-PI-multiple iteration over ``tasks`` (the plan's cost at
    ``iterations`` iterations, patience off, divided by them)."""
    config = AbsProbPIConfig(max_iterations=iterations, patience=iterations + 1)
    return cpu(lambda: absprob_pi_multiple(tasks, config), repeats) / iterations


def learning_cost(task, episodes: int, executions: int, repeats: int) -> tuple[float, float]:
    """(CPU seconds per execution of ``episodes`` episodes, mean steps per episode), over
    ``executions`` executions in one call, as a cell runs them."""
    config = LearningConfig(episodes=episodes)
    steps: list[float] = []

    def once() -> None:
        result = run_learning(task, None, config, executions=executions, seed=0, threads=1)
        steps.append(float(result.steps.sum()) / (episodes * executions))
    return cpu(once, repeats) / executions, steps[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="300,1000,3000,10000")
    parser.add_argument("--sources", default="1,5,20,100")
    parser.add_argument("--iterations", type=int, default=10)
    parser.add_argument("--episodes", type=int, default=2000, help="episodes per execution (the paper's K)")
    parser.add_argument("--executions", type=int, default=5)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--workers", default="2,8,32,128", help="cluster sizes N of the population estimate")
    args = parser.parse_args()
    sizes = [int(x) for x in args.sizes.split(",")]
    counts = [int(x) for x in args.sources.split(",")]
    args.workers = [int(x) for x in args.workers.split(",")]
    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    with tempfile.TemporaryDirectory() as folder:
        def map_of(cells: int, sources: int) -> str:
            path = Path(folder) / f"b{cells}-{sources}.map"
            if not path.exists():
                path.write_text(building(cells, seed=0, sources=sources, targets=1))
            return str(path)

        per_task_iteration: dict[int, float] = {}
        print("\nplanning: one AbsProb-PI-multiple iteration, CPU ms (a plan: at most 200 iterations)")
        print(f"{'building':>9} {'sources':>8} {'states':>7} {'ms/iteration':>13} {'ms/(iteration x source)':>24}")
        big = map_of(1000, max(counts))
        for n in counts:
            tasks = [compile_task(Task(big, f"S{i}")) for i in range(1, n + 1)]
            t = plan_iteration(tasks, args.iterations, args.repeats)
            print(f"{1000:>9} {n:>8} {tasks[0].n_states:>7} {1e3 * t:>13.2f} {1e3 * t / n:>24.3f}", flush=True)
        for cells in sizes:
            path = map_of(cells, 5)
            tasks = [compile_task(Task(path, f"S{i}")) for i in range(1, 6)]
            t = plan_iteration(tasks, args.iterations, args.repeats)
            per_task_iteration[cells] = t / 5
            print(f"{cells:>9} {5:>8} {tasks[0].n_states:>7} {1e3 * t:>13.2f} {1e3 * t / 5:>24.3f}", flush=True)

        print(f"\nlearning: one execution of {args.episodes} episodes of Q-learning on T1 (of {args.executions} in one "
              "call), CPU")
        print(f"{'building':>9} {'states':>7} {'steps/episode':>14} {'us/step':>8} {'ms/episode':>11}")
        per_step: dict[int, tuple[float, float]] = {}
        for cells in sizes:
            task = compile_task(Task(map_of(cells, 5), "T1"))
            seconds, steps = learning_cost(task, args.episodes, args.executions, args.repeats)
            per_step[cells] = (seconds / (args.episodes * steps), steps)
            print(f"{cells:>9} {task.n_states:>7} {steps:>14.1f} {1e6 * per_step[cells][0]:>8.3f} "
                  f"{1e3 * seconds / args.episodes:>11.3f}", flush=True)
        population(sizes, per_step, per_task_iteration, args.workers)
    print(f"\nload average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def population(sizes: list[int], per_step: dict[int, tuple[float, float]], per_task_iteration: dict[int, float],
               workers: list[int], buildings: int = 30) -> None:
    """CPU hours of one building at the paper scale and wall hours of ``buildings`` of them on
    N workers, from the measured costs (see the module docstring)."""
    config = scale_config("paper")
    cells = all_cells(config)
    episodes = sum(c.executions * c.episodes for c in cells)
    _, task_iterations, _ = implied_work(config)  # own + generalized policies at their iteration cap
    print(f"\npopulation study of {buildings} buildings at the paper scale ({len(cells)} cells, {episodes:,} episodes, "
          f"{task_iterations:,} planning iterations x tasks per building at the cap of 200, LG counted as one plan per (ordering, n), its trial unions aside); "
          f"wall hours on N workers = {buildings} x CPU hours / N")
    print(f"{'building':>9} {'steps/episode':>14} {'CPU h learning':>15} {'CPU h planning':>15} "
          + " ".join(f"{f'N={n}':>8}" for n in workers))
    for cells_ in sizes:
        seconds_per_step, steps = per_step[cells_]
        learning = episodes * steps * seconds_per_step / 3600
        planning = task_iterations * per_task_iteration[cells_] / 3600
        print(f"{cells_:>9} {steps:>14.1f} {learning:>15.2f} {planning:>15.2f} "
              + " ".join(f"{buildings * (learning + planning) / n:>8.2f}" for n in workers))


if __name__ == "__main__":
    main()
