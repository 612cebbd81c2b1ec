"""PRQ-learning (paper Fig. 7) with π-guidance (Fig. 6) as an agent for a plain ``env.step``
loop: ``act``, ``update`` after every step, ``end_episode`` after every episode.

It is the algorithm of :mod:`absprob.learning.reference` step by step, but it draws its
random numbers from its own ``numpy`` generator and the start state and the moves' outcomes
come from the environment, so it does not repeat the kernels' trajectories; it gives the
same learning curves in distribution (tests/envs/test_agents.py checks it). It is about a
hundred times slower than the kernels: use it to plug abstract policies into other code,
:func:`absprob.learning.run_learning` to run experiments.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import ParameterError
from ..learning.compiled_policies import compile_policies, task_arrays
from ..learning.config import LearningConfig
from ..learning.reference import Episode, reuse_score, thompson_choice, ucb_choice
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask


class PolicyGuidedQAgent:
    """Q-learning in ``task`` that reuses ``policies`` through PRQ-learning; with no policies,
    plain ε-greedy Q-learning (no transfer). Use it on the environment of the same task
    (``env.unwrapped.task``) with ``max_steps`` = ``config.horizon``::

        obs, info = env.reset(seed=0)
        while True:
            action = agent.act(obs)
            next_obs, reward, terminated, truncated, info = env.step(action)
            agent.update(obs, action, reward, next_obs, terminated)
            obs = next_obs
            if terminated or truncated:
                gain = agent.end_episode()
                break

    State between calls: ``Q`` [S, M], PRQ-learning's ``W`` and ``U`` (index m = π_l, the
    policy being learned), ``tau``; ``chosen`` is the policy of the current episode.
    """

    def __init__(
        self,
        task: CompiledTask,
        policies: Sequence[AbstractPolicy] = (),
        config: LearningConfig | None = None,
        seed: int | None = None,
    ):
        self.config = LearningConfig() if config is None else config
        if abs(self.config.gamma - task.gamma) > 1e-12:
            raise ParameterError(f"gamma = {self.config.gamma} of the learning config differs from gamma = "
                                 f"{task.gamma} of task {task.name}")
        self.task = task
        self._arrays = task_arrays(task)
        self._policies = compile_policies(list(policies), task)
        self.m = self._policies.m
        self.rng = np.random.default_rng(seed)
        self.Q = np.full((task.n_states, task.n_moves), float(self.config.q_init))
        self.W = np.zeros(self.m + 1)
        self.U = np.zeros(self.m + 1, dtype=np.int64)
        self.tau = self.config.tau0
        self.chosen: int | None = None  # None between episodes: the next act() starts one
        self.gain = 0.0
        self._total, self._steps = 0.0, 0
        self._discount = 1.0
        self._psi = self.config.psi0

    def choice_probabilities(self) -> np.ndarray:
        """The softmax selector's exp(τW_k)/Σ_p exp(τW_p) over π_1..π_m and π_l (the largest τW_p
        subtracted first)."""
        z = self.tau * self.W
        e = np.exp(z - z.max())
        return e / e.sum()

    def act(self, obs: int, info: dict | None = None) -> int:
        """The move in ground state ``obs``: the first call of an episode chooses its policy."""
        s = int(obs)
        if self.chosen is None:
            self.chosen = self._choose() if self.m else 0
            self.gain, self._discount, self._psi = 0.0, 1.0, self.config.psi0
            self._total, self._steps = 0.0, 0
        if self.chosen < self.m and self.rng.random() < self._psi:
            return self._grounding(self.chosen, s)
        return self._epsilon_greedy(s)

    def update(self, obs: int, action: int, reward: float, next_obs: int, terminated: bool) -> None:
        """Q(s,a) += μ(r + γ max_a' Q(s',a') − Q(s,a)), without bootstrap at the goal."""
        s, a, s2 = int(obs), int(action), int(next_obs)
        target = float(reward)
        if not terminated:
            target += self.config.gamma * max(self.Q[s2, b] for b in self._moves(s2))
        self.Q[s, a] += self.config.mu * (target - self.Q[s, a])
        self.gain += self._discount * float(reward)
        self._total += float(reward)
        self._steps += 1
        self._discount *= self.config.gamma
        self._psi *= self.config.v

    def end_episode(self) -> float:
        """W_k ← (W_k U_k + score)/(U_k + 1), U_k += 1, τ += Δτ, the score being the gain
        (or what ``config.reuse_score`` says); returns the episode's gain."""
        if self.chosen is None:
            raise ParameterError("end_episode called outside an episode (call act first)")
        k, gain = self.chosen, self.gain
        score = reuse_score(Episode(gain, self._steps, False, self._total), self.config.reuse_score)
        self.W[k] = (self.W[k] * self.U[k] + score) / (self.U[k] + 1)
        self.U[k] += 1
        self.tau += self.config.delta_tau
        self.chosen = None
        return gain

    def _choose(self) -> int:
        """The episode's policy, by ``config.selector`` (docs/learning.md, Selectors)."""
        if self.config.selector == "ucb":
            return ucb_choice(self.W.tolist(), self.U.tolist(), int(self.U.sum()), self.config.ucb_c)
        if self.config.selector == "thompson":
            return thompson_choice(self.W.tolist(), self.U.tolist(), self.rng, self.config.thompson_sd)
        return int(self.rng.choice(self.m + 1, p=self.choice_probabilities()))

    def _moves(self, s: int) -> np.ndarray:
        a = self._arrays
        return a.moves[a.moves_ptr[s]:a.moves_ptr[s + 1]]

    def _epsilon_greedy(self, s: int) -> int:
        moves = self._moves(s)
        if len(moves) == 0:
            raise ParameterError(f"state {s} of task {self.task.name} has no available move (is it the goal?)")
        if self.rng.random() < self.config.epsilon:
            return int(moves[self.rng.integers(len(moves))])
        q = self.Q[s, moves]
        ties = moves[q == q.max()]  # in move order
        if self.config.ties == "first":
            return int(ties[0])
        return int(ties[self.rng.integers(len(ties))])

    def _grounding(self, k: int, s: int) -> int:
        """α ~ π_k(ξ(s), ·) over the entries of s, then a ground action uniform in A_α(s)."""
        p = self._policies
        lo, hi = p.alpha_ptr[s], p.alpha_ptr[s + 1]
        weights = p.probabilities[k, lo:hi]
        e = lo + int(self.rng.choice(hi - lo, p=weights / weights.sum()))
        g_lo, g_hi = p.ground_ptr[e], p.ground_ptr[e + 1]
        return int(p.ground_move[g_lo + self.rng.integers(g_hi - g_lo)])


def run_episode(env, agent: PolicyGuidedQAgent, seed: int | None = None) -> float:
    """One episode of ``agent`` on ``env`` (the loop of the class docstring); returns its gain."""
    obs, _ = env.reset(seed=seed)
    while True:
        action = agent.act(obs)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        agent.update(obs, action, reward, next_obs, terminated)
        obs = next_obs
        if terminated or truncated:
            return agent.end_episode()


__all__ = ["PolicyGuidedQAgent", "run_episode"]
