"""The objects domain class's entry in the registry of domain classes."""

from __future__ import annotations

from ..registry import DomainRecord
from .model import OBJECTS, ground_model
from .loader import load_map
from .problem import ObjectsMap, shipped_maps, to_text


def goals(problem: ObjectsMap) -> tuple[str, ...]:
    return tuple(g.name for g in problem.goals)


def draw(problem: ObjectsMap) -> str:
    return to_text(problem)


RECORD = DomainRecord(
    name="objects", domain_class=OBJECTS, load=load_map, goals=goals, ground_model=ground_model,
    shipped=shipped_maps, draw=draw, default_problem="doorkey-2room", default_goal="mission",
)
