"""The navigation task (map, goal) as a Gymnasium environment.

The environment is a face on top of the compiled task: its dynamics are the rows of
``task.T``, so what an agent experiences here is exactly the model that planning evaluates.
"""

from __future__ import annotations

import os
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .. import render as drawing
from ..domains.navigation import ground_model, load_map
from ..domains.navigation.mapfile import MOVES
from ..errors import ParameterError
from ..tasks import CompiledTask, compile_model

Transition = tuple[float, int, float, bool]


class NavigationEnv(gym.Env):
    """
    ## Description
    An agent moves between the rooms and corridors of a building drawn as a text map
    (docs/map-format.md) and must reach a goal cell: the navigation domain class of Koga,
    Freire & Costa (2014, §VI-A). Doors are passages, not states: one move from a door's
    approach cell lands on the cell on its other side.

    ## Action Space
    `Discrete(4)`: 0 = N (up), 1 = E (right), 2 = S (down), 3 = W (left). A move into a wall
    (not available in the state) leaves the agent in place; `info["action_mask"]` says which
    moves are available.

    ## Observation Space
    `Discrete(n_states)`: the index of the agent's room or corridor cell in the compiled task,
    row-major over the free cells (`env.unwrapped.task.labels[s]` is its (row, col)).

    ## Rewards
    1 on the step that reaches the goal, 0 otherwise (R(s') = 1 at the goal).

    ## Starting State
    Drawn from the task's b0: uniform over every room and corridor cell except the goal.
    `reset(options={"cell": (row, col)})` or `{"state": s}` starts elsewhere.

    ## Episode End
    Termination: the agent reaches the goal. Truncation: `max_steps` steps have been taken.

    ## Transition Probabilities
    An available move succeeds with probability 0.95; otherwise the agent stays.
    `env.unwrapped.P[s][a]` lists `(probability, next state, reward, terminated)` as in
    FrozenLake, and `env.unwrapped.task` is the compiled task (T, R, b0, abstract states).

    ## Information
    `info` holds `atoms` (the ground state as sorted atom strings), `abstract_state` (ξ(s)
    as its canonical string), `cell` ((row, col)) and `action_mask` (np.int8 of 4).

    ## Arguments
    - `map`: a shipped map name ("fv2006", "newdomain") or a map file path. Default "fv2006".
    - `goal`: the goal name on the map (S1..S20, T1..T15 on fv2006). Default "T1".
    - `max_steps`: episode length before truncation (the paper's H). Default 100.
    - `render_mode`: None, "ansi" or "rgb_array".
    - `existential`: read abstract states existentially (SPEC §1 option). Default False.
    - `cell_pixels`: pixels per cell side in "rgb_array" pictures. Default 8.
    """

    metadata = {"render_modes": ["ansi", "rgb_array"], "render_fps": 4}

    def __init__(
        self,
        map: str | os.PathLike = "fv2006",
        goal: str = "T1",
        max_steps: int = 100,
        render_mode: str | None = None,
        existential: bool = False,
        cell_pixels: int = 8,
    ):
        if not isinstance(max_steps, (int, np.integer)) or isinstance(max_steps, bool) or max_steps < 1:
            raise ParameterError(f"max_steps = {max_steps!r} must be a whole number of at least 1")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            modes = ", ".join(self.metadata["render_modes"])
            raise ParameterError(f"render_mode = {render_mode!r} is not supported (the modes are {modes}, or None)")
        if not isinstance(cell_pixels, (int, np.integer)) or isinstance(cell_pixels, bool) or cell_pixels < 1:
            raise ParameterError(f"cell_pixels = {cell_pixels!r} must be a whole number of at least 1")
        if not isinstance(map, (str, os.PathLike)):
            raise ParameterError(f"map = {map!r} must be a shipped map name or a map file path")
        if not isinstance(goal, str):
            raise ParameterError(f"goal = {goal!r} must be a goal name such as 'T1'")
        self.navmap = load_map(map)
        self.goal = self.navmap.goal(goal)
        self.task: CompiledTask = compile_model(ground_model(self.navmap, self.goal), existential=existential)
        self.max_steps = int(max_steps)
        self.render_mode = render_mode
        self.cell_pixels = cell_pixels
        self.observation_space = spaces.Discrete(self.task.n_states)
        self.action_space = spaces.Discrete(self.task.n_moves)
        self.P: dict[int, dict[int, list[Transition]]] = _transition_lists(self.task)
        self._cumulative = {s: {a: np.cumsum([t[0] for t in row]) for a, row in rows.items()}
                            for s, rows in self.P.items()}
        self._atoms = [sorted(str(a) for a in self.task.atoms(s)) for s in range(self.task.n_states)]
        self._abstract = [str(self.task.abstract_state(s)) for s in range(self.task.n_states)]
        self._mask = self.task.avail.astype(np.int8)
        self.s = int(np.flatnonzero(self.task.b0)[0])
        self.steps = 0
        self.last_action: int | None = None

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self.s = self._start(options or {})
        self.steps = 0
        self.last_action = None
        return self.s, self._info()

    def step(self, action):
        if not self.action_space.contains(action):
            raise ParameterError(f"action = {action!r} is not a move 0-3 ({', '.join(MOVES)})")
        a = int(action)
        row = self.P[self.s][a]
        pick = int(np.searchsorted(self._cumulative[self.s][a], self.np_random.random(), side="right"))
        _, self.s, reward, terminated = row[min(pick, len(row) - 1)]
        self.steps += 1
        self.last_action = a
        truncated = self.steps >= self.max_steps and not terminated
        return self.s, reward, terminated, truncated, self._info()

    def render(self):
        if self.render_mode is None:
            gym.logger.warn('calling render without a render mode; make the env with render_mode="ansi" '
                            'or "rgb_array"')
            return None
        agent, goal = self.task.labels[self.s], self.goal.cell
        if self.render_mode == "ansi":
            grid = drawing.map_text(self.navmap, {goal: "G", agent: "A"})
            moved = "" if self.last_action is None else f", last move {MOVES[self.last_action]}"
            return f"{grid}\nagent A at {agent}, goal G ({self.goal.name}) at {goal}{moved}\n"
        markers = {goal: (drawing.GOAL_COLOURS[self.goal.role], "square"), agent: drawing.AGENT_COLOUR}
        return drawing.map_rgb(self.navmap, markers=markers, cell_pixels=self.cell_pixels)

    def _start(self, options: dict[str, Any]) -> int:
        unknown = set(options) - {"cell", "state"}
        if unknown or len(options) > 1:
            raise ParameterError(f"reset options {sorted(options)} are not understood: give at most one of "
                                 "'cell' (row, col) or 'state' (index)")
        if "cell" in options:
            try:
                cell = tuple(int(x) for x in options["cell"])
            except (TypeError, ValueError):
                cell = None
            if cell not in self.task.labels:
                raise ParameterError(f"reset option cell = {options['cell']!r} is not a room or corridor cell "
                                     f"of map {self.navmap.name}")
            s = self.task.labels.index(cell)
        elif "state" in options:
            s = options["state"]
            if not isinstance(s, (int, np.integer)) or isinstance(s, bool) or not 0 <= s < self.task.n_states:
                raise ParameterError(f"reset option state = {s!r} must be an index 0-{self.task.n_states - 1}")
            s = int(s)
        else:
            return int(self.np_random.choice(self.task.n_states, p=self.task.b0))
        if self.task.terminal[s]:
            raise ParameterError(f"cannot start on the goal {self.goal.name} at {self.goal.cell}: it is absorbing")
        return s

    def _info(self) -> dict[str, Any]:
        s = self.s
        return {
            "atoms": list(self._atoms[s]),
            "abstract_state": self._abstract[s],
            "cell": tuple(int(x) for x in self.task.labels[s]),
            "action_mask": self._mask[s].copy(),
        }


def _transition_lists(task: CompiledTask) -> dict[int, dict[int, list[Transition]]]:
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
