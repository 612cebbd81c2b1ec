"""Transfer in the objects class: policies planned on small MiniGrid layouts, reused on other
generators and sizes (issue 33, item 4; docs/objects/OBJECTS.md is this script's rendering of
its data):

    PYTHONPATH=src python benchmarks/objects_study.py --out docs/objects
    PYTHONPATH=src python benchmarks/objects_study.py --out docs/objects --render   # OBJECTS.md again, no run

Everything the run uses is declared below, before any target was run: the sources, the
targets and the rule that draws their layout seeds, the learning configuration, the library's
δ, the resampling, the comparisons and the rule of their verdicts. Per target layout: the
exact W/W* (eq. 3, from b0 = MiniGrid's start) of the generalized policy, of the library's best
member and of the uniform abstract policy; the exact success probability from MiniGrid's start
within MiniGrid's ``max_steps``; PRQ-learning's c_10 and c_K with the generalized policy and
with the library, and Q-learning without transfer; and, where the mission is reaching the goal
tile, the navigation class's fv2006 policy through ``MiniGridNavigationEnv`` (an easier task:
that env drops keys and unlocks doors). Each layout is one job whose random numbers depend on
its seed only, so the results do not depend on ``--workers``. MiniGrid seeds are 0-99 only.

What was cut, and why (BUDGET_RULE, decided from probed costs before the run): DoorKey-16x16
(about 340,000 ground states a layout, 169 s on a shared core) is run on 3 layouts,
KeyCorridorS3R3 (104,961 states, 87 s) on 5, the others on 10; BlockedUnlockPickup and
LockedRoom are only counted (COUNTED_ONLY says why).
"""

from __future__ import annotations

import argparse
import functools
import importlib.util
import json
import platform
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
from scipy import stats

from absprob.domains.objects import OBJECTS, ground_model
from absprob.domains.objects.dynamics import LAVA, Layout
from absprob.domains.objects.minigrid import from_minigrid, make_minigrid
from absprob.domains.objects.model import MAX_STATES, reachable_worlds
from absprob.errors import MapError
from absprob.experiments.stats.inference import Resampling, hierarchical_mean, paired_difference
from absprob.experiments.stats.statistics import cumulative_average
from absprob.learning import LearningConfig, run_learning
from absprob.planning import absprob_pi_multiple, build_library, evaluate, optimal_values, plan_own_policies
from absprob.planning.evaluation import entry_probabilities, move_probabilities
from absprob.planning.fallback import with_fallback
from absprob.relational import AbstractState
from absprob.support import files
from absprob.tasks.compiled import AbstractRegistry, Task, compile_model, compile_task

ROOT = Path(__file__).resolve().parents[1]

# -- declared before the run ------------------------------------------------------------------------
SOURCES = (("MiniGrid-DoorKey-5x5-v0", range(10)), ("MiniGrid-DoorKey-6x6-v0", range(10)),
           ("MiniGrid-Unlock-v0", range(10)), ("MiniGrid-FourRooms-v0", range(10)))
"""Source tasks, in this order (the library builder's order too): MiniGrid seeds 0-9 of each."""
TARGETS = {"MiniGrid-DoorKey-8x8-v0": 10, "MiniGrid-DoorKey-16x16-v0": 3, "MiniGrid-UnlockPickup-v0": 10,
           "MiniGrid-KeyCorridorS3R1-v0": 10, "MiniGrid-KeyCorridorS3R2-v0": 10,
           "MiniGrid-KeyCorridorS3R3-v0": 5}
