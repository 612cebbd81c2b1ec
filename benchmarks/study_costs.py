"""The run-time table of every committed study (docs/experiments.md, "Every committed study"),
read from the studies' own files, with the time a cluster of N single-core workers would take.

    PYTHONPATH=src python benchmarks/study_costs.py

Every number comes from a committed file: the studies' REPORT.md "Run time" lines,
sensitivity.json, population.json, the baselines' data.json and config.toml, and the
measurements of docs/runtime/ (planning_chain.py's serial planning records, ray_check.py's
Ray overheads). The model (docs/experiments.md states it in words):

* the runs of a study run one after the other (the sensitivity, factorial and population
  studies call the runner once per run, twice per map for the population's c_10 twin), and
  within a run planning ends before learning starts;
* learning: its work is 2 cores × the run's wall after planning (both cores busy), shared
  evenly by N workers, plus the dispatcher's overheads; never less than the driver's own
  time per cell (a full resume's) × the cells;
* planning: the serial record of the same configuration gives its work and its chain. Each
  batch of jobs waits for the one before (the own policies, the cross-evaluation, LG's rounds),
  so a batch takes at least its longest job and at least its work / N; the generalized
  policies fill LG's rounds; the main process's own part does not shrink. That shape is scaled
  to the run's recorded planning time (where none is recorded, the record's own time is used);
* Ray's overheads, measured at 2 workers and taken as constant in N: a start-up per runner
  call, a new pool of workers per dispatcher call (each planning batch, the learning), a wait
  per chunk of 2 jobs per worker.
"""

from __future__ import annotations

import json
import re
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
RUNTIME = DOCS / "runtime"
CORES = 2
"""Every committed study ran with --jobs 2 on the 2-core machine."""
CLUSTERS = (8, 32, 128)
RUN_TIME = re.compile(r"^Run time: ([\d.]+) s \((\d+) cells computed, (\d+) reused from earlier runs; "
                      r"([\d,]+) environment steps in all stored cells\)\.$", re.M)


@dataclass(frozen=True)
class RunCost:
    """One recorded call of the runner: its cells computed, wall seconds on 2 cores, and of
    them the planning (None: not recorded)."""

    cells: int
    seconds: float
    planning: float | None
    calls: int = 1
    """Runner calls it stands for (a population map: its long run and its c_10 twin)."""


@dataclass(frozen=True)
class Study:
    name: str
    cells: int
    steps: int | None
    seconds: float | None
    planning: float | None
    runs: tuple[RunCost, ...]
    chain: str
    """The planning_chain.py record whose shape the runs' planning has."""
    note: str = ""


# -- reading the files -------------------------------------------------------------------------


def run_time(folder: str) -> tuple[float, int, int, int]:
    """(seconds, cells computed, cells reused, steps) of a reproduction folder's REPORT.md."""
    m = RUN_TIME.search((DOCS / folder / "REPORT.md").read_text(encoding="utf-8"))
    if m is None:
        raise ValueError(f"docs/{folder}/REPORT.md: no 'Run time' line")
    return float(m[1]), int(m[2]), int(m[3]), int(m[4].replace(",", ""))


def load(path: Path) -> dict:
    return json.loads(path.read_text(encoding="utf-8"))


def sensitivity_runs(path: Path, kinds: tuple[str, ...]) -> list[dict]:
    return [r for r in load(path)["runs"] if r["kind"] in kinds]


def baselines_cells() -> int:
    """The cells of docs/baselines/config.toml, counted as the runner counts them."""
    from absprob.experiments.run.cells import all_cells
    from absprob.experiments.run.config import load_config

    return len(all_cells(load_config(DOCS / "baselines" / "config.toml")))


def baselines_steps() -> int:
    """Σ over executions of the mean steps per episode × the episodes (data.json keeps each
    execution's mean, which a whole number of steps over 2000 episodes writes exactly)."""
    data = load(DOCS / "baselines" / "data.json")
    total = 0
    for fig in data.values():
        for method in fig["values"].values():
            for per_target in method["episode_steps"].values():
                total += sum(round(mean * fig["episodes"]) for block in per_target for mean in block)
    return total


