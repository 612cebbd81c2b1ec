"""numba kernels of Q-learning, π-guidance and PRQ-learning, many executions at once.

Each function mirrors the one of the same name in :mod:`absprob.learning.reference` line
for line, with the same draws in the same order, so the two agree exactly. The driver
:func:`run_executions` runs independent executions in a ``prange``; execution i reads and
advances only ``rng_states[i]``, which makes results independent of the thread count.

The kernels take named packs (named tuples): ``task``
(:class:`~absprob.learning.compiled_policies.TaskArrays`), ``policies``
(:class:`~absprob.learning.compiled_policies.CompiledPolicies`), ``parameters``
(:class:`~absprob.learning.packs.Parameters`) and ``out``
(:class:`~absprob.learning.packs.Buffers`); :func:`run_executions` also takes ``stop``, the
flag of :mod:`~absprob.learning.stop` it reads between blocks of episodes, so that Ctrl-C ends
a run at once. The string switches of :class:`~absprob.learning.config.LearningConfig` reach
them as int codes in ``parameters``, their index in ``config.TIES`` / ``config.REUSE_SCORES``
/ ``config.SELECTORS`` (named by the constants below); each is tested once per greedy move or
once per episode, never inside a loop over moves.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from .config import THOMPSON_PRIOR_MEAN
from .rng import categorical, next_double, normal, uniform_index
from .stop import stopped

RANDOM_TIES, FIRST_TIE = 0, 1
"""``tie_rule`` codes: LearningConfig.ties "random", "first"."""
DISCOUNTED, AVERAGE, UNDISCOUNTED = 0, 1, 2
"""``reuse_score`` codes: LearningConfig.reuse_score "discounted", "average", "undiscounted"."""
SOFTMAX, UCB, THOMPSON = 0, 1, 2
"""``selector`` codes: LearningConfig.selector "softmax", "ucb", "thompson"."""


@njit(cache=True, inline="always")
def episode(task, policies, k, Q, parameters, rng, counts):
    """One episode: π-guidance with π_k when k >= 0 (Fig. 6), ε-greedy Q-learning when k < 0.
    Returns (gain Σ γ^h r_h, Σ r_h, steps, reached goal). With ``parameters.count_bonus`` β > 0
    each update's target adds β/√n(s, a) to the reward, ``counts`` holding n (reference.q_update).

    The loop spells out the reference's helpers (start_state, grounding, epsilon_greedy,
    greedy, step, q_update: the same statements and draws; the comments name them) instead
    of calling numba twins of them: calling such twins, inlined, ran the kernel at 0.44 of the
    bare ε-greedy Q-learning loop of benchmarks/bench_learning.py per core, written out at
    0.98 (numba's code for inlined helpers with array arguments, not the arithmetic, is the
    cost). The random tie-break counts the tied moves, then draws the j-th of them in a second
    scan when there is more than one: reference.greedy's move without a list of ties."""
    # the packs' fields as locals, read once per episode
    R, terminal, b0_cum, moves_ptr, moves = task.R, task.terminal, task.b0_cum, task.moves_ptr, task.moves
    T_ptr, T_next, T_cum, n_moves = task.T_ptr, task.T_next, task.T_cum, task.n_moves
    pi_cum, alpha_ptr, ground_ptr, ground_move = (policies.cumulative, policies.alpha_ptr, policies.ground_ptr,
                                                  policies.ground_move)
    horizon, mu, gamma, epsilon, v = parameters.horizon, parameters.mu, parameters.gamma, parameters.epsilon, parameters.v
    tie_rule, bonus = parameters.ties, parameters.count_bonus
    guided = k >= 0
    psi = parameters.psi0
    s = categorical(rng, b0_cum, 0, b0_cum.shape[0])  # start_state
    gain, total, discount, h = 0.0, 0.0, 1.0, 0
    while h < horizon and not terminal[s]:
        lo, hi = moves_ptr[s], moves_ptr[s + 1]
        if guided and next_double(rng) < psi:  # grounding
            e = categorical(rng, pi_cum[k], alpha_ptr[s], alpha_ptr[s + 1])
            glo = ground_ptr[e]
            j = uniform_index(rng, ground_ptr[e + 1] - glo)
            a = ground_move[glo + j]
        else:  # epsilon_greedy
            if next_double(rng) < epsilon:
                j = uniform_index(rng, hi - lo)
                a = moves[lo + j]
            elif tie_rule == FIRST_TIE:  # greedy, the lowest move index among the best: no draw
                a = -1
                best = -np.inf
                for i in range(lo, hi):
                    q = Q[s, moves[i]]
                    if q > best:
                        best = q
                        a = moves[i]
            else:  # greedy, ties broken uniformly at random: the j-th of the tied moves
                a = -1
                best = -np.inf
                count = 0
                for i in range(lo, hi):
                    q = Q[s, moves[i]]
                    if q > best:
                        best = q
                        count = 0
                        a = moves[i]
                    if q == best:
                        count += 1
                if count > 1:
                    j = uniform_index(rng, count)
                    for i in range(lo, hi):
                        if Q[s, moves[i]] == best:
                            if j == 0:
                                a = moves[i]
                                break
                            j -= 1
        row = s * n_moves + a  # step
        j = categorical(rng, T_cum, T_ptr[row], T_ptr[row + 1])
        s2 = T_next[j]
        r = R[s2]  # q_update
        target = r
        if bonus > 0.0:
            counts[s, a] += 1
            target = r + bonus / math.sqrt(counts[s, a])
        if not terminal[s2]:
            best = -np.inf
            for i in range(moves_ptr[s2], moves_ptr[s2 + 1]):
                best = max(best, Q[s2, moves[i]])
            target = target + gamma * best
        Q[s, a] += mu * (target - Q[s, a])
        gain += discount * r
        total += r
        discount *= gamma
        psi *= v
        s = s2
        h += 1
    return gain, total, h, terminal[s]


