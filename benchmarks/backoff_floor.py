"""The back-off floor: does a back-off (``nearest`` and its variants) ever lower a target's exact
W below the paper's ``uniform`` back-off, on layouts no rule here was worked out on?

    PYTHONPATH=src python benchmarks/backoff_floor.py --set development > benchmarks/backoff_floor-development.txt
    PYTHONPATH=src python benchmarks/backoff_floor.py --set held-out > benchmarks/backoff_floor-held-out.txt

Knowledge: the generalized policy of fv2006's 20 sources (AbsProb-PI-multiple, defaults), as
benchmarks/bench_fallback.py plans it. Targets, per layout: MiniGrid's goal ``G`` and up to
``--targets`` (10) targets drawn on its rooms (``import_minigrid``, no hallway rule), for every
registered MiniGrid id that imports with a goal tile (MiniGrid 3.2.0: 35 ids; an id's layouts
smaller than 10 free room cells get as many targets as they have); and the ``T1..T10`` targets of
seeded generated buildings (``generate.building``). Per target, the exact W under ``uniform`` and
under each other back-off; the drop is W(uniform) − W(back-off).

The sets, fixed before the first measurement (no seed of 100 or above is ever used):

* development: MiniGrid layout seeds 0-49; buildings of seeds 20-39;
* held out: MiniGrid layout seeds 50-99; buildings of seeds 60-79.

Building sizes: ``80 + 20 * (seed % 17)`` cells (80 to 400, as bench_fallback's).

The rule judged by: **no target's W under the back-off falls more than 0.01 below its W under
``uniform``** (0 targets lowered by more than TOLERANCE), per set; a back-off that meets it
should also raise some targets (by more than TOLERANCE). Rules are worked out looking at the
development set only; the held-out set is measured once, after, and reported as it comes out.

Prints, per generator (MiniGrid id; "building" for the generated ones): layouts, targets, and per
back-off the targets lowered by more than 0.01, the largest drop and where it is, the targets
raised by more than 0.01 and the mean change W(back-off) − W(uniform); last, the same over every
target. ``--json FILE`` writes every target's W.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
import warnings
from pathlib import Path

from absprob.domains.navigation import load_map
from absprob.domains.navigation.generate import building
from absprob.planning import absprob_pi_multiple, evaluate
from absprob.planning.fallback import with_fallback
from absprob.tasks.compiled import Task, compile_task

TOLERANCE = 0.01
TARGETS = 10
SETS = {"development": (range(0, 50), range(20, 40)), "held-out": (range(50, 100), range(60, 80))}


def building_cells(seed: int) -> int:
    return 80 + 20 * (seed % 17)


def minigrid_ids() -> list[str]:
    """Every registered MiniGrid id (MiniGrid's own entry points) whose seed-0 layout imports with a goal tile."""
    import gymnasium as gym
    import minigrid  # noqa: F401  (registers the ids)
    from absprob.domains.navigation.minigrid import import_rule, make_minigrid, read_layout

    out = []
    for env_id in sorted(e for e, s in gym.registry.items() if e.startswith("MiniGrid-")):
        entry = gym.registry[env_id].entry_point
        if not (isinstance(entry, str) and entry.startswith("minigrid")):
            continue
        try:
            layout = read_layout(make_minigrid(env_id), 0)
        except Exception:  # the WFC ids: cannot be made without their extra
            continue
        if layout.goal is not None and import_rule(layout).goals:
            out.append(env_id)
    return out


def minigrid_maps(env_id: str, seeds: range, tmp: Path):
    """(label, path) of each layout of ``env_id`` at ``seeds`` that imports with its goal tile."""
    from absprob.domains.navigation.minigrid import import_rule, make_minigrid, map_text, read_layout

    env = make_minigrid(env_id)
    for seed in seeds:
        layout = read_layout(env, seed)
        imported = import_rule(layout)
        if not imported.goals:
            continue
        free = sum(r.count(".") for r in imported.rows) - 1
        text = map_text(layout, min(TARGETS, max(free, 0)))
        path = tmp / f"{env_id}-{seed}.map"
        path.write_text(text)
        yield f"seed {seed}", path


def building_maps(seeds: range, tmp: Path):
    for seed in seeds:
        cells = building_cells(seed)
        path = tmp / f"building{cells}s{seed}.map"
        path.write_text(building(cells, seed, sources=0, targets=TARGETS))
        yield f"building({cells}, seed={seed})", path


def measure(policies: dict, maps) -> list[dict]:
    rows = []
    for label, path in maps:
        for goal in load_map(str(path)).goals:
            task = compile_task(Task(str(path), goal.name))
            rows.append({"layout": label, "target": goal.name,
                         **{fb: evaluate(task, p).W for fb, p in policies.items()}})
    return rows


def report(generator: str, rows: list[dict], fallbacks: list[str]) -> list[str]:
    cells = [generator, str(len({r["layout"] for r in rows})), str(len(rows))]
    for fb in fallbacks[1:]:
        drops = [(r["uniform"] - r[fb], r) for r in rows]
        worst, where = max(drops, key=lambda d: d[0]) if drops else (0.0, None)
        lowered = sum(d > TOLERANCE for d, _ in drops)
        raised = sum(d < -TOLERANCE for d, _ in drops)
        mean = -sum(d for d, _ in drops) / len(drops) if drops else 0.0
        cells += [f"{lowered}/{len(rows)}", f"{worst:+.4f}",
                  f"{where['layout']} {where['target']}" if where is not None and worst > TOLERANCE else "",
                  f"{raised}/{len(rows)}", f"{mean:+.4f}"]
    return cells


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--set", choices=sorted(SETS), required=True)
    parser.add_argument("--fallbacks", default="uniform,nearest,nearest-strict,nearest-blend",
                        help="comma-separated; uniform first")
    parser.add_argument("--ids", default="", help="only these MiniGrid ids (comma-separated; default all)")
    parser.add_argument("--no-buildings", action="store_true")
    parser.add_argument("--json", type=Path, help="write every target's W here")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")
    fallbacks = args.fallbacks.split(",")
    assert fallbacks[0] == "uniform"
    start = time.perf_counter()
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    generalized = absprob_pi_multiple(sources).policy
    policies = {fb: with_fallback(generalized, sources, fb) for fb in fallbacks}
    layout_seeds, building_seeds = SETS[args.set]
    ids = args.ids.split(",") if args.ids else minigrid_ids()
    header = ["generator", "layouts", "targets"]
    for fb in fallbacks[1:]:
        header += [f"lowered {fb}", f"largest drop {fb}", "where", f"raised {fb}", f"mean change {fb}"]
    print(f"\n{args.set}: layout seeds {layout_seeds.start}-{layout_seeds.stop - 1}, "
          f"building seeds {building_seeds.start}-{building_seeds.stop - 1}\n")
    print("| " + " | ".join(header) + " |\n" + "| --- " * len(header) + "|", flush=True)
    everything: dict[str, list[dict]] = {}
    with tempfile.TemporaryDirectory() as tmp:
        groups = [(env_id, lambda e=env_id: minigrid_maps(e, layout_seeds, Path(tmp))) for env_id in ids]
        if not args.no_buildings:
            groups.append(("building", lambda: building_maps(building_seeds, Path(tmp))))
        for generator, maps in groups:
            rows = everything[generator] = measure(policies, maps())
            print("| " + " | ".join(report(generator, rows, fallbacks)) + " |", flush=True)
    every = [r for rows in everything.values() for r in rows]
    print()
    for fb in fallbacks[1:]:
        drops = [r["uniform"] - r[fb] for r in every]
        lowered = sum(d > TOLERANCE for d in drops)
        raised = sum(d < -TOLERANCE for d in drops)
        print(f"{args.set}, {fb}: lowers {lowered}/{len(drops)} targets by more than {TOLERANCE}, "
              f"largest drop {max(drops):+.4f}; raises {raised}/{len(drops)} by more than {TOLERANCE}, "
              f"largest gain {-min(drops):+.4f}, mean change {-sum(drops) / len(drops):+.5f}")
    if args.json:
        args.json.write_text(json.dumps(everything, indent=1))
    print(f"\n{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