"""Target families and how many layouts of each: the first n seeds of TARGET_SEEDS (n by BUDGET_RULE)."""
COUNTED_ONLY = {
    "MiniGrid-BlockedUnlockPickup-v0": "W* not computed in 21 min (SuperLU's sparse LU in policy iteration; "
                                       "a first attempt of this run, stopped before any result)",
    "MiniGrid-LockedRoom-v0": "past MAX_STATES (the class refuses it)",
}
"""Target families of issue 33's list not run, and why: only the ground states of their first
layout are counted (up to MAX_STATES, past which the class refuses the task)."""
BUDGET_RULE = ("the whole run within about 30 minutes on 2 shared cores, from the cost of single layouts probed at "
               "the full K and executions before the run: DoorKey-16x16 seed 67 (341,217 ground states) 169 s, "
               "KeyCorridorS3R3 seed 67 (104,961) 87 s; the --quick run's other families took 0.1-41 s a layout. So: "
               "10 layouts of each family under 20,000 ground states, 5 of KeyCorridorS3R3, 3 of DoorKey-16x16; "
               "LockedRoom's first layout is past MAX_STATES (2,000,000; 34 s to count), so it is counted only. "
               "BlockedUnlockPickup (305,337-508,129 states at its first three layouts) was first given 3 layouts "
               "at an estimated 1.5 times DoorKey-16x16's cost, but that run was stopped after 21 minutes with both "
               "workers still in the ground policy iteration of W* on its first two layouts (seeds 67 and 38), "
               "before any result of any family: it is counted only")
"""How the layouts per family were cut (decided from the probes' costs, not from any result)."""
SCHEDULE = ("MiniGrid-DoorKey-16x16-v0", "MiniGrid-KeyCorridorS3R3-v0", "MiniGrid-BlockedUnlockPickup-v0",
            "MiniGrid-LockedRoom-v0", "MiniGrid-DoorKey-8x8-v0", "MiniGrid-UnlockPickup-v0",
            "MiniGrid-KeyCorridorS3R2-v0", "MiniGrid-KeyCorridorS3R1-v0")
"""The order the jobs are handed to the workers (the longest first); the results do not depend on it."""
TARGET_SEED_RULE = "the first n of numpy.random.default_rng(2014).permutation(range(10, 100))"
TARGET_SEEDS = [int(s) for s in np.random.default_rng(2014).permutation(np.arange(10, 100))]
"""The layout seeds of every target family, in this order (0-9 are the sources'; 100 on held out)."""
WARM_START = 10_000
"""Sweeps of value iteration (at most) for W* (``optimal_values(warm_start=)``: V* once a sweep
leaves V unchanged, as a deterministic task's does after its longest shortest path): from the
first available move, the policy iteration may take a linear solve per step of that path: it
was still running on DoorKey-16x16 layouts when an earlier attempt of this run was stopped."""
EPISODES = 1000
"""K of PRQ-learning."""
EXECUTIONS = 10
"""Executions of each learning method per target layout."""
LEARNING = LearningConfig(episodes=EPISODES)
"""absprob's defaults (the paper's μ, γ, ε, ψ0, v, τ0, Δτ) but K; the horizon is each id's max_steps."""
DELTA = 0.25
"""δ of the library builder (the paper's L25)."""
FALLBACK = "uniform"
"""What every reused policy does in abstract states it never saw."""
NAVIGATION_EPISODES = 10
"""Episodes of the navigation policy per layout (episode e of layout k: default_rng((k, e)))."""
RESAMPLING = Resampling(resamples=2000, level=0.95, seed=2014)
"""Every interval: 2,000 resamples, 95 % percentile, seed 2014."""
COMPARISONS = (("generalized", "no transfer", ("c_10", "c_K")), ("generalized", "library", ("W/W*", "c_10", "c_K")),
               ("generalized", "uniform", ("W/W*",)), ("generalized", "uniform (7 MiniGrid actions)", ("success",)),
               ("generalized", "navigation fv2006", ("success",)))
"""Paired comparisons (method minus comparator) and the metrics each is judged on; a comparison
with no value on a family (the navigation policy where the mission is not reaching the goal
tile) is left out there."""
VERDICT = "higher if the 95 % interval of the paired difference lies above 0, lower if below, else not told apart"
QUICK = {"layouts": 2, "episodes": 100, "executions": 3}
"""--quick: for development only (its output is labelled so)."""
HELD_OUT = 100
MINIGRID_ACTIONS = 7
LEARNERS = ("generalized", "library", "no transfer")


@functools.cache
def _benchmark(name: str):
    """The sibling benchmark ``name``.py as a module, executed once per process."""
    spec = importlib.util.spec_from_file_location(name, Path(__file__).with_name(f"{name}.py"))
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


# -- the knowledge ----------------------------------------------------------------------------------


