"""AbsProb-PI and AbsProb-PI-multiple (paper Fig. 1, SPEC §4): gradient-style policy
iteration in the space of stochastic abstract policies, over one or several source tasks.

The gradient. Write q_e = (1/|A_α(s)|) Σ_{a ∈ A_α(s)} Σ_s' T(s, a, s') V(s') for the entry
e = (s, α), so that (T_π V)(s) = Σ_α π(σ, α) q_{s,α} with σ = ξ(s). Replacing π(σ) by the
ε-greedy π_{α,ε}(σ) in the states of σ changes T_π V there by

    Δ^α(s) = γ Σ_α' (π_{α,ε}(σ, α') - π(σ, α')) q_{s,α'}
           = γ [(1 - ε) q_{s,α} + (ε/k) Σ_α' q_{s,α'} - Σ_α' π(σ, α') q_{s,α'}],  k = |A_ab(σ)|,

and, since ∂V/∂T_π = (I - γT_π)^-1 (·) V, the derivative of W = b0ᵀ V along the direction
π_{α,ε}(σ) - π(σ) is G(σ, α) = Σ_{s ∈ S_σ} C(s) Δ^α(s) with C = b0ᵀ (I - γT_π)^-1. Summing
over tasks gives the gradient of Σ_j W_j. Everything is a few bincounts over the entries.

The step. The paper moves π a fraction ρ(i) = 1/(1+i) of the way towards the ε-greedy
targets (``step = "paper"``, the default). ``step = "line-search"`` picks ρ ∈ (0, 1] by
evaluating Σ_j W_j exactly along the segment from π to the targets (golden section), and
takes no step that lowers it. Along that segment alone the iterates zigzag (the classic
Frank-Wolfe behaviour: the objective reached after 100 steps was below the paper rule's), so
each iteration also searches a multiplicative step, μ(σ, α) ∝ μ(σ, α) exp(η A(σ, α)) on the
mass above the ε floor with A = G / occupancy, and keeps the better of the two points. Either way, the Frank-Wolfe gap Σ_σ max_α G(σ, α) is the
derivative of Σ_j W_j towards the targets: it is >= 0 and zero only at a stationary ε-soft
policy, so ``gap / Σ_j W_j`` below ``gap_tolerance`` is a real optimality stop.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial
from typing import Sequence

import numpy as np

from ..errors import ParameterError, check_range
from ..policies import AbstractPolicy
from ..tasks import CompiledTask
from . import kernels
from .evaluation import Evaluation, evaluate_matrix, layout

TIES = ("class-order", "reverse")


STEPS = ("paper", "line-search")
LINE_SEARCH_GAP_TOLERANCE = 1e-6  # the gap stop of "line-search" when gap_tolerance is None
LINE_SEARCH_EVALUATIONS = 12  # golden-section points per line search: ρ to within 0.618^11 ≈ 0.005
LOG_ETA_RANGE = (-3.0, 4.0)  # log10 of the multiplicative step's η searched by "line-search"


@dataclass(frozen=True)
class AbsProbPIConfig:
    """Settings of AbsProb-PI(-multiple)."""

    epsilon: float = 0.05
    """ε of the ε-greedy targets π_{α,ε}: every policy built is ε-soft (paper: 0.05)."""
    max_iterations: int = 200
    """Stop after this many policy updates at the latest."""
    tolerance: float = 1e-9
    """An iteration counts as an improvement only if Σ_j W_j beats the best so far by more."""
    patience: int = 10
    """Stop (converged) after this many iterations without an improvement."""
    ties: str = "class-order"
    """Which α* wins a tie in argmax_α G(σ, α): the lowest abstract-action index in the domain
    class's order ("class-order", the default) or the highest ("reverse")."""
    step: str = "paper"
    """How far to move towards the ε-greedy targets: "paper" (ρ(i) = 1/(1+i), Fig. 1) or
    "line-search" (exactly searched steps, see the module docstring; Σ_j W_j never decreases)."""
    gap_tolerance: float | None = None
    """Stop (converged) when the Frank-Wolfe gap / Σ_j W_j falls below this; 0 turns the stop
    off. None: 1e-6 under "line-search", off under "paper" (so the paper's run is unchanged)."""

    def __post_init__(self) -> None:
        if self.step not in STEPS:
            raise ParameterError(f"step = {self.step!r} is not a planner step rule (known: {', '.join(STEPS)})")
        if self.gap_tolerance is not None:
            check_range("gap_tolerance", self.gap_tolerance, 0.0)
        check_range("epsilon", self.epsilon, 0.0, 1.0, high_open=True)
        if self.ties not in TIES:
            raise ParameterError(f"ties = {self.ties!r} is not a tie rule (choose from {', '.join(TIES)})")
        for name in ("max_iterations", "patience"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
                raise ParameterError(f"{name} = {value!r} must be an integer")
            check_range(name, int(value), 1)
        check_range("tolerance", self.tolerance, 0.0)


@dataclass(frozen=True, eq=False)
class PlanningResult:
    """What AbsProb-PI(-multiple) returns: the final policy (as an AbstractPolicy over the
    abstract states met in the tasks, and as a matrix over the registry), the trace of
    Σ_j W_j (trace[0] = the uniform start, trace[i] = after update i), W per task, and the
    Frank-Wolfe gap of the returned policy (see the module docstring)."""

    policy: AbstractPolicy
    matrix: np.ndarray = field(repr=False)
    trace: np.ndarray = field(repr=False)
    iterations: int
    converged: bool
    W: tuple[float, ...]
    gap: float = float("nan")

    @property
    def objective(self) -> float:
        """Σ_j W_j of the returned policy."""
        return float(self.trace[-1])


def epsilon_greedy(mask: np.ndarray, best: np.ndarray, epsilon: float) -> np.ndarray:
    """π_{α*,ε}(σ) for every row: 1 - ε + ε/k on α*, ε/k on the other α of A_ab(σ)."""
    k = mask.sum(axis=1, keepdims=True)
    target = np.divide(epsilon * mask, k, out=np.zeros(mask.shape), where=k > 0)
    rows = np.flatnonzero(k[:, 0] > 0)
    target[rows, best[rows]] += 1.0 - epsilon
    return target


def gradient(task: CompiledTask, matrix: np.ndarray, evaluation: Evaluation, epsilon: float) -> tuple[np.ndarray, np.ndarray]:
    """G_j(σ, α) [n_sigma, n_alpha] of one task (see the module docstring) and the occupancy
    Σ_{s ∈ S_σ, s not terminal} C_j(s) per σ. With q_e the entry values, per entry e of state s:
    Δ_e = γ ((1 - ε) q_e + ε Σ_{e' of s} q_e' / |A_ab(s)| - Σ_{e' of s} π_e' q_e'), and G sums
    C(s) Δ_e over the entries of each (σ, α); the sums are compiled loops (planning.kernels)."""
    lay = layout(task)
    n_sigma, n_alpha = matrix.shape
    T = task.T
    G, occupancy = kernels.gradient(evaluation.V, evaluation.C, matrix, T.indptr, T.indices, T.data, lay.ground_entry,
                                    lay.ground_flat, lay.entry_size, lay.entry_state, lay.entry_sigma, task.alpha_id,
                                    lay.actions_of, task.terminal, task.sigma, task.gamma, epsilon, n_sigma, n_alpha)
    return G.reshape(n_sigma, n_alpha), occupancy


def absprob_pi_multiple(tasks: Sequence[CompiledTask], config: AbsProbPIConfig = AbsProbPIConfig()) -> PlanningResult:
    """AbsProb-PI-multiple (paper Fig. 1): one abstract policy for n source tasks at once,
    following SPEC §4's box line by line. Ties in argmax go to the lowest abstract-action
    index (the domain class order), or the highest with ``config.ties = "reverse"``; the run
    is deterministic."""
    tasks = _check_tasks(tasks)
    registry = tasks[0].registry
    mask = registry.action_mask()
    epsilon = config.epsilon
    gap_tolerance = config.gap_tolerance
    if gap_tolerance is None:
        gap_tolerance = LINE_SEARCH_GAP_TOLERANCE if config.step == "line-search" else 0.0

    # π ← uniform over A_ab(σ) for every σ
    pi = epsilon_greedy(mask, np.zeros(len(mask), dtype=int), 1.0)

    def evaluate_all(pi: np.ndarray) -> list[Evaluation]:  # V_j, C_j for each task
        return [evaluate_matrix(t, pi) for t in tasks]

    def ascent(evaluations: list[Evaluation]) -> tuple[np.ndarray, np.ndarray, np.ndarray, float, np.ndarray]:
        # G ← Σ_j G_j, each G_j(σ, α) = Σ_{s ∈ S_σ} C_j(s) Δ_j^α(s)
        G = np.zeros(mask.shape)
        occupancy = np.zeros(len(mask))
        for task, evaluation in zip(tasks, evaluations):
            G_j, occupancy_j = gradient(task, pi, evaluation, epsilon)
            G += G_j
            occupancy += occupancy_j
        # for each σ with any occupancy: α*(σ) = argmax_α G(σ, α) (first in class order on ties,
        # or last with ties="reverse")
        visited = occupancy > 0
        scores = np.where(mask, G, -np.inf)
        if config.ties == "reverse":
            alpha_star = scores.shape[1] - 1 - np.argmax(scores[:, ::-1], axis=1)
        else:
            alpha_star = np.argmax(scores, axis=1)
        target = epsilon_greedy(mask, alpha_star, epsilon)
        gap = float(G[visited, alpha_star[visited]].sum())  # the derivative towards the targets
        return visited, target, G, gap, occupancy

    evaluations = evaluate_all(pi)
    trace = [sum(e.W for e in evaluations)]
    best, since_best, converged, i = trace[0], 0, False, 0
    visited, target, G, gap, occupancy = ascent(evaluations)
    while i < config.max_iterations:
        if gap_tolerance > 0 and gap <= gap_tolerance * abs(trace[-1]):  # Frank-Wolfe gap stop (off by default under "paper")
            converged = True
            break
        if config.step == "paper":
            # π(σ) ← (1 - ρ(i)) π(σ) + ρ(i) π_{α*(σ),ε}(σ),  ρ(i) = 1/(1+i)
            rho = 1.0 / (1.0 + i)
            pi[visited] = (1.0 - rho) * pi[visited] + rho * target[visited]
            evaluations = evaluate_all(pi)
        else:
            # the better of two exactly searched moves: along the segment to the ε-greedy
            # targets, and the multiplicative step on the mass above the ε floor
            advantage = G / np.maximum(occupancy, 1e-300)[:, None]
            segment = partial(_towards, pi.copy(), target, visited)
            multiplicative = partial(_multiplicative, pi.copy(), advantage, mask, epsilon, visited)
            rho, moved_a, along = _line_search(segment, 0.0, 1.0, trace[-1], evaluate_all)
            log_eta, moved_b, scaled = _line_search(multiplicative, *LOG_ETA_RANGE, trace[-1], evaluate_all)
            moved = moved_a or moved_b
            if sum(e.W for e in along) >= sum(e.W for e in scaled):
                evaluations, pi = along, segment(rho)
            else:
                evaluations, pi = scaled, multiplicative(log_eta)
            if not moved:  # neither move raises Σ_j W_j: π is as good as these directions allow
                converged = True
                break
        i += 1
        trace.append(sum(e.W for e in evaluations))
        visited, target, G, gap, occupancy = ascent(evaluations)
        # stopping rule: no improvement above the tolerance over `patience` iterations
        if trace[-1] > best + config.tolerance:
            best, since_best = trace[-1], 0
        else:
            since_best += 1
            if since_best >= config.patience:
                converged = True
                break

    seen = np.unique(np.concatenate([t.sigma for t in tasks]))
    policy = AbstractPolicy.from_matrix(
        registry,
        pi,
        rows=seen,
        planner="AbsProb-PI-multiple" if len(tasks) > 1 else "AbsProb-PI",
        source_tasks=[t.name for t in tasks],
        epsilon=epsilon,
        iterations=i,
        objective=trace[-1],
        step=config.step,
        gap=gap,
    )
    return PlanningResult(
        policy=policy,
        matrix=pi,
        trace=np.asarray(trace),
        iterations=i,
        converged=converged,
        W=tuple(e.W for e in evaluations),
        gap=gap,
    )


def _towards(pi: np.ndarray, target: np.ndarray, visited: np.ndarray, rho: float) -> np.ndarray:
    """(1 - ρ) π + ρ π_target on the visited abstract states."""
    out = pi.copy()
    out[visited] = (1.0 - rho) * pi[visited] + rho * target[visited]
    return out


def _multiplicative(pi: np.ndarray, advantage: np.ndarray, mask: np.ndarray, epsilon: float, visited: np.ndarray,
                    log_eta: float) -> np.ndarray:
    """Write π(σ) = ε/k + (1 - ε) μ(σ); the step μ(σ, α) ∝ μ(σ, α) exp(η A(σ, α)) with
    A = G / occupancy (the derivative per unit of visits), η = 10^log_eta. Stays ε-soft."""
    k = mask.sum(axis=1, keepdims=True)
    floor = np.divide(epsilon * mask, k, out=np.zeros(mask.shape), where=k > 0)
    mu = np.where(mask, (pi - floor) / (1.0 - epsilon), 0.0)
    available = np.where(mask, advantage, -np.inf)
    top = np.where(k > 0, available.max(axis=1, keepdims=True), 0.0)
    weight = np.exp(10.0 ** log_eta * (available - top)) * mu  # 0 on unavailable α
    total = weight.sum(axis=1, keepdims=True)
    mu = np.divide(weight, total, out=mu, where=total > 0)
    out = pi.copy()
    out[visited] = (floor + (1.0 - epsilon) * mu)[visited]
    return out


def _line_search(point, low: float, high: float, start: float, evaluate_all):
    """Golden-section search of x ∈ (low, high] for the largest Σ_j W_j at ``point(x)``, every
    point evaluated exactly. Returns (x, moved, evaluations at x): the best point seen, and
    moved = False when none beats the start."""
    cache: dict[float, tuple[float, list[Evaluation]]] = {}

    def f(x: float) -> float:
        if x not in cache:
            evaluations = evaluate_all(point(x))
            cache[x] = (sum(e.W for e in evaluations), evaluations)
        return cache[x][0]

    ratio = (np.sqrt(5.0) - 1.0) / 2.0
    a, b = high - ratio * (high - low), low + ratio * (high - low)
    f(high)
    fa, fb = f(a), f(b)
    for _ in range(LINE_SEARCH_EVALUATIONS - 3):
        if fa >= fb:  # the maximum lies in [low, b]
            high, b, fb = b, a, fa
            a = high - ratio * (high - low)
            fa = f(a)
        else:
            low, a, fa = a, b, fb
            b = low + ratio * (high - low)
            fb = f(b)
    x = max(cache, key=lambda r: (cache[r][0], r))
    value, evaluations = cache[x]
    return x, value > start, evaluations


def absprob_pi(task: CompiledTask, config: AbsProbPIConfig = AbsProbPIConfig()) -> PlanningResult:
    """AbsProb-PI: the n = 1 case of AbsProb-PI-multiple."""
    return absprob_pi_multiple([task], config)


def _check_tasks(tasks: Sequence[CompiledTask]) -> list[CompiledTask]:
    tasks = list(tasks)
    if not tasks:
        raise ParameterError("AbsProb-PI-multiple needs at least one source task, got an empty task list")
    first = tasks[0]
    for t in tasks[1:]:
        if t.registry is not first.registry:
            raise ParameterError(
                f"tasks {first.name} ({first.domain_class.name}, existential={first.registry.existential}) and "
                f"{t.name} ({t.domain_class.name}, existential={t.registry.existential}) do not share one "
                "abstract-state registry: all source tasks must be of one domain class under one reading"
            )
    return tasks
