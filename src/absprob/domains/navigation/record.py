"""The navigation domain class's entry in the registry of domain classes."""

from __future__ import annotations

from ..base import file_label
from ..registry import DomainRecord
from .mapfile import NavMap, load_map, shipped_maps
from .model import NAVIGATION, ground_model


def goals(navmap: NavMap) -> tuple[str, ...]:
    return tuple(g.name for g in navmap.goals)


def task_name(ref: str, navmap: NavMap, goal: str) -> str:
    """MAP:GOAL, MAP the map's ``name`` line when it has one, else its file label."""
    return f"{navmap.name if navmap.named else file_label(ref, shipped_maps())}:{goal}"


def draw(navmap: NavMap) -> str:
    return "\n".join(navmap.grid)


RECORD = DomainRecord(
    name="navigation", domain_class=NAVIGATION, load=load_map, goals=goals, ground_model=ground_model,
    shipped=shipped_maps, name_task=task_name, draw=draw, env="absprob.envs.navigation:NavigationEnv",
)