def knowledge() -> dict:
    """The generalized policy, the library (δ = DELTA over the same sources) and fv2006's policy."""
    tasks, names = _benchmark("objects_doorkey").source_tasks(SOURCES)
    began = time.perf_counter()
    generalized = with_fallback(absprob_pi_multiple(tasks).policy, tasks, FALLBACK)
    planned = time.perf_counter() - began
    own = plan_own_policies(tasks)
    library = build_library(tasks, DELTA, own_policies=own)
    entered = [i for i, e in enumerate(library.entries) if e.entered]
    members = [with_fallback(p, [tasks[i]], FALLBACK) for p, i in zip(library.policies, entered)]
    library_seconds = time.perf_counter() - began - planned
    navigation = absprob_pi_multiple([compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]).policy
    return {"generalized": generalized, "library": members, "navigation": navigation,
            "described": {"sources": names, "generalized_abstract_states": len(generalized.table),
                          "library_members": [names[i] for i in entered], "planning_seconds": round(planned, 1),
                          "library_seconds": round(library_seconds, 1)}}


# -- one target layout ------------------------------------------------------------------------------


def success_from_start(task, P: np.ndarray, stay: np.ndarray, horizon: int) -> float:
    return _benchmark("objects_doorkey").exact_success(task, P, stay, horizon)


def _moves(task, policy) -> np.ndarray:
    return move_probabilities(task, entry_probabilities(task, policy.to_matrix(task.registry, np.unique(task.sigma))))


def _covered(task, policy) -> float:
    ids = [task.registry.get(AbstractState(key)) for key in policy.table]
    seen = np.isin(task.sigma, [i for i in ids if i is not None])
    return float(seen[~task.terminal].mean())


def navigation_success(env_id: str, seed: int, policy) -> float:
    start = _benchmark("minigrid_start")
    env = start.MiniGridNavigationEnv(env_id)
    wins = 0
    for e in range(NAVIGATION_EPISODES):
        env.reset(seed=seed)
        act = start.chooser("fv2006 generalized", env, policy, np.random.default_rng((seed, e)))
        while True:
            _, _, terminated, truncated, info = env.step(act(env.s))
            if terminated or truncated:
                wins += bool(terminated and not info["lava"])
                break
    return wins / NAVIGATION_EPISODES


def layout_job(env_id: str, seed: int, know: dict, episodes: int, executions: int) -> dict:
    """Every number of one target layout; its draws depend on ``seed`` only."""
    began = clock = time.perf_counter()
    timing: dict[str, float] = {}

    def lap(name: str) -> None:
        nonlocal clock
        now = time.perf_counter()
        timing[name] = round(now - clock, 1)
        clock = now

    problem = from_minigrid(env_id, seed)
    task = compile_model(ground_model(problem, "mission"), registry=AbstractRegistry(OBJECTS))
    horizon = int(make_minigrid(env_id).max_steps)
    lap("model")
    W_star = optimal_values(task, warm_start=WARM_START)[1]
    lap("W*")
    gen, members = know["generalized"], know["library"]
    library_W = [evaluate(task, p).W for p in members]
    best = int(np.argmax(library_W))
    mask = task.registry.action_mask().astype(float)
    uniform = mask / np.maximum(mask.sum(axis=1, keepdims=True), 1)
    S = task.n_states
    ratio = {"generalized": evaluate(task, gen).W / W_star, "library": library_W[best] / W_star,
             "uniform": evaluate(task, uniform).W / W_star}
    lap("W")
    success = {"generalized": success_from_start(task, _moves(task, gen), np.zeros(S), horizon),
               "library": success_from_start(task, _moves(task, members[best]), np.zeros(S), horizon),
               "uniform (7 MiniGrid actions)": success_from_start(
                   task, np.full((S, task.n_moves), 1 / MINIGRID_ACTIONS), np.full(S, 1 / MINIGRID_ACTIONS), horizon)}
    lap("success")
    reach = problem.goal("mission").condition == "reach"
    success["navigation fv2006"] = navigation_success(env_id, seed, know["navigation"]) if reach else None
    lap("navigation")
    config = LEARNING.replace(episodes=episodes, horizon=horizon)
    learning = {}
    for method, policies in (("generalized", [gen]), ("library", members), ("no transfer", None)):
        result = run_learning(task, policies, config, executions=executions, seed=seed, threads=1)
        c = cumulative_average(result.gains, axis=1)
        learning[method] = {"c_10": c[:, 9].tolist(), "c_K": c[:, -1].tolist(),
                            "success": result.reached.mean(axis=1).tolist()}
    lap("learning")
    return {"family": env_id, "seed": seed, "ground_states": int(S),
            "abstract_states": int(len(np.unique(task.sigma[~task.terminal]))), "max_steps": horizon,
            "W*": float(W_star), "library_best": best, "coverage": {"generalized": _covered(task, gen),
                                                                     "library": _covered(task, members[best])},
            "W/W*": ratio, "success": success, "learning": learning, "timing": timing,
            "seconds": round(time.perf_counter() - began, 1)}


