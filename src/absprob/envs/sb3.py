"""Stable-Baselines3 with an abstract policy (docs/minigrid.md, "Stable-Baselines3"): the
optional extra ``pip install "absprob[sb3]"`` (stable-baselines3 and sb3-contrib).

* MaskablePPO (sb3-contrib) needs nothing from here: wrap the env in
  :class:`~absprob.envs.guidance.AbstractPolicyGuide`, whose ``action_masks()`` is the
  abstract policy's moves, and MaskablePPO samples only among them.
* :class:`PiGuidedDQN` is SB3's DQN exploring by π-guidance (paper Fig. 6): at every step
  of an episode, with probability ψ it takes a move drawn from the abstract policy's grounding,
  otherwise DQN's own ε-greedy move; ψ starts each episode at ψ0 and is multiplied by v after
  every step (the paper's ψ0 = 1, v = 0.95 by default). The replay buffer and the updates
  are DQN's: the guided moves are experience like any other.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces

from ..errors import ParameterError
from ..support.checks import check_range

try:
    from stable_baselines3 import DQN
    from stable_baselines3.common.buffers import ReplayBuffer
    from stable_baselines3.common.vec_env import VecEnv
except ImportError as missing:  # the optional extra
    raise ImportError('absprob.envs.sb3 needs stable-baselines3 and sb3-contrib: pip install "absprob[sb3]"') from missing

GUIDE_METHOD = "move_distribution"  # what the guided DQN asks each env for (AbstractPolicyGuide's)


class PiGuidedDQN(DQN):
    """DQN whose behaviour policy is π-guidance over DQN's ε-greedy: with probability ψ (per env
    of the VecEnv) the move is drawn from ``move_distribution()`` of the env, an
    :class:`~absprob.envs.guidance.AbstractPolicyGuide`; ψ = ``psi0`` at the first step of
    every episode, ψ ← ψ·``v`` after every step. Everything else (the warm-up, ε's schedule,
    the replay buffer, the target network, ``predict``) is DQN's, so the learned greedy policy
    is evaluated without the guide. ``psi`` holds each env's current ψ, ``guided`` whether
    each env's last move came from the abstract policy; the guide's draws come from
    ``guide_rng``, a generator seeded with ``seed``. Saved and loaded as DQN is::

        env = DummyVecEnv([lambda: AbstractPolicyGuide(MiniGridNavigationEnv(), policy)])
        model = PiGuidedDQN("MlpPolicy", env, psi0=1.0, v=0.95, seed=0).learn(10_000)

    Arguments: those of ``stable_baselines3.DQN``, and

    - ``psi0``: ψ0 in [0, 1], the probability of following the abstract policy at an episode's
      first step. Default 1 (the paper's).
    - ``v``: v in [0, 1], ψ's factor after every step. Default 0.95 (the paper's).
    """

    def __init__(self, policy: Any, env: Any, psi0: float = 1.0, v: float = 0.95, **kwargs: Any):
        check_range("psi0", psi0, 0.0, 1.0)
        check_range("v", v, 0.0, 1.0)
        self.psi0 = float(psi0)
        self.v = float(v)
        super().__init__(policy, env, **kwargs)
        if self.env is not None:  # None when DQN.load makes the model (its env comes with set_env)
            _check_guided_env(self.env)
        self.psi = np.full(getattr(self, "n_envs", 1), self.psi0)
        self.guided = np.zeros(len(self.psi), dtype=bool)
        self.guide_rng = np.random.default_rng(self.seed)

    def _setup_learn(self, total_timesteps: int, callback: Any = None, reset_num_timesteps: bool = True,
                     tb_log_name: str = "run", progress_bar: bool = False) -> Any:
        """DQN's; where it resets the envs (new episodes) or their number changed, ψ ← ψ0."""
        fresh = reset_num_timesteps or self._last_obs is None
        assert self.env is not None  # learn() needs an env
        _check_guided_env(self.env)
        out = super()._setup_learn(total_timesteps, callback, reset_num_timesteps, tb_log_name, progress_bar)
        if fresh or len(self.psi) != self.n_envs:
            self.psi = np.full(self.n_envs, self.psi0)
            self.guided = np.zeros(self.n_envs, dtype=bool)
        return out

    def _sample_action(self, learning_starts: int, action_noise: Any = None,
                       n_envs: int = 1) -> tuple[np.ndarray, np.ndarray]:
        """DQN's move (random in the warm-up, ε-greedy after), replaced with probability ψ by a
        move drawn from the abstract policy's grounding in that env's state."""
        action, buffer_action = super()._sample_action(learning_starts, action_noise, n_envs)
        self.guided = self.guide_rng.random(n_envs) < self.psi
        indices = np.flatnonzero(self.guided)
        if indices.size:
            assert self.env is not None  # learning: DQN has its env
            for i, p in zip(indices, self.env.env_method(GUIDE_METHOD, indices=indices.tolist())):
                if p.sum() > 0:  # a state where the policy has a move (not the goal)
                    buffer_action[i] = action[i] = self.guide_rng.choice(len(p), p=p / p.sum())
                else:
                    self.guided[i] = False
        return action, buffer_action

    def _store_transition(self, replay_buffer: ReplayBuffer, buffer_action: np.ndarray, new_obs: Any,
                          reward: np.ndarray, dones: np.ndarray, infos: list[dict[str, Any]]) -> None:
        """DQN's, then ψ ← ψ·v, and ψ ← ψ0 where an episode ended (the next move is a first one)."""
        super()._store_transition(replay_buffer, buffer_action, new_obs, reward, dones, infos)
        self.psi *= self.v
        self.psi[np.asarray(dones, dtype=bool)] = self.psi0


def _check_guided_env(env: VecEnv) -> None:
    """ParameterError unless every env of ``env`` has the guide's method and Discrete moves."""
    if not isinstance(env.action_space, spaces.Discrete):
        raise ParameterError(f"env action space = {env.action_space} must be Discrete (the abstract policy's moves)")
    if not env.has_attr(GUIDE_METHOD):
        raise ParameterError(f"env = {env!r} has no {GUIDE_METHOD}(): wrap each env in "
                             "absprob.envs.guidance.AbstractPolicyGuide(env, policy)")


__all__ = ["PiGuidedDQN"]
