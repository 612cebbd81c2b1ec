"""Exact evaluation: banded LU against SuperLU's sparse LU on the shipped maps and on generated
buildings of 300 to 10,000 cells, and the solver the layout picks by cost (target: never more
than 10 % slower than the better of the two). Times are CPU milliseconds of the process.

    PYTHONPATH=src python benchmarks/bench_evaluation.py [--repeats 15]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np

from absprob.domains.navigation.generate import building
from absprob.planning.evaluation import _evaluate, move_probabilities_unchecked, layout
from absprob.tasks.compiled import Task, compile_task


def median_time(task, P, banded: bool, repeats: int) -> float:
    """Median CPU seconds of the process (all its threads) per evaluation: on a shared machine
    the load stretches wall time but leaves this alone."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        _evaluate(task, P, banded=banded)
        times.append(time.process_time() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args()
    print(f"{'map':>12} {'S':>6} {'kl':>4} {'banded ms':>10} {'splu ms':>8} {'picked':>7} {'picked/best':>12}")
    worst = 1.0
    with tempfile.TemporaryDirectory() as folder:
        cases = [("fv2006", "fv2006", "S1"), ("newdomain", "newdomain", "T1")]
        for size in (300, 600, 1000, 2000, 3000, 5000, 10000):
            path = Path(folder) / f"building{size}.map"
            path.write_text(building(size, seed=0, sources=1, targets=0))
            cases.append((f"building{size}", str(path), "S1"))
        for label, map_name, goal in cases:
            task = compile_task(Task(map_name, goal))
            lay = layout(task)
            k = np.diff(task.alpha_ptr)[lay.entry_state]
            P = move_probabilities_unchecked(task, 1.0 / k)  # the uniform abstract policy
            banded, sparse = (median_time(task, P, b, args.repeats * (1 + 10 * (task.n_states < 1500))) for b in (True, False))
            picked = banded if lay.banded else sparse
            worst = max(worst, picked / min(banded, sparse))
            print(f"{label:>12} {task.n_states:>6d} {lay.kl:>4d} {1000 * banded:>10.2f} {1000 * sparse:>8.2f} "
                  f"{'banded' if lay.banded else 'splu':>7} {picked / min(banded, sparse):>12.2f}")
    print(f"worst picked/best: {worst:.2f} (target <= 1.10)")


if __name__ == "__main__":
    main()
