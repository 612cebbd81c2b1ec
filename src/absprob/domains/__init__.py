"""Domain classes built on the relational core: each turns a map and a goal into a ground model."""

from __future__ import annotations

from ..errors import ParameterError
from ..relational import DomainClass


def domain_class(name: str) -> DomainClass:
    """The domain class of that name."""
    if name == "navigation":
        from .navigation import NAVIGATION

        return NAVIGATION
    if name == "terrain":
        from .terrain import TERRAIN

        return TERRAIN
    raise ParameterError(f"unknown domain class {name!r} (known: navigation, terrain)")
