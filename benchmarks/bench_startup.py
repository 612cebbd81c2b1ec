"""Start-up of the command line: wall time of ``absprob --help``, ``absprob map check`` and
``absprob map show`` (fresh processes, median of --repeats) above ``python -c pass`` (target:
<= 0.3 s above it). ``map show`` then compiles every task of the map to count abstract
states, so its start is the time until it prints its first line.

    PYTHONPATH=src python benchmarks/bench_startup.py [--repeats 9]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

MAP = str(Path(__file__).resolve().parents[1] / "src/absprob/domains/navigation/maps/fv2006.map")
CLI = "from absprob.cli import main; raise SystemExit(main())"
CASES = {
    "python -c pass": ["-c", "pass"],
    "absprob --help": ["-c", CLI, "--help"],
    "absprob map check fv2006.map": ["-c", CLI, "map", "check", MAP],
    "absprob map show fv2006": ["-c", CLI, "map", "show", "fv2006"],
}
FIRST_LINE = {"absprob map show fv2006, first line": ["-c", CLI, "map", "show", "fv2006"]}


def wall(args: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, *args], check=True, stdout=subprocess.DEVNULL, env=os.environ)
    return time.perf_counter() - start


def first_line(args: list[str]) -> float:
    start = time.perf_counter()
    with subprocess.Popen([sys.executable, *args], stdout=subprocess.PIPE, env=os.environ) as process:
        process.stdout.readline()
        seconds = time.perf_counter() - start
        process.kill()
    return seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=9)
    args = parser.parse_args()
    times = {name: [] for name in [*CASES, *FIRST_LINE]}
    for _ in range(args.repeats):  # interleaved, so a change of load hits every case alike
        for name, argv in CASES.items():
            times[name].append(wall(argv))
        for name, argv in FIRST_LINE.items():
            times[name].append(first_line(argv))
    base = statistics.median(times["python -c pass"])
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"{name:<38} median {med:.3f} s   above python -c pass: {med - base:+.3f} s")


if __name__ == "__main__":
    main()
