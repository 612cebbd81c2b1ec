"""Plain-Python Q-learning, π-guidance (Fig. 6) and PRQ-learning (Fig. 7): the oracle.

Slow and readable, one function per algorithm box; the numba kernels in
:mod:`absprob.learning.kernels` make exactly the same random draws in the same order (same
generator, :class:`~absprob.learning.rng.Xoshiro`), so their trajectories, gains and Q tables
match this module's bit for bit. Draw order per episode: the policy choice (only when there
is more than one policy to choose from: one double with ``selector="softmax"``, none with
``"ucb"``, two per option with ``"thompson"``, option 0 first), the start state s0 ~ b0, then per step: in
π-guidance the ψ coin, then either grounding (the abstract action, then the ground action
when A_α(s) has more than one) or ε-greedy (the ε coin, then a uniform move or a random
tie-break among greedy moves, each only when there is more than one; no tie-break draw with
``ties="first"``), then the next state (only when the move has more than one outcome).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol, Sequence

import numpy as np

from .compiled_policies import CompiledPolicies, TaskArrays
from .config import THOMPSON_PRIOR_MEAN, THOMPSON_SD, UCB_C, LearningConfig
from .rng import Xoshiro


@dataclass
class Episode:
    """What one episode returns: gain Σ γ^h r_h, steps taken, whether it ended at the goal,
    and the undiscounted Σ r_h (for the reuse score)."""

    gain: float
    steps: int
    reached: bool
    total: float = 0.0


@dataclass
class PRQTrace:
    """One execution of PRQ-learning: per episode the chosen policy index (m = π_l), the
    choice probabilities used, W after the episode, and the episode itself; final Q."""

    Q: np.ndarray
    chosen: list[int] = field(default_factory=list)
    probabilities: list[list[float]] = field(default_factory=list)
    W: list[list[float]] = field(default_factory=list)
    episodes: list[Episode] = field(default_factory=list)


def start_state(env: TaskArrays, rng: Xoshiro) -> int:
    return rng.categorical(env.b0_cum, 0, env.n_states)


def step(env: TaskArrays, s: int, a: int, rng: Xoshiro) -> int:
    """s' ~ T(s, a, ·)."""
    row = s * env.n_moves + a
    return int(env.T_next[rng.categorical(env.T_cum, env.T_ptr[row], env.T_ptr[row + 1])])


def greedy(env: TaskArrays, Q: np.ndarray, s: int, rng: Xoshiro, ties: str = "random") -> int:
    """argmax_a Q(s, a) over the available moves, ties broken uniformly at random
    (``ties="random"``) or by the lowest move index (``ties="first"``, no draw)."""
    moves = env.moves[env.moves_ptr[s] : env.moves_ptr[s + 1]]
    best = max(Q[s, a] for a in moves)
    tied = [int(a) for a in moves if Q[s, a] == best]  # in move order
    if ties == "first":
        return tied[0]
    return tied[rng.uniform_index(len(tied))]


def epsilon_greedy(
    env: TaskArrays, Q: np.ndarray, s: int, epsilon: float, rng: Xoshiro, ties: str = "random"
) -> int:
    if rng.random() < epsilon:
        lo, hi = env.moves_ptr[s], env.moves_ptr[s + 1]
        return int(env.moves[lo + rng.uniform_index(hi - lo)])
    return greedy(env, Q, s, rng, ties)


def grounding(policies: CompiledPolicies, k: int, s: int, rng: Xoshiro) -> int:
    """grounding(π_k, s): α ~ π_k(ξ(s), ·) over A_ab, then a ground action uniform in A_α(s)."""
    e = rng.categorical(policies.cumulative[k], policies.alpha_ptr[s], policies.alpha_ptr[s + 1])
    lo, hi = policies.ground_ptr[e], policies.ground_ptr[e + 1]
    return int(policies.ground_move[lo + rng.uniform_index(hi - lo)])


