"""The library builder (paper Fig. 2): the inclusion rule on hand-made W values, and on
real tasks for δ = 0 and δ = 1."""

from types import SimpleNamespace

import pytest

import absprob.planning.library as library_module
from absprob.errors import ParameterError
from absprob.planning.absprob_pi import AbsProbPIConfig
from absprob.planning.evaluation import evaluate
from absprob.planning.library import build_library, plan_own_policies
from absprob.tasks.policies import AbstractPolicy
from absprob.tasks.compiled import Task, compile_task


def test_inclusion_rule_on_hand_made_values(monkeypatch):
    from absprob.domains.navigation import NAVIGATION

    names = ["t0", "t1", "t2", "t3"]
    tasks = [SimpleNamespace(name=n) for n in names]
    policies = {n: AbstractPolicy(NAVIGATION, metadata={"own": n}) for n in names}
    # W[task][policy]: t1 is served well by p0 (0.9 of own), t2 badly (0.3), t3 by p2 (0.6)
    W = {
        "t0": {"t0": 1.0},
        "t1": {"t0": 0.45, "t1": 0.5},
        "t2": {"t0": 0.3, "t1": 0.2, "t2": 1.0},
        "t3": {"t0": 0.1, "t1": 0.0, "t2": 0.6, "t3": 1.0},
    }
    monkeypatch.setattr(library_module, "evaluate",
                        lambda task, policy: SimpleNamespace(W=W[task.name][policy.metadata["own"]]))
    planner = lambda task, config: policies[task.name]
    res = build_library(tasks, 0.5, planner=planner)
    assert [p.metadata["own"] for p in res.policies] == ["t0", "t2"]  # t1: 0.45 >= 0.25; t2: 0.3 < 0.5; t3: 0.6 >= 0.5
    assert [(e.name, e.W_own, e.W_max, e.entered) for e in res.entries] == [
        ("t0", 1.0, None, True), ("t1", 0.5, 0.45, False), ("t2", 1.0, 0.3, True), ("t3", 1.0, 0.6, False)]
    assert len(build_library(tasks, 0.0, planner=planner)) == 1
    full = build_library(tasks, 1.0, planner=planner)  # every own policy beats the library on its task
    assert len(full) == 4 and [e.W_max for e in full.entries] == [None, 0.45, 0.3, 0.6]
    # δ = 0.3: t1 0.45 >= 0.15 out; t2 0.3 < 0.3 is false (strict) out; t3 then sees only p0: 0.1 < 0.3 in
    third = build_library(tasks, 0.3, planner=planner)
    assert [p.metadata["own"] for p in third.policies] == ["t0", "t3"] and third.entries[3].W_max == 0.1


@pytest.fixture(scope="module")
def sources():
    tasks = [compile_task(Task("fv2006", g)) for g in ("S3", "S9", "S14", "S20")]
    return tasks, plan_own_policies(tasks, config=AbsProbPIConfig(max_iterations=25))


def test_delta_zero_keeps_only_the_first(sources):
    tasks, own = sources
    res = build_library(tasks, 0.0, own_policies=own)
    assert len(res) == 1 and res.policies[0] is own[0]
    assert [e.entered for e in res.entries] == [True, False, False, False]


def test_delta_one_keeps_every_policy_that_beats_the_library(sources):
    tasks, own = sources
    res = build_library(tasks, 1.0, own_policies=own)
    library = [own[0]]
    for task, policy, entry in zip(tasks[1:], own[1:], res.entries[1:]):
        W_max = max(evaluate(task, p).W for p in library)
        W_own = evaluate(task, policy).W
        assert entry.W_max == pytest.approx(W_max) and entry.W_own == pytest.approx(W_own)
        assert entry.entered == (W_max < W_own)
        if entry.entered:
            library.append(policy)
    assert list(res.policies) == library


def test_bad_arguments(sources):
    tasks, own = sources
    with pytest.raises(ParameterError, match=r"delta = 1.5 is out of range"):
        build_library(tasks, 1.5, own_policies=own)
    with pytest.raises(ParameterError, match=r"delta = -0.1"):
        build_library(tasks, -0.1, own_policies=own)
    with pytest.raises(ParameterError, match="own_policies has 3 policies for 4"):
        build_library(tasks, 0.5, own_policies=own[:3])
    with pytest.raises(ParameterError, match="empty task list"):
        build_library([], 0.5)


def test_entries_from_a_table_of_values_are_build_librarys_to_the_bit():
    from absprob.planning.library import library_entries

    config = AbsProbPIConfig(max_iterations=10)
    tasks = [compile_task(Task("fv2006", g)) for g in ("S4", "S1", "S9", "S2", "S7")]
    own = plan_own_policies(tasks, config=config)
    values = [[evaluate(t, p).W for p in own] for t in tasks]
    for delta in (0.0, 0.25, 0.5, 0.9, 1.0):
        built = build_library(tasks, delta, own_policies=own)
        assert library_entries([t.name for t in tasks], values, delta) == built.entries
    # hand-made: the rule and its strict inequality, as above
    hand = [[1.0, 0, 0], [0.45, 0.5, 0], [0.3, 0.2, 1.0]]
    assert [e.entered for e in library_entries(["a", "b", "c"], hand, 0.3)] == [True, False, False]
    assert [e.entered for e in library_entries(["a", "b", "c"], hand, 0.5)] == [True, False, True]
    with pytest.raises(ParameterError, match="values must be 3 x 3"):
        library_entries(["a", "b", "c"], hand[:2], 0.5)
    with pytest.raises(ParameterError, match="delta"):
        library_entries(["a"], [[1.0]], 1.5)
