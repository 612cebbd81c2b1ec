"""How much of a run's wall time its workers spend inside the learning cells, with the workers'
caches cold and then warm, side by side in one process.

    PYTHONPATH=src python benchmarks/bench_occupancy.py [--jobs 2] [--with-lg]

The paper scale (the paper's methods unless --with-lg) runs twice from scratch into two fresh
folders in this process. joblib keeps the same worker processes for the second run, so each
worker has compiled the targets, computed their W* and laid out the policies' rows already
(memoized per process, keyed by content): the second run shows what those first calls cost.
Printed per run: the wall time, the workers' summed time inside ``learn_job``
(``RunSummary.learning_seconds``) as a share of jobs × the wall (the occupancy: the rest is
dispatch, arguments and results in transit, the planning's own jobs and the main process), and
the learning's rate per worker.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_reproduce import without_lg  # noqa: E402

from absprob.experiments.run.config import scale_config  # noqa: E402
from absprob.experiments.run.runner import reproduce  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--with-lg", action="store_true", help="the paper scale's default methods, LG included")
    args = parser.parse_args()
    config = scale_config("paper") if args.with_lg else without_lg(scale_config("paper"))
    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    with tempfile.TemporaryDirectory() as folder:
        for label in ("workers cold", "workers warm"):
            start = time.perf_counter()
            summary = reproduce(config, Path(folder) / label.split()[1], jobs=args.jobs, progress=False)
            wall = time.perf_counter() - start
            print(f"{label}: {wall:.1f} s; the workers inside the cells {summary.learning_seconds:.1f} s = "
                  f"{summary.learning_seconds / (args.jobs * wall):.0%} of {args.jobs} x the wall; "
                  f"{summary.steps / summary.learning_seconds / 1e6:.1f} M steps/s per worker", flush=True)
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
