"""The navigation domain class (paper §VI-A): text maps of rooms, corridors and doors."""

from .model import NAVIGATION, cell_atoms, ground_model, marker
from .mapfile import Door, Goal, NavMap, Place, load_map, parse_map, shipped_maps

__all__ = ["NAVIGATION", "cell_atoms", "ground_model", "marker", "Door", "Goal", "NavMap", "Place", "load_map", "parse_map", "shipped_maps"]
