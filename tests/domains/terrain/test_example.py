"""The illustrative example (paper §IV-C, Figs. 3-5) planned and evaluated end to end.

π1 = AbsProb-PI(task 1), π2 = AbsProb-PI(task 2), πg = AbsProb-PI-multiple(task 1, task 2);
each claim of the paper's text is one test, checked with the exact evaluation (eq. 3).
"""

from __future__ import annotations

import numpy as np
import pytest

from absprob.domains.terrain import TERRAIN
from absprob.planning import evaluate, optimal_values
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi, absprob_pi_multiple
from absprob.tasks.policies import AbstractPolicy
from absprob.tasks.compiled import AbstractRegistry, Task, compile_task

GAMMA = 0.95
EPSILON = AbsProbPIConfig().epsilon
TERRAINS = ("dirt", "sand", "grass", "rocks")


@pytest.fixture(scope="module")
def example():
    registry = AbstractRegistry(TERRAIN)
    tasks = [compile_task(Task(f"task{i}", "goal", GAMMA, "terrain"), registry=registry) for i in range(1, 5)]
    policies = {
        "pi1": absprob_pi(tasks[0]).policy,
        "pi2": absprob_pi(tasks[1]).policy,
        "pig": absprob_pi_multiple(tasks[:2]).policy,
    }
    uniform = registry.action_mask() / registry.action_mask().sum(axis=1, keepdims=True)
    W = {name: [evaluate(t, p).W for t in tasks] for name, p in policies.items()}
    W["uniform"] = [evaluate(t, uniform).W for t in tasks]
    return tasks, policies, W


def probs(policy: AbstractPolicy, terrain: str) -> np.ndarray:
    return policy.probabilities(TERRAIN.parse_abstract(f"{terrain}(X0)"))


def most_likely(policy: AbstractPolicy, terrain: str) -> str:
    """Ties go to the first abstract action in class order, as in the planner."""
    return TERRAIN.abstract_actions[int(np.argmax(probs(policy, terrain)))]


def test_pi1_takes_the_sandy_move_on_dirt_and_pi2_the_grassy_one(example):
    tasks, policies, _ = example
    start_moves = dict(enumerate_landings(tasks[0], 0))
    assert tasks[0].abstract_state(start_moves["east"]).key == TERRAIN.parse_abstract("sand(X0)").key
    assert tasks[0].abstract_state(start_moves["south"]).key == TERRAIN.parse_abstract("grass(X0)").key
    assert most_likely(policies["pi1"], "dirt") == "east"
    assert most_likely(policies["pi2"], "dirt") == "south"
    assert most_likely(policies["pi1"], "sand") == "east", "π1 follows sand to the goal"
    assert most_likely(policies["pi2"], "sand") == "west", "π2 leaves task 2's dead end"


def enumerate_landings(task, s: int) -> list[tuple[str, int]]:
    """(abstract action, landing state) of every move of deterministic state s."""
    rows = task.T[s * task.n_moves:(s + 1) * task.n_moves].toarray()
    return [(TERRAIN.abstract_actions[m], int(np.argmax(rows[m]))) for m in range(task.n_moves)]


def test_generalized_policy_has_the_most_likely_actions_of_pi2(example):
    """The paper: "coincidentally πg is exactly equal to π2". On rocks π2 is uniform (task 2
    never acts there: its only rocks cell is the goal), so its most likely action is the
    tie-break, north, which is also πg's (task 1's second rocks cell leads north)."""
    _, policies, _ = example
    for terrain in TERRAINS:
        assert most_likely(policies["pig"], terrain) == most_likely(policies["pi2"], terrain), terrain
    assert [most_likely(policies["pig"], t) for t in TERRAINS] == ["south", "west", "east", "north"]
    np.testing.assert_allclose(probs(policies["pi2"], "rocks"), 0.25)
    # πg is stochastic where the tasks disagree: on sand it keeps a real chance of going east
    assert 0.1 < probs(policies["pig"], "sand")[1] < 0.5


def test_each_source_policy_is_best_on_its_own_task(example):
    _, _, W = example
    assert W["pi1"][0] > W["pi2"][0]
    assert W["pi2"][1] > W["pi1"][1]
    assert W["pi1"][1] < 0.05, "π1 on task 2 goes into the sandy dead end"


def test_generalized_policy_is_best_on_both_sources_together(example):
    _, _, W = example
    total = {name: W[name][0] + W[name][1] for name in W}
    assert total["pig"] > total["pi1"] and total["pig"] > total["pi2"]


def test_target_task3_favours_pi1_and_pi2_helps_on_a_longer_way(example):
    _, _, W = example
    assert W["pi1"][2] > W["pig"][2] >= W["pi2"][2] > W["uniform"][2]
    assert W["pi2"][2] > 0.5


def test_target_task4_pi1_leads_into_a_dead_end_pi2_and_pig_help(example):
    _, _, W = example
    assert W["pi1"][3] < 0.05 < W["uniform"][3], "π1 is worse than no knowledge: negative transfer"
    assert min(W["pi2"][3], W["pig"][3]) > 0.75


def test_optimum_by_hand_bounds_every_policy(example):
    """W* = γ^(steps of the shortest path): 2, 3, 3, 4 steps on tasks 1-4."""
    tasks, _, W = example
    for task, steps in zip(tasks, (2, 3, 3, 4)):
        assert optimal_values(task)[1] == pytest.approx(GAMMA**steps, abs=1e-12)
    for name in ("pi1", "pi2", "pig", "uniform"):
        assert all(w <= GAMMA**steps + 1e-12 for w, steps in zip(W[name], (2, 3, 3, 4)))


def test_policies_are_epsilon_soft_and_at_most_epsilon_greedy(example):
    _, policies, _ = example
    for name, policy in policies.items():
        for terrain in TERRAINS:
            p = probs(policy, terrain)
            assert p.sum() == pytest.approx(1.0)
            assert p.min() >= EPSILON / 4 - 1e-12, (name, terrain)
            assert p.max() <= 1 - EPSILON + EPSILON / 4 + 1e-12, (name, terrain)


def test_exact_evaluation_agrees_with_value_iteration(example):
    """V_π of πg on every task by iterating V ← R + γ T_π V (an independent method)."""
    tasks, policies, _ = example
    for task in tasks:
        pi = np.array([probs(policies["pig"], str(task.abstract_state(s)).split("(")[0]) for s in range(task.n_states)])
        T = task.T.toarray().reshape(task.n_states, task.n_moves, task.n_states)
        T_pi = np.einsum("sm,smt->st", pi, T)
        V = np.zeros(task.n_states)
        for _ in range(2000):
            V = task.R + GAMMA * T_pi @ V
        assert evaluate(task, policies["pig"]).W == pytest.approx(task.b0 @ V, abs=1e-10)


def test_terrain_policies_round_trip_through_json(example, tmp_path):
    _, policies, _ = example
    path = tmp_path / "pig.json"
    policies["pig"].save(path)
    again = AbstractPolicy.load(path)
    assert again.domain_class is TERRAIN
    for terrain in TERRAINS:
        np.testing.assert_allclose(probs(again, terrain), probs(policies["pig"], terrain))