def refused_job(env_id: str, seed: int) -> dict:
    """The ground states of a family's first layout, for a family not run (the count stops at
    MAX_STATES, the class's own limit: past it the class refuses the task)."""
    began = time.perf_counter()
    problem = from_minigrid(env_id, seed)
    try:
        worlds, outcomes = reachable_worlds(Layout(problem), problem.goal("mission"))
        count, past = len(worlds) + 1 + any(LAVA in row for row in outcomes), False  # + the goal (and lava) sinks
    except MapError:
        count, past = MAX_STATES, True
    return {"family": env_id, "seed": seed, "reason": COUNTED_ONLY[env_id], "ground_states": count, "more_than": past,
            "seconds": round(time.perf_counter() - began, 1)}


# -- the statistics ---------------------------------------------------------------------------------


def over_layouts(values: list[float]) -> list[float]:
    """[mean, low, high]: the 95 % percentile bootstrap over layouts (SciPy, seeded)."""
    x = np.asarray(values, dtype=float)
    mean = float(x.mean())
    if len(x) < 2 or np.all(x == x[0]):
        return [mean, mean, mean]
    ci = stats.bootstrap((x,), np.mean, n_resamples=RESAMPLING.resamples, confidence_level=RESAMPLING.level,
                         method="percentile", rng=np.random.default_rng(RESAMPLING.seed)).confidence_interval
    return [mean, float(ci.low), float(ci.high)]


def nested(rows: list[dict], method: str, metric: str) -> dict[str, list[np.ndarray]]:
    return {f"{r['seed']:02d}": [np.asarray(r["learning"][method][metric])] for r in rows}


def verdict(low: float, high: float) -> str:
    return "higher" if low > 0 else "lower" if high < 0 else "not told apart"


def summarise(rows: list[dict]) -> dict:
    """Per family: each metric's mean over layouts with its interval, and the declared comparisons."""
    out: dict = {"layouts": len(rows), "seeds": [r["seed"] for r in rows],
                 "ground_states": [min(r["ground_states"] for r in rows), max(r["ground_states"] for r in rows)],
                 "W/W*": {m: over_layouts([r["W/W*"][m] for r in rows]) for m in rows[0]["W/W*"]},
                 "success": {m: over_layouts([r["success"][m] for r in rows])
                             for m, v in rows[0]["success"].items() if v is not None},
                 "coverage": {m: min(r["coverage"][m] for r in rows) for m in rows[0]["coverage"]}}
    learning: dict = {}
    for method in LEARNERS:
        learning[method] = {}
        for metric in ("c_10", "c_K", "success"):
            e = hierarchical_mean(nested(rows, method, metric), RESAMPLING)
            learning[method][metric] = [e.estimate, e.low, e.high]
    out["learning"] = learning
    comparisons = []
    for a, b, metrics in COMPARISONS:
        for metric in metrics:
            if metric in ("c_10", "c_K"):
                e = paired_difference(nested(rows, a, metric), nested(rows, b, metric), RESAMPLING)
                d, rule = [e.estimate, e.low, e.high], "nested"
            elif any(r[metric][b] is None for r in rows):
                continue
            else:
                d, rule = over_layouts([r[metric][a] - r[metric][b] for r in rows]), "layouts"
            comparisons.append({"method": a, "comparator": b, "metric": metric, "difference": d, "rule": rule,
                                "verdict": verdict(d[1], d[2])})
    out["comparisons"] = comparisons
    return out


