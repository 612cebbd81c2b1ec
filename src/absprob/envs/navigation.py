"""The navigation task (map, goal) as a Gymnasium environment (paper §VI-A)."""

from __future__ import annotations

import os
from typing import cast

import numpy as np

from ..domains.navigation import render as drawing
from ..support.checks import CELL_PIXELS
from ..domains.navigation import ground_model, load_map
from ..domains.navigation.budget import check_cost, compile_cost
from ..domains.base import MOVES
from ..errors import ParameterError
from ..tasks.compiled import compile_model
from .tabular import RENDER_MODES, TabularTaskEnv, check_bool, check_cell_pixels, check_whole, transition_lists

__all__ = ["NavigationEnv", "transition_lists"]


class NavigationEnv(TabularTaskEnv):
    """
    ## Description
    An agent moves between the rooms and corridors of a building drawn as a text map
    (docs/map-format.md) and must reach a goal cell: the navigation domain class of Koga,
    Freire & Costa (2014, §VI-A). Doors are passages, not states: one move from a door's
    approach cell lands on the cell on its other side.

    ## Action Space
    `Discrete(4)`: 0 = N (up), 1 = E (right), 2 = S (down), 3 = W (left). A move into a wall
    (not available in the state) leaves the agent in place; `info["action_mask"]` (np.int8)
    and `env.unwrapped.action_masks()` (bool, for sb3-contrib's MaskablePPO) say which moves
    are available.

    ## Observation Space
    `Discrete(n_states)`: the index of the agent's room or corridor cell in the compiled task,
    row-major over the free cells (`env.unwrapped.task.labels[s]` is its (row, col)).
    `AbstractStateObservation` turns it into the abstract state's id.

    ## Rewards
    1 on the step that reaches the goal, 0 otherwise (R(s') = 1 at the goal). The discounted
    gain of an episode is W / γ on the scale of the paper's W (eq. 3): docs/environments.md.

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
    - `render_mode`: None, "human" (the text picture printed at every reset and step),
      "ansi" or "rgb_array".
    - `existential`: read abstract states existentially (True or False; docs/decisions.md). Default False.
    - `cell_pixels`: pixels per cell side in "rgb_array" pictures, 3-1000 (the bounds of
      `absprob map show --cell-pixels`; the picture must also fit the machine's memory). Default 8.
    - `max_memory`: the memory bound of compiling the task, as `--max-memory` ("800M", "16G");
      a map whose estimate passes it is refused before it is parsed. Default: half of this
      machine's memory, the command line's.

    Bad arguments, reset options and actions raise `absprob.errors.ParameterError`; `step`
    before the first `reset` raises `ResetNeeded` (a `gymnasium.error.ResetNeeded`).
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(
        self,
        map: str | os.PathLike = "fv2006",
        goal: str = "T1",
        max_steps: int = 100,
        render_mode: str | None = None,
        existential: bool = False,
        cell_pixels: int = 8,
        max_memory: str | None = None,
    ):
        check_whole("max_steps", max_steps, 1)
        check_whole("cell_pixels", cell_pixels, CELL_PIXELS[0], CELL_PIXELS[1])
        check_bool("existential", existential)
        if not isinstance(map, (str, os.PathLike)):
            raise ParameterError(f"map = {map!r} must be a shipped map name or a map file path")
        if not isinstance(goal, str):
            raise ParameterError(f"goal = {goal!r} must be a goal name such as 'T1'")
        # the command line's memory bound, before the map is parsed (a parse alone can pass it)
        check_cost(compile_cost(map, 1), max_memory, "max_memory")
        self.navmap = load_map(map)
        self.goal = self.navmap.goal(goal)
        self.cell_pixels = check_cell_pixels(cell_pixels, CELL_PIXELS[0], self.navmap.height, self.navmap.width)
        task = compile_model(ground_model(self.navmap, self.goal), existential=bool(existential))
        self._setup(task, max_steps, render_mode)

    def _cells_are(self) -> str:
        return f"a room or corridor cell of map {self.navmap.name}"

    def _goal_text(self) -> str:
        return f"{self.goal.name} at {self.goal.cell}"

    def _text(self) -> str:
        agent, goal = cast(drawing.Cell, self.task.labels[self.s]), self.goal.cell
        grid = drawing.map_text(self.navmap, {goal: "G", agent: "A"})
        moved = "" if self.last_action is None else f", last move {MOVES[self.last_action]}"
        return f"{grid}\nagent A at {agent}, goal G ({self.goal.name}) at {goal}{moved}\n"

    def _rgb(self) -> np.ndarray:
        agent, goal = cast(drawing.Cell, self.task.labels[self.s]), self.goal.cell
        markers: dict[drawing.Cell, drawing.Marker] = {goal: (drawing.GOAL_COLOURS[self.goal.role], "square"),
                                                       agent: drawing.AGENT_COLOUR}
        return drawing.map_rgb(self.navmap, markers=markers, cell_pixels=self.cell_pixels)
