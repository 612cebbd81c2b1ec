"""A MiniGrid environment driven by the navigation task's compass moves (docs/minigrid.md).

Each compass move is carried out with MiniGrid's own actions (turn left or right until the
agent faces the move's direction, toggle a closed door ahead, forward; across a door a second
forward lands on the far approach cell, as a door is a passage in the map). By default it is
MiniGrid's task: the layout MiniGrid draws at every reset, MiniGrid's start, step limit, reward
and termination; the compiled navigation task of each layout (``env.task``, deterministic
moves, as MiniGrid's are) is rebuilt at the reset, and the agent sees the abstract atoms of its
state, a vector of one size on every layout. ``layout_seed=N`` fixes the layout,
``start="uniform"`` draws the start cell from the task's b0, and with a fixed layout
``observation="state"`` shows the ground state, so ``PolicyGuidedQAgent(env.task, ...)`` learns here.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Any, cast

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..domains.base import DELTAS, MOVES
from ..domains.navigation import NAVIGATION, NavMap, ground_model, parse_map
from ..domains.navigation.minigrid import Layout, make_minigrid, map_file, map_name, read_layout, require_minigrid
from ..errors import AbsprobError, ParameterError
from ..relational.vocabulary import abstract_atoms
from ..tasks.compiled import CompiledTask, compile_model
from .tabular import ResetNeeded, cell_option, check_bool, check_reset_options, check_whole
from .wrappers import atom_table

# MiniGrid's agent_dir: 0 east, 1 south, 2 west, 3 north; the compass moves: 0 N, 1 E, 2 S, 3 W
FACING = (3, 0, 1, 2)
LEFT, RIGHT, FORWARD, TOGGLE = 0, 1, 2, 5  # minigrid.core.actions.Actions
Cell = tuple[int, int]
CARRIED = ("key", "ball", "box")  # objects removed at reset: the navigation task carries nothing
STARTS = ("minigrid", "uniform")
OBSERVATIONS = ("atoms", "state", "dict")
CACHED_LAYOUTS = 128  # compiled layouts kept, the most recently used (a layout compiles in 2-20 ms)
SEED_BOUND = 2**31  # a reset without a seed draws the layout's seed below this from np_random


def _no_observation() -> None:
    return None


@dataclass(frozen=True)
class _Compiled:
    """One layout and its navigation task (deterministic moves, target G)."""

    layout: Layout
    navmap: NavMap
    task: CompiledTask
    cells: list[Cell]
    index: dict[Cell, int]
    atoms: np.ndarray | None  # int8 [n_states, n_atoms]: each state's abstract atoms (None: observed as states)


class MiniGridNavigationEnv(gym.Env):
    """
    ## Description
    A MiniGrid environment (an id such as `MiniGrid-FourRooms-v0`, or a MiniGrid env) seen as
    the navigation task of its imported map (docs/minigrid.md): the agent makes compass moves,
    each executed by MiniGrid's own turn, toggle and forward actions. By default it is
    MiniGrid's task: a new layout at every reset, MiniGrid's start, reward and episode end.

    ## Action Space
    `Discrete(4)`: 0 = N, 1 = E, 2 = S, 3 = W. `action_masks()` (and `info["action_mask"]`)
    says which moves the map allows. A move into a wall costs its turns and one refused
    forward and leaves the agent in place; a move into lava (masked as a wall) enters it and
    ends the episode, as in MiniGrid.

    ## Observation Space
    - `observation="atoms"` (the default when the layout varies): `MultiBinary(11)`, the
      abstract atoms of the agent's state (`env.atom_names`), the same on every layout.
    - `observation="state"` (the default with a fixed `layout_seed`, and only there):
      `Discrete(n_states)`, the agent's room or corridor cell in `env.task`
      (`env.task.labels[s]` is its (row, col); MiniGrid's (x, y) is (col, row)).
    - `observation="dict"`: `{"atoms": MultiBinary(11), "image": MiniGrid's image}`.

    ## Rewards
    MiniGrid's: summed over the primitive steps of the move (1 − 0.9 · step_count / max_steps
    on reaching the goal, 0 otherwise, 0 in lava).

    ## Starting State
    Every reset resets MiniGrid with the layout's seed (the reset's `seed`, one drawn from the
    env's generator when it is None, or `layout_seed` when fixed), unlocks locked doors and
    removes keys, balls and boxes. `start="minigrid"`: MiniGrid's own start cell and direction
    (on a gap, which the map makes a door, the approach cell it faces, or the door's first).
    `start="uniform"`: a cell drawn from the task's b0 (uniform over the free cells except the
    goal) and a uniform direction. `reset(options={"cell": (row, col)})` starts on a given cell.

    ## Episode End
    MiniGrid's: termination on the goal tile or in lava (`info["lava"]`); truncation after its
    `max_steps` primitive steps (possibly within a move).

    ## Information
    `cell`, `abstract_state` (canonical string), `abstract_state_id`, `action_mask`,
    `minigrid_steps` (MiniGrid steps of this move), `step_count` (of the episode),
    `layout_seed` and `lava`; with `minigrid_obs`, `minigrid_obs` (MiniGrid's own observation
    after the move's last step).

    ## Arguments
    - `env`: a MiniGrid environment id or a MiniGrid env (MiniGridEnv). Default "MiniGrid-FourRooms-v0".
    - `layout_seed`: None: the layout of each reset's seed; a number: that one layout always. Default None.
    - `start`: "minigrid" or "uniform" (above). Default "minigrid".
    - `observation`: "atoms", "state" or "dict" (above). Default None: "atoms", or "state" with a `layout_seed`.
    - `corridors`: import with the hallway rule. Default False.
    - `existential`: read abstract states existentially. Default False.
    - `max_steps`: MiniGrid's episode length in primitive steps (None: the env's own). Default None.
    - `minigrid_obs`: compute MiniGrid's own observation at every primitive step (nearly all
      of a step's time, and unused by the agent, so off by default). Default False.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, env: Any = "MiniGrid-FourRooms-v0", layout_seed: int | None = None, start: str = "minigrid",
                 observation: str | None = None, corridors: bool = False, existential: bool = False,
                 max_steps: int | None = None, render_mode: str | None = None, minigrid_obs: bool = False):
        check_bool("minigrid_obs", minigrid_obs)
        if layout_seed is not None:
            check_whole("layout_seed", layout_seed, 0, 2**32 - 1)
        if not isinstance(start, str) or start not in STARTS:
            raise ParameterError(f"start = {start!r} must be 'minigrid' (MiniGrid's start cell and direction) or "
                                 "'uniform' (a cell drawn from the task's b0)")
        if observation is None:
            observation = "atoms" if layout_seed is None else "state"
        if not isinstance(observation, str) or observation not in OBSERVATIONS:
            raise ParameterError(f"observation = {observation!r} must be 'atoms', 'state' or 'dict'")
        if observation == "state" and layout_seed is None:
            raise ParameterError("observation = 'state' needs a fixed layout_seed: the ground states of one layout "
                                 "are not those of another (use 'atoms')")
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
        self.layout_seed = None if layout_seed is None else int(layout_seed)
        self.start = start
        self.observation = observation
        self.corridors = bool(corridors)
        self.existential = bool(existential)
        self.minigrid_obs = bool(minigrid_obs)
        self.render_mode = render_mode
        self._cache: OrderedDict[int, _Compiled] = OrderedDict()
        self.vocabulary = abstract_atoms(NAVIGATION)
        self.atom_names = self.vocabulary.names
        self._use(self._compiled(0 if self.layout_seed is None else self.layout_seed))  # refuses a goal-less generator
        atoms = spaces.MultiBinary(len(self.vocabulary))
        if observation == "state":
            self.observation_space: spaces.Space = spaces.Discrete(self.task.n_states)
        elif observation == "atoms":
            self.observation_space = atoms
        else:
            image = cast(spaces.Dict, env.observation_space)["image"]
            self.observation_space = spaces.Dict({"atoms": atoms, "image": image})
        self.action_space = spaces.Discrete(len(MOVES))
        self.s = int(np.flatnonzero(self.task.b0)[0])
        self._has_reset = False
        self._in_lava = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        check_reset_options(options)
        super().reset(seed=seed)
        unknown = set(options or {}) - {"cell"}
        if unknown:
            raise ParameterError(f"reset options {sorted(unknown)} are not understood: give 'cell' (row, col) or none")
        if self.layout_seed is not None:
            layout_seed = self.layout_seed
        elif seed is not None:
            layout_seed = int(seed)
        else:
            layout_seed = int(self.np_random.integers(SEED_BOUND))
        self._use(self._compiled(layout_seed))
        env = self.minigrid
        self._clear()
        if options and "cell" in options:
            given = options["cell"]
            s = self._index.get(cell_option(given))
            if s is None or self.task.terminal[s]:
                raise ParameterError(f"reset option cell = {given!r} is not a free cell (row, col) of map "
                                     f"{self.navmap.name} other than the goal")
            self.s = s
            if self.start == "uniform":
                env.agent_dir = int(self.np_random.integers(4))
        elif self.start == "minigrid":
            self.s = self._minigrid_start()
        else:
            self.s = int(self.np_random.choice(self.task.n_states, p=self.task.b0))
            env.agent_dir = int(self.np_random.integers(4))
        row, col = self._cells[self.s]
        env.agent_pos = (col, row)
        env.step_count = 0
        self._has_reset = True
        self._in_lava = False
        return self._observe(), self._info(0)

    def step(self, action):
        if not self._has_reset:
            raise ResetNeeded("cannot call step() before reset(): the episode has no start state yet")
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ParameterError(f"action = {action!r} is not a move 0-3 (N, E, S, W)")
        move = int(action)
        if self.task.terminal[self.s] or self._in_lava:  # after the end nothing moves and nothing is paid
            return self._observe(), 0.0, True, False, self._info(0)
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
        under = env.grid.get(x, y)
        self._in_lava = under is not None and under.type == "lava"
        if (y, x) not in self._index:  # in lava, or truncated on a door cell between its two approach cells
            y, x = row, col
        self.s = self._index[(y, x)]
        info = self._info(steps)
        if self.minigrid_obs:
            info["minigrid_obs"] = seen
        return self._observe(), reward, bool(terminated), bool(truncated), info

    def action_masks(self) -> np.ndarray:
        """bool [4]: the compass moves the map allows in the current state (walls and lava
        excluded), ``info["action_mask"]`` as booleans; the method sb3-contrib's MaskablePPO calls."""
        return self.task.avail[self.s].copy()

    def render(self):
        return self.minigrid.render() if self.render_mode == "rgb_array" else None

    def close(self):
        self.minigrid.close()

    def _compiled(self, seed: int) -> _Compiled:
        """The layout of ``seed`` and its task, MiniGrid reset with ``seed`` (cached by seed)."""
        hit = self._cache.pop(seed, None)
        if hit is None:
            layout = read_layout(self.minigrid, seed)  # resets MiniGrid with the seed
            # refused without a goal tile the start reaches
            text, _ = map_file(layout, 0, self.corridors,
                               needs="MiniGridNavigationEnv needs one to reach, as its episodes end where MiniGrid's do")
            navmap = parse_map(text, f"<{map_name(layout, self.corridors)}>")
            task = compile_model(ground_model(navmap, "G", success=1.0), existential=self.existential)
            cells = [cast(Cell, cell) for cell in task.labels]
            atoms = atom_table(self.vocabulary, task) if self.observation != "state" else None
            hit = _Compiled(layout, navmap, task, cells, {cell: s for s, cell in enumerate(cells)}, atoms)
        else:
            self.minigrid.reset(seed=seed)
        self._cache[seed] = hit
        while len(self._cache) > CACHED_LAYOUTS:
            self._cache.popitem(last=False)
        return hit

    def _use(self, compiled: _Compiled) -> None:
        self.layout = compiled.layout
        self.navmap = compiled.navmap
        self.task = compiled.task
        self._cells = compiled.cells
        self._index = compiled.index
        self._atoms = compiled.atoms
        self._mask = self.task.avail.astype(np.int8)

    def _clear(self) -> None:
        """Unlock the doors and remove what the navigation task does not carry."""
        from minigrid.core.world_object import Door  # optional: absprob[minigrid]

        grid = self.minigrid.grid
        for x in range(grid.width):
            for y in range(grid.height):
                obj = grid.get(x, y)
                if obj is not None and obj.type in CARRIED:
                    grid.set(x, y, None)
                elif isinstance(obj, Door):
                    obj.is_locked = False
        self.minigrid.carrying = None

    def _minigrid_start(self) -> int:
        """MiniGrid's start cell; on a gap (a door of the map, no state) the approach cell the
        agent faces, else the door's first approach cell."""
        x, y = (int(v) for v in self.minigrid.agent_pos)
        s = self._index.get((y, x))
        if s is not None:
            return s
        door = self.navmap.door_at((y, x))
        if door is None:
            raise AbsprobError(f"MiniGrid's start {(y, x)} is neither a cell nor a door of map {self.navmap.name}")
        dr, dc = DELTAS[FACING.index(int(self.minigrid.agent_dir))]
        ahead = (y + dr, x + dc)
        return self._index[ahead if ahead in door.approach else door.approach[0]]

    def _observe(self) -> Any:
        if self.observation == "state":
            return self.s
        assert self._atoms is not None  # computed with each layout unless observed as states
        atoms = self._atoms[self.s].copy()
        if self.observation == "atoms":
            return atoms
        return {"atoms": atoms, "image": self.minigrid.gen_obs()["image"]}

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
                "abstract_state": str(self.task.abstract_state(s)), "abstract_state_id": int(self.task.sigma[s]),
                "action_mask": self._mask[s].copy(), "minigrid_steps": steps,
                "step_count": int(self.minigrid.step_count), "layout_seed": self.layout.seed,
                "lava": self._in_lava}