RULES = {
    "layouts": "percentile bootstrap over the family's layouts (SciPy's `bootstrap`, 2,000 resamples, seed 2014); "
               "a difference is resampled as the per-layout paired difference",
    "nested": "hierarchical bootstrap (absprob.experiments.stats.inference: the layouts resampled, then the "
              "executions within each; 2,000 resamples, seed 2014), percentile interval; a difference is paired by "
              "layout (`paired_difference`)",
}


# -- the run ----------------------------------------------------------------------------------------


def versions() -> dict:
    import gymnasium
    import minigrid
    import numba
    import scipy

    commit = subprocess.run(["git", "rev-parse", "HEAD"], capture_output=True, text=True, cwd=ROOT).stdout.strip()
    return {"python": platform.python_version(), "numpy": np.__version__, "scipy": scipy.__version__,
            "numba": numba.__version__, "gymnasium": gymnasium.__version__, "minigrid": minigrid.__version__,
            "absprob commit": commit}


def run(quick: bool, workers: int) -> dict:
    from joblib import Parallel, delayed

    began = time.perf_counter()
    episodes, executions = (QUICK["episodes"], QUICK["executions"]) if quick else (EPISODES, EXECUTIONS)
    plan = {env_id: TARGET_SEEDS[:QUICK["layouts"] if quick else n] for env_id, n in TARGETS.items()}
    assert all(10 <= s < HELD_OUT for seeds in plan.values() for s in seeds)
    know = knowledge()
    jobs = [(env_id, seed) for env_id, seeds in plan.items() for seed in seeds]
    jobs += [] if quick else [(env_id, TARGET_SEEDS[0]) for env_id in COUNTED_ONLY]
    jobs.sort(key=lambda job: SCHEDULE.index(job[0]))  # the longest first: the order of the results does not matter
    results = Parallel(n_jobs=workers, verbose=5)(
        delayed(refused_job)(env_id, seed) if env_id in COUNTED_ONLY else
        delayed(layout_job)(env_id, seed, know, episodes, executions) for env_id, seed in jobs)
    rows = [r for r in results if "reason" not in r]
    refused = [r for r in results if "reason" in r]
    per_layout = {env_id: [r for r in rows if r["family"] == env_id] for env_id in plan}
    seconds = time.perf_counter() - began
    return {"command": "PYTHONPATH=src python benchmarks/objects_study.py --out docs/objects" + (" --quick" if quick else ""),
            "quick": quick, "workers": workers, "seconds": round(seconds, 1), "versions": versions(),
            "settings": {"sources": [[e, list(s)] for e, s in SOURCES], "targets": TARGETS,
                         "target_seed_rule": TARGET_SEED_RULE, "target_seeds": plan, "episodes": episodes,
                         "executions": executions, "learning": LEARNING.replace(episodes=episodes).to_dict(),
                         "horizon": "MiniGrid's max_steps of each id", "delta": DELTA, "fallback": FALLBACK, "warm_start": WARM_START,
                         "navigation_episodes": NAVIGATION_EPISODES, "counted_only": COUNTED_ONLY,
                         "budget_rule": BUDGET_RULE,
                         "max_states": MAX_STATES, "resampling": {"resamples": RESAMPLING.resamples,
                                                                  "level": RESAMPLING.level, "seed": RESAMPLING.seed},
                         "comparisons": [[a, b, list(m)] for a, b, m in COMPARISONS], "verdict": VERDICT,
                         "rules": RULES},
            "knowledge": know["described"], "refused": refused,
            "families": {env_id: summarise(per) for env_id, per in per_layout.items()}, "per_layout": per_layout}


# -- OBJECTS.md -------------------------------------------------------------------------------------


def short(env_id: str) -> str:
    return env_id.removeprefix("MiniGrid-").removesuffix("-v0")


def number(x: float, sign: bool = False) -> str:
    """Three decimals; a value below 0.0005 in size but not 0 in three significant digits (so that
    an interval that lies above 0 never reads as 0.000)."""
    plus = "+" if sign else ""
    if x != 0 and abs(x) < 0.0005:
        return f"{x:{plus}.2e}"
    return f"{x:{plus}.3f}"