def studies() -> list[Study]:
    out = []
    # the 4-ordering reproduction: its REPORT.md was written on a resume, so the costs are those
    # of the sensitivity study's baseline of 2026-12-24, the same config.toml computed from
    # nothing (kept in docs/runtime: the study's regeneration of 2026-12-25 ran beside other work)
    _, cells, reused, steps = run_time("reproduction")
    base = load(DOCS / "runtime" / "reproduction-from-nothing.json")
    assert (DOCS / "reproduction" / "config.toml").read_bytes() == \
        (DOCS / "sensitivity" / "runs" / "baseline" / "config.toml").read_bytes()
    out.append(Study("reproduction, 4 orderings", cells + reused, steps, base["seconds"], base["planning_seconds"],
                     (RunCost(base["computed"], base["seconds"], base["planning_seconds"]),), "reproduction",
                     "a"))
    for name, folder, chain in (("reproduction, 20 orderings", "reproduction-20", "reproduction-20"),
                                ("Fig. 11 on every target", "fig11-every-target", "fig11-every-target")):
        seconds, cells, reused, steps = run_time(folder)
        out.append(Study(name, cells + reused, steps, seconds, None, (RunCost(cells, seconds, None),), chain))
    for name, path, kinds, chain in (
            ("sensitivity: baseline, 10 variants", DOCS / "sensitivity" / "sensitivity.json", ("baseline", "variant"),
             "reproduction"),
            ("placements (30)", DOCS / "sensitivity" / "sensitivity.json", ("placement",), "reproduction"),
            ("factorial (16 points)", DOCS / "sensitivity" / "factorial" / "sensitivity.json",
             ("baseline", "factorial"), "reproduction-20")):
        runs = sensitivity_runs(path, kinds)
        costs = tuple(RunCost(r["computed"], r["seconds"], r["planning_seconds"]) for r in runs)
        out.append(Study(name, sum(r["computed"] for r in runs), None, sum(r["seconds"] for r in runs),
                         sum(r["planning_seconds"] for r in runs), costs, chain, "e"))
    population = load(DOCS / "population" / "population.json")
    maps = [population["reference"], *population["buildings"]]
    for family, name in (("buildings", "population: buildings (30, fv2006)"), ("minigrid", "population: MiniGrid (30)")):
        runs = [m for m in maps if m["family"] == family]
        costs = tuple(RunCost(m["computed"], m["seconds"], m["planning_seconds"], calls=2) for m in runs)
        out.append(Study(name, sum(m["computed"] for m in runs), sum(m["steps"] for m in runs),
                         sum(m["seconds"] for m in runs), sum(m["planning_seconds"] for m in runs), costs,
                         "population-reference", "b, e"))
    out.append(Study("baselines", baselines_cells(), baselines_steps(), None, None, (), "baselines", "c"))
    tuning = load(DOCS / "baselines" / "tuning.json")
    out.append(Study("baselines: tuning", 0, None, tuning["seconds"], None, (), "baselines", "d"))
    return out


# -- the model ---------------------------------------------------------------------------------


def planning_time(chain: dict, n: int) -> float:
    """Seconds of planning on n single-core workers, from a serial record's batches (CPU
    seconds of each job): the own policies and the cross-evaluation one batch each, then LG's
    rounds with the generalized policies filling them, then the main process's own part."""
    batches = chain["batches"]
    total = 0.0
    rest: list[list[dict]] = []
    for batch in batches:
        kinds = {j["kind"] for j in batch}
        if kinds <= {"own"} or kinds <= {"cross"}:
            total += max(sum(j["cpu"] for j in batch) / n, max(j["cpu"] for j in batch))
        else:
            rest.append(batch)
    rounds = [[j for j in b if j["kind"] in ("union", "final")] for b in rest]
    fillers = [j["cpu"] for b in rest for j in b if j["kind"] == "gen"]
    chain_of_rounds = sum(max(sum(j["cpu"] for j in r) / n, max(j["cpu"] for j in r)) for r in rounds if r)
    work = sum(j["cpu"] for b in rest for j in b)
    if rest:
        total += max(work / n, chain_of_rounds, max(fillers, default=0.0))
    main = chain["cpu"] - sum(j["cpu"] for b in batches for j in b)
    return total + main


def chains() -> dict[str, dict]:
    return {p.stem.removeprefix("planning-"): load(p) for p in sorted(RUNTIME.glob("planning-*.json"))}


