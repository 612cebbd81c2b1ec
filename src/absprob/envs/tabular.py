"""A compiled task as a Gymnasium environment: what every absprob environment shares.

The dynamics are the rows of ``task.T``, so what an agent experiences here is exactly the
model that planning evaluates. ``P[s][a]`` is FrozenLake's tabular model. Its rewards are
R(s') on arrival and the goal is terminal, so value iteration on ``P`` gives the expected
*gain* Σ γ^h r_h, which is W / γ on the scale of the paper's eq. 3 (docs/environments.md).
Subclasses load their map, compile the task and draw it (``_text``, ``_rgb``).
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from typing import Any, Hashable, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..support.checks import CELL_PIXELS, check_memory, picture_bytes, shown
from ..errors import AbsprobError, ParameterError
from ..tasks.compiled import CompiledTask

Transition = tuple[float, int, float, bool]
RENDER_MODES = ["human", "ansi", "rgb_array"]


class ResetNeeded(AbsprobError, gym.error.ResetNeeded):
    """``step`` before the first ``reset``: Gymnasium's error (what its OrderEnforcing wrapper
    raises under ``gym.make``), and one of absprob's, so the raw environment says it too."""


class TabularTaskEnv(gym.Env):
    """Reset, step, the tabular model ``P`` and ``info`` of a compiled task (see the
    subclasses for the documentation of each domain class)."""

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def _setup(self, task: CompiledTask, max_steps: int, render_mode: str | None) -> None:
        check_whole("max_steps", max_steps, 1)
        if render_mode is not None and (not isinstance(render_mode, str) or render_mode not in RENDER_MODES):
            modes = ", ".join(RENDER_MODES)
            raise ParameterError(f"render_mode = {shown(render_mode)} is not supported (the modes are {modes}, or None)")
        self.task = task
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.observation_space = spaces.Discrete(task.n_states)
        self.action_space = spaces.Discrete(task.n_moves)
        self.P: dict[int, dict[int, list[Transition]]] = transition_lists(task)
        self._cumulative = {s: {a: np.cumsum([t[0] for t in row]) for a, row in rows.items()}
                            for s, rows in self.P.items()}
        self._atoms = [sorted(str(a) for a in task.atoms(s)) for s in range(task.n_states)]
        self._abstract = [str(task.abstract_state(s)) for s in range(task.n_states)]
        self._mask = task.avail.astype(np.int8)
        self.s = int(np.flatnonzero(task.b0)[0])  # what render draws before the first reset
        self.steps = 0
        self.last_action: int | None = None
        self._has_reset = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        check_reset_options(options)
        super().reset(seed=seed)
        self.s = self._start(options or {})
        self._has_reset = True
        self.steps = 0
        self.last_action = None
        if self.render_mode == "human":
            self._show()
        return self.s, self._info()

    def step(self, action):
        if not self._has_reset:
            raise ResetNeeded("cannot call step() before reset(): the episode has no start state yet")
        # a bool is an int to Python (and to Discrete.contains), but no move
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            names = ", ".join(self.task.domain_class.moves)
            raise ParameterError(f"action = {action!r} is not a move 0-{self.task.n_moves - 1} ({names}): "
                                 "moves are integers, not bools or floats")
        a = int(action)
        row = self.P[self.s][a]
        pick = int(np.searchsorted(self._cumulative[self.s][a], self.np_random.random(), side="right"))
        _, self.s, reward, terminated = row[min(pick, len(row) - 1)]
        self.steps += 1
        self.last_action = a
        truncated = self.steps >= self.max_steps and not terminated
        if self.render_mode == "human":
            self._show()
        return self.s, reward, terminated, truncated, self._info()

    def action_masks(self) -> np.ndarray:
        """bool [n_moves]: the moves available in the current state, A(s) of the compiled task
        (``info["action_mask"]`` as booleans); the method sb3-contrib's MaskablePPO calls.
        Every state, the goal included, has at least one."""
        return self.task.avail[self.s].copy()

    def render(self):
        if self.render_mode is None:
            gym.logger.warn('calling render without a render mode; make the env with render_mode="human", '
                            '"ansi" or "rgb_array"')
            return None
        if self.render_mode == "human":
            self._show()
            return None
        if self.render_mode == "ansi":
            return self._text()
        return self._rgb()

    def _show(self) -> None:
        """"human": the text picture on standard output (no window, so no pygame needed)."""
        sys.stdout.write(self._text() + "\n")
        sys.stdout.flush()

    def _text(self) -> str:
        raise NotImplementedError

    def _rgb(self) -> np.ndarray:
        raise NotImplementedError

    def _cells_are(self) -> str:
        """What the ground states are, for error messages ("a room or corridor cell of map X")."""
        return f"a ground state of task {self.task.name}"

    def _goal_text(self) -> str:
        """The goal as an error message names it ("S1 at (3, 4)")."""
        return f"{self.task.labels[self.task.goals[0]]}"

    def _start(self, options: dict[str, Any]) -> int:
        unknown = set(options) - {"cell", "state"}
        if unknown or len(options) > 1:
            raise ParameterError(f"reset options {sorted(options)} are not understood: give at most one of "
                                 "'cell' (row, col) or 'state' (index)")
        if "cell" in options:
            given = options["cell"]
            cell: Hashable = cell_option(given)
            if cell not in self.task.labels:
                raise ParameterError(f"reset option cell = {given!r} is not {self._cells_are()}")
            s = self.task.labels.index(cell)
        elif "state" in options:
            s = options["state"]
            if not _is_whole(s) or not 0 <= s < self.task.n_states:
                raise ParameterError(f"reset option state = {s!r} must be an index 0-{self.task.n_states - 1}")
            s = int(s)
        else:
            return int(self.np_random.choice(self.task.n_states, p=self.task.b0))
        if self.task.terminal[s]:
            raise ParameterError(f"cannot start on the goal {self._goal_text()}: it is absorbing")
        return s

    def _info(self) -> dict[str, Any]:
        s = self.s
        return {
            "atoms": list(self._atoms[s]),
            "abstract_state": self._abstract[s],
            "cell": tuple(int(x) for x in cast(tuple, self.task.labels[s])),
            "action_mask": self._mask[s].copy(),
        }


