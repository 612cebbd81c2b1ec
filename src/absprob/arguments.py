"""Range checks of numeric command-line options, before any work is done.

Each option gets a range that what runs downstream can hold (the kernels count in 64-bit
integers, numpy must allocate the arrays), and the memory an option implies is compared with
the machine's before the first array is made. The messages name the option as typed.
"""

from __future__ import annotations

import argparse
import math
import os
from typing import Mapping

from .errors import ParameterError

INT32 = 2**31 - 1
UINT64 = 2**64 - 1
CELL_PIXELS = (3, 1000)  # pixels per cell side of a picture: map show's --cell-pixels, the environments' cell_pixels


def check_options(args: argparse.Namespace, ranges: Mapping[str, tuple[float, float]]) -> None:
    """``ranges`` maps an option's dest to [low, high]; options left unset (None) pass."""
    for dest, (low, high) in ranges.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        option = "--" + dest.replace("_", "-")
        if isinstance(value, float) and not math.isfinite(value):
            raise ParameterError(f"{option} = {value!r} must be a finite number")
        if not low <= value <= high:
            raise ParameterError(f"{option} = {value!r} is out of range: it must lie in [{_fmt(low)}, {_fmt(high)}]")


def check_memory(nbytes: float, what: str) -> None:
    """Refuse work whose arrays alone would take more than the machine's memory."""
    available = physical_memory()
    if available and nbytes > available:
        raise ParameterError(f"{what} needs about {format_bytes(nbytes)} of memory, more than the "
                             f"{format_bytes(available)} of this machine")


def picture_bytes(height: int, width: int, cell_pixels: int) -> int:
    """What drawing a grid of cells takes: 3 bytes a pixel, three copies (the drawing, the
    picture handed out, its encoding or a wrapper's copy)."""
    return height * width * cell_pixels**2 * 3 * 3


def physical_memory() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):  # not POSIX: no check
        return 0


def format_bytes(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.1f} EiB"


def _fmt(x: float) -> str:
    return f"{x:g}" if isinstance(x, float) else f"{x}"
