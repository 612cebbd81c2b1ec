"""Compile time of tasks and the abstract-state counts of the shipped maps.

Run: python benchmarks/bench_compile.py [--repeats 5]

Prints the median wall time to compile every task of fv2006 (20 sources + 15 targets) and of
newdomain (10 targets), and the number of ground and abstract states under both readings of
the variables (object identity and existential), over the sources, over all tasks of a map,
and of the sources and targets together across both maps. Then compiles the 20 source tasks of
generated buildings (absprob.domains.navigation.generate) of 300 to 10,000 cells and fits the
growth exponent of compile time in the number of cells (targets: 20 tasks on the 10,000-cell
building in <= 10 s, exponent <= 1.05). These are CPU seconds of the process (on an idle
machine the same as wall time; on a shared one, wall time is CPU time stretched by the load).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from absprob.domains.navigation import NAVIGATION, load_map, parse_map
from absprob.domains.navigation.generate import building
from absprob.tasks.compiled import AbstractRegistry, Task, compile_task


def compile_all(map_name: str, goals: list[str], registry: AbstractRegistry, existential: bool) -> float:
    start = time.perf_counter()
    for g in goals:
        compile_task(Task(map_name, g), existential=existential, registry=registry)
    return time.perf_counter() - start


def buildings(repeats: int, sizes: tuple[int, ...] = (300, 1000, 3000, 10000)) -> None:
    """Median time to compile the 20 source tasks of generated buildings, and its growth."""
    print(f"{'cells':>7} {'doors':>6} {'20 tasks (CPU s)':>17} {'ms a task':>10}")
    cells, medians = [], []
    with tempfile.TemporaryDirectory() as folder:
        for size in sizes:
            path = Path(folder) / f"building{size}.map"
            path.write_text(building(size, seed=0, sources=20, targets=0))
            navmap = parse_map(path.read_text())
            goals = [g.name for g in navmap.goals_by_role("source")]
            times = []
            for _ in range(max(1, repeats // 2)):  # CPU time of this process: what a shared machine's load leaves alone
                start = time.process_time()
                compile_all(str(path), goals, AbstractRegistry(NAVIGATION), False)
                times.append(time.process_time() - start)
            cells.append(len(navmap.cells))
            medians.append(statistics.median(times))
            print(f"{cells[-1]:>7d} {len(navmap.doors):>6d} {medians[-1]:>17.3f} {1000 * medians[-1] / len(goals):>10.1f}")
    slope = np.polyfit(np.log(cells), np.log(medians), 1)[0]
    print(f"compile time grows as S^{slope:.3f} (target <= 1.05); 20 tasks on {cells[-1]} cells: "
          f"{medians[-1]:.2f} s of CPU (target <= 10 s)")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    fv, nd = load_map("fv2006"), load_map("newdomain")
    sources = [g.name for g in fv.goals_by_role("source")]
    fv_all = [g.name for g in fv.goals]
    nd_all = [g.name for g in nd.goals]
    buildings(args.repeats)
    print(f"\nfv2006: {len(fv.cells)} ground states; newdomain: {len(nd.cells)} ground states")
    for map_name, goals in (("fv2006", fv_all), ("newdomain", nd_all)):
        times = [compile_all(map_name, goals, AbstractRegistry(NAVIGATION), False) for _ in range(args.repeats)]
        med = statistics.median(times)
        print(f"compile {len(goals)} tasks of {map_name}: median {med:.3f} s ({1000 * med / len(goals):.1f} ms a task)")
    print("\nabstract states     object identity   existential")
    for label, groups in (
        ("fv2006 20 sources", [("fv2006", sources)]),
        ("fv2006 all 35", [("fv2006", fv_all)]),
        ("newdomain all 10", [("newdomain", nd_all)]),
        ("both maps, 45 tasks", [("fv2006", fv_all), ("newdomain", nd_all)]),
    ):
        counts = []
        for existential in (False, True):
            registry = AbstractRegistry(NAVIGATION, existential)
            for map_name, goals in groups:
                compile_all(map_name, goals, registry, existential)
            counts.append(len(registry))
        print(f"{label:20s} {counts[0]:>15d} {counts[1]:>13d}")
    # how many abstract states of newdomain's targets were never seen in fv2006's sources
    for existential in (False, True):
        registry = AbstractRegistry(NAVIGATION, existential)
        compile_all("fv2006", sources, registry, existential)
        seen = len(registry)
        compile_all("newdomain", nd_all, registry, existential)
        print(f"newdomain abstract states unseen in the 20 sources ({'existential' if existential else 'identity'}): "
              f"{len(registry) - seen}")


if __name__ == "__main__":
    main()
