"""What a call of the runner's dispatcher costs on a back-end, with one pool of workers kept
for the whole run (how the runner calls it) and with a pool per call (how it did before
2026-12-25), side by side in one process.

    PYTHONPATH=src python benchmarks/bench_dispatch.py [--backend ray] [--jobs 2] [--calls 5] [--out FILE.json]

A run makes one call per round of its planning (the own policies, the cross-evaluation, each of
LG's rounds: 32 at the paper scale) and its learning, so on Ray, which starts its pool of
workers in seconds, the per-call cost is paid 30-40 times. Printed: the median wall time of a
call with one no-op job, each way, and of a call of 200 no-op jobs with the kept pool (with
--out, also as JSON, with the load average before and after).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import os
import statistics
import time

import joblib

from absprob.experiments.run.backends import open_backend
from absprob.experiments.run.runner import _dispatcher


def nothing(i: int) -> int:
    return i


def median_call(run, calls: int, jobs: int = 1) -> float:
    times = []
    for _ in range(calls):
        start = time.perf_counter()
        list(run([joblib.delayed(nothing)(i) for i in range(jobs)], desc=None, total=None, progress=False))
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--backend", default="ray", choices=("ray", "dask", "loky"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--calls", type=int, default=5)
    parser.add_argument("--out", help="also write the figures to this JSON file")
    args = parser.parse_args()
    before = os.getloadavg()[0]
    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    with open_backend(args.backend, args.jobs) as n_jobs:
        with contextlib.ExitStack() as stack:
            kept = _dispatcher(n_jobs, stack)
            median_call(kept, 1)  # the pool's first start
            one_kept = median_call(kept, args.calls)
            many_kept = median_call(kept, max(1, args.calls // 2), jobs=200)
        per_call = _dispatcher(n_jobs)
        one_each = median_call(per_call, args.calls)
    print(f"{args.backend}, {n_jobs} workers: a call of one job {one_kept:.3f} s with the pool kept, "
          f"{one_each:.3f} s with a pool per call ({one_each / one_kept:.0f} x); 200 jobs {many_kept:.3f} s with the pool kept")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")
    if args.out:
        with open(args.out, "w", encoding="utf-8") as f:
            json.dump({"backend": args.backend, "workers": n_jobs, "calls": args.calls, "one_job_kept": one_kept,
                       "one_job_per_call": one_each, "many_jobs": 200, "many_jobs_kept": many_kept,
                       "load": [before, os.getloadavg()[0]], "date": time.strftime("%Y-%m-%d %H:%M")}, f, indent=2)
            f.write("\n")


if __name__ == "__main__":
    main()
