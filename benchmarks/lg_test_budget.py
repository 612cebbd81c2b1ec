"""LG's merge tests on a budget (``[knowledge] group_test_iterations``): the measurement that
chooses the budget N of LG's rule, on development maps only (docs/decisions.md and
docs/experiments.md, "LG's merge tests on a budget").

The criterion, declared before the measurement and not changed after it:

* The development groupings: on each development map, the paper scale's groupings (every
  ordering × every n LG has in the paper scale's experiments, ``needed_groupings``, auto rule,
  share 0.8) of n >= 2 sources (n = 1 has no merge test): 4 orderings × n = 2..20, 76 per map.
* The candidates: N in :data:`GRID` (the cap ``max_iterations`` is 200, so every N is a budget).
* A grouping *agrees* when its final groups under the budget N are the full rule's (each test
  the union's full plan); the other groupings' policies are then the full rule's to the bit.
* The chosen N is the smallest of :data:`GRID` whose groupings agree on at least
  :data:`POOLED` (95 %) of the development groupings pooled over the development maps, and
  on at least :data:`PER_MAP` (90 %) of each map's. If none passes, LG's rule stays the full plan.
* The development maps (:func:`development_maps`): :data:`BUILDINGS` generated buildings, each
  drawn as the population study draws its buildings (size uniform in [200, 600] cells, layout
  seed beside it, 20 sources and 10 targets on distinct room cells) but from the seeds
  ``derived_seed(2014, "lg-budget/building/k")``, and the MiniGrid layouts of :data:`LAYOUTS`,
  each generator's MiniGrid seeds taken in the order of the permutation of 0..99 drawn from
  ``derived_seed(2014, "lg-budget/minigrid/<generator>")``, passing over the seeds the population
  study's layouts use and those with fewer than 30 room cells, imported with the population's
  rule (hallways as corridors) and 20 sources + 10 targets drawn from ``derived_seed(2014,
  "lg-budget/minigrid/goals/<label>")``. MiniGrid seeds from 100 on are never used. The number
  of maps was fixed from the cost of the full rule on one building (``--cost``, which times
  that rule alone and compares nothing).
* fv2006 (shipped) is measured after the choice, as a check: it chooses nothing.

The measurement runs every rule in one process through the runner's own grouping rounds
(``experiments.run.groupings.plan_groupings``), each job run in turn. A plan (its tasks and
planner settings) is computed once for the whole measurement and its time kept; each rule is
charged the plans it asks for, each once, with their times: a rule's "time" is the sum of its
distinct plans' planning times on one core, what a run of that rule alone would plan.

    PYTHONPATH=src python benchmarks/lg_test_budget.py [--json docs/lg-budget.json]
    PYTHONPATH=src python benchmarks/lg_test_budget.py --cost   # the full rule's time on building 1
    PYTHONPATH=src python benchmarks/lg_test_budget.py --check-orderings 20 [--json FILE]  # fv2006, 20 orderings

A grouping ending in other groups changes LG's cells at its (ordering, n): Fig. 11's at
that n, and Figs. 10 and 12's when n is 20.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import tempfile
import time
from pathlib import Path
from typing import Any

import numpy as np

from absprob.domains.navigation.generate import building
from absprob.experiments.run.cells import derived_seed, needed_groupings, orderings
from absprob.experiments.run.config import ReproductionConfig, scale_config
from absprob.experiments.run.groupings import plan_groupings
from absprob.experiments.run.rounds import Rounds
from absprob.experiments.methods import group_count
from absprob.experiments.studies.population_layouts import (
    MINIGRID_GENERATORS, SEEDS, layout_specs, room_cells, room_grid,
)
from absprob.planning import AbsProbPIConfig, absprob_pi_multiple, plan_own_policies
from absprob.planning.grouping import cross_values
from absprob.tasks.compiled import Task, compile_task

GRID = (10, 20, 30, 50, 100, 150)
"""The candidate budgets N of LG's merge tests, smallest first."""
POOLED = 0.95
"""The share of the development groupings, pooled over the maps, that must agree."""
PER_MAP = 0.90
"""The share of each development map's groupings that must agree."""
BUILDINGS = 4
"""Generated buildings among the development maps: 4, not 6, from the cost probe (``--cost``: the full
rule alone took 127 s on building 1, 636 states, and the buildings are 270-640 states), so that
the measurement fits about half an hour of one core."""
LAYOUTS: tuple[tuple[str, int], ...] = (
    ("MiniGrid-FourRooms-v0", 2),
    ("MiniGrid-MultiRoom-N6-v0", 1),
    ("MiniGrid-LockedRoom-v0", 1),
    ("MiniGrid-KeyCorridorS6R3-v0", 1),
    ("MiniGrid-Playground-v0", 1),
)
"""(MiniGrid generator, layouts) among the development maps: the population's generators."""
ROOT = 2014
"""The root seed of every draw (the reproduction's)."""
CELLS = (200, 600)
SOURCES, TARGETS = 20, 10
MIN_N = 2
"""The smallest n of a development grouping (n = 1 makes no merge test)."""