def q_update(env: TaskArrays, Q: np.ndarray, s: int, a: int, s2: int, mu: float, gamma: float,
             bonus: float = 0.0, counts: np.ndarray | None = None) -> float:
    """Q(s,a) += μ(r + γ max_a' Q(s',a') − Q(s,a)), without bootstrap at the goal; returns r.
    The max is a value: the tie rule of the greedy move does not apply to it. With ``bonus``
    β > 0 the target's reward is r + β/√n(s,a) (MBIE-EB's bonus), n(s,a) in ``counts``
    counting this update too; the returned (and reported) reward stays r."""
    r = env.R[s2]
    target = r
    if bonus > 0.0:
        assert counts is not None
        counts[s, a] += 1
        target = r + bonus / math.sqrt(counts[s, a])
    if not env.terminal[s2]:
        target = target + gamma * max(Q[s2, a2] for a2 in env.moves[env.moves_ptr[s2] : env.moves_ptr[s2 + 1]])
    Q[s, a] += mu * (target - Q[s, a])
    return r


def q_learning_episode(env: TaskArrays, Q: np.ndarray, config: LearningConfig, rng: Xoshiro,
                       counts: np.ndarray | None = None) -> Episode:
    """One ε-greedy Q-learning episode (the π_l branch of PRQ-learning; "no transfer")."""
    s = start_state(env, rng)
    gain, total, discount, h = 0.0, 0.0, 1.0, 0
    while h < config.horizon and not env.terminal[s]:
        a = epsilon_greedy(env, Q, s, config.epsilon, rng, config.ties)
        s2 = step(env, s, a, rng)
        r = q_update(env, Q, s, a, s2, config.mu, config.gamma, config.count_bonus, counts)
        gain += discount * r
        total += r
        discount *= config.gamma
        s, h = s2, h + 1
    return Episode(gain, h, bool(env.terminal[s]), total)


def pi_guidance(
    env: TaskArrays, policies: CompiledPolicies, k: int, Q: np.ndarray, config: LearningConfig, rng: Xoshiro,
    counts: np.ndarray | None = None,
) -> Episode:
    """π-guidance (paper Fig. 6) with π_past = π_k: follow grounding(π_past, s) with
    probability ψ, else ε-greedy on Q; update Q on every step; ψ ← ψ·v after each step."""
    psi = config.psi0
    s = start_state(env, rng)
    gain, total, discount, h = 0.0, 0.0, 1.0, 0
    while h < config.horizon and not env.terminal[s]:
        if rng.random() < psi:
            a = grounding(policies, k, s, rng)
        else:
            a = epsilon_greedy(env, Q, s, config.epsilon, rng, config.ties)
        s2 = step(env, s, a, rng)
        r = q_update(env, Q, s, a, s2, config.mu, config.gamma, config.count_bonus, counts)
        gain += discount * r
        total += r
        discount *= config.gamma
        psi *= config.v
        s, h = s2, h + 1
    return Episode(gain, h, bool(env.terminal[s]), total)


def reuse_score(episode: Episode, rule: str) -> float:
    """What W_k averages for one episode (``LearningConfig.reuse_score``): the gain Σ γ^h r_h
    ("discounted"), the mean reward per step taken ("average", 0 without a step) or Σ r_h
    ("undiscounted")."""
    if rule == "average":
        return episode.total / episode.steps if episode.steps > 0 else 0.0
    if rule == "undiscounted":
        return episode.total
    return episode.gain


def softmax_cumulative(tau: float, W: list[float]) -> tuple[list[float], list[float]]:
    """P(k) = exp(τW_k)/Σ_p exp(τW_p), computed after subtracting the largest τW_p; returns
    the probabilities and their cumulative sums (ending at exactly 1.0)."""
    z = [tau * w for w in W]
    top = max(z)
    e = [math.exp(zk - top) for zk in z]
    total = 0.0
    for ek in e:
        total += ek
    probabilities, cumulative, running = [], [], 0.0
    for ek in e:
        running += ek
        probabilities.append(ek / total)
        cumulative.append(running / total)
    last = max(i for i, ek in enumerate(e) if ek > 0)
    for i in range(last, len(e)):
        cumulative[i] = 1.0
    return probabilities, cumulative


