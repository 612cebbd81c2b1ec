"""The navigation domain class's entry in the registry of domain classes."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

from ..base import file_label
from ..registry import DomainRecord
from .mapfile import NavMap, load_map, shipped_maps
from .model import NAVIGATION, ground_model
from .placement import placed_map_text


def goals(navmap: NavMap) -> tuple[str, ...]:
    return tuple(g.name for g in navmap.goals)


def task_name(ref: str, navmap: NavMap, goal: str) -> str:
    """MAP:GOAL, MAP the map's ``name`` line when it has one, else its file label."""
    return f"{navmap.name if navmap.named else file_label(ref, shipped_maps())}:{goal}"


def draw(navmap: NavMap) -> str:
    return "\n".join(navmap.grid)


def map_figure(path: Path, ref: str, goals: Sequence[str]) -> Path:
    from .map_figure import map_figure as draw_map  # matplotlib: only when a report draws it

    return draw_map(path, ref, goals)


def place_goals(ref: str, seed: int, rule: str) -> tuple[str, str]:
    """The file name and text of the map with its goals placed (domains.navigation.placement)."""
    navmap = load_map(ref)
    suffix = "" if rule == "rooms" else f"-{rule}"
    return f"{navmap.name}-placement{seed}{suffix}.map", placed_map_text(navmap, seed, rule)


RECORD = DomainRecord(
    name="navigation", domain_class=NAVIGATION, load=load_map, goals=goals, ground_model=ground_model,
    shipped=shipped_maps, name_task=task_name, draw=draw, env="absprob.envs.navigation:NavigationEnv",
    default_problem="fv2006", default_goal="T1", map_figure=map_figure, place_goals=place_goals,
)
