"""Transfer to buildings the policies never saw (the tables of docs/transfer.md's "Measurements").

    PYTHONPATH=src python benchmarks/transfer.py --executions 20 --episodes 2000 --out docs/transfer-measurements.json
    PYTHONPATH=src python benchmarks/transfer.py --tables docs/transfer-measurements.json
    PYTHONPATH=src python benchmarks/transfer.py --skip-learning

Knowledge: the 20 source tasks of fv2006 in file order (S1..S20): their own policies
(AbsProb-PI), the generalized policy (AbsProb-PI-multiple on all 20), L25 (δ = 0.25) and LG
(the library of generalized policies, auto rule). Targets: every target of newdomain and of
the buildings of examples/maps/.

Exact (eq. 3): W/W* on every target of the uniform random policy, of the best single library
member (the best of the 20 own policies on that target, paper's uniform fallback), and of the
generalized policy under each fallback; with the coverage of the generalized policy; their mean
per map.
PRQ-learning: c_10 / c_100 / c_K of generalized, LG and L25 for each fallback asked (default:
uniform and nearest), per target (mean over executions) and per map (mean over the targets,
with the stratified bootstrap interval: executions resampled within each target, the targets
kept); per map, the paired differences generalized − LG and generalized − L25 of c_K with the
hierarchical bootstrap interval of absprob.experiments.stats.inference (the targets resampled,
then the executions within each).

``--out`` writes every number (and each execution's c_k) to a JSON file; ``--tables`` prints
the markdown tables of such a file again without running anything (docs/transfer.md's tables
are this output; tests/docs/test_transfer_numbers.py checks them against the file).
Nothing here is tuned: every setting is the paper's or the documented default.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import sys
import time
from pathlib import Path

import numpy as np

from absprob.domains.navigation import load_map
from absprob.experiments.stats.inference import Resampling, paired_difference
from absprob.experiments.stats.significance import stratified_bootstrap_ci
from absprob.experiments.stats.statistics import cumulative_average
from absprob.learning import LearningConfig, run_learning
from absprob.planning import (
    AbsProbPIConfig,
    absprob_pi_multiple,
    build_library,
    evaluate,
    optimal_values,
    plan_own_policies,
)
from absprob.planning.fallback import coverage, with_fallback
from absprob.planning.grouping import group_sources, merge_test_config
from absprob.tasks.compiled import Task, compile_task

ROOT = Path(__file__).resolve().parents[1]
MAPS = ["newdomain"] + [str(p) for p in sorted((ROOT / "examples" / "maps").glob("*.map"))]
METHODS = ("generalized", "LG", "L25")
DIFFERENCES = (("generalized", "LG"), ("generalized", "L25"))
"""The paired comparisons of c_K, method minus comparator."""
FALLBACKS = ("uniform", "existential", "nearest")  # the columns of docs/transfer.md
EXACT = ["random", "best member"] + [f"gen {fb}" for fb in FALLBACKS]
"""The W/W* columns of the exact table."""
PER_MAP = ("per map: the mean over the map's targets of the per-target means, with the stratified bootstrap 95 % "
           "percentile interval (the executions resampled within each target, the targets and the knowledge fixed; "
           "2,000 resamples, seed 0)")


def targets():
    for name in MAPS:
        navmap = load_map(name)
        for goal in navmap.goals_by_role("target"):
            yield compile_task(Task(name, goal.name))


def map_of(target: str) -> str:
    return target.split(":")[0]


def uniform_W(task) -> float:
    """W of the uniform random policy over the available moves."""
    from absprob.planning import evaluate_ground_policy

    P = task.avail.astype(float)
    P[task.terminal] = 0.0
    rows = P.sum(axis=1, keepdims=True)
    return evaluate_ground_policy(task, np.divide(P, rows, out=np.zeros_like(P), where=rows > 0)).W


def knowledge():
    """The policies reused, as one maker per method: fallback -> the method's policies."""
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    own = plan_own_policies(sources)
    generalized = absprob_pi_multiple(sources).policy
    l25 = build_library(sources, 0.25, own_policies=own)
    lg = group_sources(sources, "auto", own_policies=own, test_config=merge_test_config(AbsProbPIConfig()))  # LG's rule
    by_name = {t.name: t for t in sources}
    entered = [e.name for e in l25.entries if e.entered]
    sets = {
        "generalized": lambda fb: [with_fallback(generalized, sources, fb)],
        "LG": lambda fb: [with_fallback(p, [by_name[n] for n in g], fb) for p, g in zip(lg.policies, lg.groups)],
        "L25": lambda fb: [with_fallback(p, [by_name[n]], fb) for p, n in zip(l25.policies, entered)],
    }
    described = {"sources": [t.name for t in sources], "L25": len(l25), "LG groups": [len(g) for g in lg.groups]}
    return sources, own, generalized, sets, described


