"""Rounds of planning jobs topped up with jobs that wait for nothing, and the runner's cells
learned beside the planning: the same numbers as learned after it."""

from __future__ import annotations

import dataclasses
import time

import numpy as np

from absprob.experiments.run import runner
from absprob.experiments.run.rounds import Filler, Rounds, take_fillers
from absprob.experiments.run.store import Store

from ..conftest import tiny_config


def serial(calls, desc=None, total=None, progress=False):
    return (function(*args, **kwargs) for function, args, kwargs in calls)


def test_fillers_top_a_round_up_to_workers_times_its_longest_job():
    pending = [Filler(c, f"f{c}") for c in (9, 5, 3, 2, 1)]
    calls = [(6, "u6"), (2, "u2")]
    taken = take_fillers(calls, pending, n_jobs=2, last=False)
    # room = 2 x 6 - 8 = 4: 9 and 5 do not fit, 3 does (room 1), then 1
    assert [f.call for f in taken] == ["f3", "f1"]
    assert [f.cost for f in pending] == [9, 5, 2]
    taken = take_fillers(calls, pending, n_jobs=2, last=True)
    assert not pending and [f.cost for f in taken] == [9, 5, 2]


def test_a_round_yields_its_own_results_and_hands_each_filler_its_own():
    got: list = []
    rounds = Rounds(serial, n_jobs=2)
    rounds.add([Filler(1, (lambda: "f1", (), {}), got.append), Filler(9, (lambda: "f9", (), {}), got.append)])
    # room = 2 x 3 - 4 = 2: the filler of cost 1 joins, the one of cost 9 waits
    assert list(rounds([(3, (lambda: "u3", (), {})), (1, (lambda: "u1", (), {}))])) == ["u3", "u1"]
    assert got == ["f1"] and [f.cost for f in rounds.pending] == [9]
    rounds.drain()
    assert got == ["f1", "f9"] and not rounds.pending


def test_one_worker_takes_no_fillers_into_a_round():
    rounds = Rounds(serial, n_jobs=1)
    rounds.add([Filler(1, (lambda: "f", (), {}))])
    assert list(rounds([(2, (lambda: "u", (), {}))])) == ["u"] and len(rounds.pending) == 1


def test_cells_learned_beside_the_planning_equal_cells_learned_after_it(tmp_path, monkeypatch):
    # two "workers" in this process, so the rounds take fillers, and a log of what ran in which order
    order: list[str] = []

    def logged(function, name):
        def call(*args, **kwargs):
            order.append(name if name != "learn" else f"learn {args[0].method}")
            return function(*args, **kwargs)
        call.__name__ = function.__name__
        return call

    for name in ("plan_job", "union_job", "cross_job", "learn_job"):
        monkeypatch.setattr(runner, name, logged(getattr(runner, name), name.split("_")[0]))

    def run(calls, desc=None, total=None, progress=False):
        return serial(calls)
    run.n_jobs = 2  # type: ignore[attr-defined]

    # one grouping (one ordering, n = 3) and no generalized policy to plan: each of LG's rounds
    # plans one union, which leaves the second worker free for the cells
    base = tiny_config()
    config = base.replace(knowledge=dataclasses.replace(base.knowledge, orderings=1),
                          fig10=dataclasses.replace(base.fig10, methods=("no_transfer", "L25", "LG")),
                          fig11=dataclasses.replace(base.fig11, methods=("L25",)),
                          fig12=dataclasses.replace(base.fig12, methods=("no_transfer", "L25")))
    with Store(tmp_path / "run", config.fingerprint()) as store:
        summary = runner._run(config, store, run, False, time.perf_counter())
    # the cells without transfer fill the planning's rounds: some is learned before LG's last union
    last_union = max(i for i, name in enumerate(order) if name == "union")
    assert any(name == "learn no_transfer" for name in order[:last_union]), " ".join(order)
    assert summary.computed == len(summary.results) and summary.learning_seconds > 0
    # each cell as it would be computed once every policy was planned: the same numbers
    for cell, result in summary.results.items():
        _, args = runner.cell_job_args(summary.config, summary.knowledge, cell)
        _, after = runner.learn_job(*args)
        for name, array in after.arrays().items():
            np.testing.assert_array_equal(result.arrays()[name], array, err_msg=f"{cell.identity}: {name}")


def test_generalized_policies_in_the_sources_order_plan_each_set_once(tmp_path, monkeypatch):
    from absprob.planning import AbsProbPIConfig, absprob_pi_multiple
    from absprob.tasks.compiled import Task, compile_task

    planned: list[tuple[str, ...]] = []
    plan_job = runner.plan_job

    def counted(label, map_name, goals, *args, **kwargs):
        planned.append(tuple(goals))
        return plan_job(label, map_name, goals, *args, **kwargs)

    monkeypatch.setattr(runner, "plan_job", counted)
    base = tiny_config()
    config = base.replace(knowledge=dataclasses.replace(base.knowledge, generalized_order="sources"),
                          experiments=("10",), fig10=dataclasses.replace(base.fig10, methods=("generalized",)))
    run = runner.reproduce(config, tmp_path / "run", jobs=1, progress=False)
    sources = config.knowledge.sources
    # n = 3 of both orderings is one set: planned once, in the sources' order (the own policies
    # are one task each)
    assert [goals for goals in planned if len(goals) > 1] == [sources]
    expected = absprob_pi_multiple([compile_task(Task("fv2006", s)) for s in sources],
                                   AbsProbPIConfig(**config.knowledge.planner())).policy.to_dict()
    assert run.knowledge.generalized[(0, 3)] == run.knowledge.generalized[(1, 3)] == expected
    # the default plans each ordering's in its own order
    planned.clear()
    default = runner.reproduce(base.replace(experiments=("10",), fig10=config.fig10), tmp_path / "default", jobs=1,
                               progress=False)
    orders = default.knowledge.orderings
    assert orders[0] != orders[1] and sorted(g for g in planned if len(g) > 1) == sorted(orders)


def test_a_round_of_no_calls_waits_for_the_drain():
    got: list = []
    rounds = Rounds(serial, n_jobs=2)
    rounds.add([Filler(1, (lambda: "f", (), {}), got.append)])
    assert list(rounds([])) == [] and got == [] and len(rounds.pending) == 1
    rounds.drain()
    assert got == ["f"]
