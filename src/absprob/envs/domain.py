"""Any registered domain class's task as a Gymnasium environment (``absprob/Domain-v0``)."""

from __future__ import annotations

import importlib
import os
from typing import Any

import gymnasium as gym

from ..domains import DomainRecord, domain_record
from ..errors import ParameterError
from ..tasks.compiled import Task, compile_task, problem_of
from .tabular import TabularTaskEnv, check_bool, check_whole

TEXT_MODES = ["human", "ansi"]


class DomainEnv(TabularTaskEnv):
    """
    ## Description
    A task (problem, goal) of any registered domain class (docs/domains.md): the compiled
    task's ground states, moves and transition rows, as planning and learning see them.

    ## Action Space
    `Discrete(n_moves)`: the domain class's primitive moves, in the class's order
    (`env.unwrapped.task.domain_class.moves`). A move not available in the state leaves the
    agent in place; `info["action_mask"]` and `action_masks()` say which are available.

    ## Observation Space
    `Discrete(n_states)`: the index of the ground state in the compiled task
    (`env.unwrapped.task.labels[s]` is its label). `AbstractStateObservation` turns it into
    the abstract state's id.

    ## Rewards
    1 on the step that reaches the goal, 0 otherwise.

    ## Starting State
    Drawn from the task's b0 (the ground model's, else uniform over the non-goal states).
    `reset(options={"state": s})` starts in state s.

    ## Episode End
    Termination: the agent reaches a goal. Truncation: `max_steps` steps have been taken.

    ## Information
    `atoms` (the ground state as sorted atom strings), `abstract_state` (ξ(s) as its
    canonical string), `label` (the state's label as text) and `action_mask` (np.int8).

    ## Arguments
    - `domain`: a registered domain class. Default "navigation".
    - `map`: a problem reference the class's loader reads (a map name or file). Default: the
      class's default problem (navigation: "fv2006").
    - `goal`: a goal of the problem. Default: the class's default goal (navigation: "T1").
    - `max_steps`: episode length before truncation. Default 100.
    - `render_mode`: None, "human" (text printed at every reset and step) or "ansi"; the text
      is the record's drawing of the problem, when it has one, and the agent's state.
    - `existential`: read abstract states existentially (True or False). Default False.
    """

    metadata = {"render_modes": TEXT_MODES, "render_fps": 4}

    def __init__(
        self,
        domain: str = "navigation",
        map: str | os.PathLike | None = None,
        goal: str | None = None,
        max_steps: int = 100,
        render_mode: str | None = None,
        existential: bool = False,
    ):
        check_whole("max_steps", max_steps, 1)
        check_bool("existential", existential)
        if render_mode is not None and render_mode not in TEXT_MODES:
            raise ParameterError(f"render_mode = {render_mode!r} is not supported by DomainEnv "
                                 f"(the modes are {', '.join(TEXT_MODES)}, or None)")
        record = domain_record(domain)
        map, goal = defaults_of(record, map, goal)
        if not isinstance(map, (str, os.PathLike)):
            raise ParameterError(f"map = {map!r} must be a problem name or file path")
        if not isinstance(goal, str):
            raise ParameterError(f"goal = {goal!r} must be a goal name")
        task = Task(str(map), goal, domain_class=record.name)
        self.domain = record.name
        self.problem = problem_of(task)
        record.check_goal(self.problem, goal)
        self._drawing = record.draw(self.problem) if record.draw is not None else None
        self._setup(compile_task(task, existential=bool(existential)), max_steps, render_mode)

    def _text(self) -> str:
        label = self.task.labels[self.s]
        moved = "" if self.last_action is None else f", last move {self.task.domain_class.moves[self.last_action]}"
        state = f"state {label!s}: {' & '.join(self._atoms[self.s])}{moved}\n"
        return state if self._drawing is None else f"{self._drawing}\n{state}"

    def _info(self) -> dict[str, Any]:
        s = self.s
        return {"atoms": list(self._atoms[s]), "abstract_state": self._abstract[s],
                "label": str(self.task.labels[s]), "action_mask": self._mask[s].copy()}


def defaults_of(record: DomainRecord, map: Any, goal: Any) -> tuple[Any, Any]:
    """(map, goal) with the class's default problem and goal for those left None; a None the
    class has no default for is refused."""
    if map is None:
        map = record.default_problem
        if map is None:
            raise ParameterError(f"map is needed: the domain class {record.name!r} has no default problem")
    if goal is None:
        goal = record.default_goal
        if goal is None:
            raise ParameterError(f"goal is needed: the domain class {record.name!r} has no default goal")
    return map, goal


def make_env(domain: str = "navigation", map: str | os.PathLike | None = None, goal: str | None = None,
             **kwargs: Any) -> gym.Env:
    """The environment of a task of a registered domain class: the class's own environment
    when its record names one (NavigationEnv, TerrainEnv), else :class:`DomainEnv`; the class's
    default problem and goal for those not named."""
    record = domain_record(domain)
    map, goal = defaults_of(record, map, goal)
    factory = record.env
    if factory is None:
        return DomainEnv(record.name, map, goal, **kwargs)
    if isinstance(factory, str):
        module, _, name = factory.partition(":")
        factory = getattr(importlib.import_module(module), name)
    return factory(map=map, goal=goal, **kwargs)
