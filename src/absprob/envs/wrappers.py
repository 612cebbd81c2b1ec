"""Observation wrappers that show an agent the abstract state instead of the ground state: its
id in the process's registry (``Discrete``, for tabular agents on the tasks of one process),
or its abstract atoms (``MultiBinary``, the same on every task and in every process)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..errors import ParameterError
from ..relational.vocabulary import AbstractAtoms, abstract_atoms


class AbstractStateObservation(gym.Wrapper):
    """Observation: the id of ξ(s) in the task's abstract-state registry (``Discrete(n)``, n the
    registry's size when wrapped; ids are shared by every task of the process with the same
    domain class and reading, so one table indexed by them transfers between tasks).
    ``info`` keeps ``abstract_state`` (the canonical string) and gains ``state`` (the ground
    state index the wrapped env observed) and ``abstract_state_id``."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        # a layout per reset is a task per reset: these ids are one task's
        task = _ground_state_task(env, "AbstractStateObservation",
                                  "on a layout per reset use AbstractAtomsObservation (or MiniGridNavigationEnv's "
                                  "observation='atoms'), one size on every layout")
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


class AbstractAtomsObservation(gym.ObservationWrapper):
    """Observation: the abstract atoms of the state (``MultiBinary(n)``, 1 where an atom holds),
    the list of the domain class's definition (:func:`absprob.relational.vocabulary.abstract_atoms`),
    so the vector has the same length and order on every task of the class and in every
    process: one network reads the states of every map. ``atom_names`` names its entries. It
    follows the wrapped env's task when that changes (a MiniGrid layout per reset)."""

    def __init__(self, env: gym.Env):
        super().__init__(env)
        task = _ground_state_task(env, "AbstractAtomsObservation",
                                  "MiniGridNavigationEnv(observation='atoms') shows the atoms itself")
        self.vocabulary = abstract_atoms(task.domain_class)
        self.atom_names = self.vocabulary.names
        self.observation_space = spaces.MultiBinary(len(self.vocabulary))
        self._tables = AtomTables(self.vocabulary)

    def observation(self, observation: int) -> np.ndarray:
        unwrapped: Any = self.env.unwrapped  # an absprob env: it has a task (checked in __init__)
        return self._tables.of(unwrapped.task)[int(observation)].copy()


class AtomTables:
    """The abstract atoms of every ground state of a task, as an int8 array [n_states, n_atoms],
    kept for the last task asked (an env's task changes only at a reset)."""

    def __init__(self, vocabulary: AbstractAtoms):
        self.vocabulary = vocabulary
        self._task: Any = None
        self._table = np.zeros((0, len(vocabulary)), dtype=np.int8)

    def of(self, task: Any) -> np.ndarray:
        if task is not self._task:
            self._table = atom_table(self.vocabulary, task)
            self._task = task
        return self._table


def atom_table(vocabulary: AbstractAtoms, task: Any) -> np.ndarray:
    """int8 [n_states, n_atoms]: the abstract atoms of every ground state of ``task``."""
    return np.array([vocabulary.vector(task.atoms(s)) for s in range(task.n_states)],
                    dtype=np.int8).reshape(task.n_states, len(vocabulary))


def _ground_state_task(env: gym.Env, wrapper: str, otherwise: str) -> Any:
    """The compiled task of an absprob env that observes its ground state; ParameterError
    naming ``wrapper`` (and what to use ``otherwise``) for any other env."""
    task = getattr(env.unwrapped, "task", None)
    if task is None or not hasattr(task, "sigma"):
        raise ParameterError(f"{wrapper} needs an absprob environment (with a compiled task), got {env.unwrapped!r}")
    if not isinstance(env.observation_space, spaces.Discrete):
        raise ParameterError(f"{wrapper} needs the ground state as the observation (Discrete), got "
                             f"{env.observation_space}: {otherwise}")
    return task
