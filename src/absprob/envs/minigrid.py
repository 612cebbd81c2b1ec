"""A MiniGrid environment driven by the navigation task's compass moves (docs/minigrid.md).

Each compass move is carried out with MiniGrid's own actions (turn left or right until the
agent faces the move's direction, toggle a closed door ahead, forward; across a door a second
forward lands on the far approach cell, as a door is a passage in the map). MiniGrid counts
its steps and pays its reward; the observation is the agent's ground state in the compiled
navigation task of the imported map, so ``PolicyGuidedQAgent(env.task, ...)`` learns here.
"""

from __future__ import annotations

from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..domains.base import DELTAS, MOVES
from ..domains.navigation import ground_model, parse_map
from ..domains.navigation.minigrid import (convert, make_minigrid, map_name, map_text, no_goal, read_layout,
                                          require_minigrid)
from ..errors import ParameterError
from ..tasks.compiled import compile_model
from .tabular import ResetNeeded, cell_option, check_bool, check_reset_options, check_whole

# MiniGrid's agent_dir: 0 east, 1 south, 2 west, 3 north; the compass moves: 0 N, 1 E, 2 S, 3 W
FACING = (3, 0, 1, 2)
LEFT, RIGHT, FORWARD, TOGGLE = 0, 1, 2, 5  # minigrid.core.actions.Actions
Cell = tuple[int, int]
CARRIED = ("key", "ball", "box")  # objects removed at reset: the navigation task carries nothing


def _no_observation() -> None:
    return None


