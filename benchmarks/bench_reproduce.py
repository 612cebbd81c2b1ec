"""End-to-end reproduction speed beside the machine's limit, measured in one run.

    PYTHONPATH=src python benchmarks/bench_reproduce.py [--jobs 2] [--paper]

1. The bare numba ε-greedy Q-learning loop (benchmarks/bench_learning.py) on fv2006 T1, one
   core: the limit of this design is jobs × its rate. Then the same loop in ``jobs`` processes
   at once: what share of that limit the machine itself gives to as many copies of it.
2. The quick scale, warm (a first quick run into another folder compiles or loads the kernels
   in the workers first): target <= 15 s.
3. A full resume of that folder (every cell reused): target <= 2 s.
4. With --paper, the paper scale from scratch: its steps/s against jobs × the bare loop
   (target >= 70 %; about 40 s on 2 idle cores); the time until every policy was planned (the
   cells are learned beside the planning from the first second, so the rest of the run is
   not "the learning phase"); the learning's own rate, its steps over the workers' summed wall
   time in the cells, against one core's bare loop (target >= 85 %), and against the bare loop
   run on the cells' own targets, each weighted by the steps learned on it (newdomain's
   larger tasks run the bare loop slower than fv2006's T1: the limit of the same work); then a
   full resume of it (target <= 1 s). The load average is printed at the start and after each
   paper-scale run.
5. With --paper-methods, the paper scale again with the paper's methods only (LG, our
   extension, left out of Figs. 10-12), the same way: the ratio no rule of LG's can beat.
6. With --lg-tests N, the paper scale again with LG's merge tests planned on N iterations
   (``[knowledge] group_test_iterations``; 0: each test the union's full plan, the rule before
   LG's budget; LG's numbers change with it), the same way.
7. With --orderings N, the paper scale again with N orderings of the sources (the same
   executions spread over them: docs/reproduction-20 has 20), beside the first paper run:
   target <= 2.5 x its time.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_learning import bare_q_learning  # noqa: E402

from absprob.experiments.run.config import is_grouped, scale_config  # noqa: E402
from absprob.experiments.run.runner import reproduce  # noqa: E402
from absprob.learning import LearningConfig, task_arrays  # noqa: E402
from absprob.learning.rng import seed_states  # noqa: E402
from absprob.tasks.compiled import Task, compile_task  # noqa: E402


def bare_rate(repeats: int = 5, episodes: int = 2000, map_name: str = "fv2006", goal: str = "T1") -> float:
    """Steps per second of the bare loop on one core (median over repeats) on one task."""
    task = compile_task(Task(map_name, goal))
    env, c = task_arrays(task), LearningConfig()

    def once() -> tuple[int, float]:
        Q = np.zeros((env.n_states, env.n_moves))
        start = time.perf_counter()
        steps = bare_q_learning(env.R, env.terminal, env.b0_cum, env.moves_ptr, env.moves, env.T_ptr, env.T_next,
                                env.T_cum, env.n_moves, episodes, c.horizon, c.mu, c.gamma, c.epsilon,
                                seed_states(0, 1)[0], Q)
        return steps, time.perf_counter() - start

    once()  # compile or load
    return statistics.median(s / t for s, t in (once() for _ in range(repeats)))


def _bare_rate_of_one(_: int) -> float:
    return bare_rate(repeats=3)


def together_rate(jobs: int) -> float:
    """Steps per second of ``jobs`` bare loops run at the same time in as many processes (the
    sum of their medians)."""
    import concurrent.futures
    import multiprocessing

    with concurrent.futures.ProcessPoolExecutor(jobs, mp_context=multiprocessing.get_context("spawn")) as pool:
        list(pool.map(_bare_rate_of_one, range(jobs)))  # compile or load in each process first
        return sum(pool.map(_bare_rate_of_one, range(jobs)))


def timed(scale: str, out: Path, jobs: int, paper_methods: bool = False, lg_tests: int | None = None,
          orderings: int | None = None):
    config = scale_config(scale)
    if orderings is not None:
        config = replace(config, knowledge=replace(config.knowledge, orderings=orderings))
    if paper_methods:
        config = without_lg(config)
    if lg_tests is not None:
        config = replace(config, knowledge=replace(config.knowledge, group_test_iterations=lg_tests))
    start = time.perf_counter()
    summary = reproduce(config, out, jobs=jobs, progress=False)
    return time.perf_counter() - start, summary


def without_lg(config):
    """The configuration with LG and LG<k> removed from every experiment's methods."""
    figures = {f: getattr(config, f) for f in ("fig10", "fig11", "fig12")}
    return replace(config, **{f: replace(e, methods=tuple(m for m in e.methods if not is_grouped(m)))
                              for f, e in figures.items()})


