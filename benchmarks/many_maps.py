"""Knowledge from many maps: the generalized policy planned over fv2006's 20 sources and the
sources of 30 generated buildings, beside fv2006's alone, on maps neither saw (docs/many-maps.md).

    PYTHONPATH=src python benchmarks/many_maps.py [--seeds 20] [--out docs/many-maps/measurement.json]

The two policies are the committed files docs/many-maps/fv2006.json and
fv2006-30-buildings.json (``absprob plan``'s defaults, fallback ``nearest``); their planning
times are the ones ``absprob plan`` printed, kept beside them as .log files. Targets: MiniGrid's
goal G of the imported layouts of FAMILIES at the layout seeds 0..seeds-1 (seeds below 100 only:
the seeds from 100 up are kept for held-out work), and every target goal of the shipped maps
fv2006 and newdomain. Per target the exact W/W* (eq. 3, ``evaluate`` against
``optimal_values``); per family the mean of each policy and of the paired difference
many-maps − fv2006 alone, each with a 95 % t interval over the targets (SciPy). Nothing is tuned.
"""

from __future__ import annotations

import argparse
import json
import re
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy import stats

from absprob.domains.navigation import load_map
from absprob.planning import evaluate, optimal_values
from absprob.tasks.compiled import Task, compile_task
from absprob.tasks.policies import AbstractPolicy

ROOT = Path(__file__).resolve().parents[1]
FOLDER = ROOT / "docs" / "many-maps"
POLICIES = {"fv2006 alone": "fv2006", "many maps": "fv2006-30-buildings"}
FAMILIES = ["MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N6-v0", "MiniGrid-LockedRoom-v0", "MiniGrid-DoorKey-8x8-v0"]
SHIPPED = ["fv2006", "newdomain"]
MAX_SEED = 100  # layout seeds from here up are never looked at


def planning_seconds(log: Path) -> float:
    """The planning time ``absprob plan`` printed: 'AbsProb-PI-multiple on N source tasks: ...; 1.58 s,'."""
    match = re.search(r"; ([0-9.]+) s, sum of W", log.read_text(encoding="utf-8"))
    assert match, f"{log}: no planning time"
    return float(match.group(1))


def ratios(policies: dict[str, AbstractPolicy], ref: str, goals: list[str]) -> list[dict[str, float]]:
    rows = []
    for goal in goals:
        task = compile_task(Task(ref, goal))
        W_star = optimal_values(task)[1]
        rows.append({name: evaluate(task, p).W / W_star for name, p in policies.items()})
    return rows


def interval(values: list[float]) -> tuple[float, float, float]:
    """Mean and its 95 % t interval (the mean twice when there is one value)."""
    x = np.asarray(values, dtype=float)
    mean = float(x.mean())
    if len(x) < 2 or float(x.std()) == 0.0:
        return mean, mean, mean
    low, high = stats.t.interval(0.95, len(x) - 1, loc=mean, scale=stats.sem(x))
    return mean, float(low), float(high)


def summary(rows: list[dict[str, float]]) -> dict:
    names = list(POLICIES)
    out = {"targets": len(rows)}
    for name in names:
        out[name] = interval([r[name] for r in rows])
    out["difference"] = interval([r["many maps"] - r["fv2006 alone"] for r in rows])
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20, help="MiniGrid layout seeds 0..N-1 per family (N <= 100)")
    parser.add_argument("--out", default=str(FOLDER / "measurement.json"), help="write every number here")
    args = parser.parse_args()
    if not 1 <= args.seeds <= MAX_SEED:
        parser.error(f"--seeds must lie in 1..{MAX_SEED}: the seeds from {MAX_SEED} up are kept unseen")
    from absprob.domains.navigation.minigrid import import_minigrid

    start = time.perf_counter()
    policies = {name: AbstractPolicy.load(FOLDER / f"{stem}.json") for name, stem in POLICIES.items()}
    planning = {name: {"sources": len(p.metadata["source_tasks"]),
                       "seconds": planning_seconds(FOLDER / f"{POLICIES[name]}.log")} for name, p in policies.items()}
    per_target: dict[str, list[dict]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        for env_id in FAMILIES:
            per_target[env_id] = []
            for seed in range(args.seeds):
                path = Path(tmp) / f"{env_id}-{seed}.map"
                path.write_text(import_minigrid(env_id, seed))
                goals = [g.name for g in load_map(str(path)).goals]
                for goal, row in zip(goals, ratios(policies, str(path), goals)):
                    per_target[env_id].append({"seed": seed, "goal": goal, **row})
    for name in SHIPPED:
        goals = [g.name for g in load_map(name).goals_by_role("target")]
        per_target[name] = [{"goal": g, **row} for g, row in zip(goals, ratios(policies, name, goals))]
    families = {family: summary(rows) for family, rows in per_target.items()}
    families["MiniGrid, all four"] = summary([r for f in FAMILIES for r in per_target[f]])
    seconds = time.perf_counter() - start
    print(table(families, planning))
    print(f"\n{seconds:.0f} s")
    data = {"command": f"PYTHONPATH=src python benchmarks/many_maps.py --seeds {args.seeds}", "seeds": args.seeds,
            "planning": planning, "families": families, "per_target": per_target, "seconds": round(seconds, 1)}
    Path(args.out).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    print(f"written to {args.out}")


def table(families: dict, planning: dict) -> str:
    """The markdown table of docs/many-maps.md."""
    shown = lambda m: f"{m[0]:.3f} [{m[1]:.3f}, {m[2]:.3f}]"  # noqa: E731
    lines = ["| targets | n | W/W* fv2006 alone | W/W* many maps | many maps − fv2006 alone |",
             "| --- | --- | --- | --- | --- |"]
    for family, s in families.items():
        lines.append(f"| {family} | {s['targets']} | {shown(s['fv2006 alone'])} | {shown(s['many maps'])} | "
                     f"{s['difference'][0]:+.3f} [{s['difference'][1]:+.3f}, {s['difference'][2]:+.3f}] |")
    lines.append("")
    lines += [f"planning {name}: {p['sources']} sources, {p['seconds']:.2f} s" for name, p in planning.items()]
    return "\n".join(lines)


if __name__ == "__main__":
    main()
