"""AbsProb-PI and AbsProb-PI-multiple (paper Fig. 1; docs/planning.md): gradient-style policy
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
targets (``step = "paper"``, the default). ``step = "line-search"`` takes only exactly
evaluated steps that raise Σ_j W_j: in its first PAPER_WARMUP = 10 iterations it tries the
paper's step first, then (or when that step would lower Σ_j W_j) a Levenberg-Marquardt step
with the exact Hessian, damped until Σ_j W_j rises (planning/newton.py). The objective is
not concave in π, and from the uniform start alone the Newton steps ended in a lower local
maximum than the paper rule's on three of 23 tested task sets; the paper's first steps lead
into the paper rule's basin, Newton's quadratic convergence then finishes it. Either way,
the Frank-Wolfe gap Σ_σ max_α G(σ, α) is the derivative of Σ_j W_j towards the targets: it
is >= 0 and zero only at a stationary ε-soft policy, so ``gap / Σ_j W_j`` below
``gap_tolerance`` is a real optimality stop.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import NamedTuple, Sequence

import numpy as np

from ..support.checks import LIMITS, check_range, shown
from ..errors import ParameterError
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask
from . import kernels
from .batch import TaskBatch
from .evaluation import Evaluation, evaluate_matrix, task_part
from .newton import TrustRegion

TIES = ("class-order", "reverse")


STEPS = ("paper", "line-search")
ITERATIONS = ("compiled", "per-task")
LINE_SEARCH_GAP_TOLERANCE = 1e-6  # the gap stop of "line-search" when gap_tolerance is None
PAPER_WARMUP = 10  # "line-search" tries the paper's step first in its first iterations (module docstring)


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
    "line-search" (exactly evaluated, damped Newton steps, see the module docstring; Σ_j W_j
    never decreases)."""
    gap_tolerance: float | None = None
    """Stop (converged) when the Frank-Wolfe gap / Σ_j W_j falls below this; 0 turns the stop
    off. None: 1e-6 under "line-search", off under "paper" (Fig. 1 has no such stop)."""

    def __post_init__(self) -> None:
        if self.step not in STEPS:
            raise ParameterError(f"step = {shown(self.step)} is not a planner step rule (known: {', '.join(STEPS)})")
        if self.gap_tolerance is not None:
            check_range("gap_tolerance", self.gap_tolerance, 0.0)
        check_range("epsilon", self.epsilon, 0.0, 1.0, high_open=True)
        if self.ties not in TIES:
            raise ParameterError(f"ties = {shown(self.ties)} is not a tie rule (choose from {', '.join(TIES)})")
        for name in ("max_iterations", "patience"):
            value = getattr(self, name)
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool):
                raise ParameterError(f"{name} = {shown(value)} must be an integer")
            check_range(name, int(value), *LIMITS[name])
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
    stop: str = "iterations"
    """Why it stopped: "iterations" (max_iterations reached), "gap" (gap / Σ_j W_j below
    gap_tolerance), "stationary" (no damped line-search step raises Σ_j W_j) or "patience" (no
    improvement over ``patience`` iterations)."""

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
    G, occupancy = kernels.gradient(evaluation.V, evaluation.C, matrix, task_part(task), epsilon)
    return G.reshape(matrix.shape), occupancy


def absprob_pi_multiple(tasks: Sequence[CompiledTask], config: AbsProbPIConfig = AbsProbPIConfig(),
                        iteration: str = "compiled") -> PlanningResult:
    """AbsProb-PI-multiple (paper Fig. 1): one abstract policy for n source tasks at once,
    following the paper's Fig. 1 box line by line. Ties in argmax go to the lowest abstract-action
    index (the domain class order), or the highest with ``config.ties = "reverse"``; the run
    is deterministic. ``iteration``: "compiled" evaluates all tasks and sums their gradients
    in one compiled call (planning.batch), "per-task" task by task from Python; both give the
    same numbers to the last bit."""
    if iteration not in ITERATIONS:
        raise ParameterError(f"iteration = {iteration!r} is not a planner iteration (known: {', '.join(ITERATIONS)})")
    tasks = _check_tasks(tasks)
    sources = _Sources(tasks, config, iteration)
    gap_tolerance = _gap_tolerance(config)

    # π ← uniform over A_ab(σ) for every σ
    pi = epsilon_greedy(sources.mask, np.zeros(len(sources.mask), dtype=int), 1.0)
    if sources.batch is not None and _one_call(sources.batch, config, gap_tolerance):
        return _paper_rule_compiled(tasks, config, sources.batch, pi, sources.mask, sources.soft, sources.acting)

    evaluations = sources.evaluate(pi)
    trace = [_total(evaluations)]
    best, since_best, converged, i, stop = trace[0], 0, False, 0, "iterations"
    ascent = sources.ascent(pi, evaluations)  # G ← Σ_j G_j; α*(σ) ← argmax_α G(σ, α)
    search = TrustRegion(tasks, sources.mask, config.epsilon)
    while i < config.max_iterations:
        if gap_tolerance > 0 and ascent.gap <= gap_tolerance * abs(trace[-1]):  # Frank-Wolfe gap stop (off by default under "paper")
            converged, stop = True, "gap"
            break
        if config.step == "paper":
            # π(σ) ← (1 - ρ(i)) π(σ) + ρ(i) π_{α*(σ),ε}(σ),  ρ(i) = 1/(1+i)
            pi = _paper_step(pi, ascent, i)
            evaluations = sources.evaluate(pi)
        else:
            pi, evaluations, moved = _line_search_step(sources, search, i, pi, evaluations, ascent, trace[-1])
            if not moved:  # no damped step raises Σ_j W_j: π is stationary to machine precision
                converged, stop = True, "stationary"
                break
        i += 1
        trace.append(_total(evaluations))
        ascent = sources.ascent(pi, evaluations)
        # stopping rule: no improvement above the tolerance over `patience` iterations
        if trace[-1] > best + config.tolerance:
            best, since_best = trace[-1], 0
        else:
            since_best += 1
            if since_best >= config.patience:
                converged, stop = True, "patience"
                break

    return _result(tasks, config, pi, trace, i, converged, tuple(e.W for e in evaluations), ascent.gap, stop)


