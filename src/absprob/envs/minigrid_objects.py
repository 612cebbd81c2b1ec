"""MiniGrid itself, seen as the objects class's task of its layout (docs/domains.md, "The objects
class in MiniGrid").

The agent acts with MiniGrid's actions 0-5 (the class's ground actions); each step is MiniGrid's
own step, and the compiled objects task of the layout (``env.task``: MiniGrid's dynamics as a
deterministic model, built by breadth-first search from MiniGrid's start) is stepped beside it;
after every step the two are compared (the agent's cell and direction, what it carries, every
door and every object) and any difference is an error, not a silent resync. By default it is
MiniGrid's task: the layout of each reset's seed, MiniGrid's start, step limit, reward and
termination.
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from ..domains.objects import OBJECTS, ground_model
from ..domains.objects.dynamics import ACTIONS, CARRIED, LOCKED, OPEN, Layout, World
from ..domains.objects.encoding import NAMES, SIZE, encode
from ..domains.objects.minigrid import INSTALL, MAX_SEED, MissingExtra, make_minigrid, read_minigrid
from ..domains.objects.problem import ObjectsMap
from ..errors import AbsprobError, ParameterError
from ..tasks.compiled import AbstractRegistry, CompiledTask, compile_model
from ..tasks.policies import AbstractPolicy
from .tabular import ResetNeeded, check_bool, check_reset_options, check_whole

OBSERVATIONS = ("counts", "state")
CACHED_LAYOUTS = 16  # compiled layouts kept, the most recently used (DoorKey-8x8: 0.6 s and 1.2 MB each)
LAYOUT_SEEDS = range(MAX_SEED + 1)  # the team's MiniGrid seeds; from 100 on they are held out


def _no_observation() -> None:
    return None


class ModelDisagrees(AbsprobError):
    """MiniGrid and the objects model of its layout differ after a step (a bug in one of them)."""


@dataclass(frozen=True)
class _Compiled:
    """One layout: its objects map, the map's static tables, the compiled task, and the vector
    observation of each ground state (None when the ground state is observed)."""

    seed: int
    problem: ObjectsMap
    layout: Layout
    task: CompiledTask
    counts: np.ndarray | None


class MiniGridObjectsEnv(gym.Env):
    """
    ## Description
    A MiniGrid environment (an id such as `MiniGrid-DoorKey-8x8-v0`, or a MiniGridEnv whose class
    the objects class maps) as the objects class's task of its layout: the mission is the goal
    `mission` (reach the goal tile, open the door, pick up the named object; docs/domains.md).

    ## Action Space
    `Discrete(6)`: MiniGrid's actions 0 left, 1 right, 2 forward, 3 pickup, 4 drop, 5 toggle
    (`done`, 6, is none of the class's). `action_masks()` (and `info["action_mask"]`) marks the
    moves that change the state (the task's A(s)); a masked action is still MiniGrid's step: it
    costs a step and changes nothing. After the episode's end every action is allowed and none
    moves anything, so the mask is never empty.

    ## Observation Space
    - `observation="counts"` (the default when the layout varies): `Box(0, 255, (125,), uint8)`,
      the objects per profile (type, door state and which of carrying, target, matchesCarried,
      opensLocked, ahead, reachable hold) and the 0-ary atoms (`env.observation_names`): the
      abstract state itself (the object-identity reading; counts read as 0/1 the existential),
      one size on every layout (:mod:`absprob.domains.objects.encoding`).
    - `observation="state"` (the default with a fixed `layout_seed`, and only there):
      `Discrete(n_states)`, the ground state's index in `env.task`.

    ## Rewards
    MiniGrid's: 1 − 0.9 · step_count / max_steps on the step that completes the mission, else 0.

    ## Starting State
    Every reset resets MiniGrid with the layout's seed and starts at MiniGrid's start. The layout
    seed is `layout_seed` when fixed; else the reset's `seed` when it is one of the team's seeds
    0-99; else (a seed from 100 on, or None) one of 0-99 drawn from the env's generator, which that
    seed seeds: seeds from 100 on are held out (docs/decisions.md), so no layout of theirs is drawn.

    ## Episode End
    MiniGrid's: termination when the mission is done or in lava (`info["lava"]`); truncation
    after its `max_steps` steps.

    ## Information
    `state` (the ground state's index in `env.task`), `abstract_state` (canonical string),
    `abstract_state_id` (in `env.registry`, shared by every layout of this env), `action_mask`
    (int8), `step_count`, `layout_seed` and `lava`.

    ## Arguments
    - `env`: a MiniGrid environment id or a MiniGridEnv. Default "MiniGrid-DoorKey-8x8-v0".
    - `layout_seed`: None: the layout of each reset (above); 0-99: that one layout always. Default None.
    - `observation`: "counts" or "state" (above). Default None: "counts", or "state" with a `layout_seed`.
    - `existential`: read abstract states existentially. Default False.
    - `max_steps`: MiniGrid's episode length (None: the env's own). Default None.
    - `render_mode`: None or "rgb_array" (MiniGrid's picture).
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, env: Any = "MiniGrid-DoorKey-8x8-v0", layout_seed: int | None = None,
                 observation: str | None = None, existential: bool = False, max_steps: int | None = None,
                 render_mode: str | None = None):
        if layout_seed is not None:
            check_whole("layout_seed", layout_seed, 0, MAX_SEED)
        if observation is None:
            observation = "counts" if layout_seed is None else "state"
        if not isinstance(observation, str) or observation not in OBSERVATIONS:
            raise ParameterError(f"observation = {observation!r} must be 'counts' or 'state'")
        if observation == "state" and layout_seed is None:
            raise ParameterError("observation = 'state' needs a fixed layout_seed: the ground states of one layout "
                                 "are not those of another (use 'counts')")
        check_bool("existential", existential)
        if max_steps is not None:
            check_whole("max_steps", max_steps, 1)
        if render_mode not in (None, "rgb_array"):
            raise ParameterError(f"render_mode = {render_mode!r} is not supported (the modes are rgb_array, or None)")
        try:
            from minigrid.minigrid_env import MiniGridEnv  # optional: absprob[minigrid]
        except ImportError:
            raise MissingExtra(INSTALL) from None
        if isinstance(env, str):
            self.env_id = env
            env = make_minigrid(env)
        else:
            self.env_id = type(env).__name__
        if not isinstance(env, MiniGridEnv):
            raise ParameterError(f"env = {env!r} must be a MiniGrid environment id or a MiniGridEnv")
        env.render_mode = render_mode
        if max_steps is not None:
            env.max_steps = int(max_steps)
        self.minigrid = env
        self.layout_seed = None if layout_seed is None else int(layout_seed)
        self.observation = observation
        self.existential = bool(existential)
        self.render_mode = render_mode
        self.registry = AbstractRegistry(OBJECTS, self.existential)
        self.observation_names = NAMES
        self._cache: OrderedDict[int, _Compiled] = OrderedDict()
        self._use(self._compiled(0 if self.layout_seed is None else self.layout_seed))  # refuses an unmapped mission
        if observation == "state":
            self.observation_space: spaces.Space = spaces.Discrete(self.task.n_states)
        else:
            self.observation_space = spaces.Box(0, 255, (SIZE,), np.uint8)
        self.action_space = spaces.Discrete(len(ACTIONS))
        self._has_reset = False
        self._ended = False
        self._lava = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        check_reset_options(options)
        if options:
            raise ParameterError(f"reset options {sorted(options)} are not understood: this env takes none")
        super().reset(seed=seed)
        if self.layout_seed is not None:
            layout_seed = self.layout_seed
        elif seed is not None and 0 <= seed <= MAX_SEED:
            layout_seed = int(seed)
        else:
            layout_seed = int(self.np_random.integers(len(LAYOUT_SEEDS)))
        self._use(self._compiled(layout_seed))
        self.s = int(np.flatnonzero(self.task.b0)[0])
        self._agree("at the start")
        self._has_reset, self._ended, self._lava = True, False, False
        return self._observe(), self._info()

    def step(self, action):
        if not self._has_reset:
            raise ResetNeeded("cannot call step() before reset(): the episode has no start state yet")
        if isinstance(action, (bool, np.bool_)) or not self.action_space.contains(action):
            raise ParameterError(f"action = {action!r} is not one of MiniGrid's actions 0-5 ({', '.join(ACTIONS)})")
        if self._ended:  # after the end nothing moves and nothing is paid
            return self._observe(), 0.0, True, False, self._info()
        a = int(action)
        env = self.minigrid
        env.gen_obs = _no_observation  # MiniGrid's observation is not used: spare its cost
        try:
            _, reward, terminated, truncated, _ = env.step(a)
        finally:
            env.__dict__.pop("gen_obs", None)
        T, M = self.task.T, self.task.n_moves
        lo, hi = T.indptr[self.s * M + a], T.indptr[self.s * M + a + 1]
        if hi > lo:  # a move that changes the state (one successor: the model is deterministic)
            self.s = int(T.indices[lo])
        label = self.task.labels[self.s]
        where = f"after {ACTIONS[a]} at step {env.step_count}"
        if label in ("goal", "lava"):
            if not terminated or (label == "goal") != (reward > 0):
                raise ModelDisagrees(f"{self._name()}: the model reached its {label} sink {where}, MiniGrid "
                                     f"terminated = {terminated} with reward {reward}")
            self._lava = label == "lava"
        elif terminated:
            raise ModelDisagrees(f"{self._name()}: MiniGrid ended the episode {where} (reward {reward}), "
                                 f"the model is in {label}")
        else:
            self._agree(where)
        self._ended = bool(terminated or truncated)
        return self._observe(), float(reward), bool(terminated), bool(truncated), self._info()

    def action_masks(self) -> np.ndarray:
        """bool [6]: the moves that change the current state (A(s) of ``env.task``), all six after
        the episode's end; the method sb3-contrib's MaskablePPO calls."""
        mask = self.task.avail[self.s].copy()
        return mask if mask.any() and not self._ended else np.ones(len(ACTIONS), dtype=bool)

    def move_probabilities(self, policy: AbstractPolicy) -> np.ndarray:
        """float [6]: the grounding of ``policy`` at the current state, Σ_α π(ξ(s), α) ·
        count(m in A_α(s)) / |A_α(s)| (an unseen ξ(s) gets the policy's fallback): sample from
        it to act by the policy. Zero after the episode's end (no move is needed)."""
        if not isinstance(policy, AbstractPolicy) or policy.domain_class.name != OBJECTS.name:
            raise ParameterError(f"policy = {policy!r} must be an AbstractPolicy of the objects class")
        if policy.existential != self.existential:
            raise ParameterError(f"the policy reads abstract states with existential = {policy.existential}, "
                                 f"this env with {self.existential}")
        task, s = self.task, self.s
        out = np.zeros(len(ACTIONS))
        if self._ended or task.terminal[s]:
            return out
        pi = policy.probabilities(task.abstract_state(s))
        for e in range(task.alpha_ptr[s], task.alpha_ptr[s + 1]):
            moves = task.ground_move[task.ground_ptr[e]:task.ground_ptr[e + 1]]
            np.add.at(out, moves, pi[task.alpha_id[e]] / len(moves))
        total = out.sum()
        if not abs(total - 1.0) < 1e-9:
            raise ParameterError(f"the policy's probabilities at {task.abstract_state(s)} sum to {total:.9g} over the "
                                 "abstract actions available there, not 1")
        return out

    def render(self):
        return self.minigrid.render() if self.render_mode == "rgb_array" else None

    def close(self):
        self.minigrid.close()

    # -- layouts ---------------------------------------------------------------------------

    def _compiled(self, seed: int) -> _Compiled:
        """The layout of ``seed`` compiled, MiniGrid reset with ``seed`` (cached by seed)."""
        hit = self._cache.pop(seed, None)
        self.minigrid.reset(seed=seed)
        if hit is None:
            problem = read_minigrid(self.minigrid, f"{self.env_id}-seed{seed}")
            task = compile_model(ground_model(problem, "mission"), existential=self.existential, registry=self.registry)
            counts = None
            if self.observation == "counts":
                counts = np.stack([encode(task.atoms(s)) for s in range(task.n_states)])
            hit = _Compiled(seed, problem, Layout(problem), task, counts)
        self._cache[seed] = hit
        while len(self._cache) > CACHED_LAYOUTS:
            self._cache.popitem(last=False)
        return hit

    def _use(self, compiled: _Compiled) -> None:
        self.compiled = compiled
        self.problem, self.layout, self.task = compiled.problem, compiled.layout, compiled.task
        self.s = int(np.flatnonzero(self.task.b0)[0])

    def _name(self) -> str:
        return f"{self.env_id} layout seed {self.compiled.seed}"

    def _agree(self, where: str) -> None:
        """ModelDisagrees unless MiniGrid's grid, agent and carried object are the model's world."""
        world = self.task.labels[self.s]
        assert isinstance(world, World)  # not a sink: the caller checks those
        env, lay = self.minigrid, self.layout
        found = []
        r, c = divmod(world.cell, lay.width)
        if (c, r) != tuple(int(v) for v in env.agent_pos) or world.direction != env.agent_dir:
            found.append(f"the agent is at (row, col) ({r}, {c}) facing {world.direction} in the model, at "
                         f"(x, y) {tuple(int(v) for v in env.agent_pos)} facing {env.agent_dir} in MiniGrid")
        carried = lay.carried(world)
        mine = None if carried is None else (lay.things[carried].type, lay.things[carried].colour)
        theirs = None if env.carrying is None else (env.carrying.type, env.carrying.color)
        if mine != theirs:
            found.append(f"the agent carries {mine} in the model, {theirs} in MiniGrid")
        for k, i in enumerate(lay.doors):
            cell = lay.things[i].cell
            assert cell is not None  # a door is on the grid
            dr, dc = cell
            door: Any = env.grid.get(dc, dr)
            state = (world.doors[k] == OPEN, world.doors[k] == LOCKED)
            if door is None or door.type != "door" or state != (door.is_open, door.is_locked):
                found.append(f"door {lay.things[i].name} at ({dr}, {dc}) differs")
        placed = 0
        for i, place in enumerate(world.places):
            if place >= 0:
                placed += 1
                obj = env.grid.get(place % lay.width, place // lay.width)
                thing = lay.things[i]
                if obj is None or (obj.type, obj.color) != (thing.type, thing.colour):
                    found.append(f"{thing.name} is at ({place // lay.width}, {place % lay.width}) in the model, "
                                 f"MiniGrid has {getattr(obj, 'type', 'nothing')} there")
        on_grid = sum(1 for obj in env.grid.grid if obj is not None and obj.type in ("door", "key", "ball", "box"))
        if on_grid != placed:
            found.append(f"{placed} objects lie on the model's grid, {on_grid} on MiniGrid's")
        if found:
            raise ModelDisagrees(f"{self._name()}: the objects model and MiniGrid differ {where}: {'; '.join(found)}")
        assert world.places.count(CARRIED) == (carried is not None)

    def _observe(self) -> Any:
        if self.observation == "state":
            return self.s
        assert self.compiled.counts is not None  # computed with each layout unless the state is observed
        return self.compiled.counts[self.s].copy()

    def _info(self) -> dict[str, Any]:
        s = self.s
        return {"state": s, "abstract_state": str(self.task.abstract_state(s)),
                "abstract_state_id": int(self.task.sigma[s]), "action_mask": self.action_masks().astype(np.int8),
                "step_count": int(self.minigrid.step_count), "layout_seed": self.compiled.seed, "lava": self._lava}
