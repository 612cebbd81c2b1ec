"""AbsProb-PI(-multiple): the gradient against finite differences, ε-softness, the trace,
the gap to W*, determinism and the errors."""

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.planning.absprob_pi import AbsProbPIConfig, absprob_pi, absprob_pi_multiple, epsilon_greedy, gradient
from absprob.planning.evaluation import evaluate, optimal_values
from absprob.tasks.compiled import Task, compile_task
from tests.recorded import close, exact_when_locked


@pytest.fixture(scope="module")
def tasks():
    return [compile_task(Task("fv2006", g)) for g in ("S1", "S7")]


@pytest.fixture(scope="module")
def result(tasks):
    return absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=40))


def total_W(tasks, matrix):
    return sum(evaluate(t, matrix).W for t in tasks)


def test_gradient_matches_central_finite_differences(tasks):
    registry = tasks[0].registry
    mask = registry.action_mask()
    rng = np.random.default_rng(3)
    pi = np.where(mask, rng.random(mask.shape) + 0.1, 0.0)
    pi /= np.maximum(pi.sum(axis=1, keepdims=True), 1e-300)
    eps = 0.05
    G = np.zeros(mask.shape)
    for t in tasks:
        G += gradient(t, pi, evaluate(t, pi), eps)[0]
    visited = np.unique(np.concatenate([t.sigma[~t.terminal] for t in tasks]))
    checked = 0
    for sigma in visited[:: max(1, len(visited) // 8)]:
        for alpha in np.flatnonzero(mask[sigma]):
            target = epsilon_greedy(mask[[sigma]], np.array([alpha]), eps)[0]
            direction = np.zeros(mask.shape)
            direction[sigma] = target - pi[sigma]
            h = 1e-5
            fd = (total_W(tasks, pi + h * direction) - total_W(tasks, pi - h * direction)) / (2 * h)
            assert G[sigma, alpha] == pytest.approx(fd, rel=1e-5, abs=1e-9)
            checked += 1
    assert checked >= 8


def test_policies_are_epsilon_soft_and_rows_sum_to_one(tasks, result):
    mask = tasks[0].registry.action_mask()
    k = mask.sum(axis=1)
    rows = np.flatnonzero(k)
    assert np.allclose(result.matrix[rows].sum(axis=1), 1.0)
    floor = np.where(mask, 0.05 / np.maximum(k, 1)[:, None], 0.0)
    assert np.all(result.matrix >= floor - 1e-12)
    assert np.all(result.matrix[~mask] == 0.0)
    for p in result.policy.table.values():
        assert p.sum() == pytest.approx(1.0)


def test_trace_never_falls_below_the_start_and_ends_above_it(result):
    assert len(result.trace) == result.iterations + 1
    assert np.all(result.trace >= result.trace[0])
    assert result.trace[-1] > 2 * result.trace[0]
    assert result.objective == pytest.approx(sum(result.W))


def test_returned_W_is_the_exact_W_of_the_policy(tasks, result):
    for t, W in zip(tasks, result.W):
        assert evaluate(t, result.policy).W == pytest.approx(W, abs=1e-14)


def test_single_task_against_the_optimum(tasks):
    task = tasks[0]
    res = absprob_pi(task)
    W_star = optimal_values(task)[1]
    # abstract + ε-soft: below W*, but far above the uniform start (measured gap: 0.246 vs 0.358)
    assert res.W[0] <= W_star
    assert res.W[0] > 0.6 * W_star
    assert res.W[0] > 5 * res.trace[0]


def test_deterministic(tasks):
    config = AbsProbPIConfig(max_iterations=15)
    a, b = absprob_pi_multiple(tasks, config), absprob_pi_multiple(tasks, config)
    assert np.array_equal(a.matrix, b.matrix) and np.array_equal(a.trace, b.trace)
    assert a.policy == b.policy


def test_patience_stops_and_reports_convergence(tasks):
    res = absprob_pi_multiple(tasks, AbsProbPIConfig(tolerance=10.0, patience=3))
    assert res.converged and res.iterations == 3
    res = absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=4))
    assert not res.converged and res.iterations == 4


