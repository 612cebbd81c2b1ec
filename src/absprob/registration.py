"""The Gymnasium ids of absprob, registered without importing Gymnasium eagerly.

``import absprob`` must register the environments (as ``import minigrid`` does) and must stay
cheap: the command line imports the package too, and Gymnasium pulls in numpy (about 0.15 s).
So when Gymnasium is already imported the ids are registered at once; otherwise a one-shot
finder on ``sys.meta_path`` registers them right after ``gymnasium.envs.registration`` has
been executed, whoever imports it. Nothing here imports numpy, numba or matplotlib.
"""

from __future__ import annotations

import sys
from importlib.util import find_spec
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from types import ModuleType

REGISTRATION_MODULE = "gymnasium.envs.registration"
NAVIGATION = "absprob.envs.navigation:NavigationEnv"
TERRAIN = "absprob.envs.terrain:TerrainEnv"
DOMAIN = "absprob.envs.domain:make_env"  # any registered domain class (docs/domains.md)
# id -> (entry point, default kwargs); the navigation presets differ only in the map
ENV_IDS: dict[str, tuple[str, dict[str, Any]]] = {
    "absprob/Navigation-v0": (NAVIGATION, {"map": "fv2006", "goal": "T1"}),
    "absprob/FV2006-v0": (NAVIGATION, {"map": "fv2006", "goal": "T1"}),
    "absprob/NewDomain-v0": (NAVIGATION, {"map": "newdomain", "goal": "T1"}),
    "absprob/Terrain-v0": (TERRAIN, {"map": "task1"}),
    "absprob/Domain-v0": (DOMAIN, {"domain": "navigation", "map": "fv2006", "goal": "T1"}),
}
MINIGRID = "absprob.envs.minigrid:MiniGridNavigationEnv"  # docs/minigrid.md
MINIGRID_OBJECTS = "absprob.envs.minigrid_objects:MiniGridObjectsEnv"  # docs/domains.md, the objects class
OPTIONAL_IDS: dict[str, tuple[str, dict[str, Any], str]] = {
    "absprob/MiniGridNavigation-v0": (MINIGRID, {"env": "MiniGrid-FourRooms-v0"}, "minigrid"),
    "absprob/MiniGridObjects-v0": (MINIGRID_OBJECTS, {"env": "MiniGrid-DoorKey-8x8-v0"}, "minigrid"),
}
"""id -> (entry point, default kwargs, the package it needs): registered only where that
package can be imported (looked up, not imported: MiniGrid is imported when the env is made)."""


def optional_ids() -> dict[str, tuple[str, dict[str, Any]]]:
    """The ids of OPTIONAL_IDS whose package this Python can import."""
    return {env_id: (entry, kwargs) for env_id, (entry, kwargs, package) in OPTIONAL_IDS.items()
            if find_spec(package) is not None}


def register_envs(registration: ModuleType | None = None) -> None:
    """Register every id of ENV_IDS, and of OPTIONAL_IDS whose package is installed, that is not
    registered yet (a reload does not warn)."""
    module: Any = registration
    if module is None:
        import gymnasium.envs.registration as module  # start-up: Gymnasium imports numpy (module docstring)
    for env_id, (entry_point, kwargs) in {**ENV_IDS, **optional_ids()}.items():
        if env_id not in module.registry:
            module.register(id=env_id, entry_point=entry_point, kwargs=dict(kwargs))


class _RegisterAfterImport:
    """Finds Gymnasium's registration module with the other finders, runs it, then registers.
    (A meta path finder and a loader by their methods; importlib.abc is not imported, it is slow.)"""

    def find_spec(self, fullname, path, target=None):
        if fullname != REGISTRATION_MODULE:
            return None
        uninstall()  # one shot; also keeps the search below from finding this finder again
        spec = None
        for finder in sys.meta_path:
            find = getattr(finder, "find_spec", None)
            spec = find(fullname, path, target) if find is not None else None
            if spec is not None:
                break
        if spec is None or spec.loader is None:
            return spec
        self._loader = spec.loader
        spec.loader = self
        return spec

    def create_module(self, spec):
        return self._loader.create_module(spec)

    def exec_module(self, module):
        self._loader.exec_module(module)
        register_envs(module)


_FINDER = _RegisterAfterImport()


def uninstall() -> None:
    if _FINDER in sys.meta_path:
        sys.meta_path.remove(_FINDER)


def install() -> None:
    """Register now if Gymnasium's registry exists, else as soon as it is imported."""
    module = sys.modules.get(REGISTRATION_MODULE)
    if module is not None:
        register_envs(module)
    elif _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