@njit(cache=True, inline="always")
def reuse_score(rule, gain, total, steps):
    """What W_k averages for one episode (LearningConfig.reuse_score)."""
    if rule == AVERAGE:
        return total / steps if steps > 0 else 0.0
    if rule == UNDISCOUNTED:
        return total
    return gain


@njit(cache=True)
def softmax_cumulative(tau, W, probabilities, cumulative):
    """Fill P(k) = exp(τW_k)/Σ exp(τW_p) (stable) and its cumulative sums ending at 1.0."""
    n = W.shape[0]
    top = -np.inf
    for i in range(n):
        if tau * W[i] > top:
            top = tau * W[i]
    total = 0.0
    for i in range(n):
        probabilities[i] = math.exp(tau * W[i] - top)
        total += probabilities[i]
    running = 0.0
    last = 0
    for i in range(n):
        if probabilities[i] > 0:
            last = i
        running += probabilities[i]
        probabilities[i] = probabilities[i] / total
        cumulative[i] = running / total
    for i in range(last, n):
        cumulative[i] = 1.0


@njit(cache=True)
def ucb_choice(W, U, t, c):
    """UCB1 (reference.ucb_choice): the first option never tried, else the first argmax of
    W_k + c·sqrt(2 ln t / U_k), t the episodes so far. No draw."""
    n = W.shape[0]
    for k in range(n):
        if U[k] == 0:
            return k
    log_t = math.log(t)
    best = -np.inf
    choice = 0
    for k in range(n):
        bound = W[k] + c * math.sqrt(2.0 * log_t / U[k])
        if bound > best:
            best = bound
            choice = k
    return choice


