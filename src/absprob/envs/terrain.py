"""The illustrative example's terrain task (paper §IV-C) as a Gymnasium environment."""

from __future__ import annotations

import os
from typing import cast

import numpy as np

from ..support.checks import CELL_PIXELS
from ..domains.terrain import TERRAINS, ground_model, load_terrain
from ..domains.base import MOVES
from ..errors import ParameterError
from ..tasks.compiled import compile_model
from .tabular import RENDER_MODES, TabularTaskEnv, check_cell_pixels, check_whole

# fill colours of the terrains (the tutorial's pictures use the same ones), walls, agent, goal
TERRAIN_COLOURS: dict[str, tuple[int, int, int]] = {
    "dirt": (255, 255, 255), "sand": (242, 220, 155), "grass": (181, 217, 156), "rocks": (140, 140, 140),
}
WALL_COLOUR = (0, 0, 0)
AGENT_COLOUR = (200, 30, 30)
GOAL_COLOUR = (20, 150, 60)


class TerrainEnv(TabularTaskEnv):
    """
    ## Description
    The grid world of the paper's illustrative example (Koga, Freire & Costa 2014, §IV-C,
    Figs. 3-5; docs/tutorial.md): every cell is dirt, sand, grass or rocks, thin walls stand
    between some cells, and the agent must reach the goal, a rocks cell. The agent perceives
    only the terrain under it, so there are four abstract states (`dirt(X0)`, ...).

    ## Action Space
    `Discrete(4)`: 0 = N, 1 = E, 2 = S, 3 = W, always available (`action_masks()` is all
    True); a move into a thin wall or off the grid leaves the agent where it is.

    ## Observation Space
    `Discrete(height * width)`: the cell index, row-major (`env.unwrapped.task.labels[s]` is
    its (row, col)).

    ## Rewards
    1 on the step that reaches the goal, 0 otherwise.

    ## Starting State
    Always the top-left cell (the paper's b0). `reset(options={"cell": (row, col)})` or
    `{"state": s}` starts elsewhere.

    ## Episode End
    Termination: the agent reaches the goal. Truncation: `max_steps` steps have been taken.

    ## Transition Probabilities
    Moves are deterministic unless `success` < 1: then a move succeeds with that probability
    and otherwise stays. `env.unwrapped.P` is the FrozenLake-style tabular model.

    ## Information
    `atoms` (e.g. `['sand(c_0_1)']`), `abstract_state` (e.g. `sand(X0)`), `cell`, `action_mask`.

    ## Arguments
    - `map`: a shipped terrain map ("task1" .. "task4") or a terrain map file. Default "task1".
    - `goal`: "goal" (a terrain map has one goal, the cell marked R). Default "goal".
    - `max_steps`: episode length before truncation. Default 100.
    - `success`: probability that a move succeeds, in (0, 1]. Default 1.
    - `render_mode`: None, "human" (text printed at every reset and step), "ansi" or "rgb_array".
    - `cell_pixels`: pixels per cell side in "rgb_array" pictures, 4-1000 (at most what
      `absprob map show --cell-pixels` allows; the picture must also fit the machine's memory).
      Default 32.

    Bad arguments, reset options and actions raise `absprob.errors.ParameterError`; `step`
    before the first `reset` raises `ResetNeeded` (a `gymnasium.error.ResetNeeded`).
    """

    metadata = {"render_modes": RENDER_MODES, "render_fps": 4}

    def __init__(
        self,
        map: str | os.PathLike = "task1",
        goal: str = "goal",
        max_steps: int = 100,
        success: float = 1.0,
        render_mode: str | None = None,
        cell_pixels: int = 32,
    ):
        check_whole("max_steps", max_steps, 1)
        check_whole("cell_pixels", cell_pixels, 4, CELL_PIXELS[1])  # 4: a wall line, the agent's disc
        if not isinstance(map, (str, os.PathLike)):
            raise ParameterError(f"map = {map!r} must be a shipped terrain map name (task1..task4) or a file path")
        self.terrain_map = load_terrain(map)
        self.cell_pixels = check_cell_pixels(cell_pixels, 4, self.terrain_map.height, self.terrain_map.width)
        task = compile_model(ground_model(self.terrain_map, goal, success=success))
        self._setup(task, max_steps, render_mode)

    def _cells_are(self) -> str:
        m = self.terrain_map
        return f"a cell of terrain map {m.name} ({m.height} rows x {m.width} columns)"

    def _goal_text(self) -> str:
        return f"at {self.terrain_map.goal}"

    def _text(self) -> str:
        r, c = cast(tuple[int, int], self.task.labels[self.s])
        lines = [list(line) for line in self.terrain_map.grid]
        lines[2 * r + 1][2 * c + 1] = "A"
        moved = "" if self.last_action is None else f", last move {MOVES[self.last_action]}"
        legend = ", ".join(f"{k} {v}" for k, v in TERRAINS.items())
        return ("\n".join("".join(line) for line in lines) +
                f"\nagent A at {(r, c)}, goal R at {self.terrain_map.goal}{moved} ({legend}, R the goal)\n")

    def _rgb(self) -> np.ndarray:
        m, p = self.terrain_map, self.cell_pixels
        image = np.empty((m.height * p, m.width * p, 3), dtype=np.uint8)
        y, x = np.mgrid[0:p, 0:p] + 0.5
        disc = (y - p / 2) ** 2 + (x - p / 2) ** 2 <= (0.3 * p) ** 2
        line = max(1, p // 12)
        for r, c in m.cells:
            block = image[r * p:(r + 1) * p, c * p:(c + 1) * p]
            block[:] = TERRAIN_COLOURS[m.terrain((r, c))]
            if (r, c) == m.goal:
                block[line:p - line, line:line * 3] = GOAL_COLOUR
                block[line:p - line, p - line * 3:p - line] = GOAL_COLOUR
                block[line:line * 3, line:p - line] = GOAL_COLOUR
                block[p - line * 3:p - line, line:p - line] = GOAL_COLOUR
            if (r, c) == self.task.labels[self.s]:
                block[disc] = AGENT_COLOUR
            for move, side in enumerate((np.s_[:line, :], np.s_[:, p - line:], np.s_[p - line:, :], np.s_[:, :line])):
                if m.wall((r, c), move):
                    block[side] = WALL_COLOUR
        return image
