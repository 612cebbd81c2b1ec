"""An observation wrapper that shows an agent the abstract state instead of the ground state,
so any Gymnasium agent over a ``Discrete`` observation can learn or act on abstract states."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
from gymnasium import spaces

from ..errors import ParameterError


class AbstractStateObservation(gym.Wrapper):
    """Observation: the id of ξ(s) in the task's abstract-state registry (``Discrete(n)``, n the
    registry's size when wrapped; ids are shared by every task of the process with the same
    domain class and reading, so one table indexed by them transfers between tasks).
    ``info`` keeps ``abstract_state`` (the canonical string) and gains ``state`` (the ground
    state index the wrapped env observed) and ``abstract_state_id``."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        task = getattr(env.unwrapped, "task", None)
        if task is None or not hasattr(task, "sigma"):
            raise ParameterError(f"AbstractStateObservation needs an absprob environment (with a compiled "
                                 f"task), got {env.unwrapped!r}")
        self.task = task
        self.observation_space = spaces.Discrete(len(task.registry))

    def _abstract(self, obs: int, info: dict[str, Any]) -> tuple[int, dict[str, Any]]:
        sid = int(self.task.sigma[obs])
        return sid, {**info, "state": int(obs), "abstract_state_id": sid}

    def reset(self, **kwargs):
        obs, info = self.env.reset(**kwargs)
        return self._abstract(obs, info)

    def step(self, action):
        obs, reward, terminated, truncated, info = self.env.step(action)
        sid, info = self._abstract(obs, info)
        return sid, reward, terminated, truncated, info