def _gap_tolerance(config: AbsProbPIConfig) -> float:
    """The gap stop in force: the configured one, else 1e-6 under "line-search" and off (0)
    under "paper"."""
    if config.gap_tolerance is not None:
        return config.gap_tolerance
    return LINE_SEARCH_GAP_TOLERANCE if config.step == "line-search" else 0.0


def _one_call(batch: TaskBatch, config: AbsProbPIConfig, gap_tolerance: float) -> bool:
    """Whether the whole run is one compiled call (:func:`_paper_rule_compiled`): the paper rule
    with no gap stop, on tasks the batch can run end to end."""
    return config.step == "paper" and gap_tolerance == 0 and batch.fused_loop()


def _total(evaluations: Sequence[Evaluation]) -> float:
    """Σ_j W_j."""
    return sum(e.W for e in evaluations)


class _Ascent(NamedTuple):
    """The direction of one update at a policy π (module docstring)."""

    G: np.ndarray
    """Σ_j G_j(σ, α) [n_sigma, n_alpha]."""
    occupancy: np.ndarray
    """Σ_j Σ_{s ∈ S_σ, s not terminal} C_j(s) per σ."""
    visited: np.ndarray
    """The σ with any occupancy: the rows an update moves."""
    target: np.ndarray
    """π_{α*(σ),ε}(σ) for every σ."""
    gap: float
    """The Frank-Wolfe gap Σ_{visited σ} G(σ, α*(σ))."""


class _Sources:
    """The source tasks as AbsProb-PI-multiple iterates over them: their evaluations and the
    ascent direction at a policy, in one compiled call per iteration (planning.batch) or task by
    task from Python."""

    def __init__(self, tasks: list[CompiledTask], config: AbsProbPIConfig, iteration: str):
        self.tasks = tasks
        self.mask = tasks[0].registry.action_mask()
        self.epsilon = config.epsilon
        self.reverse = config.ties == "reverse"
        # π_{α,ε} of every row for a given α*: its ε/k part is the same in every iteration
        actions = self.mask.sum(axis=1, keepdims=True)
        self.soft = np.divide(self.epsilon * self.mask, actions, out=np.zeros(self.mask.shape), where=actions > 0)
        self.acting = np.flatnonzero(actions[:, 0] > 0)
        self.batch = TaskBatch(tasks) if iteration == "compiled" else None
        self.fuse = self.epsilon if config.step == "paper" else None  # the paper rule takes the gradient of every evaluation

    def evaluate(self, pi: np.ndarray) -> list[Evaluation]:
        """V_j, C_j, W_j of π for each task."""
        if self.batch is not None:
            return self.batch.evaluate(pi, self.fuse)
        return [evaluate_matrix(t, pi) for t in self.tasks]

    def ascent(self, pi: np.ndarray, evaluations: list[Evaluation]) -> _Ascent:
        """G, α* and the ε-greedy targets at π, whose evaluations these are."""
        # G ← Σ_j G_j, each G_j(σ, α) = Σ_{s ∈ S_σ} C_j(s) Δ_j^α(s)
        G, occupancy = self._gradient(pi, evaluations)
        # for each σ with any occupancy: α*(σ) = argmax_α G(σ, α) (first in class order on ties,
        # or last with ties="reverse")
        visited = occupancy > 0
        scores = np.where(self.mask, G, -np.inf)
        if self.reverse:
            alpha_star = scores.shape[1] - 1 - np.argmax(scores[:, ::-1], axis=1)
        else:
            alpha_star = np.argmax(scores, axis=1)
        target = self._targets(alpha_star)
        # the derivative towards the targets; summed exactly, so it does not depend on the order of
        # the registry's ids (which follows the order tasks were compiled in, process by process)
        gap = math.fsum(G[visited, alpha_star[visited]])
        return _Ascent(G, occupancy, visited, target, gap)

    def _gradient(self, pi: np.ndarray, evaluations: list[Evaluation]) -> tuple[np.ndarray, np.ndarray]:
        """Σ_j G_j and Σ_j occupancy_j, added in task order."""
        if self.batch is not None:
            return self.batch.gradient(pi, evaluations, self.epsilon)
        G = np.zeros(self.mask.shape)
        occupancy = np.zeros(len(self.mask))
        for task, evaluation in zip(self.tasks, evaluations):
            G_j, occupancy_j = gradient(task, pi, evaluation, self.epsilon)
            G += G_j
            occupancy += occupancy_j
        return G, occupancy

    def _targets(self, alpha_star: np.ndarray) -> np.ndarray:
        """epsilon_greedy(mask, alpha_star, epsilon), bit for bit."""
        target = self.soft.copy()
        target[self.acting, alpha_star[self.acting]] += 1.0 - self.epsilon
        return target


