"""Run the reproduction: plan once, dispatch the missing cells, write each as it finishes.

Planning (each source's own policy, the generalized policy of every (ordering, n) a cell
needs, LG's groupings) runs as jobs on the chosen back-end; the libraries are built in this
process from the own policies, once per (ordering, δ) over all sources, and the library after
n tasks is the prefix state of that sequential build. Everything is cached in the store.
Learning cells run as independent jobs, each as soon as the policies it reuses exist: the
cells without transfer from the start, a library's once the libraries are built, a
generalized policy's once it is planned, LG's once the groupings end. They fill the planning's
rounds (:mod:`.rounds`), so the workers learn while the planning waits on its slowest job; a
cell's numbers do not depend on when it runs. A Ctrl-C or a killed process loses only the
cells still running.
"""

from __future__ import annotations

import contextlib
import time
from dataclasses import asdict, dataclass, field, fields
from pathlib import Path
from typing import Any, Callable, Sequence

import joblib
import numpy as np
from tqdm import tqdm

from ...domains import domain_source, require_domain
from ...learning import LearningConfig, run_learning
from ...learning.compiled_policies import assemble, policy_rows
from ...support.memo import memoize
from ...planning.absprob_pi import AbsProbPIConfig, absprob_pi, absprob_pi_multiple
from ...planning.evaluation import evaluate, ground_values, optimal_values
from ...planning.fallback import with_fallback
from ...planning.library import library_entries
from ...tasks.policies import AbstractPolicy
from ...tasks.compiled import CompiledTask, Task, compile_task
from .backends import BackendError, lost_worker, open_backend
from .cells import Cell, all_cells, cell_seed, needed_groupings, needed_knowledge, orderings
from .config import ReproductionConfig, group_count, library_name, save_config
from .groupings import plan_groupings
from .maps import map_key
from ..methods import GENERALIZED_POLICY, GROUPING, NONE, SOURCES, Method
from .placement import apply_placement
from .rounds import Filler, Rounds
from ..stats.inference import window_means
from ..stats.statistics import cumulative_average
from .store import CellResult, Store, policy_hash


# -- work done in the workers -------------------------------------------------------------------


NAVIGATION: tuple[str, str | None] = ("navigation", None)
"""The domain of the paper's tasks, as jobs receive a domain (see domains.domain_source)."""


@memoize()
def compiled(map_name: str, goal: str, gamma: float, existential: bool,
             domain: tuple[str, str | None] = NAVIGATION) -> CompiledTask:
    """One compiled task per process (workers are reused, so each compiles a task once); a
    user's domain class is imported from its module's file in a worker that lacks it."""
    name = require_domain(domain).name
    return compile_task(Task(map_name, goal, gamma, domain_class=name), existential=existential)


def plan_job(label: tuple, map_name: str, goals: tuple[str, ...], gamma: float, existential: bool,
             planner: dict[str, Any], fallback: str = "uniform",
             domain: tuple[str, str | None] = NAVIGATION) -> tuple[tuple, dict[str, Any]]:
    """AbsProb-PI(-multiple) on the given source tasks; the policy as JSON data."""
    tasks = [compiled(map_name, g, gamma, existential, domain) for g in goals]
    config = AbsProbPIConfig(**planner)
    result = absprob_pi(tasks[0], config) if len(tasks) == 1 else absprob_pi_multiple(tasks, config)
    policy = result.policy if fallback == "uniform" else with_fallback(result.policy, tasks, fallback)
    return label, policy.to_dict()


def union_job(label: tuple, map_name: str, goals: tuple[str, ...], gamma: float, existential: bool,
              planner: dict[str, Any], domain: tuple[str, str | None] = NAVIGATION
              ) -> tuple[tuple, tuple[float, ...], dict[str, Any]]:
    """AbsProb-PI-multiple on one union of LG's groupings: W per task and the policy as JSON."""
    tasks = [compiled(map_name, g, gamma, existential, domain) for g in goals]
    result = absprob_pi_multiple(tasks, AbsProbPIConfig(**planner))
    return label, result.W, result.policy.to_dict()