class MiniGridNavigationEnv(gym.Env):
    """
    ## Description
    A MiniGrid layout (an environment id such as `MiniGrid-FourRooms-v0`, or a MiniGrid env)
    seen as the navigation task of its imported map (docs/minigrid.md): the agent makes
    compass moves, each executed by MiniGrid's own turn, toggle and forward actions.

    ## Action Space
    `Discrete(4)`: 0 = N, 1 = E, 2 = S, 3 = W. A move into a wall costs its turns and one
    refused forward, and leaves the agent in place; `info["action_mask"]` says which moves
    the map allows.

    ## Observation Space
    `Discrete(n_states)`: the agent's room or corridor cell in the compiled task `env.task`
    (`env.task.labels[s]` is its (row, col); MiniGrid's (x, y) is (col, row)).
    `AbstractStateObservation(env)` shows the abstract state's id instead.

    ## Rewards
    MiniGrid's: summed over the primitive steps of the move (1 − 0.9 · step_count / max_steps
    on reaching the goal, 0 otherwise).

    ## Starting State
    Every reset regenerates the layout with `layout_seed` (so doors are closed again), unlocks
    locked doors and removes keys, balls and boxes; then the agent is put on a cell drawn from
    the task's b0 (uniform over the free cells except the goal), facing a uniform direction.
    `reset(options={"cell": (row, col)})` starts on a given cell.

    ## Episode End
    MiniGrid's: termination on reaching the goal tile; truncation after its `max_steps`
    primitive steps (possibly within a move).

    ## Information
    `cell`, `abstract_state` (canonical string), `abstract_state_id`, `action_mask`,
    `minigrid_steps` (MiniGrid steps of this move) and `step_count` (of the episode); with
    `minigrid_obs`, `minigrid_obs` (MiniGrid's own observation after the move's last step).

    ## Arguments
    - `env`: a MiniGrid environment id or a MiniGrid env (MiniGridEnv). Default "MiniGrid-FourRooms-v0".
    - `layout_seed`: the seed MiniGrid's reset draws the layout with. Default 0.
    - `corridors`: import with the hallway rule. Default False.
    - `existential`: read abstract states existentially. Default False.
    - `max_steps`: MiniGrid's episode length in primitive steps (None: the env's own). Default None.
    - `minigrid_obs`: compute MiniGrid's own observation at every primitive step (nearly all
      of a step's time, and unused by the agent, so off by default). Default False.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, env: Any = "MiniGrid-FourRooms-v0", layout_seed: int = 0, corridors: bool = False,
                 existential: bool = False, max_steps: int | None = None, render_mode: str | None = None,
                 minigrid_obs: bool = False):
        check_bool("minigrid_obs", minigrid_obs)
        check_whole("layout_seed", layout_seed, 0, 2**32 - 1)
        check_bool("corridors", corridors)
        check_bool("existential", existential)
        if max_steps is not None:
            check_whole("max_steps", max_steps, 1)
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode = {render_mode!r} is not supported (the modes are rgb_array, or None)")
        require_minigrid()
        from minigrid.minigrid_env import MiniGridEnv  # optional: absprob[minigrid], after require_minigrid's hint

        if isinstance(env, str):
            env = make_minigrid(env, render_mode=render_mode)
        if not isinstance(env, MiniGridEnv):
            raise ParameterError(f"env = {env!r} must be a MiniGrid environment id or a MiniGridEnv")
        if max_steps is not None:
            env.max_steps = int(max_steps)
        self.minigrid = env
        self.layout_seed = int(layout_seed)
        self.minigrid_obs = bool(minigrid_obs)
        self.render_mode = render_mode
        layout = read_layout(env, self.layout_seed)
        if not convert(layout, 0, bool(corridors))[1]:  # no goal tile, or none the start reaches
            raise ParameterError(no_goal(layout, "MiniGridNavigationEnv needs one to reach, as its episodes end "
                                                 "where MiniGrid's do"))
        self.navmap = parse_map(map_text(layout, 0, bool(corridors)), f"<{map_name(layout, bool(corridors))}>")
        self.task = compile_model(ground_model(self.navmap, "G"), existential=bool(existential))
        self.observation_space = spaces.Discrete(self.task.n_states)
        self.action_space = spaces.Discrete(len(MOVES))
        self._cells = [cast(Cell, cell) for cell in self.task.labels]
        self._index = {cell: s for s, cell in enumerate(self._cells)}
        self._abstract = [str(self.task.abstract_state(s)) for s in range(self.task.n_states)]
        self._mask = self.task.avail.astype(np.int8)
        self.s = int(np.flatnonzero(self.task.b0)[0])
        self._has_reset = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        check_reset_options(options)
        super().reset(seed=seed)
        unknown = set(options or {}) - {"cell"}
        if unknown:
            raise ParameterError(f"reset options {sorted(unknown)} are not understood: give 'cell' (row, col) or none")
        from minigrid.core.world_object import Door  # optional: absprob[minigrid]

        env = self.minigrid
        env.reset(seed=self.layout_seed)
        grid = env.grid
        for x in range(grid.width):
            for y in range(grid.height):
                obj = grid.get(x, y)
                if obj is not None and obj.type in CARRIED:
                    grid.set(x, y, None)
                elif isinstance(obj, Door):
                    obj.is_locked = False
        env.carrying = None
        if options and "cell" in options:
            given = options["cell"]
            s = self._index.get(cell_option(given))
            if s is None or self.task.terminal[s]:
                raise ParameterError(f"reset option cell = {given!r} is not a free cell (row, col) of map "
                                     f"{self.navmap.name} other than the goal")
            self.s = s
        else:
            self.s = int(self.np_random.choice(self.task.n_states, p=self.task.b0))
        row, col = self._cells[self.s]
        env.agent_pos = (col, row)
        env.agent_dir = int(self.np_random.integers(4))
        env.step_count = 0
        self._has_reset = True
        return self.s, self._info(0)

    def step(self, action):
        if not self._has_reset:
            raise ResetNeeded("cannot call step() before reset(): the episode has no start state yet")
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ParameterError(f"action = {action!r} is not a move 0-3 (N, E, S, W)")
        move = int(action)
        if self.task.terminal[self.s]:  # after the goal: nothing moves and nothing is paid, as on the navigation env
            return self.s, 0.0, True, False, self._info(0)
        env = self.minigrid
        reward, terminated, truncated, steps, seen = 0.0, False, False, 0, None
        row, col = self._cells[self.s]
        dr, dc = DELTAS[move]
        across = self.navmap.door_at((row + dr, col + dc)) is not None
        if not self.minigrid_obs:
            env.gen_obs = _no_observation  # shadows the method on this instance for the move
        try:
            for primitive in self._primitives(move, across):
                if primitive == TOGGLE and not self._closed_door_ahead():
                    continue
                seen, r, terminated, truncated, _ = env.step(primitive)
                reward += float(r)
                steps += 1
                if terminated or truncated:
                    break
        finally:
            env.__dict__.pop("gen_obs", None)
        x, y = (int(v) for v in env.agent_pos)
        if (y, x) not in self._index:  # truncated on a door cell, between its two approach cells
            y, x = row, col
        self.s = self._index[(y, x)]
        info = self._info(steps)
        if self.minigrid_obs:
            info["minigrid_obs"] = seen
        return self.s, reward, bool(terminated), bool(truncated), info

    def render(self):
        return self.minigrid.render() if self.render_mode == "rgb_array" else None

    def close(self):
        self.minigrid.close()

    def _primitives(self, move: int, across: bool) -> list[int]:
        """Turns to face the move (the shorter way; two rights for a half turn), then a toggle
        (skipped unless a closed door is ahead) and one forward, or two across a door."""
        turn = (FACING[move] - int(self.minigrid.agent_dir)) % 4
        turns = {0: [], 1: [RIGHT], 2: [RIGHT, RIGHT], 3: [LEFT]}[turn]
        return turns + [TOGGLE, FORWARD] + ([TOGGLE, FORWARD] if across else [])

    def _closed_door_ahead(self) -> bool:
        from minigrid.core.world_object import Door  # optional: absprob[minigrid]

        obj = self.minigrid.grid.get(*self.minigrid.front_pos)
        return isinstance(obj, Door) and not obj.is_open

    def _info(self, steps: int) -> dict[str, Any]:
        s = self.s
        return {"cell": self._cells[s],
                "abstract_state": self._abstract[s], "abstract_state_id": int(self.task.sigma[s]),
                "action_mask": self._mask[s].copy(), "minigrid_steps": steps,
                "step_count": int(self.minigrid.step_count)}
