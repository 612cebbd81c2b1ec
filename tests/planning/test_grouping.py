"""The library of generalized policies: grouping the sources (docs/decisions.md)."""

from __future__ import annotations

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.planning import AbsProbPIConfig, absprob_pi_multiple, evaluate, plan_own_policies
from absprob.planning.grouping import (
    GroupPlans,
    _linkage,
    check_groups,
    cross_evaluation,
    group_sources,
)
from absprob.tasks.compiled import Task, compile_task

CONFIG = AbsProbPIConfig(max_iterations=15)


@pytest.fixture(scope="module")
def sources():
    tasks = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 6)]
    return tasks, plan_own_policies(tasks, config=CONFIG)


def test_cross_evaluation_is_relative_to_each_own_policy(sources):
    tasks, own = sources
    M = cross_evaluation(tasks, own)
    np.testing.assert_array_equal(np.diag(M), np.ones(len(tasks)))
    assert M[1, 3] == evaluate(tasks[1], own[3]).W / evaluate(tasks[1], own[1]).W


def test_average_linkage_by_hand():
    closeness = np.array([[1.0, 0.2, 0.4], [0.2, 1.0, 0.6], [0.4, 0.6, 1.0]])
    assert _linkage(closeness, (0,), (1, 2)) == pytest.approx((0.2 + 0.4) / 2)


def test_fixed_groups_partition_the_sources_and_are_deterministic(sources):
    tasks, own = sources
    first = group_sources(tasks, 2, CONFIG, own_policies=own)
    again = group_sources(tasks, 2, CONFIG, own_policies=own)
    assert len(first) == 2 and first.groups == again.groups
    assert sorted(n for g in first.groups for n in g) == sorted(t.name for t in tasks)
    assert all(a == b for a, b in zip(first.policies, again.policies))
    assert len(group_sources(tasks, 9, CONFIG, own_policies=own)) == len(tasks)  # k > n: one group per task
    assert group_sources(tasks, 1, CONFIG, own_policies=own).groups == (tuple(t.name for t in tasks),)


def test_auto_groups_keep_the_share_of_every_members_value(sources):
    tasks, own = sources
    result = group_sources(tasks, "auto", CONFIG, own_policies=own, share=0.8)
    assert result.groups == group_sources(tasks, "auto", CONFIG, own_policies=own, share=0.8).groups
    by_name = {t.name: (t, p) for t, p in zip(tasks, own)}
    for policy, group in zip(result.policies, result.groups):
        for name in group:
            task, mine = by_name[name]
            assert evaluate(task, policy).W >= 0.8 * evaluate(task, mine).W
    # share 0 merges everything, share 1 keeps every task alone (a merge never keeps all of it)
    assert len(group_sources(tasks, "auto", CONFIG, own_policies=own, share=0.0)) == 1
    assert len(group_sources(tasks, "auto", CONFIG, own_policies=own, share=1.0)) == len(tasks)


def test_bad_group_counts_are_refused():
    for bad in (0, -1, "two", 1.5, True):
        with pytest.raises(ParameterError, match="groups"):
            check_groups(bad)


def test_group_plans_share_a_pair_in_either_order_to_the_bit(sources):
    tasks, _ = sources
    plans = GroupPlans()
    a, b = tasks[1], tasks[3]
    first = plans([a, b], CONFIG)
    assert plans([a, b], CONFIG) is first  # the same union in the same order: the same result object
    swapped = plans([b, a], CONFIG)
    assert plans.planned == 1  # the swapped order is not planned again
    assert swapped.policy.table is first.policy.table  # one table, relabelled
    fresh = absprob_pi_multiple([b, a], CONFIG)
    assert swapped.policy == fresh.policy and swapped.policy.to_dict() == fresh.policy.to_dict()
    assert swapped.W == fresh.W and np.array_equal(swapped.trace, fresh.trace)
    assert np.array_equal(swapped.matrix, fresh.matrix) and swapped.gap == fresh.gap
    # a reordering beyond the first two tasks may change last bits: planned anew
    plans([a, b, tasks[0]], CONFIG)
    plans([tasks[0], a, b], CONFIG)
    assert plans.planned == 3


def test_groupings_of_two_orderings_sharing_plans_are_each_as_planned_alone(sources):
    tasks, own = sources
    plans = GroupPlans()
    alone = 0
    for order in ([0, 1, 2, 3, 4], [3, 1, 4, 0, 2]):
        ts, ps = [tasks[i] for i in order], [own[i] for i in order]
        shared = group_sources(ts, "auto", CONFIG, own_policies=ps, share=0.9, planner=plans)
        counted = GroupPlans()
        fresh = group_sources(ts, "auto", CONFIG, own_policies=ps, share=0.9, planner=counted)
        alone += counted.planned
        assert shared.groups == fresh.groups
        assert [p.to_dict() for p in shared.policies] == [p.to_dict() for p in fresh.policies]
    assert plans.planned < alone  # the second ordering reused some of the first's plans


def test_tests_on_a_budget_of_their_own_plan_each_final_group_in_full(sources):
    tasks, own = sources
    calls = []

    def recording(ts, config):
        calls.append((tuple(t.name for t in ts), config.max_iterations))
        return absprob_pi_multiple(ts, config)

    short = AbsProbPIConfig(max_iterations=4)
    result = group_sources(tasks, "auto", CONFIG, own_policies=own, share=0.8, planner=recording, test_config=short)
    several = [g for g in result.groups if len(g) > 1]
    assert several  # the case exercises a merge
    finals = calls[-len(several):]
    # the merge tests first, all on the tests' budget; then one full plan per final group
    assert all(n == 4 for _, n in calls[:-len(several)]) and calls[:-len(several)]
    assert finals == [(g, CONFIG.max_iterations) for g in several]
    by_name = {t.name: t for t in tasks}
    for policy, group in zip(result.policies, result.groups):
        if len(group) > 1:
            assert policy.to_dict() == absprob_pi_multiple([by_name[n] for n in group], CONFIG).policy.to_dict()
    # the groups are those whose tests passed on the short plans: the default rule fed those plans
    assert result.groups == group_sources(tasks, "auto", short, own_policies=own, share=0.8).groups


def test_tests_on_the_full_budget_give_lg_itself(sources):
    tasks, own = sources
    plain = group_sources(tasks, "auto", CONFIG, own_policies=own, share=0.8)
    same = group_sources(tasks, "auto", CONFIG, own_policies=own, share=0.8, test_config=CONFIG)
    assert same.groups == plain.groups
    assert [p.to_dict() for p in same.policies] == [p.to_dict() for p in plain.policies]