def cross_job(label: object, map_name: str, goal: str, gamma: float, existential: bool,
              own: list[dict[str, Any]], domain: tuple[str, str | None] = NAVIGATION) -> tuple[object, list[float]]:
    """W_i(π_j) of one source task i under every given own policy π_j (a row of eq. 3's matrix)."""
    task = compiled(map_name, goal, gamma, existential, domain)
    return label, [evaluate(task, parsed_policy(p)).W for p in own]


def parsed_policy(policy: dict[str, Any], digest: str | None = None) -> AbstractPolicy:
    """The AbstractPolicy of a policy's JSON data, parsed once per process (``digest``: its
    policy_hash when the caller has it)."""
    return _parse(policy_hash(policy) if digest is None else digest, policy)


@memoize(maxsize=4096, key=lambda digest, policy: digest)  # by content hash: one object per policy
def _parse(digest: str, policy: dict[str, Any]) -> AbstractPolicy:
    return AbstractPolicy.from_dict(policy)


EARLY = 10
"""The episode of the early score c_10 each cell keeps per execution."""


def learn_job(cell: Cell, map_name: str, gamma: float, existential: bool, learning: dict[str, Any],
              policies: list[dict[str, Any]], seed: int, digests: tuple[str, ...] | None = None,
              windows: tuple[tuple[int, int], ...] = (),
              domain: tuple[str, str | None] = NAVIGATION, choice: bool = True) -> tuple[Cell, CellResult]:
    """One cell: its executions of PRQ-learning (or of Q-learning without transfer).
    ``digests`` are the policies' content hashes (the cell's key has them already); each
    execution's mean gain and success over each of ``windows`` are kept too and, when it reuses
    policies and ``choice`` (its experiment's kind reads them), per episode the sum over its
    executions of the choice probabilities (``choice``)."""
    start = time.perf_counter()
    task = compiled(map_name, cell.target, gamma, existential, domain)
    config = LearningConfig(**{**learning, "episodes": cell.episodes})
    target = (map_name, cell.target, gamma, existential, domain)
    rows = [_policy_rows(target, d, p) for p, d in zip(policies, digests or [policy_hash(p) for p in policies])]
    # the choice probabilities are only written out by the kernel: the learning numbers stay as they are
    result = run_learning(task, assemble(rows, task) if rows else None, config, executions=cell.executions, seed=seed,
                          threads=1, record=("probabilities",) if rows and choice else ())
    c = cumulative_average(result.gains, axis=1)
    mean = c.mean(axis=0)
    greedy = ground_values(task, result.greedy_move_probabilities())
    return cell, CellResult(mean, ((c - mean) ** 2).sum(axis=0), c[:, -1].copy(), int(result.steps.sum()),
                            result.reached.mean(axis=1), result.steps.mean(axis=1),
                            greedy / optimal_value(map_name, cell.target, gamma, existential, domain),
                            c[:, min(EARLY, cell.episodes) - 1].copy(), np.array(windows, dtype=np.int64).reshape(-1, 2),
                            window_means(result.gains, windows), window_means(result.reached, windows),
                            choice=None if result.probabilities is None
                            else result.probabilities.sum(axis=0).astype(np.float32),
                            seconds=time.perf_counter() - start)


