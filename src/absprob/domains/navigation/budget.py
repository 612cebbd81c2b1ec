"""What a navigation map will cost to compile or count, estimated from its text before anything
is built, and the memory bound the commands keep to (docs/map-format.md, "Large maps").

Compiling holds, per room or corridor cell, the parsed map, the ground model (a frozenset of
atoms and the action atoms of every state) and the task's arrays: Python objects, not the
arrays, dominate. The constants are peak resident memory over the imports, measured with
``resource.getrusage`` on buildings of ``domains.navigation.generate.building`` with 10,000,
40,000 and 160,000 cells (6.5-6.8 kB a cell for the first task; ``learn`` on 10,000 and 40,000
cells differed by 7.5 kB a cell; ``plan`` on one and four tasks of one map by 1.1 kB a cell per
further task; ``map show`` on 40,000 to 320,000 cells and on fv2006 by 1.3-1.9 kB a cell). The
time constants are rough, measured on an idle core: compiling 40,000 cells took 2.7 s (66 µs a
cell), ``map show`` 13.3 s on 320,000 cells and 35 goals, 2.9 s on 12,600 cells and 1,000 goals.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass

from ...support.checks import format_bytes, physical_memory
from ...errors import ParameterError
from .mapfile import map_size

BYTES_PER_CELL_TASK = 7_500  # the first task of a map: parsed map, ground model, arrays
BYTES_PER_CELL_MORE_TASKS = 2_000  # each further task of the same map (the parsed map is shared)
BYTES_PER_CELL_SHOW = 2_500  # map show: the parsed map and the arrays of its counts
SECONDS_PER_CELL_TASK = 65e-6  # compiling one task
SECONDS_PER_CELL_SHOW = 30e-6  # map show: parsing, drawing, each cell's observations
SECONDS_PER_STATE_SHOW = 0.2e-6  # map show's counts: one cell under one goal
MEMORY_FRACTION = 0.5  # the default bound: this share of the machine's memory
_SIZE = re.compile(r"([0-9]+(?:\.[0-9]*)?)\s*([KMGT]?)i?B?", re.IGNORECASE)
_UNITS = {"": 1, "K": 2**10, "M": 2**20, "G": 2**30, "T": 2**40}


@dataclass(frozen=True)
class Cost:
    """The estimate of one piece of work on a map."""

    what: str  # "compiling 3 tasks of map X (2,370,000 cells)"
    bytes: float
    seconds: float


def compile_cost(name_or_path: str | os.PathLike, tasks: int = 1, extra_bytes: float = 0.0,
                 extra_per_cell: float = 0.0) -> Cost:
    """Compiling ``tasks`` tasks of a map, plus what the caller allocates besides: ``extra_bytes``
    and ``extra_per_cell`` bytes a cell (learn's Q tables)."""
    size = _size(name_or_path)
    n = size.cells
    memory = n * (BYTES_PER_CELL_TASK + (tasks - 1) * BYTES_PER_CELL_MORE_TASKS + extra_per_cell) + extra_bytes
    what = f"compiling {tasks} task{'s' if tasks != 1 else ''} of {size.path} ({n:,} room and corridor cells)"
    return Cost(what, memory, tasks * n * SECONDS_PER_CELL_TASK)


def show_cost(name_or_path: str | os.PathLike) -> Cost:
    """``map show``: parsing the map and counting abstract states under every goal."""
    size = _size(name_or_path)
    goals = sum(size.goals.values())
    what = f"showing {size.path} ({size.cells:,} room and corridor cells, {goals:,} goals)"
    seconds = size.cells * (SECONDS_PER_CELL_SHOW + goals * SECONDS_PER_STATE_SHOW)
    return Cost(what, size.cells * BYTES_PER_CELL_SHOW, seconds)


def memory_bound(max_memory: str | None = None, option: str = "--max-memory") -> tuple[float, str]:
    """The bound in bytes and how it was set: ``max_memory`` as given (e.g. "16G"), else
    MEMORY_FRACTION of the machine's memory (no bound where that cannot be read)."""
    if max_memory is not None:
        limit = parse_size(max_memory, option)
        return limit, f"the {format_bytes(limit)} of {option}"
    machine = physical_memory()
    if not machine:
        return float("inf"), "no bound (the machine's memory cannot be read)"
    return machine * MEMORY_FRACTION, f"half of this machine's {format_bytes(machine)} (raise it with {option} SIZE)"


def check_cost(cost: Cost, max_memory: str | None = None, option: str = "--max-memory") -> None:
    """Refuse, in one line and before anything is built, work whose estimate passes the bound."""
    limit, how = memory_bound(max_memory, option)
    if cost.bytes > limit:
        raise ParameterError(f"{cost.what} needs about {format_bytes(cost.bytes)} of memory and "
                             f"{_duration(cost.seconds)}, more than the bound of {how}")


def parse_size(text: str, option: str = "--max-memory") -> int:
    """Bytes of "800M", "16G", "1.5 GiB", "123456" (units of 1024)."""
    match = _SIZE.fullmatch(str(text).strip())
    if match is None or float(match.group(1)) <= 0:
        raise ParameterError(f"{option} {text!r} must be a positive size such as 800M, 16G or 1.5T")
    return int(float(match.group(1)) * _UNITS[match.group(2).upper()])


def _size(name_or_path: str | os.PathLike):
    return map_size(name_or_path)


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"about {max(seconds, 1):.0f} s"
    if seconds < 5400:
        return f"about {seconds / 60:.0f} min"
    return f"about {seconds / 3600:.1f} h"