def test_epsilon_greedy_and_ties_go_to_the_first_action():
    mask = np.array([[True, False, True, True], [False, False, False, False]])
    out = epsilon_greedy(mask, np.array([2, 0]), 0.3)
    assert out[0] == pytest.approx([0.1, 0.0, 0.8, 0.1])
    assert np.all(out[1] == 0)
    G = np.array([[1.0, 5.0, 1.0, 1.0]])
    assert int(np.argmax(np.where(mask[:1], G, -np.inf), axis=1)[0]) == 0  # α = 1 is unavailable


@pytest.mark.parametrize("kwargs, message", [
    ({"epsilon": 1.0}, r"epsilon = 1.0 is out of range"),
    ({"epsilon": -0.1}, r"epsilon = -0.1"),
    ({"max_iterations": 0}, r"max_iterations = 0"),
    ({"patience": 2.5}, r"patience = 2.5 must be an integer"),
    ({"tolerance": -1.0}, r"tolerance = -1.0"),
])
def test_config_validation(kwargs, message):
    with pytest.raises(ParameterError, match=message):
        AbsProbPIConfig(**kwargs)


def test_task_list_errors(tasks):
    with pytest.raises(ParameterError, match="empty task list"):
        absprob_pi_multiple([])
    other = compile_task(Task("fv2006", "S2"), existential=True)
    with pytest.raises(ParameterError, match="do not share one abstract-state registry"):
        absprob_pi_multiple([tasks[0], other])


def test_defaults_unchanged_bit_for_bit():
    # numbers of the paper's tie rule (ties to the lowest index) for this same call, recorded on
    # earlier library versions (so to tests/recorded.REL), and bit for bit in the locked
    # environment; the digest is of the policy's probabilities by readable abstract state (JSON
    # floats are exact), not of the matrix, whose rows depend on what the process registered before
    import hashlib
    import json

    def digest(policy):
        return hashlib.sha256(json.dumps(policy.to_dict()["policy"], sort_keys=True).encode()).hexdigest()[:16]

    tasks = [compile_task(Task("fv2006", g, 0.95)) for g in ("S1", "S7", "S12")]
    multi = absprob_pi_multiple(tasks, AbsProbPIConfig(max_iterations=15))
    close(multi.objective, 0.7163663337169686)
    exact_when_locked(multi.objective, 0.7163663337169686)
    exact_when_locked(digest(multi.policy), "508283457484b0d7")
    own = absprob_pi(tasks[0], AbsProbPIConfig(max_iterations=15))
    close(own.objective, 0.24377881056850606)
    exact_when_locked(own.objective, 0.2437788105685061)
    exact_when_locked(digest(own.policy), "8dc2ec1d7ab5338e")


def test_ties_reverse_takes_the_last_of_a_hand_built_tie(tmp_path):
    # 2 x 2 dirt cells, goal bottom-right, start top-left: the map is symmetric about its
    # diagonal, so from the uniform start east and south are exactly as good (an exact tie)
    from absprob.planning.evaluation import _evaluate, move_probabilities_unchecked, layout

    path = tmp_path / "tie.map"
    path.write_text("+-+-+\n|d d|\n+ + +\n|d R|\n+-+-+\n")
    task = compile_task(Task(str(path), "goal", 0.9, "terrain"))
    mask = task.registry.action_mask()
    dirt = int(task.sigma[0])
    uniform = epsilon_greedy(mask, np.zeros(len(mask), dtype=int), 1.0)
    start = _evaluate(task, move_probabilities_unchecked(task, uniform[task.sigma[layout(task).entry_state], task.alpha_id]))
    G, _ = gradient(task, uniform, start, 0.05)
    north, east, south, west = G[dirt]
    assert east == south > max(north, west)  # the tie is exact
    first = absprob_pi(task, AbsProbPIConfig(max_iterations=1)).matrix[dirt]
    last = absprob_pi(task, AbsProbPIConfig(max_iterations=1, ties="reverse")).matrix[dirt]
    # ρ(0) = 1: one update jumps to the ε-greedy policy of α*: 1 - ε + ε/4 on it, ε/4 elsewhere
    assert first == pytest.approx([0.0125, 0.9625, 0.0125, 0.0125])  # class order: east (index 1)
    assert last == pytest.approx([0.0125, 0.0125, 0.9625, 0.0125])  # reverse: south (index 2)