@njit(cache=True)
def thompson_choice(W, U, rng, sd):
    """Thompson sampling (reference.thompson_choice): the first argmax of one draw from each
    option's Gaussian posterior on its mean score; no draw with one option."""
    n = W.shape[0]
    if n == 1:
        return 0
    best = -np.inf
    choice = 0
    for k in range(n):
        z = normal(rng)
        precision = 1.0 / (sd * sd) + U[k] / (sd * sd)
        mean = (THOMPSON_PRIOR_MEAN / (sd * sd) + U[k] * W[k] / (sd * sd)) / precision
        theta = mean + z / math.sqrt(precision)
        if theta > best:
            best = theta
            choice = k
    return choice


@njit(cache=True)
def prq_learning(task, policies, parameters, rng, out, i):
    """PRQ-learning (Fig. 7), execution i: row i of every buffer of ``out``; policies 0..m-1
    of ``policies`` plus π_l = m."""
    prq_episodes(task, policies, parameters, rng, out, i, 0, parameters.episodes, parameters.tau0)


@njit(cache=True)
def prq_episodes(task, policies, parameters, rng, out, i, first, last, tau):
    """Episodes first..last-1 of :func:`prq_learning`, τ being ``tau`` at episode ``first``;
    returns τ after them. The rows of ``out`` and ``rng`` carry the rest from one block to the next."""
    Q, counts, W, U = out.Q[i], out.counts[i], out.W[i], out.U[i]
    m = policies.cumulative.shape[0]
    probabilities = np.empty(m + 1)
    cumulative = np.empty(m + 1)
    selector = parameters.selector
    for j in range(first, last):
        if selector == SOFTMAX:
            softmax_cumulative(tau, W, probabilities, cumulative)
            k = categorical(rng, cumulative, 0, m + 1)
        else:  # a deterministic argmax given the draws: probability 1 on the choice
            k = (ucb_choice(W, U, j, parameters.ucb_c) if selector == UCB
                 else thompson_choice(W, U, rng, parameters.thompson_sd))
            probabilities[:] = 0.0
            probabilities[k] = 1.0
        g, total, h, done = episode(task, policies, k if k < m else -1, Q, parameters, rng, counts)
        W[k] = (W[k] * U[k] + reuse_score(parameters.reuse_score, g, total, h)) / (U[k] + 1)
        U[k] += 1
        tau += parameters.delta_tau
        out.gains[i, j], out.steps[i, j], out.reached[i, j], out.chosen[i, j] = g, h, done, k
        if parameters.record_W:
            out.W_trace[i, j, :] = W
        if parameters.record_P:
            out.P_trace[i, j, :] = probabilities
    return tau


STOP_STEPS = 1 << 22
"""The most steps between two reads of the stop flag, unless one episode (H steps) is longer."""
STOP_EPISODES = 1024
"""The most episodes between two reads: each block of episodes is a call of prq_episodes, whose
cost (its views and scratch arrays) a block of this size makes negligible. The flag is not read
in the episode loop itself: that slows the loop, by the code around the read, not the read."""


@njit(cache=True, parallel=True, nogil=True)
def run_executions(task, policies, parameters, rng_states, out, stop):
    """PRQ-learning for every execution i (row i of every buffer of ``out``), in parallel, in
    blocks of episodes (:data:`STOP_STEPS`, :data:`STOP_EPISODES`) until done or ``stop`` (the
    flag of :mod:`~absprob.learning.stop`) is raised. Without the GIL, so that the caller's main
    thread can take Ctrl-C while a worker thread runs it
    (:func:`~absprob.learning.stop.run_interruptibly`)."""
    K = parameters.episodes
    block = max(1, min(STOP_EPISODES, STOP_STEPS // parameters.horizon))
    for i in prange(rng_states.shape[0]):
        # i as int64: the parallel body's index is unsigned, and a second type of i would
        # compile prq_episodes a second time (3 s)
        row = np.int64(i)
        tau = parameters.tau0
        for first in range(0, K, block):
            if stopped(stop):  # Ctrl-C: the rest of row i is left as it is
                break
            tau = prq_episodes(task, policies, parameters, rng_states[row], out, row, first, min(first + block, K), tau)
