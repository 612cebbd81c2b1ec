"""The planning phase of one configuration, every job run in this process one after the other
and timed, grouped by the batch the runner sends it in: what a cluster's planning costs in
work (the sum of the jobs) and in its serial chain (each batch waits for the one before).

    PYTHONPATH=src python benchmarks/planning_chain.py --config docs/reproduction/config.toml \
        --label reproduction --out docs/runtime/planning-reproduction.json

A batch is one call of the runner's ``run``: the own policies, the cross-evaluation, then LG's
rounds of unions with the generalized policies filling them (``n_jobs`` 1 here, so each round
holds few fillers; at N workers the fillers move, the rounds do not). The main process's own
time (the records, the libraries, LG's bookkeeping) is the elapsed time less the jobs'.
benchmarks/study_costs.py reads the file.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

from absprob.experiments.run.config import load_config
from absprob.experiments.run.runner import plan_job, plan_knowledge
from absprob.experiments.run.store import Store


def kind_of(label: object) -> str:
    """The kind of a job's result label: own, gen, union, final or cross."""
    if isinstance(label, tuple) and label and isinstance(label[0], str):
        return label[0]
    return "cross"  # cross_job's label is the source's name


def serial_run(batches: list[list[dict]]):
    """A ``run`` for plan_knowledge that runs each call here and records its time."""

    def run(calls, desc=None, total=None, progress=False):
        batch: list[dict] = []
        batches.append(batch)
        for function, args, kwargs in calls:
            start, cpu = time.perf_counter(), time.process_time()
            result = function(*args, **kwargs)
            label = result[0]
            batch.append({"kind": kind_of(label), "tasks": len(args[2]) if kind_of(label) != "cross" else 1,
                          "seconds": time.perf_counter() - start, "cpu": time.process_time() - cpu})
            yield result
    run.n_jobs = 1  # type: ignore[attr-defined]
    return run


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--config", required=True)
    parser.add_argument("--label", required=True)
    parser.add_argument("--out", required=True)
    args = parser.parse_args()
    config = load_config(args.config)
    k = config.knowledge
    # the kernels loaded and one task compiled before the clock starts (a worker's first job pays it once)
    plan_job(("own", k.sources[0]), k.map, (k.sources[0],), config.learning.gamma, k.existential,
             k.planner(own=True), k.fallback)
    load_start = os.getloadavg()
    batches: list[list[dict]] = []
    with tempfile.TemporaryDirectory() as folder, Store(Path(folder) / "run", config.fingerprint()) as store:
        start, cpu = time.perf_counter(), time.process_time()
        plan_knowledge(config, store, serial_run(batches), False)
        elapsed, cpu = time.perf_counter() - start, time.process_time() - cpu
    batches = [b for b in batches if b]
    jobs = sum(j["seconds"] for b in batches for j in b)
    record = {"label": args.label, "config": args.config, "elapsed": elapsed, "cpu": cpu, "jobs_seconds": jobs,
              "main_seconds": elapsed - jobs, "load": [load_start[0], os.getloadavg()[0]],
              "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "batches": batches}
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(record, indent=1) + "\n")
    longest = sum(max(j["seconds"] for j in b) for b in batches)
    print(f"{args.label}: {elapsed:.1f} s elapsed ({cpu:.1f} s CPU), jobs {jobs:.1f} s in {len(batches)} batches, "
          f"the batches' longest jobs {longest:.1f} s; load {load_start[0]:.2f} -> {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