# -- the development maps ---------------------------------------------------------------------


def building_maps() -> dict[str, str]:
    """label -> map text of the development buildings (the population's rule, other seeds)."""
    out = {}
    for k in range(1, BUILDINGS + 1):
        rng = np.random.default_rng(derived_seed(ROOT, f"lg-budget/building/{k}"))
        cells = int(rng.integers(CELLS[0], CELLS[1] + 1))
        layout = int(rng.integers(0, 2**63 - 1))
        label = f"b{k}"
        head = f"; development building {label} of benchmarks/lg_test_budget.py: generate.building(cells={cells}, seed={layout})\n"
        out[label] = head + building(cells, layout, SOURCES, TARGETS, f"lg-budget-{label}")
    return out


def layout_maps() -> dict[str, str]:
    """label -> map text of the development MiniGrid layouts (see the module)."""
    used = {(s.generator, s.seed) for s in layout_specs(ROOT, MINIGRID_GENERATORS, SOURCES + TARGETS)}
    out = {}
    for generator, count in LAYOUTS:
        rng = np.random.default_rng(derived_seed(ROOT, f"lg-budget/minigrid/{generator}"))
        taken = 0
        for seed in (int(s) for s in rng.permutation(SEEDS)):
            if taken == count:
                break
            if (generator, seed) in used:
                continue
            rows = room_grid(generator, seed)
            cells = room_cells(rows)
            if len(cells) < SOURCES + TARGETS:
                continue
            taken += 1
            label = f"m{len(out) + 1}"
            goals = np.random.default_rng(derived_seed(ROOT, f"lg-budget/minigrid/goals/{label}"))
            picks = [cells[int(i)] for i in goals.choice(len(cells), size=SOURCES + TARGETS, replace=False)]
            lines = [f"; development layout {label} of benchmarks/lg_test_budget.py: {generator} reset seed {seed}",
                     "", f"name lg-budget-{label}", "", *rows, ""]
            lines += [f"source S{i + 1} {r} {c}" for i, (r, c) in enumerate(picks[:SOURCES])]
            lines += [f"target T{i + 1} {r} {c}" for i, (r, c) in enumerate(picks[SOURCES:])]
            out[label] = "\n".join(lines) + "\n"
        if taken < count:
            raise SystemExit(f"{generator}: only {taken} development layouts among MiniGrid seeds 0-{SEEDS - 1}")
    return out


def development_maps(folder: Path) -> dict[str, tuple[str, str]]:
    """label -> (family, map file) of every development map, written under ``folder``."""
    out = {}
    for family, texts in (("building", building_maps()), ("minigrid", layout_maps())):
        for label, text in texts.items():
            path = folder / f"{label}.map"
            path.write_text(text, encoding="utf-8")
            out[label] = (family, str(path))
    return out


# -- one map ------------------------------------------------------------------------------------


class Plans:
    """AbsProb-PI-multiple of each (tasks, settings) once for the whole measurement, with the
    task-iterations and seconds it took."""

    def __init__(self, tasks: dict[str, Any]) -> None:
        self.tasks = tasks
        self.done: dict[tuple[tuple[str, ...], AbsProbPIConfig], tuple[Any, int, float]] = {}

    def __call__(self, names: tuple[str, ...], config: AbsProbPIConfig) -> tuple[Any, int, float]:
        key = (names, config)
        if key not in self.done:
            tasks = [self.tasks[s] for s in names]
            start = time.perf_counter()
            result = absprob_pi_multiple(tasks, config)
            self.done[key] = (result, result.iterations * len(tasks), time.perf_counter() - start)
        return self.done[key]


def run_rule(sources, wanted, share, rows, plans: Plans, full: AbsProbPIConfig, test: AbsProbPIConfig | None):
    """The groupings under one rule (``test``: the merge tests' settings; None: the full rule)
    and the plans it asked for, each once: (groups and policies per key, {plan key: (its, s)})."""
    charged: dict[tuple, tuple[int, float]] = {}

    def job(kind: str, names: tuple[str, ...], config: AbsProbPIConfig):
        def call():
            result, its, secs = plans(names, config)
            charged[(names, config)] = (its, secs)
            return (kind, names), result.W, result.policy
        return call, (), {}  # as joblib.delayed gives a call

    def run(calls, **_):
        return [function(*a, **k) for function, a, k in calls]

    out = plan_groupings(sources, wanted, share, lambda names: job("union", names, test or full), rows, Rounds(run),
                         final_call=None if test is None else (lambda names: job("final", names, full)))
    return out, charged


