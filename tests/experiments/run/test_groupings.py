"""LG's groupings of a run planned side by side: each union once, each grouping as alone."""

from __future__ import annotations

import collections

import pytest

from absprob.experiments.run.groupings import plan_groupings
from absprob.experiments.run.rounds import Filler, Rounds
from absprob.planning import AbsProbPIConfig, absprob_pi_multiple, evaluate, plan_own_policies
from absprob.planning.grouping import group_sources
from absprob.tasks.compiled import Task, compile_task

CONFIG = AbsProbPIConfig(max_iterations=10)
SOURCES = ("S1", "S2", "S3", "S4")


@pytest.fixture(scope="module")
def sources():
    tasks = {s: compile_task(Task("fv2006", s)) for s in SOURCES}
    own = dict(zip(SOURCES, plan_own_policies(list(tasks.values()), config=CONFIG)))
    return tasks, own


def rows(sources):
    """W_i(π_j) of every source under every own policy, in SOURCES order."""
    tasks, own = sources
    return {s: [evaluate(tasks[s], own[t]).W for t in SOURCES] for s in SOURCES}


def serial(calls, desc=None, total=None, progress=False):
    return (function(*args, **kwargs) for function, args, kwargs in calls)


def test_every_union_is_planned_once_and_each_grouping_is_as_planned_alone(sources):
    tasks, own = sources
    asked: collections.Counter = collections.Counter()

    def union(goals):
        asked[goals] += 1
        result = absprob_pi_multiple([tasks[g] for g in goals], CONFIG)
        return (lambda: (("union", goals), result.W, result.policy.to_dict()), (), {})

    filled: list = []
    rounds = Rounds(serial, n_jobs=2)
    rounds.add([Filler(1, (lambda: (("gen", 0, 1), "payload"), (), {}), filled.append)])
    orders = [("S3", "S1", "S4", "S2"), ("S2", "S4", "S1", "S3")]
    wanted = {("LG", o, n): (order[:n], "auto") for o, order in enumerate(orders) for n in (3, 4)}
    wanted[("LG2", 0, 4)] = (orders[0], 2)
    out = plan_groupings(SOURCES, wanted, 0.9, union, rows(sources), rounds)
    rounds.drain()  # whether a round had room for it or not
    assert filled == [(("gen", 0, 1), "payload")]
    assert asked and max(asked.values()) == 1  # no union planned twice, whatever ordering asked
    planned_alone = 0

    def counted(ts, config):
        nonlocal planned_alone
        planned_alone += 1
        return absprob_pi_multiple(ts, config)

    for (method, o, n), (groups, policies) in out.items():
        names = wanted[(method, o, n)][0]
        alone = group_sources([tasks[s] for s in names], wanted[(method, o, n)][1], CONFIG,
                              own_policies=[own[s] for s in names], share=0.9, planner=counted,
                              rank=[SOURCES.index(s) for s in names])
        assert [tuple(f"fv2006:{s}" for s in g) for g in groups] == list(alone.groups)
        expected = [p.to_dict() for p in alone.policies]
        assert [own[g[0]].to_dict() if p is None else p for g, p in zip(groups, policies)] == expected
    # five groupings of the same four sources share unions: fewer plans than alone
    assert len(asked) < planned_alone


def test_no_grouping_leaves_the_fillers_to_the_drain_which_runs_those_they_add():
    filled: list = []
    rounds = Rounds(serial, n_jobs=2)

    def more(result):  # a planned policy makes a cell ready: the drain runs it too
        filled.append(result)
        rounds.add([Filler(5, (lambda: "cell", (), {}), filled.append)])

    rounds.add([Filler(2, (lambda: (("gen", 0, 2), "a"), (), {}), filled.append),
                Filler(1, (lambda: (("gen", 0, 1), "b"), (), {}), more)])
    assert plan_groupings(SOURCES, {}, 0.8, None, {}, rounds) == {}
    assert filled == [] and len(rounds.pending) == 2
    rounds.drain()
    assert filled == [(("gen", 0, 2), "a"), (("gen", 0, 1), "b"), "cell"] and not rounds.pending


def test_tests_on_their_own_budget_then_one_round_of_final_groups(sources):
    tasks, own = sources
    short = AbsProbPIConfig(max_iterations=3)
    asked: collections.Counter = collections.Counter()

    def job(kind, config):
        def call(goals):
            asked[(kind, goals)] += 1
            result = absprob_pi_multiple([tasks[g] for g in goals], config)
            return (lambda: ((kind, goals), result.W, result.policy.to_dict()), (), {})
        return call

    orders = [("S3", "S1", "S4", "S2"), ("S2", "S4", "S1", "S3")]
    wanted = {("LG", o, n): (order[:n], "auto") for o, order in enumerate(orders) for n in (3, 4)}
    out = plan_groupings(SOURCES, wanted, 0.9, job("union", short), rows(sources), Rounds(serial, n_jobs=2),
                         final_call=job("final", CONFIG))
    assert max(asked.values()) == 1  # each test and each final group planned once
    finals = {goals for kind, goals in asked if kind == "final"}
    assert finals and finals == {tuple(sorted(g, key=SOURCES.index)) for groups, _ in out.values()
                                 for g in groups if len(g) > 1}
    for (method, o, n), (groups, policies) in out.items():
        names = wanted[(method, o, n)][0]
        alone = group_sources([tasks[s] for s in names], "auto", CONFIG, own_policies=[own[s] for s in names],
                              share=0.9, rank=[SOURCES.index(s) for s in names], test_config=short)
        assert [tuple(f"fv2006:{s}" for s in g) for g in groups] == list(alone.groups)
        assert [own[g[0]].to_dict() if p is None else p for g, p in zip(groups, policies)] == \
            [p.to_dict() for p in alone.policies]