def exact(tasks, sources, own, generalized) -> dict:
    gen = {fb: with_fallback(generalized, sources, fb) for fb in FALLBACKS}
    out = {}
    for task in tasks:
        W_star = optimal_values(task)[1]
        cov = coverage(gen["uniform"], task)
        values = [uniform_W(task) / W_star, max(evaluate(task, p).W for p in own) / W_star]
        values += [evaluate(task, gen[fb]).W / W_star for fb in FALLBACKS]
        out[task.name] = {"W*": W_star, "unseen": cov.unseen, "abstract states": cov.abstract_states,
                          "unseen visits": cov.unseen_visits, **dict(zip(EXACT, values))}
        print(f"exact: {task.name}", file=sys.stderr, flush=True)
    return out


def learning(tasks, sets, fallback: str, config: LearningConfig, checkpoints, executions: int, seed: int) -> dict:
    """Each execution's c_k: target -> method -> "c_k" -> [one value per execution]."""
    out: dict[str, dict] = {}
    for task in tasks:
        out[task.name] = {}
        for method, make in sets.items():
            result = run_learning(task, make(fallback), config, executions=executions, seed=seed, threads=1)
            c = cumulative_average(result.gains, axis=1)
            out[task.name][method] = {f"c_{k}": [float(v) for v in c[:, k - 1]] for k in checkpoints}
        print(f"learning, {fallback}: {task.name}", file=sys.stderr, flush=True)
    return out


def summarise(runs: dict, checkpoints) -> dict:
    """Per-target means, per-map means with their intervals, and the paired differences of c_K."""
    maps: dict[str, list[str]] = {}
    for name in runs:
        maps.setdefault(map_of(name), []).append(name)
    per_target = {t: {m: {k: float(np.mean(v)) for k, v in cs.items()} for m, cs in ms.items()} for t, ms in runs.items()}
    per_map: dict[str, dict] = {}
    differences: dict[str, dict] = {}
    last = f"c_{checkpoints[-1]}"
    for name, members in maps.items():
        per_map[name] = {}
        for method in METHODS:
            per_map[name][method] = {}
            for k in (f"c_{k}" for k in checkpoints):
                mean, low, high = stratified_bootstrap_ci([np.array(runs[t][method][k]) for t in members])
                per_map[name][method][k] = {"mean": mean, "low": low, "high": high}
        differences[name] = {}
        for a, b in DIFFERENCES:
            d = paired_difference({t: [np.array(runs[t][a][last])] for t in members},
                                  {t: [np.array(runs[t][b][last])] for t in members}, Resampling())
            differences[name][f"{a} - {b}"] = {"estimate": d.estimate, "low": d.low, "high": d.high, "p": d.p,
                                               "positive": d.positive, "targets": len(members), "rule": d.rule}
    return {"per target": per_target, "per map": per_map, "differences": differences}


# -- the tables -------------------------------------------------------------------------------------


def _row(cells) -> str:
    return "| " + " | ".join(str(c) for c in cells) + " |"


def _head(cells) -> list[str]:
    return [_row(cells), "| --- " * len(cells) + "|"]


def exact_tables(data: dict) -> list[str]:
    lines = ["W/W* per target:", "", *_head(["target", "W*", "unseen σ", "unseen visits", *EXACT])]
    for name, t in data["exact"].items():
        lines.append(_row([name, f"{t['W*']:.4f}", f"{t['unseen']}/{t['abstract states']}",
                           f"{100 * t['unseen visits']:.1f} %", *(f"{t[c]:.4f}" for c in EXACT)]))
    lines += ["", "Mean W/W* per map:", "", *_head(["map", *EXACT])]
    for name, means in data["exact per map"].items():
        lines.append(_row([name, *(f"{means[c]:.4f}" for c in EXACT)]))
    return lines