def overheads() -> dict:
    """The Ray overheads ray_check.py measured with the most workers it had: start-up per
    runner call, a call of the dispatcher (a new pool of Ray workers), a chunk of 2 jobs per
    worker; and the driver's own time per cell, a full resume's (docs/reproduction/REPORT.md:
    every cell read back) per cell."""
    over = dict(load(RUNTIME / "ray-check.json")["overhead"])
    seconds, computed, reused, _ = run_time("reproduction")
    assert computed == 0
    over["driver_per_cell"] = seconds / reused
    return over


def dispatch(jobs: int, n: int, over: dict) -> float:
    """The Ray overhead of one dispatcher call of ``jobs`` jobs on n workers."""
    return over["call"] + -(-jobs // (2 * n)) * over["chunk"]


def run_seconds(run: RunCost, chain: dict, n: int, over: dict) -> tuple[float, float]:
    """(estimated wall seconds on n workers, learning CPU seconds) of one recorded run."""
    model2 = planning_time(chain, CORES)
    planning = model2 if run.planning is None else run.planning
    share = planning / model2  # below 1: a run that read some of its policies back from shared records
    plan_n = share * planning_time(chain, n) + min(1.0, share) * sum(dispatch(len(b), n, over) for b in chain["batches"])
    learning = CORES * max(0.0, run.seconds - planning)
    learn_n = max(learning / n + dispatch(run.cells, n, over) + (run.calls - 1) * over["call"],
                  run.cells * over["driver_per_cell"])
    return run.calls * over["startup"] + plan_n + learn_n, learning


def one_pool(over: dict) -> dict:
    """The overheads if a run kept one pool of Ray workers for all its dispatcher calls (it
    opens one per call): the pool's start paid once per runner call, with the start-up."""
    return {**over, "call": 0.0, "startup": over["startup"] + over["call"]}


def study_seconds(study: Study, n: int, chain: dict, over: dict, per_step: float) -> float | None:
    if study.runs:
        return sum(run_seconds(r, chain, n, over)[0] for r in study.runs)
    if study.steps is None:
        return None
    # no recorded run: the learning at the borrowed CPU seconds per step, the planning the record's own
    learning = study.steps * per_step
    return (over["startup"] + planning_time(chain, n) + sum(dispatch(len(b), n, over) for b in chain["batches"])
            + max(learning / n + dispatch(study.cells, n, over), study.cells * over["driver_per_cell"]))


# -- the table ---------------------------------------------------------------------------------


def duration(seconds: float | None) -> str:
    if seconds is None:
        return "not recorded"
    if seconds < 100:
        return f"{seconds:.1f} s"
    if seconds < 6000:
        return f"{seconds / 60:.1f} min"
    return f"{seconds / 3600:.2f} h"


def estimate(today: float | None, pooled: float | None) -> str:
    return "not estimated" if today is None or pooled is None else f"{duration(today)} ({duration(pooled)})"


NOTES = {
    "a": "wall and planning: the sensitivity study's baseline run of 2026-12-24, the same config.toml computed from "
         "nothing (docs/runtime/reproduction-from-nothing.json; the folder's REPORT.md was written on a resume)",
    "b": "a map's cells and wall include its c_10 twin, its steps are the long run's; the planning records' shape is "
         "fv2006's at the population's configuration (docs/runtime/population-reference.toml)",
    "c": "the run's time is not recorded (docs/baselines has no run time); cells counted from its config.toml, steps "
         "from data.json; the estimate takes the 20-ordering reproduction's learning CPU seconds per step",
    "d": "tuning.json's seconds; its cells and steps are not recorded",
    "e": "the sum of the runs' seconds; the study's own total adds its reports; docs/sensitivity's runs (baseline, "
         "variants, placements) and docs/population were computed again on 2026-12-25 under LG's rule beside other "
         "work (load 2-6), so their times are a loaded machine's",
}


def totals() -> str:
    """The studies' own totals beside note (e)."""
    named = (("docs/sensitivity/sensitivity.json", DOCS / "sensitivity" / "sensitivity.json"),
             ("docs/sensitivity/factorial/sensitivity.json", DOCS / "sensitivity" / "factorial" / "sensitivity.json"),
             ("docs/population/population.json", DOCS / "population" / "population.json"))
    return ", ".join(f"{name} {duration(load(path)['seconds'])}" for name, path in named)


def borrowed_rate(found: list[Study], chain_of: dict[str, dict], over: dict) -> float:
    """The 20-ordering reproduction's learning CPU seconds per environment step."""
    ref = next(s for s in found if s.name == "reproduction, 20 orderings")
    assert ref.steps is not None
    return run_seconds(ref.runs[0], chain_of[ref.chain], CORES, over)[1] / ref.steps


def table() -> str:
    found, chain_of, over = studies(), chains(), overheads()
    per_step = borrowed_rate(found, chain_of, over)
    head = ["study", "cells", "environment steps", "wall on 2 cores", "of it planning", "learning CPU s per cell",
            *(f"{n} workers" for n in CLUSTERS)]
    lines = ["| " + " | ".join(head) + " |", "|" + " --- |" * len(head)]
    for s in found:
        chain = chain_of[s.chain]
        per_cell = "not recorded"
        if s.runs:
            per_cell = f"{sum(run_seconds(r, chain, CORES, over)[1] for r in s.runs) / s.cells:.3f}"
        row = [s.name + (f" ({s.note})" if s.note else ""), f"{s.cells:,}" if s.cells else "not recorded",
               f"{s.steps:,}" if s.steps is not None else "not recorded", duration(s.seconds), duration(s.planning),
               per_cell, *(estimate(study_seconds(s, n, chain, over, per_step),
                                    study_seconds(s, n, chain, one_pool(over), per_step)) for n in CLUSTERS)]
        lines.append("| " + " | ".join(row) + " |")
    lines.append("")
    lines += [f"({k}) {v}." for k, v in NOTES.items()]
    lines[-1] = lines[-1][:-1] + f" ({totals()})."
    lines += ["", planning_table(chain_of)]
    return "\n".join(lines)


INFINITE = 10**9


def planning_table(chain_of: dict[str, dict]) -> str:
    """The serial planning records: their work and the chain no number of workers shortens."""
    lines = ["| planning record (docs/runtime/) | jobs | batches | CPU s of work | on 2 workers | its chain | "
             "of it the main process | load at start, end |", "|" + " --- |" * 8]
    for name, c in chain_of.items():
        main = c["cpu"] - sum(j["cpu"] for b in c["batches"] for j in b)
        lines.append(f"| planning-{name}.json | {sum(len(b) for b in c['batches']):,} | {len(c['batches'])} | "
                     f"{c['cpu']:.1f} | {planning_time(c, CORES):.1f} | {planning_time(c, INFINITE):.1f} | "
                     f"{main:.1f} | {c['load'][0]:.1f}, {c['load'][1]:.1f} |")
    return "\n".join(lines)


def check_table() -> str:
    """The Ray check (ray_check.py) beside the model's time for the 4-ordering reproduction's
    recorded costs at the same number of workers. With 1 worker joblib runs every job in the
    driver (n_jobs = 1), so the model there has no dispatch overhead."""
    check, found, chain_of = load(RUNTIME / "ray-check.json"), studies(), chains()
    over = overheads()
    study = next(s for s in found if s.name == "reproduction, 4 orderings")
    chain = chain_of[study.chain]
    lines = ["| worker nodes (1 CPU each) | Ray workers' niceness | load at start, end | measured run | model | "
             "measured / model |", "|" + " --- |" * 6]
    for r in check["runs"]:
        n = r["nodes"]
        quiet = over if n > 1 else {**over, "call": 0.0, "chunk": 0.0}
        model = sum(run_seconds(run, chain, n, quiet)[0] for run in study.runs)
        nice = "none: the driver runs the jobs" if n == 1 else str(15 if r.get("worker_niceness") is None
                                                                  else r["worker_niceness"])
        lines.append(f"| {n} | {nice} | {r['load'][0]:.1f}, {r['load'][1]:.1f} | {r['run_seconds']:.1f} s | "
                     f"{model:.1f} s | {r['run_seconds'] / model:.2f} |")
    return "\n".join(lines)


def main() -> None:
    print(table())
    print()
    print(check_table())


if __name__ == "__main__":
    main()
