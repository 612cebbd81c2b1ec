"""Gymnasium environments of the navigation domain class, registered on import.

Gymnasium 1.x loads no plugins by itself: ``import absprob.envs`` (or the id form
``gymnasium.make("absprob.envs:absprob/Navigation-v0")``) registers the ids below.
"""

from __future__ import annotations

from gymnasium.envs.registration import register, registry

from .navigation import NavigationEnv

ENTRY_POINT = "absprob.envs.navigation:NavigationEnv"
# id -> default kwargs; the presets differ only in the map (and a goal that exists on it)
ENV_IDS: dict[str, dict[str, object]] = {
    "absprob/Navigation-v0": {"map": "fv2006", "goal": "T1"},
    "absprob/FV2006-v0": {"map": "fv2006", "goal": "T1"},
    "absprob/NewDomain-v0": {"map": "newdomain", "goal": "T1"},
}

for _id, _kwargs in ENV_IDS.items():
    if _id not in registry:  # a reload must not warn about overriding
        register(id=_id, entry_point=ENTRY_POINT, kwargs=dict(_kwargs))

__all__ = ["ENV_IDS", "NavigationEnv"]