def measure_map(label: str, family: str, map_file: str, base: ReproductionConfig, budgets, cost_only=False):
    """Every rule on one map: the full rule, then each budget of ``budgets``."""
    config = base.replace(knowledge=dataclasses.replace(base.knowledge, map=map_file))
    k = config.knowledge
    full = AbsProbPIConfig(**k.planner())
    start = time.perf_counter()
    tasks = {s: compile_task(Task(map_file, s, config.learning.gamma)) for s in k.sources}
    own = plan_own_policies([tasks[s] for s in k.sources], config=AbsProbPIConfig(**k.planner(own=True)))
    W = cross_values([tasks[s] for s in k.sources], own)
    rows = {s: list(W[i]) for i, s in enumerate(k.sources)}
    setup = time.perf_counter() - start
    wanted = {(method, o, n): (order[:n], group_count(method))
              for method, n in sorted(needed_groupings(config)) if n >= MIN_N
              for o, order in enumerate(orderings(config))}
    plans = Plans(tasks)
    reference, charged = run_rule(k.sources, wanted, k.group_share, rows, plans, full, None)
    states = len(next(iter(tasks.values())).alpha_ptr) - 1
    record: dict[str, Any] = {
        "label": label, "family": family, "states": int(states), "groupings": len(wanted),
        "setup_seconds": round(setup, 2),
        "full": {"plans": len(charged), "task_iterations": sum(i for i, _ in charged.values()),
                 "seconds": round(sum(s for _, s in charged.values()), 2),
                 "kept": len({frozenset(g) for groups, _ in reference.values() for g in groups if len(g) > 1})},
        "budgets": {},
    }
    print(f"{label} ({family}, {states} states): set-up {setup:.1f} s; full rule {record['full']['plans']} plans, "
          f"{record['full']['task_iterations']} task-iterations, {record['full']['seconds']:.1f} s", flush=True)
    if cost_only:
        return record
    for budget in budgets:
        test = dataclasses.replace(full, max_iterations=budget)
        short, charged = run_rule(k.sources, wanted, k.group_share, rows, plans, full, test)
        moved = sorted(key for key in wanted if short[key][0] != reference[key][0])
        same_policies = all(all(a is b for a, b in zip(short[key][1], reference[key][1]))
                            for key in wanted if key not in moved)
        gaps = [abs(a - b) / abs(b) for (names, cfg), (result, _, _) in plans.done.items() if cfg == test
                and (names, full) in plans.done for a, b in zip(result.W, plans.done[(names, full)][0].W)]
        its = sum(i for i, _ in charged.values())
        secs = sum(s for _, s in charged.values())
        record["budgets"][str(budget)] = {
            "moved": len(moved), "moved_n": [n for _, _, n in moved], "agree": 1 - len(moved) / len(wanted),
            "plans": len(charged), "task_iterations": its, "seconds": round(secs, 2),
            "test_gap": max(gaps, default=0.0), "same_policies": same_policies}
        print(f"  N = {budget}: {len(moved)} of {len(wanted)} groupings end in other groups "
              f"(n = {', '.join(str(n) for n in record['budgets'][str(budget)]['moved_n']) or '-'}); "
              f"the others' policies the full rule's: {same_policies}; {len(charged)} plans, {its} task-iterations "
              f"({its / record['full']['task_iterations']:.0%}), {secs:.1f} s ({secs / record['full']['seconds']:.0%}); "
              f"a test's W per task at most {record['budgets'][str(budget)]['test_gap']:.1%} from the full plan's",
              flush=True)
    return record


# -- the verdict ------------------------------------------------------------------------------