def cell(m: list[float] | None, sign: bool = False) -> str:
    if m is None:
        return "n/a"
    return f"{number(m[0], sign)} [{number(m[1], sign)}, {number(m[2], sign)}]"


def tables(data: dict) -> str:
    fam = data["families"]
    out = ["| target | layouts | ground states | W/W* generalized | W/W* library (best member) | W/W* uniform |",
           "| --- | --- | --- | --- | --- | --- |"]
    for env_id, f in fam.items():
        lo, hi = f["ground_states"]
        out.append(f"| {short(env_id)} | {f['layouts']} | {lo:,}-{hi:,} | {cell(f['W/W*']['generalized'])} | "
                   f"{cell(f['W/W*']['library'])} | {cell(f['W/W*']['uniform'])} |")
    out += ["", "| target | success generalized | success library (best member) | success uniform (7 MiniGrid actions) "
                "| success navigation fv2006 (easier task) |", "| --- | --- | --- | --- | --- |"]
    for env_id, f in fam.items():
        s = f["success"]
        out.append(f"| {short(env_id)} | {cell(s['generalized'])} | {cell(s['library'])} | "
                   f"{cell(s['uniform (7 MiniGrid actions)'])} | {cell(s.get('navigation fv2006'))} |")
    out += ["", "| target | c_10 generalized | c_10 library | c_10 no transfer | c_K generalized | c_K library | "
                "c_K no transfer |", "| --- | --- | --- | --- | --- | --- | --- |"]
    for env_id, f in fam.items():
        L = f["learning"]
        out.append(f"| {short(env_id)} | " + " | ".join(cell(L[m][k]) for k in ("c_10", "c_K") for m in LEARNERS) + " |")
    out += ["", "| target | episodes reaching the goal: generalized | library | no transfer |", "| --- | --- | --- | --- |"]
    for env_id, f in fam.items():
        out.append(f"| {short(env_id)} | " + " | ".join(cell(f["learning"][m]["success"]) for m in LEARNERS) + " |")
    out += ["", "| target | comparison | metric | difference [95 % interval] | interval by | verdict |",
            "| --- | --- | --- | --- | --- | --- |"]
    for env_id, f in fam.items():
        for c in f["comparisons"]:
            out.append(f"| {short(env_id)} | {c['method']} − {c['comparator']} | {c['metric']} | "
                       f"{cell(c['difference'], sign=True)} | {c['rule']} | {c['verdict']} |")
    return "\n".join(out)


def refused_table(data: dict) -> str:
    out = ["| target | layout seed | ground states | why not run | counting took |", "| --- | --- | --- | --- | --- |"]
    for r in data["refused"]:
        n = f"more than {r['ground_states']:,}" if r["more_than"] else f"{r['ground_states']:,}"
        out.append(f"| {short(r['family'])} | {r['seed']} | {n} | {r['reason']} | {r['seconds']:.0f} s |")
    return "\n".join(out)


