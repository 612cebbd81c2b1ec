"""The objects domain class: keys, balls, boxes, doors and MiniGrid's missions (docs/domains.md)."""

from .model import OBJECTS, ground_model
from .loader import load_map
from .problem import ObjectsMap, parse_map, to_text

__all__ = ["OBJECTS", "ObjectsMap", "ground_model", "load_map", "parse_map", "to_text"]
