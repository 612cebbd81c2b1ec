"""End-to-end reproduction speed beside the machine's limit, measured in one run.

    PYTHONPATH=src python benchmarks/bench_reproduce.py [--jobs 2] [--paper]

1. The bare numba ε-greedy Q-learning loop (benchmarks/bench_learning.py) on fv2006 T1, one
   core: the limit of this design is jobs × its rate. Then the same loop in ``jobs`` processes
   at once: what share of that limit the machine itself gives to as many copies of it.
2. The quick scale, warm (a first quick run into another folder compiles or loads the kernels
   in the workers first): target <= 15 s.
3. A full resume of that folder (every cell reused): target <= 2 s.
4. With --paper, the paper scale from scratch: its steps/s against jobs × the bare loop
   (target >= 70 %; about 40 s on 2 idle cores), split into planning (own and generalized
   policies, LG's groupings, libraries) and learning (the cells), with the learning phase's
   own steps/s against the limit; then a full resume of it (target <= 1 s). The load average
   is printed at the start and after each paper-scale run.
5. With --paper-methods, the paper scale again with the paper's methods only (LG, our
   extension, left out of Figs. 10-12), the same way: the ratio no rule of LG's can beat.
6. With --lg-tests N, the paper scale again with LG's merge tests planned on N iterations
   (``[knowledge] group_test_iterations``; 0: each test the union's full plan, the rule before
   LG's budget; LG's numbers change with it), the same way.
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


def bare_rate(repeats: int = 5, episodes: int = 2000) -> float:
    """Steps per second of the bare loop on one core (median over repeats)."""
    task = compile_task(Task("fv2006", "T1"))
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


def timed(scale: str, out: Path, jobs: int, paper_methods: bool = False, lg_tests: int | None = None):
    config = scale_config(scale)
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


def paper_run(label: str, out: Path, jobs: int, limit: float, paper_methods: bool, lg_tests: int | None = None) -> None:
    seconds, summary = timed("paper", out, jobs, paper_methods, lg_tests)
    rate = summary.steps / seconds
    learning = seconds - summary.planning_seconds
    print(f"{label}: {seconds:.1f} s, {summary.steps / 1e9:.2f} G steps, {rate / 1e6:.1f} M steps/s = "
          f"{rate / limit:.0%} of {jobs} x the bare loop (target >= 70 %)")
    print(f"  planning {summary.planning_seconds:.1f} s ({summary.planning_seconds / seconds:.0%} of the run); "
          f"learning {learning:.1f} s at {summary.steps / learning / 1e6:.1f} M "
          f"steps/s = {summary.steps / learning / limit:.0%} of the limit")
    seconds, summary = timed("paper", out, jobs, paper_methods, lg_tests)
    print(f"{label}, full resume: {seconds:.2f} s (target <= 1 s); {summary.reused} cells reused")
    print(f"  load average now: {load()} (2 cores)")


def load() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--paper", action="store_true", help="also run the paper scale from scratch (minutes)")
    parser.add_argument("--paper-methods", action="store_true",
                        help="also run the paper scale with the paper's methods only (no LG), from scratch")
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
        if args.paper:
            paper_run("paper scale", Path(folder) / "paper", args.jobs, limit, paper_methods=False)
        if args.paper_methods:
            paper_run("paper scale, the paper's methods (no LG)", Path(folder) / "paper-methods", args.jobs, limit,
                      paper_methods=True)
        if args.lg_tests is not None:
            paper_run(f"paper scale, LG's merge tests on {args.lg_tests} iterations", Path(folder) / "lg-tests",
                      args.jobs, limit, paper_methods=False, lg_tests=args.lg_tests)


if __name__ == "__main__":
    main()
