"""Time and memory of ``absprob map check`` as the map grows (it should be linear in its size).

Run: python benchmarks/bench_map_check.py [--sides 500,1000,2000] [--repeats 3]

For each side n, writes an n x n map (a single room closed by walls, split by a wall with a
door, one goal in each half), and prints the median wall time of ``check_map`` over the
repeats, the time per million cells and the peak memory of one check (tracemalloc, numpy
included). Linear means the time per million cells stays flat.
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
import tracemalloc
from pathlib import Path

from absprob.domains.navigation.mapfile import check_map


def square_map(n: int) -> str:
    wall = n // 2
    inner = ["#" + "." * (wall - 1) + "#" + "." * (n - wall - 2) + "#" for _ in range(n - 2)]
    inner[n // 3] = inner[n // 3][:wall] + "d" + inner[n // 3][wall + 1:]
    return "\n".join(["#" * n, *inner, "#" * n, "goal A 1 1", f"goal B {n - 2} {n - 2}"]) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sides", default="500,1000,2000")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(f"{'side':>6} {'cells':>10} {'median s':>9} {'s per M cells':>14} {'peak MiB':>9}")
    with tempfile.TemporaryDirectory() as tmp:
        for n in (int(s) for s in args.sides.split(",")):
            path = Path(tmp) / f"square{n}.map"
            path.write_text(square_map(n))
            times = []
            for _ in range(args.repeats):
                start = time.perf_counter()
                result = check_map(path)
                times.append(time.perf_counter() - start)
            tracemalloc.start()
            check_map(path)
            peak = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
            median = statistics.median(times)
            print(f"{n:>6} {n * n:>10} {median:>9.2f} {median / (n * n / 1e6):>14.2f} {peak / 2**20:>9.0f}"
                  f"   ({result.states} states, {result.rooms} rooms, {result.doors} doors)")


if __name__ == "__main__":
    main()
