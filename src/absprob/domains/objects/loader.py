"""Where an objects map comes from: a shipped name, a file, or a MiniGrid layout."""

from __future__ import annotations

import os

from ..base import read_map_text
from .problem import ObjectsMap, parse_map, shipped_maps


def load_map(ref: str | os.PathLike) -> ObjectsMap:
    """A shipped map by name, a map file by path, or ``minigrid:ENV_ID:SEED`` (MiniGrid's
    layout after ``reset(seed=SEED)``, :func:`absprob.domains.objects.minigrid.from_minigrid`)."""
    if isinstance(ref, str) and ref.startswith("minigrid:"):
        from .minigrid import from_reference  # MiniGrid: optional, imported when named

        return from_reference(ref)
    text, path = read_map_text(ref, shipped_maps(), kind="objects map")
    return parse_map(text, str(path))