def test_unknown_tie_rule():
    with pytest.raises(ParameterError, match="ties = 'sideways' is not a tie rule"):
        AbsProbPIConfig(ties="sideways")


# -- step rules and the Frank-Wolfe gap ------------------------------------------------------------


def test_paper_rule_at_the_defaults_is_unchanged():
    # numbers of the paper's step rule ρ(i) = 1/(1+i), the default, recorded on earlier library
    # versions (so to tests/recorded.REL; bit for bit in the locked environment):
    # absprob_pi_multiple on fv2006 S1..S5 with the default config
    tasks = [compile_task(Task("fv2006", g)) for g in ("S1", "S2", "S3", "S4", "S5")]
    r = absprob_pi_multiple(tasks)
    assert r.iterations == 200 and not r.converged
    close(r.objective, 1.2435380590846128)
    exact_when_locked(r.objective, 1.2435380590846135)
    close(r.trace[1], 1.216621994245287)
    close(r.trace[57], 1.2433329774981556)
    exact_when_locked((r.trace[1], r.trace[57]), (1.216621994245287, 1.2433329774981556))
    assert r.policy.metadata["step"] == "paper" and r.policy.metadata["gap"] == r.gap


def test_line_search_never_lowers_the_objective_and_beats_the_paper_rule_early(tasks):
    r = absprob_pi_multiple(tasks, AbsProbPIConfig(step="line-search", max_iterations=30))
    assert np.all(np.diff(r.trace) >= 0)
    assert r.gap >= 0 and r.policy.metadata["step"] == "line-search"
    assert r.objective > absprob_pi_multiple(tasks).objective  # the paper rule's 200 iterations
    stopped = absprob_pi_multiple(tasks, AbsProbPIConfig(step="line-search", gap_tolerance=2e-3))
    assert stopped.converged and stopped.iterations < 200 and stopped.gap <= 2e-3 * stopped.objective


def test_gap_is_the_derivative_towards_the_greedy_targets(tasks, result):
    pi, eps = result.matrix, 0.05
    mask = tasks[0].registry.action_mask()[: len(pi)]
    G = sum(gradient(t, pi, evaluate(t, pi), eps)[0] for t in tasks)
    occupancy = sum(gradient(t, pi, evaluate(t, pi), eps)[1] for t in tasks)
    visited = occupancy > 0
    best = np.argmax(np.where(mask, G, -np.inf), axis=1)
    direction = np.where(visited[:, None], epsilon_greedy(mask, best, eps) - pi, 0.0)
    h = 1e-5
    derivative = (total_W(tasks, pi + h * direction) - total_W(tasks, pi - h * direction)) / (2 * h)
    assert result.gap == pytest.approx(derivative, rel=1e-5)
    assert result.gap == pytest.approx(G[visited, best[visited]].sum(), rel=1e-12)
    assert np.all(G[visited, best[visited]] >= -1e-12)  # each abstract state's best direction is an ascent


def test_gap_stop(tasks):
    r = absprob_pi_multiple(tasks, AbsProbPIConfig(gap_tolerance=0.01))
    assert r.converged and r.gap <= 0.01 * r.objective
    assert r.iterations < 200


def test_bad_step_rule_is_refused():
    with pytest.raises(ParameterError, match="step = 'newton'"):
        AbsProbPIConfig(step="newton")
    with pytest.raises(ParameterError, match="gap_tolerance"):
        AbsProbPIConfig(gap_tolerance=-1.0)