def _paper_step(pi: np.ndarray, ascent: _Ascent, i: int) -> np.ndarray:
    """The paper's update (a new matrix): π(σ) ← (1 - ρ(i)) π(σ) + ρ(i) π_{α*(σ),ε}(σ) in the
    visited σ, ρ(i) = 1/(1+i)."""
    rho = 1.0 / (1.0 + i)
    visited = ascent.visited
    moved = pi.copy()
    moved[visited] = (1.0 - rho) * pi[visited] + rho * ascent.target[visited]
    return moved


def _line_search_step(sources: _Sources, search: TrustRegion, i: int, pi: np.ndarray, evaluations: list[Evaluation],
                      ascent: _Ascent, objective: float) -> tuple[np.ndarray, list[Evaluation], bool]:
    """One "line-search" update from π (whose Σ_j W_j is ``objective``): (π', its evaluations,
    moved), moved = False when no step raises Σ_j W_j."""
    if i < PAPER_WARMUP:  # the paper's step, taken only if it raises Σ_j W_j
        candidate = _paper_step(pi, ascent, i)
        candidate_evaluations = sources.evaluate(candidate)
        if _total(candidate_evaluations) > objective:
            return candidate, candidate_evaluations, True
    # a Levenberg-Marquardt step on the ε-soft simplices, damped until Σ_j W_j rises
    return search.move(pi, evaluations, ascent.G, ascent.occupancy, ascent.visited, sources.evaluate)


def _result(tasks: list[CompiledTask], config: AbsProbPIConfig, pi: np.ndarray, trace: Sequence[float], i: int,
            converged: bool, W: tuple[float, ...], gap: float, stop: str) -> PlanningResult:
    """The PlanningResult of a run ending at policy ``pi`` (both loops end here)."""
    seen = np.unique(np.concatenate([t.sigma for t in tasks]))
    policy = AbstractPolicy.from_matrix(
        tasks[0].registry,
        pi,
        rows=seen,
        planner="AbsProb-PI-multiple" if len(tasks) > 1 else "AbsProb-PI",
        source_tasks=[t.name for t in tasks],
        epsilon=config.epsilon,
        iterations=i,
        objective=float(trace[-1]),
        step=config.step,
        gap=gap,
    )
    return PlanningResult(policy=policy, matrix=pi, trace=np.array(trace, dtype=np.float64), iterations=i,
                          converged=converged, W=W, gap=gap, stop=stop)


def _paper_rule_compiled(tasks: list[CompiledTask], config: AbsProbPIConfig, batch: TaskBatch, pi: np.ndarray,
                         mask: np.ndarray, soft: np.ndarray, acting: np.ndarray) -> PlanningResult:
    """The paper rule's loop above as one compiled call (planning.batch.paper_rule_run): the
    same operations in the same order, so the same result to the last bit."""
    trace, i, stop, W, G, alpha_star, visited = batch.paper_rule(pi, config.epsilon, mask, soft, acting,
                                                                config.ties == "reverse", config.max_iterations,
                                                                config.tolerance, config.patience)
    if stop < 0:  # cannot happen for γ < 1 (the matrix is diagonally dominant)
        raise ArithmeticError(f"I - γ T_π is singular (LAPACK dgbtrf info = {-stop})")
    n_alpha = mask.shape[1]
    gap = math.fsum(G[np.flatnonzero(visited) * n_alpha + alpha_star[visited]])
    return _result(tasks, config, pi, trace, i, stop == 1, tuple(float(w) for w in W), gap,
                   "patience" if stop == 1 else "iterations")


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
