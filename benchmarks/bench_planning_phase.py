"""The reproduction's planning phase alone (own policies, generalized policies, LG's groupings,
libraries), from scratch in a fresh store, at the paper scale or the quick scale with LG:
wall time, the jobs dispatched per kind, the load before and after.

    PYTHONPATH=src python benchmarks/bench_planning_phase.py [--scale paper] [--jobs 2] [--repeats 1]

Run it with PYTHONPATH pointing at two checkouts one after the other to compare them (the
jobs are counted by the name of the function each runs).
"""

from __future__ import annotations

import argparse
import collections
import os
import statistics
import tempfile
import time
from dataclasses import replace
from pathlib import Path

from absprob.experiments.run.backends import open_backend
from absprob.experiments.run.config import GROUPED, scale_config
from absprob.experiments.run.rounds import Rounds
from absprob.experiments.run.runner import _dispatcher, plan_knowledge
from absprob.experiments.run.store import Store


def config_of(scale: str):
    config = scale_config(scale)
    if scale == "quick":  # the quick scale leaves LG out; this benchmark is about it
        config = replace(config, fig10=replace(config.fig10, methods=config.fig10.methods + (GROUPED,)),
                         fig11=replace(config.fig11, methods=config.fig11.methods + (GROUPED,)))
    return config


def once(scale: str, jobs: int, out: Path) -> tuple[float, collections.Counter]:
    config = config_of(scale)
    counts: collections.Counter = collections.Counter()
    with Store(out, config.fingerprint()) as store, open_backend("loky", jobs, None) as n_jobs:
        dispatch = _dispatcher(n_jobs)

        def run(calls, **kwargs):
            # the rounds tag each call: (_tagged, (tag, function, args, kwargs), {})
            counts.update(call[1][1].__name__ for call in calls)
            return dispatch(calls, **kwargs)
        run.n_jobs = getattr(dispatch, "n_jobs", n_jobs)  # type: ignore[attr-defined]
        start = time.perf_counter()
        rounds = Rounds(run, run.n_jobs)  # type: ignore[attr-defined]
        plan_knowledge(config, store, rounds, False)
        rounds.drain()  # the generalized policies not planned in LG's rounds
        return time.perf_counter() - start, counts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scale", default="paper", choices=("paper", "quick"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=1)
    args = parser.parse_args()
    print(f"load at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    times = []
    with tempfile.TemporaryDirectory() as folder:
        for r in range(args.repeats):
            seconds, counts = once(args.scale, args.jobs, Path(folder) / f"run{r}")
            times.append(seconds)
            print(f"planning, {args.scale} scale with LG, {args.jobs} jobs: {seconds:.1f} s; jobs: "
                  + ", ".join(f"{name} {n}" for name, n in sorted(counts.items())), flush=True)
    print(f"median {statistics.median(times):.1f} s over {len(times)}; load at the end: "
          f"{' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