def test_line_search_stops_by_the_gap_early_above_the_paper_rule(tasks):
    paper = absprob_pi_multiple(tasks)  # 200 iterations of ρ(i) = 1/(1+i)
    r = absprob_pi_multiple(tasks, AbsProbPIConfig(step="line-search"))
    assert r.converged and r.iterations <= 30
    assert r.gap <= 1e-6 * r.objective  # the default gap tolerance of line search, not patience
    assert np.all(np.diff(r.trace) > 0)  # every step raised Σ_j W_j
    assert r.objective > paper.objective
    assert int(np.flatnonzero(r.trace >= paper.objective)[0]) <= 15
    for t, W in zip(tasks, r.W):  # the returned numbers are the policy's exact values
        assert evaluate(t, r.policy).W == pytest.approx(W, abs=1e-14)
    again = absprob_pi_multiple(tasks, AbsProbPIConfig(step="line-search"))
    assert np.array_equal(again.matrix, r.matrix) and np.array_equal(again.trace, r.trace)


def test_line_search_on_one_task_is_stationary_below_the_optimum(tasks):
    task = tasks[0]
    r = absprob_pi(task, AbsProbPIConfig(step="line-search"))
    assert r.converged and r.gap <= 1e-6 * r.objective
    assert r.objective <= optimal_values(task)[1]
    # stationary: no ε-greedy move of any one abstract state raises W by more than the gap allows
    pi, mask = r.matrix, task.registry.action_mask()[: len(r.matrix)]
    for sigma in np.unique(task.sigma[~task.terminal]):
        for alpha in np.flatnonzero(mask[sigma]):
            moved = pi.copy()
            moved[sigma] = 0.99 * pi[sigma] + 0.01 * epsilon_greedy(mask[[sigma]], np.array([alpha]), 0.05)[0]
            assert evaluate(task, moved).W <= r.objective + 0.01 * r.gap + 1e-15


@pytest.fixture(scope="module")
def shuffled_registry():
    """A registry that met newdomain's abstract states first, then fv2006's goals in reverse:
    every id shifts (compiled once for both step rules; planning adds no state to it)."""
    from absprob.domains.navigation import NAVIGATION, ground_model, load_map
    from absprob.tasks.compiled import AbstractRegistry, compile_model

    fv, new = load_map("fv2006"), load_map("newdomain")
    shuffled = AbstractRegistry(NAVIGATION)
    for goal in reversed(new.goals):  # other abstract states first: every id shifts
        compile_model(ground_model(new, goal), registry=shuffled)
    for goal in reversed(fv.goals):
        compile_model(ground_model(fv, goal), registry=shuffled)
    return shuffled


@pytest.mark.parametrize("step", ["paper", "line-search"])
def test_same_policy_whatever_order_the_registry_met_the_abstract_states_in(step, shuffled_registry):
    """Workers compile tasks in different orders, so their registries number the abstract
    states differently; the planned policy (its metadata, gap included) must not depend on it."""
    from absprob.domains.navigation import NAVIGATION, ground_model, load_map
    from absprob.relational import AbstractState
    from absprob.tasks.compiled import AbstractRegistry, compile_model

    fv = load_map("fv2006")
    sources = [fv.goal(f"S{i}") for i in (2, 9, 14)]
    plain, shuffled = AbstractRegistry(NAVIGATION), shuffled_registry
    planned = {}
    for name, registry in (("plain", plain), ("shuffled", shuffled)):
        tasks = [compile_model(ground_model(fv, g), registry=registry) for g in sources]
        planned[name] = absprob_pi_multiple(tasks, AbsProbPIConfig(step=step)).policy.to_dict()
    keys = [plain.state(i).key for i in range(len(plain))]
    assert [shuffled.id_of(AbstractState(k)) for k in keys] != list(range(len(keys)))  # numbered otherwise
    assert planned["plain"] == planned["shuffled"]