def verdicts(maps: list[dict[str, Any]], budgets) -> dict[str, Any]:
    """Pooled figures and the criterion's verdict of each N; the chosen N (None: the full rule)."""
    out: dict[str, Any] = {}
    groupings = sum(m["groupings"] for m in maps)
    for budget in budgets:
        b = str(budget)
        moved = sum(m["budgets"][b]["moved"] for m in maps)
        worst = min(m["budgets"][b]["agree"] for m in maps)
        its = sum(m["budgets"][b]["task_iterations"] for m in maps)
        secs = sum(m["budgets"][b]["seconds"] for m in maps)
        out[b] = {"moved": moved, "groupings": groupings, "agree": 1 - moved / groupings, "worst_map": worst,
                  "plans": sum(m["budgets"][b]["plans"] for m in maps), "task_iterations": its,
                  "seconds": round(secs, 2),
                  "passes": bool(1 - moved / groupings >= POOLED and worst >= PER_MAP)}
    full = {"plans": sum(m["full"]["plans"] for m in maps),
            "task_iterations": sum(m["full"]["task_iterations"] for m in maps),
            "seconds": round(sum(m["full"]["seconds"] for m in maps), 2)}
    chosen = next((budget for budget in budgets if out[str(budget)]["passes"]), None)
    return {"full": full, "budgets": out, "chosen": chosen}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=None, help="write every number here (docs/lg-budget.json)")
    parser.add_argument("--cost", action="store_true", help="time the full rule on building 1 only, compare nothing")
    parser.add_argument("--check-orderings", type=int, metavar="K",
                        help="only fv2006 with K orderings and N = the rule's budget: whether a committed study's "
                             "groupings (docs/reproduction-20 has 20 orderings) stay those of the full-plan tests")
    args = parser.parse_args()
    base = scale_config("paper")
    if args.check_orderings is not None:
        from absprob.planning.grouping import TEST_ITERATIONS

        base = base.replace(knowledge=dataclasses.replace(base.knowledge, orderings=args.check_orderings))
        absprob_pi_multiple([compile_task(Task("fv2006", s)) for s in ("S1", "S2")], AbsProbPIConfig())
        record = measure_map("fv2006", "shipped", "fv2006", base, (TEST_ITERATIONS,))
        if args.json:
            Path(args.json).write_text(json.dumps({"orderings": args.check_orderings, "date": time.strftime(
                "%Y-%m-%d %H:%M UTC", time.gmtime()), "check": record}, indent=1) + "\n", encoding="utf-8")
        return
    assert base.knowledge.max_iterations == 200 and max(GRID) < base.knowledge.max_iterations
    started = {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()), "load": os.getloadavg()[0]}
    warm = {s: compile_task(Task("fv2006", s)) for s in ("S1", "S2")}
    absprob_pi_multiple(list(warm.values()), AbsProbPIConfig())  # compile or load the kernels
    with tempfile.TemporaryDirectory() as folder:
        if args.cost:
            path = Path(folder) / "b1.map"
            path.write_text(building_maps()["b1"], encoding="utf-8")
            measure_map("b1", "building", str(path), base, (), cost_only=True)
            return
        maps = development_maps(Path(folder))
        print(f"development maps: {', '.join(maps)}; grid {GRID}; criterion: the smallest N whose groupings agree on "
              f">= {POOLED:.0%} pooled and >= {PER_MAP:.0%} of each map", flush=True)
        records = []
        for label, (family, path) in maps.items():
            records.append(measure_map(label, family, path, base, GRID))
            if args.json:  # what is measured so far, in case the run is cut short
                Path(args.json).write_text(json.dumps({"partial": True, "maps": records}, indent=1) + "\n",
                                           encoding="utf-8")
    result = verdicts(records, GRID)
    for b, v in result["budgets"].items():
        print(f"pooled, N = {b}: {v['moved']} of {v['groupings']} groupings moved ({v['agree']:.1%} agree; worst map "
              f"{v['worst_map']:.1%}); {v['plans']} plans, {v['task_iterations']} task-iterations "
              f"({v['task_iterations'] / result['full']['task_iterations']:.0%}), {v['seconds']:.1f} s "
              f"({v['seconds'] / result['full']['seconds']:.0%}): {'passes' if v['passes'] else 'fails'}")
    print(f"full rule pooled: {result['full']['plans']} plans, {result['full']['task_iterations']} task-iterations, "
          f"{result['full']['seconds']:.1f} s")
    print(f"chosen: N = {result['chosen']}" if result["chosen"] else "chosen: none passes; LG's rule stays the full plan",
          flush=True)
    check = measure_map("fv2006", "shipped", "fv2006", base, GRID)  # a check only, after the choice
    if args.json:
        data = {"criterion": {"grid": list(GRID), "pooled": POOLED, "per_map": PER_MAP, "min_n": MIN_N,
                              "buildings": BUILDINGS, "layouts": [list(x) for x in LAYOUTS], "root": ROOT,
                              "max_iterations": base.knowledge.max_iterations},
                "started": started, "ended": {"date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
                                              "load": os.getloadavg()[0]},
                "maps": records, "pooled": result, "check": check}
        Path(args.json).write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")


if __name__ == "__main__":
    main()