def render(data: dict, reading: str) -> str:
    s, k = data["settings"], data["knowledge"]
    quick = ("\n**This is a `--quick` run for development, not the study: "
             f"{QUICK['layouts']} layouts per target, K = {s['episodes']}, {s['executions']} executions.**\n"
             if data["quick"] else "")
    sources = ", ".join(f"{short(e)} seeds {seeds[0]}-{seeds[-1]}" for e, seeds in s["sources"])
    seeds = "; ".join(f"{short(e)} {', '.join(map(str, v))}" for e, v in s["target_seeds"].items())
    cfg = s["learning"]
    return f"""# Transfer in the objects class

Issue 33, item 4: the objects class's policies, planned on small MiniGrid layouts, reused on
other generators and sizes, from MiniGrid's start. Generated with its data
([study.json](study.json)) by

<!-- docs-test: skip (the whole study: about {data['seconds'] / 60:.0f} minutes on {data['workers']} cores) -->
```sh
{data['command']}
```
{quick}
## Setting

- **Sources** ({len(k['sources'])} tasks, MiniGrid's mission of each): {sources}.
- **Generalized policy**: AbsProb-PI-multiple (defaults) over all sources, {k['generalized_abstract_states']}
  abstract states, {s['fallback']} fallback; planned in {k['planning_seconds']} s.
- **Library**: the library builder (Fig. 2) over the same sources in the order above, δ = {s['delta']}:
  {len(k['library_members'])} members ({', '.join(k['library_members'])}), each with the {s['fallback']} fallback.
  Its W/W* and success are those of the member with the highest W on each layout (picked with the
  target's own model, so an upper bound for reusing one member); PRQ-learning reuses all members.
- **Targets**: layout seeds by the rule "{s['target_seed_rule']}" (declared before the run; seeds
  0-9 are the sources', 100 on are never used): {seeds}.
- **Budget** (how many layouts per family; declared before the run): {s['budget_rule']}.
- **Learning**: PRQ-learning with the generalized policy, with the library, and Q-learning
  without transfer; K = {s['episodes']} episodes, {s['executions']} executions per layout and method (execution i
  of layout k: the i-th child of `SeedSequence(k)`), horizon = MiniGrid's `max_steps` of the id,
  μ = {cfg['mu']}, γ = {cfg['gamma']}, ε = {cfg['epsilon']}, ψ0 = {cfg['psi0']}, v = {cfg['v']}, τ0 = {cfg['tau0']},
  Δτ = {cfg['delta_tau']} (absprob's defaults). c_10 and c_K are the mean gain Σ γ^h r_h over the first 10 and K
  episodes of an execution, averaged over its executions.
- **The optimum** W* of each layout's ground task: `optimal_values(task, warm_start={s['warm_start']})`: value
  iteration until a sweep leaves V unchanged (then V is V*, as in these deterministic tasks), else policy
  iteration from its greedy policy. From its default cold start the policy iteration was still
  running on DoorKey-16x16 layouts when an earlier attempt of this run was stopped.
- **Uniform random**: W/W* of the uniform abstract policy; success of MiniGrid's 7 actions
  drawn uniformly (`done` a step without effect).
- **Navigation fv2006**: the navigation class's generalized policy (AbsProb-PI-multiple on
  fv2006's 20 sources) through `MiniGridNavigationEnv`, {s['navigation_episodes']} episodes per layout, only where the
  mission is reaching the goal tile (DoorKey); that env drops the key and unlocks the door
  (the navigation class carries nothing), so it plays an easier task. Elsewhere: n/a.
- **Success from MiniGrid's start**: the exact probability that the objects model gives of the
  mission done within `max_steps` steps from b0 (the navigation policy: the share of its
  sampled episodes).

**Intervals.** Each cell is the mean over the target's layouts [95 % interval]. W/W* and
success: {s['rules']['layouts']}. c_10, c_K and the episodes reaching the goal: {s['rules']['nested']}.
**Verdicts** (declared before the run): each comparison is {s['verdict']}.

## Results

{tables(data)}

Not run (counted at the first layout seed):

{refused_table(data)}

The run took {data['seconds']:.0f} s on {data['workers']} workers (versions in study.json).

## What it shows

{reading.strip()}
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "docs" / "objects", help="folder of study.json and OBJECTS.md")
    parser.add_argument("--quick", action="store_true", help=f"a small run for development: {QUICK}")
    parser.add_argument("--workers", type=int, default=2, help="joblib processes (results do not depend on it)")
    parser.add_argument("--render", action="store_true", help="write OBJECTS.md from the folder's study.json, run nothing")
    args = parser.parse_args()
    path = args.out / "study.json"
    args.out.mkdir(parents=True, exist_ok=True)  # before the run: a run is never lost to a missing folder
    if not args.render:
        data = run(args.quick, args.workers)
        files.atomic_write(path, json.dumps(data, indent=1) + "\n")
    data = json.loads(path.read_text(encoding="utf-8"))
    reading_file = args.out / "study-reading.md"
    reading = reading_file.read_text(encoding="utf-8") if reading_file.exists() else "(not written yet)"
    files.atomic_write(args.out / "OBJECTS.md", render(data, reading))
    print(tables(data))
    print(f"\n{data['seconds']:.0f} s")


if __name__ == "__main__":
    main()
