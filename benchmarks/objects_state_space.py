"""What the objects class's state space costs: ground states, abstract states, memory of the
compiled arrays and compile time on DoorKey-16x16 and KeyCorridorS6R3 (seed 0 each).

    PYTHONPATH=src python benchmarks/objects_state_space.py > benchmarks/objects_state_space.txt

A layout whose reachable set passes the counting limit is reported as "more than" with the
time the count took (the ground model is then not built).
"""

from __future__ import annotations

import resource
import sys
import time

from absprob.domains.objects.dynamics import Layout
from absprob.domains.objects.minigrid import from_minigrid
from absprob.domains.objects.model import ground_model, reachable_worlds
from absprob.errors import MapError
from absprob.tasks.compiled import AbstractRegistry, compile_model
from absprob.domains.objects import OBJECTS

LAYOUTS = (("MiniGrid-DoorKey-8x8-v0", 0), ("MiniGrid-DoorKey-16x16-v0", 0), ("MiniGrid-KeyCorridorS3R3-v0", 0),
           ("MiniGrid-KeyCorridorS6R3-v0", 0))
COUNT_LIMIT = 3_000_000


def arrays_bytes(task) -> int:
    fields = ("R", "b0", "terminal", "avail", "sigma", "alpha_ptr", "alpha_id", "ground_ptr", "ground_move")
    T = task.T
    return sum(getattr(task, f).nbytes for f in fields) + T.data.nbytes + T.indices.nbytes + T.indptr.nbytes


def main() -> None:
    print(f"python {sys.version.split()[0]}; one process; peak RSS is the process's so far")
    print(f"{'layout':34} {'ground states':>13} {'abstract':>8} {'arrays MB':>9} {'model s':>7} {'compile s':>9} {'peak RSS MB':>11}")
    for env_id, seed in LAYOUTS:
        problem = from_minigrid(env_id, seed)
        name = f"{env_id} seed {seed}"
        t0 = time.perf_counter()
        try:
            model = ground_model(problem, "mission")
        except MapError:
            t1 = time.perf_counter()
            try:
                worlds, _ = reachable_worlds(Layout(problem), problem.goal("mission"), limit=COUNT_LIMIT)
                count = f"{len(worlds):,}"
            except MapError:
                count = f">{COUNT_LIMIT:,}"
            print(f"{name:34} {count:>13} {'-':>8} {'-':>9} {time.perf_counter() - t1:7.1f} {'-':>9} "
                  f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:11.0f}  (not built: past MAX_STATES)")
            continue
        t1 = time.perf_counter()
        task = compile_model(model, registry=AbstractRegistry(OBJECTS))
        t2 = time.perf_counter()
        print(f"{name:34} {task.n_states:13,} {len(set(task.sigma.tolist())):8} {arrays_bytes(task) / 2**20:9.1f} "
              f"{t1 - t0:7.1f} {t2 - t1:9.1f} {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:11.0f}")
        del model, task


if __name__ == "__main__":
    main()
