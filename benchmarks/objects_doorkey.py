"""How often four ways of acting reach DoorKey-8x8's goal from MiniGrid's start, in MiniGrid's
task (issue 33's "done when"; docs/objects/README.md):

    PYTHONPATH=src python benchmarks/objects_doorkey.py --json docs/objects/doorkey-8x8.json

One episode at each layout seed 0..N-1 (default 50) of MiniGrid-DoorKey-8x8-v0: MiniGrid's
layout of ``reset(seed=k)``, its start, its ``max_steps`` (640), reward and termination.

* ``objects generalized``: AbsProb-PI-multiple (the defaults, uniform fallback) on the objects
  tasks of DoorKey-5x5, DoorKey-6x6 and Unlock at MiniGrid seeds 0-9 each (30 sources: other
  sizes and another generator, never DoorKey-8x8), acting in MiniGrid through
  ``MiniGridObjectsEnv``: a move drawn from ``env.move_probabilities(policy)``;
* ``uniform random (7 MiniGrid actions)``: MiniGrid's own env (``gym.make``), each of its seven
  actions uniformly, as a MiniGrid user would run it;
* ``uniform random (6 class actions)``: MiniGridObjectsEnv, each of actions 0-5 uniformly
  (masked ones included: MiniGrid spends a step on them);
* ``navigation fv2006 generalized``: the navigation class's policy of benchmarks/minigrid_start.py
  (fv2006's 20 sources) through ``MiniGridNavigationEnv``, re-run here with that script's code;
* ``optimal``: the optimal ground policy of each layout's objects task (greedy on V*).

The draws of episode k come from ``numpy.random.default_rng(k)``. A success is an episode that
ends with the mission done within MiniGrid's step limit. Intervals: Wilson's 95 % score interval
(statsmodels' ``proportion_confint(method="wilson")``) over the N episodes. Beside the sampled
rate, ``exact`` is the success probability the model gives each way of acting (b0 pushed
through T_π for max_steps steps, a stay for each move without effect and for ``done``),
averaged over the layouts. Layout seeds are 0-99 only (from 100 on they are held out).
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import scipy.sparse as sp
from statsmodels.stats.proportion import proportion_confint

from absprob.domains.objects import OBJECTS, ground_model
from absprob.domains.objects.minigrid import from_minigrid
from absprob.envs.minigrid_objects import MiniGridObjectsEnv
from absprob.planning import absprob_pi_multiple
from absprob.relational import AbstractState
from absprob.planning.evaluation import entry_probabilities, greedy_moves, move_probabilities, optimal_values
from absprob.support import files
from absprob.tasks.compiled import AbstractRegistry, compile_model

TARGET = "MiniGrid-DoorKey-8x8-v0"
SOURCES = (("MiniGrid-DoorKey-5x5-v0", range(10)), ("MiniGrid-DoorKey-6x6-v0", range(10)), ("MiniGrid-Unlock-v0", range(10)))
METHODS = ("objects generalized", "uniform random (7 MiniGrid actions)", "uniform random (6 class actions)",
           "navigation fv2006 generalized", "optimal")
HELD_OUT = 100  # layout seeds from here on are never used
N_MINIGRID_ACTIONS = 7


def wilson(k: int, n: int) -> tuple[float, float]:
    low, high = proportion_confint(k, n, alpha=0.05, method="wilson")
    return float(low), float(high)


def source_tasks(sources) -> tuple[list, list[str]]:
    """The compiled tasks of ``sources`` ((MiniGrid id, seeds) pairs, MiniGrid's mission of
    each) over one registry, with their names ``id:seed``."""
    registry = AbstractRegistry(OBJECTS)
    tasks, names = [], []
    for env_id, seeds in sources:
        for seed in seeds:
            tasks.append(compile_model(ground_model(from_minigrid(env_id, seed), "mission"), registry=registry))
            names.append(f"{env_id}:{seed}")
    return tasks, names


def plan() -> tuple[object, list[str]]:
    tasks, names = source_tasks(SOURCES)
    return absprob_pi_multiple(tasks).policy, names


def exact_success(task, P: np.ndarray, stay: np.ndarray, horizon: int) -> float:
    """P(the goal within ``horizon`` steps from b0) when move m is taken with P[s, m] (a move
    without effect in s stays) and the agent stays with ``stay[s]`` besides (MiniGrid's done)."""
    S, M = task.n_states, task.n_moves
    moving = P * task.avail
    mix = sp.csr_matrix((moving.ravel(), np.arange(S * M), np.arange(0, S * M + 1, M)), shape=(S, S * M))
    staying = (P * ~task.avail).sum(axis=1) + stay
    staying[task.terminal] = 0.0
    T = ((mix @ task.T) + sp.diags(staying)).T.tocsr()
    b, goal, reached = task.b0.astype(float).copy(), task.goals[0], 0.0
    for _ in range(horizon):
        b = T @ b
        reached += b[goal]
        b[goal] = 0.0
    return float(reached)


def run_objects(env: MiniGridObjectsEnv, method: str, seed: int, policy) -> dict:
    """One episode through MiniGridObjectsEnv (and the model's exact success of that way of acting)."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    task, S = env.task, env.task.n_states
    if method == "objects generalized":
        P = move_probabilities(task, entry_probabilities(task, policy.to_matrix(env.registry, np.unique(task.sigma))))
        act = lambda: int(rng.choice(6, p=env.move_probabilities(policy)))
    elif method == "optimal":
        best = greedy_moves(task, optimal_values(task)[0])
        P = np.zeros((S, task.n_moves))
        acting = best >= 0
        P[np.flatnonzero(acting), best[acting]] = 1.0
        act = lambda: int(best[env.s])
    else:
        P = np.full((S, task.n_moves), 1 / 6)
        act = lambda: int(rng.integers(6))
    exact = exact_success(task, P, np.zeros(S), env.minigrid.max_steps)
    total = 0.0
    while True:
        _, reward, terminated, truncated, info = env.step(act())
        total += reward
        if terminated or truncated:
            return {"seed": seed, "success": bool(terminated and not info["lava"]), "return": total,
                    "minigrid_steps": info["step_count"], "exact": exact}


def run_minigrid_uniform(env, env_objects: MiniGridObjectsEnv, seed: int) -> dict:
    """One episode of MiniGrid's own env, its seven actions uniform; exact: on the objects model."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    total = 0.0
    while True:
        _, reward, terminated, truncated, _ = env.step(int(rng.integers(N_MINIGRID_ACTIONS)))
        total += reward
        if terminated or truncated:
            break
    env_objects.reset(seed=seed)
    task = env_objects.task
    P = np.full((task.n_states, task.n_moves), 1 / N_MINIGRID_ACTIONS)
    exact = exact_success(task, P, np.full(task.n_states, 1 / N_MINIGRID_ACTIONS), env_objects.minigrid.max_steps)
    return {"seed": seed, "success": bool(terminated), "return": float(total),
            "minigrid_steps": int(env.unwrapped.step_count), "exact": exact}


def navigation_runs(seeds: range) -> list[dict]:
    """benchmarks/minigrid_start.py's fv2006 generalized policy on DoorKey-8x8, with its code."""
    spec = importlib.util.spec_from_file_location("minigrid_start", Path(__file__).with_name("minigrid_start.py"))
    assert spec is not None and spec.loader is not None
    start = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = start
    spec.loader.exec_module(start)
    from absprob.tasks.compiled import Task, compile_task

    policy = absprob_pi_multiple([compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]).policy
    env = start.MiniGridNavigationEnv(TARGET)
    return [{**start.episode(env, "fv2006 generalized", seed, policy), "exact": None} for seed in seeds]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50, help="layout seeds 0..N-1 (N at most 100)")
    parser.add_argument("--json", type=Path, help="write every episode and the table here")
    args = parser.parse_args()
    if not 1 <= args.seeds <= HELD_OUT:
        parser.error(f"--seeds {args.seeds} must be between 1 and {HELD_OUT}: seeds from {HELD_OUT} on are held out")
    seeds = range(args.seeds)
    began = time.perf_counter()
    policy, sources = plan()
    planned = time.perf_counter() - began
    env = MiniGridObjectsEnv(TARGET)
    raw = gym.make(TARGET)
    runs: dict[str, list[dict]] = {m: [] for m in METHODS}
    coverage = []
    for seed in seeds:  # layout by layout: each is compiled once
        env.reset(seed=seed)
        ids = [env.registry.get(AbstractState(key)) for key in policy.table]
        seen = np.isin(env.task.sigma, [i for i in ids if i is not None])
        coverage.append(float(seen[~env.task.terminal].mean()))
        for method in ("objects generalized", "uniform random (6 class actions)", "optimal"):
            runs[method].append(run_objects(env, method, seed, policy))
        runs["uniform random (7 MiniGrid actions)"].append(run_minigrid_uniform(raw, env, seed))
    runs["navigation fv2006 generalized"] = navigation_runs(seeds)
    seconds = time.perf_counter() - began
    rows = []
    for method in METHODS:
        episodes = runs[method]
        k = sum(e["success"] for e in episodes)
        low, high = wilson(k, len(episodes))
        exact = [e["exact"] for e in episodes]
        rows.append({"method": method, "successes": k, "episodes": len(episodes), "rate": k / len(episodes),
                     "wilson_low": low, "wilson_high": high,
                     "mean_return": float(np.mean([e["return"] for e in episodes])),
                     "exact": None if None in exact else float(np.mean(exact))})
    print("| method | successes | rate | 95 % interval (Wilson) | exact (model) | mean return |")
    print("| --- | --- | --- | --- | --- | --- |")
    for r in rows:
        exact = "" if r["exact"] is None else f"{r['exact']:.3f} "
        print(f"| {r['method']} | {r['successes']}/{r['episodes']} | {r['rate']:.2f} | "
              f"{r['wilson_low']:.2f}-{r['wilson_high']:.2f} | {exact}| {r['mean_return']:.3f} |")
    print(f"\n{seconds:.0f} s ({planned:.0f} s planning the objects policy); policy covers "
          f"{min(coverage):.3f}-{max(coverage):.3f} of each layout's ground states")
    if args.json:
        data = {"command": "PYTHONPATH=src python benchmarks/objects_doorkey.py --json " + str(args.json),
                "target": TARGET, "seeds": list(seeds), "sources": sources, "max_steps": int(env.minigrid.max_steps),
                "seconds": round(seconds, 1), "planning_seconds": round(planned, 1),
                "policy_abstract_states": len(policy.table), "coverage": coverage,
                "table": rows, "episodes": {m: runs[m] for m in METHODS}}
        files.atomic_write(args.json, json.dumps(data, indent=1) + "\n")


if __name__ == "__main__":
    main()
