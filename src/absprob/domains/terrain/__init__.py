"""The terrain domain class (paper §IV-C): the illustrative example's grid of dirt, sand,
grass and rocks, a second domain class showing the framework is not tied to navigation."""

from ..base import MOVES
from .mapfile import TERRAINS, TerrainMap, load_terrain, parse_terrain, shipped_terrain_maps
from .model import ACTION_PREDICATES, TERRAIN, TERRAIN_PREDICATES, cell_atoms, constant, ground_model

__all__ = [
    "ACTION_PREDICATES", "MOVES", "TERRAIN", "TERRAINS", "TERRAIN_PREDICATES", "TerrainMap", "cell_atoms",
    "constant", "ground_model", "load_terrain", "parse_terrain", "shipped_terrain_maps",
]
