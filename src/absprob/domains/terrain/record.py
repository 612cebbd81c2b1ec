"""The terrain domain class's entry in the registry of domain classes."""

from __future__ import annotations

from ..base import file_label
from ..registry import DomainRecord
from .mapfile import TerrainMap, load_terrain, shipped_terrain_maps
from .model import GOAL_NAMES, TERRAIN, ground_model


def goals(terrain_map: TerrainMap) -> tuple[str, ...]:
    return GOAL_NAMES  # a terrain map has one goal, the cell marked R, named either way


def task_name(ref: str, terrain_map: TerrainMap, goal: str) -> str:
    """FILE:goal (terrain maps have no name line and one goal)."""
    return f"{file_label(ref, shipped_terrain_maps())}:goal"


def draw(terrain_map: TerrainMap) -> str:
    return terrain_map.draw()


RECORD = DomainRecord(
    name="terrain", domain_class=TERRAIN, load=load_terrain, goals=goals, ground_model=ground_model,
    shipped=shipped_terrain_maps, name_task=task_name, draw=draw, env="absprob.envs.terrain:TerrainEnv",
)