def transition_lists(task: CompiledTask) -> dict[int, dict[int, list[Transition]]]:
    """P[s][a] from the rows of task.T; at the goal and for unavailable moves the agent stays
    (the goal keeps reporting terminated, as FrozenLake's holes and goal do)."""
    M, T = task.n_moves, task.T
    P: dict[int, dict[int, list[Transition]]] = {}
    for s in range(task.n_states):
        P[s] = {}
        for a in range(M):
            lo, hi = T.indptr[s * M + a], T.indptr[s * M + a + 1]
            if lo == hi:
                P[s][a] = [(1.0, s, 0.0, bool(task.terminal[s]))]
            else:
                P[s][a] = [(float(p), int(t), float(task.R[t]), bool(task.terminal[t]))
                           for t, p in zip(T.indices[lo:hi], T.data[lo:hi])]
    return P


def check_reset_options(options: object) -> None:
    """``reset``'s options: a dict, or None (every environment of absprob refuses others alike)."""
    if options is not None and not isinstance(options, Mapping):
        raise ParameterError(f"reset options = {options!r} must be a dict (or None), e.g. {{'cell': (row, col)}}")


def cell_option(given: object) -> tuple[int, int]:
    """The reset option ``cell`` as (row, col); ParameterError unless it is a pair of integers."""
    if not (isinstance(given, (tuple, list, np.ndarray)) and len(given) == 2 and all(_is_whole(x) for x in given)):
        raise ParameterError(f"reset option cell = {given!r} must be a pair of integers (row, col)")
    return int(given[0]), int(given[1])


def _is_whole(value: object) -> bool:
    """An int or numpy integer, not a bool (which Python counts as an int)."""
    return isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_whole(name: str, value: object, low: int, high: int | None = None) -> None:
    """ParameterError unless ``value`` is a whole number (not a bool) in [low, high]."""
    if not _is_whole(value) or value < low or (high is not None and value > high):  # type: ignore[operator]
        within = f"between {low} and {high}" if high is not None else f"of at least {low}"
        raise ParameterError(f"{name} = {value!r} must be a whole number {within}")


def check_bool(name: str, value: object) -> None:
    if not isinstance(value, (bool, np.bool_)):
        raise ParameterError(f"{name} = {value!r} must be True or False")


def check_cell_pixels(cell_pixels: object, low: int, height: int, width: int) -> int:
    """The pictures' bounds of ``absprob map show --cell-pixels``: at most CELL_PIXELS[1] pixels
    a cell side, and a picture that fits the machine's memory."""
    check_whole("cell_pixels", cell_pixels, low, CELL_PIXELS[1])
    p = int(cell_pixels)  # type: ignore[call-overload]
    check_memory(picture_bytes(height, width, p), f"an rgb_array picture of {height} x {width} cells at cell_pixels = {p}")
    return p
