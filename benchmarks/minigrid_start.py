"""How often three ground policies reach MiniGrid's goal from MiniGrid's own start, in
MiniGrid's task (docs/minigrid.md, "From MiniGrid's start"):

    PYTHONPATH=src python benchmarks/minigrid_start.py --json docs/minigrid/start-success.json

Per environment, one episode at each layout seed 0..N-1 (``reset(seed=k)`` of
``MiniGridNavigationEnv``'s default: MiniGrid's layout, start cell and direction, step limit,
reward and termination; its compass moves are deterministic):

* ``fv2006 generalized``: AbsProb-PI-multiple on fv2006's 20 sources (the defaults, uniform
  fallback; docs/minigrid.md's knowledge), acting by its grounding: α ~ π(ξ(s), ·), then a
  move uniform in A_α(s), as ``PolicyGuidedQAgent`` does when it follows a policy;
* ``uniform random``: one of the four compass moves uniformly (walls and lava included);
* ``optimal``: the optimal ground policy of the layout's compiled task (policy iteration on
  ``env.task``, greedy with the lowest move on ties).

The random draws of episode k come from ``numpy.random.default_rng(k)``. A success is an
episode that ends on the goal tile. The interval is Wilson's 95 % score interval (SciPy's
``binomtest(...).proportion_ci(method="wilson")``). Layout seeds are 0-99 only (from 100 on
they are held out, docs/decisions.md). About a minute on one core, most of it the planning.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
from scipy.stats import binomtest

from absprob.envs.minigrid import MiniGridNavigationEnv
from absprob.learning.compiled_policies import compile_policies
from absprob.planning import absprob_pi_multiple
from absprob.planning.evaluation import greedy_moves, optimal_values
from absprob.support import files
from absprob.tasks.compiled import Task, compile_task

ENVS = ("MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N6-v0", "MiniGrid-LockedRoom-v0", "MiniGrid-DoorKey-8x8-v0")
METHODS = ("fv2006 generalized", "uniform random", "optimal")
HELD_OUT = 100  # layout seeds from here on are never used


def chooser(method: str, env: MiniGridNavigationEnv, policy, rng: np.random.Generator):
    """The move in ground state s of the layout just reset, for ``method``."""
    task = env.task
    if method == "uniform random":
        return lambda s: int(rng.integers(task.n_moves))
    if method == "optimal":
        best = greedy_moves(task, optimal_values(task)[0])
        return lambda s: int(best[s])
    p = compile_policies([policy], task)

    def grounding(s: int) -> int:
        lo, hi = p.alpha_ptr[s], p.alpha_ptr[s + 1]
        weights = p.probabilities[0, lo:hi]
        e = lo + int(rng.choice(hi - lo, p=weights / weights.sum()))
        g_lo, g_hi = p.ground_ptr[e], p.ground_ptr[e + 1]
        return int(p.ground_move[g_lo + rng.integers(g_hi - g_lo)])

    return grounding


def episode(env: MiniGridNavigationEnv, method: str, seed: int, policy) -> dict:
    """One episode from MiniGrid's start of layout ``seed``: success, MiniGrid's return and steps."""
    env.reset(seed=seed)
    act = chooser(method, env, policy, np.random.default_rng(seed))
    total = 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(act(env.s))
        total += reward
        if terminated or truncated:
            return {"seed": seed, "success": bool(terminated and not info["lava"]), "return": total,
                    "minigrid_steps": info["step_count"]}


def wilson(k: int, n: int) -> tuple[float, float]:
    ci = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    return float(ci.low), float(ci.high)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50, help="layout seeds 0..N-1 (N at most 100)")
    parser.add_argument("--json", type=Path, help="write every episode and the table here")
    args = parser.parse_args()
    if not 1 <= args.seeds <= HELD_OUT:
        parser.error(f"--seeds {args.seeds} must be between 1 and {HELD_OUT}: seeds from {HELD_OUT} on are held out")
    began = time.perf_counter()
    policy = absprob_pi_multiple([compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]).policy
    planned = time.perf_counter() - began
    rows, episodes = [], []
    for env_id in ENVS:
        env = MiniGridNavigationEnv(env_id)
        for method in METHODS:
            runs = [episode(env, method, seed, policy) for seed in range(args.seeds)]
            k = sum(r["success"] for r in runs)
            low, high = wilson(k, len(runs))
            rows.append({"env": env_id, "method": method, "successes": k, "episodes": len(runs),
                         "rate": k / len(runs), "wilson_low": low, "wilson_high": high,
                         "mean_return": float(np.mean([r["return"] for r in runs])),
                         "max_steps": int(env.minigrid.max_steps)})
            episodes += [{"env": env_id, "method": method, **r} for r in runs]
    seconds = time.perf_counter() - began
    print("| env | method | successes | rate | 95 % interval (Wilson) | mean return |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        print(f"| {r['env']} | {r['method']} | {r['successes']}/{r['episodes']} | {r['rate']:.2f} | "
              f"{r['wilson_low']:.2f}-{r['wilson_high']:.2f} | {r['mean_return']:.3f} |")
    print(f"\n{seconds:.0f} s ({planned:.0f} s planning the policy)")
    if args.json:
        data = {"command": "PYTHONPATH=src python benchmarks/minigrid_start.py --json " + str(args.json),
                "seeds": list(range(args.seeds)), "start": "minigrid", "moves": "deterministic (MiniGrid's)",
                "table": rows, "episodes": episodes}
        files.atomic_write(args.json, json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
