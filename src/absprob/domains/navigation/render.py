"""Pictures of a navigation map: as text and as an RGB array.

Both drawings take the map plus per-cell overrides (a character in text; a fill colour and a
marker in the picture), so the environments, ``absprob map show`` and later policy or value
pictures share one drawing code and differ only in what they put on the cells.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from typing import Union

import numpy as np

from .mapfile import CORRIDOR, DOOR, ROOM, WALL, NavMap
from ...support import files
from ...errors import ParameterError

Cell = tuple[int, int]
RGB = tuple[int, int, int]
Marker = Union[RGB, tuple[RGB, str]]  # a colour (drawn as a disc) or (colour, shape)

# One colour per kind of cell; '-' walls are walls.
KIND_COLOURS: dict[str, RGB] = {
    WALL: (40, 40, 48),
    ROOM: (236, 230, 214),
    CORRIDOR: (176, 196, 222),
    DOOR: (150, 100, 50),
}
KIND_NAMES: dict[str, str] = {WALL: "wall", ROOM: "room", CORRIDOR: "corridor", DOOR: "door"}  # for legends
AGENT_COLOUR: RGB = (200, 30, 30)
GOAL_COLOURS: dict[str, RGB] = {"source": (30, 110, 200), "target": (20, 150, 60), "goal": (230, 170, 0)}
GOAL_CHARS: dict[str, str] = {"source": "S", "target": "T", "goal": "G"}
SHAPES = ("disc", "square", "ring", "N", "E", "S", "W")  # N/E/S/W: a triangle pointing that way


def unit_rgb(rgb: RGB) -> tuple[float, float, float]:
    """A 0-255 colour as matplotlib's 0-1 triple."""
    return (rgb[0] / 255, rgb[1] / 255, rgb[2] / 255)


def map_text(navmap: NavMap, marks: Mapping[Cell, str] | None = None) -> str:
    """The map's grid as lines of text, with the character of each cell in ``marks`` replaced."""
    marks = marks or {}
    lines = []
    for r, row in enumerate(navmap.grid):
        chars = list(row)
        for c in range(len(chars)):
            mark = marks.get((r, c))
            if mark is not None:
                if len(mark) != 1:
                    raise ParameterError(f"text mark for cell {(r, c)} must be one character, got {mark!r}")
                chars[c] = mark
        lines.append("".join(chars))
    return "\n".join(lines)


def map_rgb(
    navmap: NavMap,
    fills: Mapping[Cell, RGB] | None = None,
    markers: Mapping[Cell, Marker] | None = None,
    cell_pixels: int = 8,
) -> np.ndarray:
    """The map as a uint8 image [height*cell_pixels, width*cell_pixels, 3].

    Each cell is filled with its kind's colour unless ``fills`` gives another (a value or a
    visit count drawn as a colour); a marker is then drawn on top of the cell: a colour alone
    is a disc, or (colour, shape) with shape in SHAPES.
    """
    if not isinstance(cell_pixels, (int, np.integer)) or isinstance(cell_pixels, bool) or cell_pixels < 3:
        raise ParameterError(f"cell_pixels = {cell_pixels!r} must be a whole number of at least 3")
    p = int(cell_pixels)
    image = np.empty((navmap.height * p, navmap.width * p, 3), dtype=np.uint8)
    fills = fills or {}
    for r in range(navmap.height):
        for c in range(navmap.width):
            colour = fills.get((r, c), KIND_COLOURS[navmap.kind((r, c))])
            image[r * p:(r + 1) * p, c * p:(c + 1) * p] = _colour(colour, f"fill of cell {(r, c)}")
    for (r, c), marker in (markers or {}).items():
        if not (0 <= r < navmap.height and 0 <= c < navmap.width):
            raise ParameterError(f"marker cell {(r, c)} is outside map {navmap.name} "
                                 f"({navmap.height} rows x {navmap.width} columns)")
        colour, shape = (marker, "disc") if len(marker) == 3 and not isinstance(marker[1], str) else marker
        mask = _shape_mask(shape, p)
        block = image[r * p:(r + 1) * p, c * p:(c + 1) * p]
        block[mask] = _colour(colour, f"marker of cell {(r, c)}")
    return image


def _colour(colour, what: str) -> np.ndarray:
    value = np.asarray(colour)
    if value.shape != (3,) or not np.all((value >= 0) & (value <= 255)):
        raise ParameterError(f"{what} must be three integers 0-255 (R, G, B), got {colour!r}")
    return value.astype(np.uint8)


def _shape_mask(shape: str, p: int) -> np.ndarray:
    """Boolean [p, p] mask of a marker shape inside one cell, leaving a margin."""
    if shape not in SHAPES:
        raise ParameterError(f"unknown marker shape {shape!r} (the shapes are {', '.join(SHAPES)})")
    y, x = np.mgrid[0:p, 0:p] + 0.5
    centre, radius = p / 2, p * 0.38
    dy, dx = (y - centre) / radius, (x - centre) / radius
    if shape == "disc":
        return dy**2 + dx**2 <= 1.0
    if shape == "ring":
        d = dy**2 + dx**2
        return (d <= 1.0) & (d >= 0.45)
    if shape == "square":
        return (np.abs(dy) <= 1.0) & (np.abs(dx) <= 1.0)
    # a triangle whose tip points in the move's direction: along the axis u, half-width shrinks to 0
    u, v = {"N": (-dy, dx), "S": (dy, dx), "E": (dx, dy), "W": (-dx, dy)}[shape]
    return (u >= -1.0) & (u <= 1.0) & (np.abs(v) <= (1.0 - u) / 2)


def save_png(image: np.ndarray, path: str | os.PathLike) -> None:
    """Write an RGB image as PNG (always PNG, whatever the extension)."""
    from matplotlib import image as mpimg  # needs no backend  # start-up: only when a PNG is written

    files.atomic_write(path, lambda f: mpimg.imsave(f, image, format="png"))