def learning_tables(data: dict) -> list[str]:
    ks = [f"c_{k}" for k in data["settings"]["checkpoints"]]
    columns = [f"{m} {k}" for m in METHODS for k in ks]
    lines: list[str] = []
    for fb, summary in data["learning"].items():
        lines += [f"Fallback {fb}, per map:", "", *_head(["map", *columns])]
        for name, methods in summary["per map"].items():
            lines.append(_row([name, *(f"{c['mean']:.4f} [{c['low']:.4f}, {c['high']:.4f}]"
                                       for m in METHODS for c in (methods[m][k] for k in ks))]))
        lines.append("")
    last = ks[-1]
    lines += [f"Paired differences of {last} per map (method minus comparator; targets resampled):", ""]
    head = ["map", "fallback", "targets"]
    for a, b in DIFFERENCES:
        head += [f"{a} − {b} {last}", "above 0"]
    lines += _head(head)
    for fb, summary in data["learning"].items():
        for name, diffs in summary["differences"].items():
            cells = [name, fb, next(iter(diffs.values()))["targets"]]
            for a, b in DIFFERENCES:
                d = diffs[f"{a} - {b}"]
                cells += [f"{d['estimate']:+.4f} [{d['low']:+.4f}, {d['high']:+.4f}]", f"{d['positive']}/{d['targets']}"]
            lines.append(_row(cells))
    for fb, summary in data["learning"].items():
        lines += ["", f"Per target, fallback {fb}:", "", *_head(["target", *columns])]
        for name, methods in summary["per target"].items():
            lines.append(_row([name, *(f"{methods[m][k]:.4f}" for m in METHODS for k in ks)]))
    return lines


def tables(data: dict) -> str:
    lines = [f"knowledge: {len(data['knowledge']['sources'])} fv2006 sources; |L25| = {data['knowledge']['L25']}, "
             f"LG: {len(data['knowledge']['LG groups'])} groups {data['knowledge']['LG groups']}", "",
             *exact_tables(data)]
    if "learning" in data:
        lines += ["", *learning_tables(data)]
    if "seconds" in data:
        lines += ["", f"{data['seconds']:.0f} s (load average {data['load average']['start']:.1f} at the start, "
                      f"{data['load average']['end']:.1f} at the end)"]
    return "\n".join(lines)


def dumps(data: dict) -> str:
    """JSON with one line per list of numbers (each execution's c_k), so that the file reads and diffs."""
    text = json.dumps(data, indent=1, ensure_ascii=False)
    return re.sub(r"\[\s+([-+0-9.eE,\s]+?)\s+\]", lambda m: "[" + " ".join(m.group(1).split()) + "]", text) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--executions", type=int, default=20)
    parser.add_argument("--episodes", type=int, default=2000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--fallbacks", default="uniform,nearest", help="fallbacks of the learning tables")
    parser.add_argument("--skip-learning", action="store_true")
    parser.add_argument("--out", type=Path, help="write every number to this JSON file")
    parser.add_argument("--tables", type=Path, metavar="JSON", help="print the tables of a file --out wrote; run nothing")
    args = parser.parse_args()
    if args.tables:
        print(tables(json.loads(args.tables.read_text(encoding="utf-8"))))
        return
    start = time.perf_counter()
    load = os.getloadavg()[0]
    sources, own, generalized, sets, described = knowledge()
    tasks = list(targets())
    checkpoints = sorted({k for k in (10, 100, args.episodes) if k <= args.episodes})
    data: dict = {"command": "PYTHONPATH=src python " + " ".join(["benchmarks/transfer.py", *sys.argv[1:]]),
                  "settings": {"executions": args.executions, "episodes": args.episodes, "seed": args.seed,
                               "checkpoints": checkpoints},
                  "knowledge": described, "exact": exact(tasks, sources, own, generalized)}
    rows: dict[str, list[dict]] = {}
    for name, t in data["exact"].items():
        rows.setdefault(map_of(name), []).append(t)
    data["exact per map"] = {name: {c: float(np.mean([t[c] for t in ts])) for c in EXACT} for name, ts in rows.items()}
    if not args.skip_learning:
        config = LearningConfig(episodes=args.episodes)
        data["rules"] = {"per map": PER_MAP}
        data["learning"] = {}
        for fb in args.fallbacks.split(","):
            runs = learning(tasks, sets, fb, config, checkpoints, args.executions, args.seed)
            data["learning"][fb] = {**summarise(runs, checkpoints), "executions": runs}
    data["seconds"] = time.perf_counter() - start
    data["load average"] = {"start": load, "end": os.getloadavg()[0]}
    if args.out:
        args.out.write_text(dumps(data), encoding="utf-8")
    print(tables(data))


if __name__ == "__main__":
    main()
