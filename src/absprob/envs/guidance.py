"""An abstract policy's grounding at an environment's current state: the distribution over
ground moves it acts by, and the mask of the moves it would take, for agents outside absprob
(sb3-contrib's MaskablePPO reads ``action_masks()``; :mod:`absprob.envs.sb3` guides SB3's DQN
with ``move_distribution()``).

The distribution is the one π-guidance draws from (paper Fig. 6, ``PolicyGuidedQAgent``):
α ~ π(ξ(s), ·), then a move uniform in A_α(s), so move m has probability
Σ_α π(ξ(s), α) · [m ∈ A_α(s)] / |A_α(s)| (:func:`absprob.planning.evaluation.move_probabilities`).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np

from ..errors import ParameterError
from ..learning.compiled_policies import policy_rows
from ..planning.evaluation import move_probabilities
from ..support.checks import check_range, shown
from ..tasks.compiled import CompiledTask
from ..tasks.policies import AbstractPolicy


def move_distribution(policy: AbstractPolicy, task: CompiledTask) -> np.ndarray:
    """float [S, M]: the probability of each move in each ground state of ``task`` when acting
    by ``policy``'s grounding (its fallback for abstract states it has not seen); goal rows are
    0. The policy must be of the task's domain class (ParameterError otherwise)."""
    probabilities, _ = policy_rows(policy, task)
    return move_probabilities(task, probabilities)


class AbstractPolicyGuide(gym.Wrapper):
    """An absprob environment (``env.unwrapped`` has a compiled ``task`` and its state ``s``:
    ``NavigationEnv``, ``TerrainEnv``, ``MiniGridNavigationEnv`` in any observation) with an
    abstract policy's grounding at its current state:

    * ``move_distribution()``: float [M], the policy's probability of each move now;
    * ``action_masks()``: bool [M], the moves whose probability exceeds ``min_probability``
      (default 0: the support of the distribution), with the most probable moves always in,
      so it is never empty; where the policy gives no move (the goal) it is the env's own mask,
      or every move if that is empty too. After ``open_after`` steps of this wrapper (None:
      never) it is the env's own mask, so an agent that learned inside the policy's moves can
      go on to the moves it left out.

    The distribution of every state is computed once per task (a MiniGrid layout per reset
    makes a task per layout; the last ``cached`` tasks are kept). Observations, rewards and
    ``info`` are the env's; ``info["policy_mask"]`` is the mask after each reset and step.
    """

    def __init__(self, env: gym.Env, policy: AbstractPolicy, min_probability: float = 0.0,
                 open_after: int | None = None, cached: int = 128):
        super().__init__(env)
        if not isinstance(policy, AbstractPolicy):
            raise ParameterError(f"policy = {shown(policy)} must be an AbstractPolicy")
        check_range("min_probability", min_probability, 0.0, 1.0, high_open=True)
        if open_after is not None:
            check_range("open_after", open_after, 0, integer=True)
        check_range("cached", cached, 1, integer=True)
        unwrapped: Any = env.unwrapped
        task = getattr(unwrapped, "task", None)
        if not isinstance(task, CompiledTask) or not hasattr(unwrapped, "s"):
            raise ParameterError(f"AbstractPolicyGuide needs an absprob environment (with a compiled task and its "
                                 f"state s), got {env.unwrapped!r}")
        move_distribution(policy, task)  # refuses a policy of another domain class here, not at the first step
        self.policy = policy
        self.min_probability = float(min_probability)
        self.open_after = None if open_after is None else int(open_after)
        self.cached = int(cached)
        self.steps = 0
        """Steps taken through this wrapper (what ``open_after`` counts)."""
        self._tables: list[tuple[CompiledTask, np.ndarray]] = []  # (task, its move distribution), newest last

    def move_distribution(self) -> np.ndarray:
        """float [M]: the policy's probability of each move in the env's current state."""
        unwrapped: Any = self.env.unwrapped
        return self._table(unwrapped.task)[int(unwrapped.s)].copy()

    def action_masks(self) -> np.ndarray:
        """bool [M]: the moves the policy gives more than ``min_probability`` now, the most
        probable always among them (the env's own mask once ``open_after`` steps are taken)."""
        env_mask = np.asarray(self.env.get_wrapper_attr("action_masks")(), dtype=bool)
        if self.open_after is not None and self.steps >= self.open_after:
            return env_mask
        p = self.move_distribution()
        if not p.any():  # the goal: no move of the policy
            return env_mask if env_mask.any() else np.ones_like(env_mask)
        return (p > self.min_probability) | (p == p.max())

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return obs, {**info, "policy_mask": self.action_masks()}

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self.steps += 1
        return obs, reward, terminated, truncated, {**info, "policy_mask": self.action_masks()}

    def _table(self, task: CompiledTask) -> np.ndarray:
        for i, (known, table) in enumerate(self._tables):
            if known is task:
                self._tables.append(self._tables.pop(i))
                return table
        table = move_distribution(self.policy, task)
        self._tables.append((task, table))
        del self._tables[:-self.cached]
        return table


__all__ = ["AbstractPolicyGuide", "move_distribution"]