class NormalSource(Protocol):
    """What Thompson sampling draws from: :class:`Xoshiro`, or a numpy ``Generator``."""

    def normal(self) -> float: ...


def ucb_choice(W: Sequence[float], U: Sequence[int], t: int, c: float = UCB_C) -> int:
    """UCB1: the first option never tried, else argmax_k W_k + c·sqrt(2 ln t / U_k) with t the
    episodes so far (ties: the lowest index). No draw."""
    for k, n in enumerate(U):
        if n == 0:
            return k
    log_t = math.log(t)
    best, choice = -math.inf, 0
    for k in range(len(W)):
        bound = W[k] + c * math.sqrt(2.0 * log_t / U[k])
        if bound > best:
            best, choice = bound, k
    return choice


def thompson_choice(W: Sequence[float], U: Sequence[int], rng: NormalSource, sd: float = THOMPSON_SD) -> int:
    """Thompson sampling: one draw θ_k from each option's Gaussian posterior on its mean score
    (prior N(μ0, σ²), U_k scores of mean W_k with known noise σ, σ = ``sd``), then argmax_k θ_k (ties: the
    lowest index). Draws nothing when there is one option."""
    if len(W) == 1:
        return 0
    best, choice = -math.inf, 0
    for k in range(len(W)):
        z = rng.normal()
        precision = 1.0 / (sd * sd) + U[k] / (sd * sd)
        mean = (THOMPSON_PRIOR_MEAN / (sd * sd) + U[k] * W[k] / (sd * sd)) / precision
        theta = mean + z / math.sqrt(precision)
        if theta > best:
            best, choice = theta, k
    return choice


def prq_learning(env: TaskArrays, policies: CompiledPolicies, config: LearningConfig, rng: Xoshiro) -> PRQTrace:
    """PRQ-learning (paper Fig. 7) with P = {π_1..π_m} plus π_l (index m). With m = 0 it is
    Q-learning without transfer (and the choice draws nothing). Every Q entry starts at
    ``config.q_init``; W_k is the running mean of the episodes' reuse scores. The episode's
    policy is chosen by ``config.selector``: the paper's softmax of τW_k, or UCB1 or Thompson
    sampling on W_k and U_k (τ is then unused)."""
    m = policies.m
    Q = np.full((env.n_states, env.n_moves), config.q_init, dtype=np.float64)
    counts = np.zeros((env.n_states, env.n_moves), dtype=np.int64)  # n(s, a) of the count-based bonus
    W = [0.0] * (m + 1)
    U = [0] * (m + 1)
    tau = config.tau0
    trace = PRQTrace(Q)
    for j in range(config.episodes):
        if config.selector == "softmax":
            probabilities, cumulative = softmax_cumulative(tau, W)
            k = rng.categorical(cumulative, 0, m + 1)
        else:  # a deterministic argmax given the draws: probability 1 on the choice
            k = (ucb_choice(W, U, j, config.ucb_c) if config.selector == "ucb"
                 else thompson_choice(W, U, rng, config.thompson_sd))
            probabilities = [float(i == k) for i in range(m + 1)]
        if k == m:
            episode = q_learning_episode(env, Q, config, rng, counts)
        else:
            episode = pi_guidance(env, policies, k, Q, config, rng, counts)
        W[k] = (W[k] * U[k] + reuse_score(episode, config.reuse_score)) / (U[k] + 1)
        U[k] += 1
        tau += config.delta_tau
        trace.chosen.append(k)
        trace.probabilities.append(probabilities)
        trace.W.append(list(W))
        trace.episodes.append(episode)
    return trace
