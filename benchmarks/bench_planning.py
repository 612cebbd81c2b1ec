"""Planning benchmark: AbsProb-PI-multiple on the 20 fv2006 source tasks (target: <= 1 s on
one core), W per task beside the task's own AbsProb-PI policy and W*, and library sizes per δ
over 4 seeded orderings beside the paper's 1, 5, 11, 20. Then the two step rules ("paper" and
"line-search") side by side on fv2006 with 1, 5 and 20 sources and on generated buildings:
objective, Frank-Wolfe gap, iterations, exact evaluations, stop reason, median time and its
ratio to the paper rule's, mean W on the 15 fv2006 targets, and the first iteration at which
line search reaches the paper rule's final objective (goal: <= 30).

    PYTHONPATH=src python benchmarks/bench_planning.py [--repeats 3] [--steps-only]
"""

from __future__ import annotations

import argparse
import importlib
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from absprob.domains.navigation import load_map
from absprob.domains.navigation.generate import building
from absprob.planning.absprob_pi import LINE_SEARCH_GAP_TOLERANCE, AbsProbPIConfig, absprob_pi_multiple
from absprob.planning.evaluation import optimal_values
from absprob.planning.library import build_library, plan_own_policies
from absprob.planning.evaluation import evaluate
from absprob.tasks.compiled import Task, compile_task

absprob_pi_module = importlib.import_module("absprob.planning.absprob_pi")  # the package exports a function of that name
PAPER_SIZES = {0.0: 1, 0.25: 5, 0.5: 11, 1.0: 20}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--steps-only", action="store_true", help="only the comparison of the step rules")
    args = parser.parse_args()
    if args.steps_only:
        step_rules(repeats=args.repeats)
        return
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
    step_rules()


def step_rules(building_sizes: tuple[int, ...] = (300, 1000, 3000), repeats: int = 3) -> None:
    """Both step rules on the same tasks, side by side: each run ``repeats`` times, the median
    time and the ratio of the medians (line search / paper). ``evals``: exact evaluations of
    Σ_j W_j (one sparse solve per task each). ``stop``: gap (gap / objective <= the gap
    tolerance), patience, stuck (no damped step raises Σ_j W_j) or cap (max_iterations)."""
    fv = load_map("fv2006")
    sources = [compile_task(Task("fv2006", g.name)) for g in fv.goals_by_role("source")]
    targets = [compile_task(Task("fv2006", g.name)) for g in fv.goals_by_role("target")]
    cases = [(f"fv2006 n={n}", sources[:n], True) for n in (1, 5, 20)]
    print(f"\nload average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} (2 cores)")
    with tempfile.TemporaryDirectory() as folder:
        for size in building_sizes:
            path = Path(folder) / f"building{size}.map"
            path.write_text(building(size, seed=0, sources=5, targets=0))
            cases.append((f"building {size} n=5", [compile_task(Task(str(path), f"S{i}")) for i in range(1, 6)], False))
        print(f"\n{'case':<20} {'step':<12} {'objective':>11} {'gap':>9} {'gap/obj':>8} {'iter':>5} {'evals':>6} "
              f"{'stop':>9} {'time s':>7} {'ratio':>6} {'W targets':>10} {'reaches':>8}")
        for label, tasks, transfer in cases:
            absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=1))  # layouts outside the timing
            paper_objective, paper_seconds = float("nan"), float("nan")
            for step in ("paper", "line-search"):
                config = AbsProbPIConfig(step=step)
                times = []
                for _ in range(repeats):
                    start = time.perf_counter()
                    r = absprob_pi_multiple(tasks, config)
                    times.append(time.perf_counter() - start)
                seconds = statistics.median(times)
                evals = count_evaluations(tasks, config)
                w_targets = np.mean([evaluate(t, r.policy).W for t in targets]) if transfer else float("nan")
                if step == "paper":
                    paper_objective, paper_seconds, reaches, ratio = r.objective, seconds, "-", "-"
                else:
                    hit = np.flatnonzero(r.trace >= paper_objective)
                    reaches = str(int(hit[0])) if len(hit) else "never"
                    ratio = f"{seconds / paper_seconds:.2f}"
                print(f"{label:<20} {step:<12} {r.objective:>11.6f} {r.gap:>9.2e} {r.gap / r.objective:>8.1e} "
                      f"{r.iterations:>5d} {evals:>6d} {stop_reason(r, config):>9} {seconds:>7.2f} {ratio:>6} "
                      f"{w_targets:>10.4f} {reaches:>8}")
    print(f"\nload average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


def count_evaluations(tasks, config: AbsProbPIConfig) -> int:
    """Exact evaluations of Σ_j W_j in one run (the planner's solves, counted through its module
    on the per-task path, which gives the same run as the compiled one)."""
    calls = [0]
    original = absprob_pi_module.evaluate_matrix

    def counted(*args, **kwargs):
        calls[0] += 1
        return original(*args, **kwargs)

    absprob_pi_module.evaluate_matrix = counted
    try:
        absprob_pi_multiple(tasks, config, iteration="per-task")
    finally:
        absprob_pi_module.evaluate_matrix = original
    return calls[0] // len(tasks)


def stop_reason(r, config: AbsProbPIConfig) -> str:
    tolerance = config.gap_tolerance if config.gap_tolerance is not None else (
        LINE_SEARCH_GAP_TOLERANCE if config.step == "line-search" else 0.0)
    if not r.converged:
        return "cap"
    if tolerance > 0 and r.gap <= tolerance * abs(r.objective):
        return "gap"
    last = config.patience
    if len(r.trace) > last and max(r.trace[-last:]) <= max(r.trace[:-last]) + config.tolerance:
        return "patience"
    return "stuck"


if __name__ == "__main__":
    main()