@memoize(maxsize=1024, key=lambda target, digest, policy: (target, digest))
def _policy_rows(target: tuple, digest: str, policy: dict[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """A policy's rows of the learning kernels' arrays on a target task, once per process (a
    policy guides many cells of one target: the libraries share their members)."""
    return policy_rows(parsed_policy(policy, digest), compiled(*target))


@memoize(maxsize=64)
def optimal_value(map_name: str, goal: str, gamma: float, existential: bool,
                  domain: tuple[str, str | None] = NAVIGATION) -> float:
    """W* of the task :func:`compiled` gives for the same arguments."""
    return optimal_values(compiled(map_name, goal, gamma, existential, domain))[1]


# -- knowledge ---------------------------------------------------------------------------------


@dataclass
class Knowledge:
    """The planning results: own policies per source, generalized policies per (ordering, n),
    and per (ordering, δ) which sources entered the library, in ordering order."""

    orderings: list[tuple[str, ...]]
    own: dict[str, dict[str, Any]] = field(default_factory=dict)
    generalized: dict[tuple[int, int], dict[str, Any]] = field(default_factory=dict)
    entered: dict[tuple[int, float], list[bool]] = field(default_factory=dict)
    grouped: dict[tuple[str, int, int], dict[str, Any]] = field(default_factory=dict)
    """Per (LG method, ordering, n): {"groups": [[task names]], "policies": [policy JSON]}."""

    def library(self, ordering: int, delta: float, n: int) -> list[str]:
        """Sources in the library after the first n tasks of the ordering (the prefix state)."""
        order = self.orderings[ordering]
        return [s for s, inside in zip(order[:n], self.entered[(ordering, delta)][:n]) if inside]

    def policies(self, method: Method, ordering: int, n: int,
                 best: Callable[[Sequence[dict[str, Any]]], int] | None = None) -> list[dict[str, Any]]:
        """What a cell of ``method`` reuses (``best``: the oracle's choice on the cell's target)."""
        return method.policies(self, ordering, n, best)


@memoize(maxsize=4096)
def _task_name(map_name: str, goal: str, gamma: float, domain: tuple[str, str | None] = NAVIGATION) -> str:
    """The name of the task :func:`compiled` gives (without compiling it)."""
    return Task(map_name, goal, gamma, domain_class=require_domain(domain).name).name


_HASHED: dict[int, tuple[dict[str, Any], str]] = {}  # id -> (the policy, kept alive; its hash)


def _policy_hash_once(policy: dict[str, Any]) -> str:
    """policy_hash of a policy dict of this run's knowledge, computed once per dict."""
    held = _HASHED.get(id(policy))
    if held is None or held[0] is not policy:
        held = _HASHED[id(policy)] = (policy, policy_hash(policy))
    return held[1]


Ready = Callable[[Knowledge, tuple], None]
"""Told, with the knowledge so far, what the planning has just made: ("none",) at the start,
("sources",) once the libraries exist, ("generalized", o, n) once that policy exists,
("grouping", method, o, n) once that grouping exists."""


def _nothing_ready(knowledge: Knowledge, what: tuple) -> None:
    pass


def plan_knowledge(config: ReproductionConfig, store: Store, rounds: Rounds, progress: bool,
                   ready: Ready = _nothing_ready) -> Knowledge:
    """Plan (or load) every policy the cells of ``config`` reuse, in rounds of jobs on
    ``rounds``; ``ready`` hears of each piece as it exists (its cells may then be added to
    ``rounds`` as fillers). Fillers still pending when this returns are the caller's to drain."""
    k = config.knowledge
    gamma, planner, own_planner = config.learning.gamma, k.planner(), k.planner(own=True)
    base = {**map_key(k.map, config.domain), "gamma": gamma, "existential": k.existential, "planner": planner}
    if k.fallback != "uniform":  # only then: stores of runs at the paper's defaults stay valid
        base["fallback"] = k.fallback
    domain = domain_source(config.domain)
    if domain != NAVIGATION:  # likewise
        base["domain"] = config.domain
    knowledge = Knowledge(orderings(config))
    ready(knowledge, ("none",))
    jobs: list[tuple[tuple, tuple[str, ...]]] = []
    keys: dict[tuple, dict[str, object]] = {}
    for s in k.sources:
        keys[("own", s)] = key = {**base, "planner": own_planner, "kind": "own", "sources": [s]}
        payload = store.load_json("own", s, key)
        if payload is None:
            jobs.append((("own", s), (s,)))
        else:
            knowledge.own[s] = payload
    shared = k.generalized_order == "sources"  # a set of sources planned once, in the run's order
    asked: dict[tuple[str, ...], list[tuple[int, int]]] = {}  # the tasks of a plan -> the (o, n) it serves
    for o, order in enumerate(knowledge.orderings):
        for n in sorted(needed_knowledge(config)):
            goals = tuple(sorted(order[:n], key=k.sources.index)) if shared else order[:n]
            keys[("gen", o, n)] = key = {**base, "kind": "generalized", "sources": list(goals)}
            if shared:  # only then: records of the ordering's order keep their keys
                key["order"] = "sources"
            payload = store.load_json("generalized", f"o{o}-n{n}", key)
            if payload is None:
                asked.setdefault(goals, []).append((o, n))
            else:
                knowledge.generalized[(o, n)] = payload
                ready(knowledge, ("generalized", o, n))
    serves = {("gen", *served[0]): served for served in asked.values()}  # a plan's label -> the (o, n) it serves
    jobs += [(("gen", *served[0]), goals) for goals, served in asked.items()]
    own_jobs = [(label, goals) for label, goals in jobs if label[0] == "own"]

    def generalized(result: tuple) -> None:
        label, payload = result
        for o, n in serves[label]:
            knowledge.generalized[(o, n)] = payload
            store.save_json("generalized", f"o{o}-n{n}", keys[("gen", o, n)], payload)
            ready(knowledge, ("generalized", o, n))

    # the generalized policies need nothing planned first: they fill the rounds from the first
    rounds.add(Filler(len(goals), joblib.delayed(plan_job)(label, k.map, goals, gamma, k.existential, planner,
                                                         k.fallback, domain), generalized)
               for label, goals in jobs if label[0] != "own")
    own_calls = [(1, joblib.delayed(plan_job)(label, k.map, goals, gamma, k.existential, own_planner, k.fallback, domain))
                 for label, goals in own_jobs]
    for label, policy in tqdm(rounds(own_calls), desc="own policies", total=len(own_jobs),
                              disable=not (progress and own_jobs), dynamic_ncols=True):
        knowledge.own[label[1]] = policy
        store.save_json("own", label[1], keys[label], policy)
    wanted, grouped_keys = _missing_groupings(config, store, knowledge, base)
    for stored in knowledge.grouped:
        ready(knowledge, ("grouping", *stored))
    own_hash = {s: _policy_hash_once(knowledge.own[s]) for s in k.sources}
    libraries = {}
    for o, order in enumerate(knowledge.orderings):
        for delta in k.deltas:
            key = {**base, "planner": own_planner, "kind": "library", "delta": delta, "sources": list(order),
                   "own": [own_hash[s] for s in order]}
            name = f"o{o}-{library_name(delta)}"
            payload = store.load_json("libraries", name, key)
            if payload is None:
                libraries[(o, delta)] = (name, key)
            else:
                knowledge.entered[(o, delta)] = [e["entered"] for e in payload["entries"]]
    # W_i(π_j) of the sources under the own policies, one job per source: what LG's groupings
    # and the libraries weigh (eq. 3), computed once for both
    needed = k.sources if libraries else sorted({s for names, _ in wanted.values() for s in names},
                                                 key=k.sources.index)
    own_list = [knowledge.own[s] for s in k.sources]
    rows = dict(rounds([(1, joblib.delayed(cross_job)(s, k.map, s, gamma, k.existential, own_list, domain))
                        for s in needed]))
    place = {s: i for i, s in enumerate(k.sources)}
    for (o, delta), (name, key) in libraries.items():
        order = knowledge.orderings[o]
        entries = library_entries([_task_name(k.map, s, gamma, domain) for s in order],
                                  [[rows[s][place[t]] for t in order] for s in order], delta)
        store.save_json("libraries", name, key, {"entries": [asdict(e) for e in entries]})
        knowledge.entered[(o, delta)] = [e.entered for e in entries]
    knowledge.entered = {(o, d): knowledge.entered[(o, d)] for o in range(len(knowledge.orderings)) for d in k.deltas}
    ready(knowledge, ("sources",))
    tests = k.test_budget() is not None  # LG's merge tests planned on a budget of their own
    test_planner = k.planner(test=True)

    def union_call(kind: str, goals: tuple[str, ...], settings: dict[str, Any]) -> Any:
        return joblib.delayed(union_job)((kind, goals), k.map, goals, gamma, k.existential, settings, domain)

    grouped = plan_groupings(
        k.sources, wanted, k.group_share, lambda goals: union_call("union", goals, test_planner), rows,
        rounds, progress=progress, final_call=(lambda goals: union_call("final", goals, planner)) if tests else None)
    for (method, o, n), (groups, policies) in grouped.items():
        policies = [knowledge.own[g[0]] if p is None else p for g, p in zip(groups, policies)]
        if k.fallback != "uniform":
            policies = [with_fallback(parsed_policy(p), [compiled(k.map, s, gamma, k.existential, domain) for s in g],
                                     k.fallback).to_dict() for g, p in zip(groups, policies)]
        payload = {"groups": [[_task_name(k.map, s, gamma, domain) for s in g] for g in groups], "policies": policies}
        knowledge.grouped[(method, o, n)] = payload
        store.save_json("grouped", f"o{o}-n{n}-{method}", grouped_keys[(method, o, n)], payload)
        ready(knowledge, ("grouping", method, o, n))
    return knowledge


def _missing_groupings(config: ReproductionConfig, store: Store, knowledge: Knowledge, base: dict[str, Any]
                       ) -> tuple[dict[tuple[str, int, int], tuple[tuple[str, ...], int | str]], dict[tuple, dict[str, Any]]]:
    """The libraries of generalized policies (LG, LG<k>) of every (ordering, n) a cell needs
    and the store has not, as (method, ordering, n) -> (its sources, its group count) (the
    stored ones are loaded into ``knowledge``); and every record's key."""
    k = config.knowledge
    missing = {}
    keys = {}
    for method, n in sorted(needed_groupings(config)):
        for o, order in enumerate(knowledge.orderings):
            goals = order[:n]
            key = {**base, "kind": "grouped", "groups": group_count(method), "share": k.group_share,
                   "union_order": "sources", "sources": list(goals), "own": [_policy_hash_once(knowledge.own[s]) for s in goals]}
            if (budget := k.test_budget()) is not None:  # the full-plan tests' records keep their keys
                key["test_iterations"] = budget
            keys[(method, o, n)] = key
            payload = store.load_json("grouped", f"o{o}-n{n}-{method}", key)
            if payload is None:
                missing[(method, o, n)] = (goals, group_count(method))
            else:
                knowledge.grouped[(method, o, n)] = payload
    return missing, keys


# -- cells -------------------------------------------------------------------------------------


def cell_job_args(config: ReproductionConfig, knowledge: Knowledge, cell: Cell) -> tuple[dict[str, Any], tuple]:
    """(the cell's storage key, the arguments of :func:`learn_job`)."""
    exp = config.experiment_named(cell.experiment).record
    target = (exp.map, cell.target, config.learning.gamma, config.knowledge.existential, domain_source(config.domain))
    policies = knowledge.policies(config.method(cell.method), cell.ordering, cell.n,
                                  lambda members: best_member(target, tuple(_policy_hash_once(p) for p in members), members))
    learning = _learning_dict(config.cell_learning(cell.method))
    seed = cell_seed(config, cell)
    digests = tuple(_policy_hash_once(p) for p in policies)
    task: dict[str, Any] = {**map_key(exp.map, config.domain), "goal": cell.target,
                            "existential": config.knowledge.existential}
    key = {"cell": {f.name: getattr(cell, f.name) for f in fields(cell)}, "seed": seed, "learning": {**learning, "episodes": cell.episodes}, "task": task,
           "policies": list(digests)}
    args = (cell, exp.map, config.learning.gamma, config.knowledge.existential, learning, policies, seed, digests,
            config.evaluation.windows_for(cell.episodes))
    domain = domain_source(config.domain)
    # only the kinds that read them keep the choice probabilities (Fig. 11's 40,000 cells on every
    # target would store some 2 GB of them, read by no report)
    reads = config.experiment_named(cell.experiment).kind.reads_choice
    if domain == NAVIGATION:  # the navigation tasks' keys name no domain (run folders keep their keys)
        return key, (*args, NAVIGATION, reads)
    task["domain"] = config.domain
    return key, (*args, domain, reads)


Target = tuple[str, str, float, bool, tuple[str, str | None]]
"""(map, goal, γ, existential, domain): the arguments of :func:`compiled`."""


def best_member(target: Target, digests: tuple[str, ...], members: Sequence[dict[str, Any]]) -> int:
    """The index of the member of the highest exact W on the target task (the first of equals)."""
    return _best_member(target, digests, tuple(members))


@memoize(maxsize=4096, key=lambda target, digests, members: (target, digests))
def _best_member(target: Target, digests: tuple[str, ...], members: tuple) -> int:
    task = compiled(*target)
    values = [evaluate(task, parsed_policy(p, d)).W for p, d in zip(members, digests)]
    return max(range(len(values)), key=lambda i: (values[i], -i))


@memoize(maxsize=8)
def _learning_dict(learning: LearningConfig) -> dict[str, Any]:
    """The learning settings as data, once per run (not once per cell; callers copy it)."""
    return learning.to_dict()


@dataclass
class RunSummary:
    config: ReproductionConfig
    knowledge: Knowledge
    results: dict[Cell, CellResult]
    computed: int
    reused: int
    seconds: float
    steps: int
    planning_seconds: float = 0.0
    """Of ``seconds``, the time until every policy was planned or loaded; cells are learned
    from the start, beside the planning."""
    given: ReproductionConfig | None = None
    """The configuration as given (what the run's config.toml holds: a ``[placement] seed``
    beside the shipped map names); ``config`` is the one run, its maps the placed map files.
    None: ``config`` itself."""
    learning_seconds: float = 0.0
    """The workers' wall time in the cells computed, summed over the cells (they overlap the
    planning and each other)."""


def reproduce(config: ReproductionConfig, out: str | Path, backend: str = "loky", jobs: int = 1,
              address: str | None = None, progress: bool = True, records: str | Path | None = None) -> RunSummary:
    """Run (or resume) every cell of ``config`` under ``out``; figures and report are separate
    (:func:`absprob.experiments.report.document.write_report`). ``records`` is a folder of planning and
    cell records shared with other runs (default: ``out`` itself); records are keyed by their
    full inputs, so runs of different configurations can share one."""
    start = time.perf_counter()
    _HASHED.clear()
    config.check_goals()  # before any work: a wrong goal name would surface only inside a job
    with contextlib.ExitStack() as stack:
        store = stack.enter_context(Store(out, config.fingerprint(), records,  # locked: one run per folder
                                          run_files(config)))
        try:
            n_jobs = stack.enter_context(open_backend(backend, jobs, address))
            return _run(config, store, _dispatcher(n_jobs, stack), progress, start)
        except Exception as e:
            why = lost_worker(e)
            if why is None:
                raise
            raise BackendError(f"a worker process died during the run ({why}); the {store.writes} results written "
                               f"so far are kept: start the same command again to resume (absprob reproduce "
                               f"--config {store.root / 'config.toml'} --out {store.root})") from None


def run_files(config: ReproductionConfig) -> tuple[str, ...]:
    """The figures the report writes for a user's experiments (the paper's are store.RUN_FILES)."""
    return tuple(f"figures/{e.stem}{suffix}.png" for d in config.experiment
                 for e in [config.experiment_named(d.name)] for suffix in e.kind.figures)


def _run(config: ReproductionConfig, store: Store, run: Callable, progress: bool, start: float) -> RunSummary:
    # once the folder is known to be ours: an interrupted run can be resumed with --config
    save_config(config, store.root / "config.toml")
    store.check()
    given, config = config, apply_placement(config, store.root)  # [placement] seed: placed map files (same goal names)
    cells = all_cells(config)
    rounds = Rounds(run, _workers(run))
    learning = _Learning(config, store, cells, rounds, progress)
    try:
        knowledge = plan_knowledge(config, store, rounds, progress, learning.ready)
        planned = time.perf_counter()
        rounds.drain()
    finally:
        learning.bar.close()
    ordered = {c: learning.results[c] for c in cells}
    return RunSummary(config, knowledge, ordered, learning.computed, learning.reused, time.perf_counter() - start,
                      sum(r.steps for r in ordered.values()), planned - start, given, learning.seconds)


def waits_for(method: Method, cell: Cell) -> tuple:
    """What of the planning a cell of ``method`` waits for (a :data:`Ready` message)."""
    plans = method.record.plans
    if plans == NONE:
        return ("none",)
    if plans == SOURCES:
        return ("sources",)
    if plans == GENERALIZED_POLICY:
        return ("generalized", cell.ordering, cell.n)
    assert plans == GROUPING, plans
    return ("grouping", cell.method, cell.ordering, cell.n)


class _Learning:
    """The run's cells, each read from the store or handed to the rounds as a filler once the
    planning has made what it reuses; each result is written as it arrives."""

    def __init__(self, config: ReproductionConfig, store: Store, cells: Sequence[Cell], rounds: Rounds,
                 progress: bool) -> None:
        self.config, self.store, self.rounds = config, store, rounds
        self.waiting: dict[tuple, list[Cell]] = {}
        for cell in cells:
            self.waiting.setdefault(waits_for(config.method(cell.method), cell), []).append(cell)
        self.results: dict[Cell, CellResult] = {}
        self.keys: dict[Cell, dict[str, Any]] = {}
        self.computed = self.reused = self.steps = 0
        self.seconds = 0.0
        self.bar = tqdm(total=len(cells), desc="cells", unit="cell", disable=not progress, dynamic_ncols=True)

    def ready(self, knowledge: Knowledge, what: tuple) -> None:
        fillers = []
        for cell in self.waiting.pop(what, ()):
            key, args = cell_job_args(self.config, knowledge, cell)
            self.keys[cell] = key
            options = len(key["policies"]) + 1 if key["policies"] else None
            stored = self.store.load_cell(cell, key, self.config.evaluation.windows_for(cell.episodes), options,
                                          options is not None and self.config.experiment_named(cell.experiment).kind.reads_choice)
            if stored is None:
                fillers.append(Filler(cell.executions * cell.episodes * EPISODE_COST, joblib.delayed(learn_job)(*args),
                                      self.done))
            else:
                self.results[cell] = stored
                self.reused += 1
                self.bar.update()
        self.rounds.add(fillers)

    def done(self, result: tuple[Cell, CellResult]) -> None:
        cell, outcome = result
        self.store.save_cell(cell, self.keys[cell], outcome)
        self.results[cell] = outcome
        self.computed += 1
        self.steps += outcome.steps
        self.seconds += outcome.seconds
        self.bar.set_postfix_str(f"{self.steps / 1e6:.1f}M env steps", refresh=False)
        self.bar.update()


EPISODE_COST = 1.5e-4
"""A learning episode's cost in the rounds' unit, a task's plan (AbsProb-PI's 200 iterations):
at the paper scale a cell of 25 × 2,000 episodes took 67 ms on fv2006 and 206 ms on newdomain,
a plan 13 ms per task (2026-12-25, one core). It only orders the jobs and tops up the rounds."""


def _dispatcher(n_jobs: int, stack: contextlib.ExitStack | None = None) -> Callable:
    """``run(calls)`` yields results as they finish. Back-ends without joblib's generators
    (Ray's) get the calls in chunks of a few per worker, so results still reach the store
    chunk by chunk rather than at the very end; with ``stack`` they keep one pool of workers
    open in it for every call (Ray starts a pool in seconds, and a run makes a call per round
    of its planning), else one per call."""
    backend = joblib.parallel.get_active_backend()[0]
    streams = getattr(backend, "supports_return_generator", False)
    kept = None if streams or stack is None else stack.enter_context(joblib.Parallel(n_jobs=n_jobs, batch_size=1))

    def results(calls: list):
        if streams:
            parallel = joblib.Parallel(n_jobs=n_jobs, return_as="generator_unordered", batch_size=1,
                                       pre_dispatch="2*n_jobs")
            yield from parallel(calls)
            return
        chunk = 2 * n_jobs
        with contextlib.nullcontext(kept) if kept is not None else joblib.Parallel(n_jobs=n_jobs, batch_size=1) as parallel:
            for start in range(0, len(calls), chunk):
                yield from parallel(calls[start:start + chunk])

    def run(calls: list, desc: str | None, total: int | None, progress: bool):
        if not calls:
            return iter(())
        out = results(calls)
        return tqdm(out, desc=desc, total=total, disable=not progress, dynamic_ncols=True) if progress else out
    run.n_jobs = n_jobs  # type: ignore[attr-defined]
    return run


def _workers(run: Callable) -> int:
    """How many jobs ``run`` runs at once (1 for a caller's own function)."""
    return max(1, int(getattr(run, "n_jobs", 1)))
