"""Where a learning cell's time goes, per method, at the paper scale: the kernels' share of
the cell and their rate against the bare ε-greedy Q-learning loop on the cell's own target.

    PYTHONPATH=src python benchmarks/bench_cell.py [--cells 60] [--seed 0]

It plans the paper scale's knowledge without LG in this process (own and generalized policies,
libraries; LG's cells reuse policies as a library's do), then times ``learn_job`` on a random
sample of the paper scale's cells (each target's task compiled and its W* computed before the
timings, as a worker does once), one after the other on one core: the cell's wall time, the
time inside ``run_learning`` (the kernels, the buffers and the policies' arrays), and the bare
loop's time for as many steps on the cell's target (benchmarks/bench_learning.py's loop, the
median of 3). What the cell does besides the kernel (the greedy policies' exact W, the
cumulative averages, the window means) is the cell's time minus the kernel's.
"""

from __future__ import annotations

import argparse
import os
import random
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_reproduce import bare_rate, without_lg  # noqa: E402

from absprob.experiments.run import runner  # noqa: E402
from absprob.experiments.run.cells import all_cells  # noqa: E402
from absprob.experiments.run.config import scale_config  # noqa: E402
from absprob.experiments.run.rounds import Rounds  # noqa: E402
from absprob.experiments.run.store import Store  # noqa: E402


def serial(calls, desc=None, total=None, progress=False):
    return (function(*args, **kwargs) for function, args, kwargs in calls)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=60)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    print(f"load average at the start: {' '.join(f'{x:.2f}' for x in os.getloadavg())} ({os.cpu_count()} cores)")
    config = without_lg(scale_config("paper"))
    with tempfile.TemporaryDirectory() as folder, Store(Path(folder) / "run", config.fingerprint()) as store:
        rounds = Rounds(serial)
        knowledge = runner.plan_knowledge(config, store, rounds, False)
        rounds.drain()
    cells = random.Random(args.seed).sample(all_cells(config), args.cells)
    jobs = [runner.cell_job_args(config, knowledge, cell)[1] for cell in cells]
    for job in {(j[1], j[0].target): j for j in jobs}.values():  # each target compiled, W* known, kernels loaded
        runner.learn_job(*job)
    inside = [0.0]
    learn = runner.run_learning

    def timed(*a, **k):
        start = time.perf_counter()
        try:
            return learn(*a, **k)
        finally:
            inside[0] += time.perf_counter() - start

    runner.run_learning = timed
    bare: dict[tuple[str, str], float] = {}
    rows: dict[str, list[float]] = defaultdict(lambda: [0.0, 0.0, 0.0, 0])  # cell s, kernel s, bare s, steps
    for cell, job in zip(cells, jobs):
        inside[0] = 0.0
        start = time.perf_counter()
        _, result = runner.learn_job(*job)
        seconds = time.perf_counter() - start
        target = (job[1], cell.target)
        if target not in bare:
            bare[target] = bare_rate(repeats=3, map_name=target[0], goal=target[1])
        row = rows[cell.method]
        row[0] += seconds
        row[1] += inside[0]
        row[2] += result.steps / bare[target]
        row[3] += result.steps
    print(f"{len(cells)} cells of the paper scale (seed {args.seed}), one core; kernel = run_learning")
    print(f"{'method':14}{'cells':>6}{'kernel share':>14}{'kernel vs bare':>16}{'cell vs bare':>14}")
    total = [0.0, 0.0, 0.0, 0]
    for method, (cell_s, kernel_s, bare_s, steps) in sorted(rows.items()):
        count = sum(1 for c in cells if c.method == method)
        print(f"{method:14}{count:>6}{kernel_s / cell_s:>14.0%}{bare_s / kernel_s:>16.0%}{bare_s / cell_s:>14.0%}")
        total = [t + x for t, x in zip(total, (cell_s, kernel_s, bare_s, steps))]
    print(f"{'all':14}{len(cells):>6}{total[1] / total[0]:>14.0%}{total[2] / total[1]:>16.0%}{total[2] / total[0]:>14.0%}")
    print(f"load average at the end: {' '.join(f'{x:.2f}' for x in os.getloadavg())}")


if __name__ == "__main__":
    main()