def same_targets_rate(summary) -> float:
    """One core's bare-loop rate on the run's own work: the steps of its computed cells over
    the time the bare loop takes for as many steps on each cell's target (median of 3 runs each)."""
    steps: dict[tuple[str, str], int] = {}
    for cell, result in summary.results.items():
        target = (summary.config.experiment_named(cell.experiment).record.map, cell.target)
        steps[target] = steps.get(target, 0) + result.steps
    seconds = sum(n / bare_rate(repeats=3, map_name=m, goal=g) for (m, g), n in steps.items())
    return sum(steps.values()) / seconds


def paper_run(label: str, out: Path, jobs: int, bare: float, paper_methods: bool, lg_tests: int | None = None,
              orderings: int | None = None) -> float:
    """One paper-scale run from scratch and its full resume, printed; returns the run's time."""
    limit = jobs * bare
    seconds, summary = timed("paper", out, jobs, paper_methods, lg_tests, orderings)
    took = seconds
    rate = summary.steps / seconds
    print(f"{label}: {seconds:.1f} s, {summary.steps / 1e9:.2f} G steps, {rate / 1e6:.1f} M steps/s = "
          f"{rate / limit:.0%} of {jobs} x the bare loop (target >= 70 %)")
    per_core = summary.steps / summary.learning_seconds
    same = same_targets_rate(summary)
    print(f"  every policy planned after {summary.planning_seconds:.1f} s ({summary.planning_seconds / seconds:.0%} of "
          f"the run, cells learned beside it); the learning {summary.learning_seconds:.1f} worker-seconds at "
          f"{per_core / 1e6:.1f} M steps/s per worker = {per_core / bare:.0%} of the bare loop on fv2006 T1 "
          f"(target >= 85 %), {per_core / same:.0%} of the bare loop on the cells' own targets "
          f"({same / 1e6:.1f} M steps/s); the run {rate / (jobs * same):.0%} of {jobs} x the latter")
    seconds, summary = timed("paper", out, jobs, paper_methods, lg_tests, orderings)
    print(f"{label}, full resume: {seconds:.2f} s (target <= 1 s); {summary.reused} cells reused")
    print(f"  load average now: {load()} (2 cores)")
    return took


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--paper", action="store_true", help="also run the paper scale from scratch (minutes)")
    parser.add_argument("--paper-methods", action="store_true",
                        help="also run the paper scale with the paper's methods only (no LG), from scratch")
    parser.add_argument("--orderings", type=int, metavar="N",
                        help="also run the paper scale with N orderings, from scratch, beside the first paper run")
    parser.add_argument("--lg-tests", type=int, metavar="N",
                        help="also run the paper scale with LG's merge tests on N iterations (0: full plans), from scratch")
    args = parser.parse_args()
    print(f"load average at the start: {load()} (2 cores)")
    bare = bare_rate()
    limit = args.jobs * bare
    print(f"bare numba loop: {bare / 1e6:.1f} M steps/s on one core; limit with {args.jobs} jobs: {limit / 1e6:.1f} M steps/s")
    if args.jobs > 1:
        together = together_rate(args.jobs)
        print(f"  {args.jobs} bare loops at once: {together / 1e6:.1f} M steps/s = {together / limit:.0%} of the limit "
              f"(what the machine gives {args.jobs} copies of the loop)")
    with tempfile.TemporaryDirectory() as folder:
        timed("quick", Path(folder) / "warm-up", args.jobs)
        seconds, summary = timed("quick", Path(folder) / "quick", args.jobs)
        print(f"quick scale, warm: {seconds:.1f} s (target <= 15 s); {summary.computed} cells, {summary.steps / 1e6:.0f} M "
              f"steps, {summary.steps / seconds / 1e6:.1f} M steps/s = {summary.steps / seconds / limit:.0%} of the limit "
              f"(planning {summary.planning_seconds:.1f} s)")
        seconds, summary = timed("quick", Path(folder) / "quick", args.jobs)
        print(f"quick scale, full resume: {seconds:.2f} s (target <= 2 s); {summary.reused} cells reused, "
              f"{summary.computed} computed")
        first = None
        if args.paper:
            first = paper_run("paper scale", Path(folder) / "paper", args.jobs, bare, paper_methods=False)
        if args.paper_methods:
            paper_run("paper scale, the paper's methods (no LG)", Path(folder) / "paper-methods", args.jobs, bare,
                      paper_methods=True)
        if args.lg_tests is not None:
            paper_run(f"paper scale, LG's merge tests on {args.lg_tests} iterations", Path(folder) / "lg-tests",
                      args.jobs, bare, paper_methods=False, lg_tests=args.lg_tests)
        if args.orderings is not None:
            more = paper_run(f"paper scale with {args.orderings} orderings", Path(folder) / "orderings", args.jobs, bare,
                             paper_methods=False, orderings=args.orderings)
            if first is not None:
                print(f"  {args.orderings} orderings: {more / first:.2f} x the paper scale's run (target <= 2.5)")


if __name__ == "__main__":
    main()
