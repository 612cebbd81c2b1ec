"""Transfer to buildings the policies never saw (the tables of docs/transfer.md).

    PYTHONPATH=src python benchmarks/transfer.py [--executions 20] [--episodes 2000] [--skip-learning]

Knowledge: the 20 source tasks of fv2006 in file order (S1..S20): their own policies
(AbsProb-PI), the generalized policy (AbsProb-PI-multiple on all 20), L25 (δ = 0.25) and LG
(the library of generalized policies, auto rule). Targets: every target of newdomain and of
the buildings of examples/maps/.

Table 1, exact (eq. 3): W/W* on every target of the uniform random policy, of the best single
library member (the best of the 20 own policies on that target, paper's uniform fallback), and
of the generalized policy under each fallback; with the coverage of the generalized policy.
Table 2: PRQ-learning c_10 / c_100 / c_K of generalized, LG and L25 (mean over executions) for
each fallback asked (default: uniform and nearest).
Nothing here is tuned: every setting is the paper's or the documented default.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from absprob.domains.navigation import load_map
from absprob.experiments.stats.significance import stratified_bootstrap_ci
from absprob.experiments.stats.statistics import cumulative_average
from absprob.tasks.fallback_names import FALLBACKS
from absprob.learning import LearningConfig, run_learning
from absprob.planning import (
    absprob_pi_multiple,
    build_library,
    evaluate,
    optimal_values,
    plan_own_policies,
)
from absprob.planning.fallback import coverage, with_fallback
from absprob.planning.grouping import group_sources
from absprob.tasks.compiled import Task, compile_task

ROOT = Path(__file__).resolve().parents[1]
MAPS = ["newdomain"] + [str(p) for p in sorted((ROOT / "examples" / "maps").glob("*.map"))]


def targets():
    for name in MAPS:
        navmap = load_map(name)
        for goal in navmap.goals_by_role("target"):
            yield compile_task(Task(name, goal.name))


def uniform_W(task) -> float:
    """W of the uniform random policy over the available moves."""
    from absprob.planning import evaluate_ground_policy

    P = task.avail.astype(float)
    P[task.terminal] = 0.0
    rows = P.sum(axis=1, keepdims=True)
    return evaluate_ground_policy(task, np.divide(P, rows, out=np.zeros_like(P), where=rows > 0)).W


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--executions", type=int, default=20)
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fallbacks", default="uniform,nearest", help="fallbacks of Table 2")
    parser.add_argument("--skip-learning", action="store_true")
    args = parser.parse_args()
    start = time.perf_counter()
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    own = plan_own_policies(sources)
    generalized = absprob_pi_multiple(sources).policy
    l25 = build_library(sources, 0.25, own_policies=own)
    lg = group_sources(sources, "auto", own_policies=own)
    by_name = {t.name: t for t in sources}
    entered = [e.name for e in l25.entries if e.entered]
    sets = {
        "generalized": lambda fb: [with_fallback(generalized, sources, fb)],
        "LG": lambda fb: [with_fallback(p, [by_name[n] for n in g], fb) for p, g in zip(lg.policies, lg.groups)],
        "L25": lambda fb: [with_fallback(p, [by_name[n]], fb) for p, n in zip(l25.policies, entered)],
    }
    print(f"knowledge: 20 fv2006 sources; |L25| = {len(l25)}, LG: {len(lg)} groups {[len(g) for g in lg.groups]} "
          f"({time.perf_counter() - start:.1f} s)\n")
    tasks = list(targets())
    gen = {fb: with_fallback(generalized, sources, fb) for fb in FALLBACKS}

    print("Table 1: W/W* (exact)")
    cols = ["random", "best member"] + [f"gen {fb}" for fb in FALLBACKS]
    print(f"| target | W* | unseen σ | unseen visits | {' | '.join(cols)} |")
    print("| --- " * (4 + len(cols)) + "|")
    rows: dict[str, list[list[float]]] = {}
    for task in tasks:
        W_star = optimal_values(task)[1]
        cov = coverage(gen["uniform"], task)
        values = [uniform_W(task) / W_star, max(evaluate(task, p).W for p in own) / W_star]
        values += [evaluate(task, gen[fb]).W / W_star for fb in FALLBACKS]
        rows.setdefault(task.name.split(":")[0], []).append(values)
        print(f"| {task.name} | {W_star:.4f} | {cov.unseen}/{cov.abstract_states} | {100 * cov.unseen_visits:.1f} % | "
              + " | ".join(f"{v:.4f}" for v in values) + " |")
    print("\nmean W/W* per map")
    print(f"| map | {' | '.join(cols)} |")
    print("| --- " * (1 + len(cols)) + "|")
    for name, values in rows.items():
        print(f"| {name} | " + " | ".join(f"{v:.4f}" for v in np.mean(values, axis=0)) + " |")
    if args.skip_learning:
        return

    config = LearningConfig(episodes=args.episodes)
    checkpoints = [k for k in (10, 100, args.episodes) if k <= args.episodes]
    for fb in args.fallbacks.split(","):
        print(f"\nTable 2: PRQ-learning, fallback {fb}: c_k (mean over {args.executions} executions)")
        print("| target | " + " | ".join(f"{m} c_{k}" for m in sets for k in checkpoints) + " |")
        print("| --- " * (1 + len(sets) * len(checkpoints)) + "|")
        runs: dict[str, list[list[np.ndarray]]] = {}  # map -> per target, per column: c_k of every execution
        for task in tasks:
            columns = []
            for make in sets.values():
                result = run_learning(task, make(fb), config, executions=args.executions, seed=args.seed, threads=1)
                c = cumulative_average(result.gains, axis=1)
                columns += [c[:, k - 1] for k in checkpoints]
            runs.setdefault(task.name.split(":")[0], []).append(columns)
            print(f"| {task.name} | " + " | ".join(f"{v.mean():.4f}" for v in columns) + " |", flush=True)
        print("\nmean over the targets of each map [stratified bootstrap 95% CI]")
        print("| map | " + " | ".join(f"{m} c_{k}" for m in sets for k in checkpoints) + " |")
        print("| --- " * (1 + len(sets) * len(checkpoints)) + "|")
        for name, per_target in runs.items():
            cells = [stratified_bootstrap_ci([t[j] for t in per_target]) for j in range(len(per_target[0]))]
            print(f"| {name} | " + " | ".join(f"{m:.4f} [{lo:.4f}, {hi:.4f}]" for m, lo, hi in cells) + " |")
    print(f"\n{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
