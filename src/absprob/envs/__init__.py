"""Gymnasium environments of absprob's tasks, an abstract-state observation wrapper and an
agent for a plain ``env.step`` loop, MiniGrid environments driven by compass moves, MiniGrid as
the objects class's task, and a wrapper that gives other agents an abstract policy's moves
(``AbstractPolicyGuide``; with Stable-Baselines3 in :mod:`absprob.envs.sb3`, the extra absprob[sb3]).

``import absprob`` already registers the ids (:mod:`absprob.registration`); importing this
package registers any of them not registered yet (an optional one whose package is installed
since, say); the others are left as they are. The agent (which
needs the learning layer, hence numba) and the guide are imported only when first used.
"""

from __future__ import annotations

from typing import Any

from ..registration import ENV_IDS, register_envs
from .domain import DomainEnv, make_env
from .navigation import NavigationEnv
from .tabular import TabularTaskEnv
from .terrain import TerrainEnv
from .wrappers import AbstractAtomsObservation, AbstractStateObservation

register_envs()

__all__ = ["ENV_IDS", "AbstractAtomsObservation", "AbstractPolicyGuide", "AbstractStateObservation", "DomainEnv",
           "MiniGridNavigationEnv", "MiniGridObjectsEnv", "NavigationEnv",
           "PolicyGuidedQAgent", "TabularTaskEnv", "TerrainEnv", "make_env", "run_episode"]


def __getattr__(name: str) -> Any:
    if name in ("PolicyGuidedQAgent", "run_episode"):
        from . import agents  # start-up: the agents load the learning kernels (numba)

        return getattr(agents, name)
    if name == "AbstractPolicyGuide":
        from .guidance import AbstractPolicyGuide  # start-up: the guide loads the learning kernels (numba)

        return AbstractPolicyGuide
    if name == "MiniGridNavigationEnv":  # needs the extra absprob[minigrid] when made, not when imported
        from .minigrid import MiniGridNavigationEnv  # optional: absprob[minigrid]

        return MiniGridNavigationEnv
    if name == "MiniGridObjectsEnv":  # the objects class in MiniGrid: the extra absprob[minigrid] when made
        from .minigrid_objects import MiniGridObjectsEnv  # optional: absprob[minigrid]

        return MiniGridObjectsEnv
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
