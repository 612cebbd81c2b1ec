"""Seeded buildings of any size in the map format (docs/map-format.md), for benchmarks and tests.

A building is a stack of bands. Each band is a row of rooms above a corridor and a row of
rooms below it; every room has one door onto its corridor, and some neighbouring rooms also
share a door. A corridor down the west side joins the corridors of all bands, so the whole
building is one corridor system with rooms off it. Room widths and heights, door positions
and goal cells are drawn from one seeded generator: the same arguments give the same text.
"""

from __future__ import annotations

import numpy as np

from ...errors import ParameterError

MIN_CELLS = 40  # below this a band of rooms does not fit


def building(cells: int, seed: int = 0, sources: int = 20, targets: int = 15, name: str | None = None) -> str:
    """The map text of a building with at least ``cells`` room and corridor cells (bands are
    added until there are that many, so it overshoots by less than one band), with goals ``S1..`` (role source) and ``T1..``
    (role target) on distinct room cells."""
    for label, value, low in (("cells", cells, MIN_CELLS), ("sources", sources, 0), ("targets", targets, 0)):
        if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < low:
            raise ParameterError(f"building {label} = {value!r} must be an integer >= {low}")
    rng = np.random.default_rng(seed)
    width = max(14, int(round(1.3 * np.sqrt(cells))))
    # room columns are 3 .. width-2; column 1 is the west corridor, column 2 its wall
    rows: list[list[str]] = [["#"] * width]
    free = 0

    def wall_row() -> list[str]:
        row = ["#"] * width
        row[1] = ":"
        return row

    def room_rows(height: int) -> tuple[list[list[str]], list[tuple[int, int]]]:
        """``height`` rows of rooms separated by wall columns, and each room's column span."""
        block = [wall_row() for _ in range(height)]
        spans, c = [], 3
        while c <= width - 2:
            w = int(rng.integers(3, 8))
            end = min(c + w - 1, width - 2)
            if width - 2 - end < 3:  # too narrow a leftover: this room takes it
                end = width - 2
            for row in block:
                row[c:end + 1] = ["."] * (end - c + 1)
            spans.append((c, end))
            c = end + 2
        for (_, a1), _next in zip(spans, spans[1:]):  # some neighbours share a door
            if rng.random() < 0.3:
                block[int(rng.integers(height))][a1 + 1] = "d"
        return block, spans

    while free < cells:
        height_top, height_bottom = (int(h) for h in rng.integers(2, 6, size=2))
        top, top_spans = room_rows(height_top)
        bottom, bottom_spans = room_rows(height_bottom)
        doors_top, corridor, doors_bottom = wall_row(), [":"] * width, wall_row()
        corridor[0] = corridor[width - 1] = "#"
        for spans, row in ((top_spans, doors_top), (bottom_spans, doors_bottom)):
            for a, b in spans:
                row[int(rng.integers(a, b + 1))] = "d"
        band = top + [doors_top, corridor, doors_bottom] + bottom
        rows.extend(band + [wall_row()])
        free += sum(row.count(".") + row.count(":") for row in band) + 1
    rows[-1] = ["#"] * width
    free -= 1
    grid = ["".join(r) for r in rows]
    room_cells = [(r, c) for r, line in enumerate(grid) for c, ch in enumerate(line) if ch == "."]
    if sources + targets > len(room_cells):
        raise ParameterError(f"building of {free} cells has {len(room_cells)} room cells, too few for "
                             f"{sources} sources and {targets} targets")
    picks = rng.choice(len(room_cells), size=sources + targets, replace=False)
    goals = [room_cells[int(i)] for i in picks]
    lines = [f"name {name or f'building{cells}s{seed}'}", *grid, ""]
    lines += [f"source S{i + 1} {r} {c}" for i, (r, c) in enumerate(goals[:sources])]
    lines += [f"target T{i + 1} {r} {c}" for i, (r, c) in enumerate(goals[sources:])]
    return "\n".join(lines) + "\n"
