"""The fallbacks of unseen abstract states on buildings no policy saw: how often each one
lowers W below the paper's uniform fallback, and by how much (the tables of docs/transfer.md).

    PYTHONPATH=src python benchmarks/bench_fallback.py [--targets 10]

Knowledge: the generalized policy of fv2006's 20 sources (AbsProb-PI-multiple, defaults).
Targets: the target goals of seeded generated buildings (domains/navigation/generate.py) of
80 to 400 cells, in two sets: the buildings the rule of ``nearest`` was worked out on
("development") and buildings of other seeds, looked at only after ("held out"). Per building,
the mean exact W of each fallback; per fallback, how many targets it lowers by more than 0.01
below ``uniform`` and its largest drop. Then the same W/W* per target of the shipped maps of
docs/transfer.md (newdomain, examples/maps/*), which the rule was not worked out on. About
20 s on an idle machine.

    PYTHONPATH=src python benchmarks/bench_fallback.py --minigrid [--targets 10]

instead measures imported MiniGrid layouts (docs/minigrid.md; needs the extra
``absprob[minigrid]``): per layout of MINIGRID (chosen before the first run), MiniGrid's goal G
and ``--targets`` drawn targets; per fallback the mean exact W/W*, the targets it lowers by
more than 0.01 below ``uniform`` and its largest drop in W.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

from absprob.domains.navigation.generate import building
from absprob.domains.navigation import load_map
from absprob.planning import absprob_pi_multiple, evaluate, optimal_values
from absprob.planning.fallback import with_fallback
from absprob.tasks.compiled import Task, compile_task

DEVELOPMENT = [(80, 0), (120, 1), (200, 2), (300, 3), (150, 4), (100, 5), (400, 6), (250, 7)]
HELD_OUT = [(90, 11), (140, 12), (220, 13), (320, 14), (180, 15), (110, 16)]
ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ["newdomain"] + [str(p) for p in sorted((ROOT / "examples" / "maps").glob("*.map"))]
FALLBACKS = ("uniform", "existential", "nearest")  # the tables of docs/transfer.md
TOLERANCE = 0.01  # a drop below uniform that counts as lowering W
# (environment id, layout seed, hallway rule): the multi-room generators, seeds 0 and 1 of the two
# the MiniGrid example learns on, and the hallway rule where a generator has hallways
MINIGRID = [("MiniGrid-FourRooms-v0", 0, False), ("MiniGrid-FourRooms-v0", 1, False),
            ("MiniGrid-MultiRoom-N6-v0", 0, False), ("MiniGrid-MultiRoom-N6-v0", 1, False),
            ("MiniGrid-LockedRoom-v0", 0, False), ("MiniGrid-LockedRoom-v0", 0, True),
            ("MiniGrid-KeyCorridorS6R3-v0", 0, False), ("MiniGrid-KeyCorridorS6R3-v0", 0, True),
            ("MiniGrid-Playground-v0", 0, False), ("MiniGrid-DoorKey-16x16-v0", 0, False)]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--targets", type=int, default=10, help="target goals per building")
    parser.add_argument("--minigrid", action="store_true", help="measure imported MiniGrid layouts instead")
    args = parser.parse_args()
    start = time.perf_counter()
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    generalized = absprob_pi_multiple(sources).policy
    policies = {fb: with_fallback(generalized, sources, fb) for fb in FALLBACKS}
    if args.minigrid:
        minigrid_table(policies, args.targets)
        print(f"\n{time.perf_counter() - start:.0f} s")
        return
    with tempfile.TemporaryDirectory() as tmp:
        for label, buildings in (("development", DEVELOPMENT), ("held out", HELD_OUT)):
            print(f"\n{label}\n\n| building | targets | " + " | ".join(f"mean W {fb}" for fb in FALLBACKS)
                  + " | largest drop existential | largest drop nearest |")
            print("| --- " * (4 + len(FALLBACKS)) + "|")
            drops: dict[str, list[float]] = {fb: [] for fb in FALLBACKS}
            for cells, seed in buildings:
                path = Path(tmp) / f"b{cells}s{seed}.map"
                path.write_text(building(cells, seed, sources=0, targets=args.targets))
                W = {fb: [] for fb in FALLBACKS}
                for g in range(1, args.targets + 1):
                    task = compile_task(Task(str(path), f"T{g}"))
                    for fb, policy in policies.items():
                        W[fb].append(evaluate(task, policy).W)
                worst = {}
                for fb in FALLBACKS:
                    d = [u - w for u, w in zip(W["uniform"], W[fb])]
                    drops[fb].extend(d)
                    worst[fb] = max(d)
                means = " | ".join(f"{sum(W[fb]) / len(W[fb]):.4f}" for fb in FALLBACKS)
                print(f"| building({cells}, seed={seed}) | {args.targets} | {means} | "
                      f"{worst['existential']:+.4f} | {worst['nearest']:+.4f} |")
            print()
            for fb in FALLBACKS[1:]:
                lowered = sum(d > TOLERANCE for d in drops[fb])
                print(f"{label}, {fb}: lowers {lowered}/{len(drops[fb])} targets by more than {TOLERANCE} "
                      f"({100 * lowered / len(drops[fb]):.0f} %), largest drop {max(drops[fb]):+.4f}")
    print("\nshipped maps: W/W* (exact)\n\n| target | " + " | ".join(f"gen {fb}" for fb in FALLBACKS) + " |")
    print("| --- " * (1 + len(FALLBACKS)) + "|")
    for name in SHIPPED:
        for goal in load_map(name).goals_by_role("target"):
            task = compile_task(Task(name, goal.name))
            W_star = optimal_values(task)[1]
            print(f"| {task.name} | " + " | ".join(f"{evaluate(task, policies[fb]).W / W_star:.4f}" for fb in FALLBACKS) + " |")
    print(f"\n{time.perf_counter() - start:.0f} s")


def minigrid_table(policies: dict, targets: int) -> None:
    """The table of docs/transfer.md's imported MiniGrid layouts."""
    from absprob.domains.navigation.minigrid import import_minigrid

    print("\n| layout | targets | " + " | ".join(f"W/W* {fb}" for fb in FALLBACKS)
          + " | lowered existential | lowered nearest | largest drop existential | largest drop nearest |")
    print("| --- " * (6 + len(FALLBACKS)) + "|")
    drops: dict[str, list[float]] = {fb: [] for fb in FALLBACKS}
    with tempfile.TemporaryDirectory() as tmp:
        for env_id, seed, corridors in MINIGRID:
            text = import_minigrid(env_id, seed, targets, corridors)
            path = Path(tmp) / f"{env_id}-{seed}-{int(corridors)}.map"
            path.write_text(text)
            W: dict[str, list[float]] = {fb: [] for fb in FALLBACKS}
            ratio: dict[str, list[float]] = {fb: [] for fb in FALLBACKS}
            goals = load_map(str(path)).goals
            for goal in goals:
                task = compile_task(Task(str(path), goal.name))
                W_star = optimal_values(task)[1]
                for fb, policy in policies.items():
                    W[fb].append(evaluate(task, policy).W)
                    ratio[fb].append(W[fb][-1] / W_star)
            cells = []
            for fb in FALLBACKS[1:]:
                d = [u - w for u, w in zip(W["uniform"], W[fb])]
                drops[fb].extend(d)
                cells.append((sum(x > TOLERANCE for x in d), max(d)))
            means = " | ".join(f"{sum(ratio[fb]) / len(ratio[fb]):.4f}" for fb in FALLBACKS)
            label = f"{env_id} seed {seed}" + (" corridors" if corridors else "")
            print(f"| {label} | {len(goals)} | {means} | " + " | ".join(f"{n}/{len(goals)}" for n, _ in cells)
                  + " | " + " | ".join(f"{m:+.4f}" for _, m in cells) + " |")
    print()
    for fb in FALLBACKS[1:]:
        lowered = sum(d > TOLERANCE for d in drops[fb])
        print(f"MiniGrid layouts, {fb}: lowers {lowered}/{len(drops[fb])} targets by more than {TOLERANCE} "
              f"({100 * lowered / len(drops[fb]):.0f} %), largest drop {max(drops[fb]):+.4f}")


if __name__ == "__main__":
    main()
