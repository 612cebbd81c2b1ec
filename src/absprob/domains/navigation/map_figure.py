"""The picture of a navigation map with the goals an experiment uses (the report's Figs. 8 and 9)."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from ...support import files  # noqa: E402
from .mapfile import load_map  # noqa: E402
from .render import GOAL_COLOURS, KIND_COLOURS, KIND_NAMES, map_rgb, unit_rgb  # noqa: E402


def map_figure(path: Path, map_name: str, goals: Sequence[str]) -> Path:
    """Fig. 8 / 9 analogue: the map with the goals used, each labelled by its name, and a
    legend of the cell kinds and goal roles."""
    navmap = load_map(map_name)
    markers = {}
    used = [navmap.goal(name) for name in goals]
    for g in used:
        markers[g.cell] = (GOAL_COLOURS[g.role], "square")
    image = map_rgb(navmap, markers=markers, cell_pixels=16)
    fig, ax = plt.subplots(figsize=(max(6.0, navmap.width * 0.42), max(4.5, navmap.height * 0.42 + 1.2)), dpi=110)
    ax.imshow(image, extent=(0, navmap.width, navmap.height, 0), interpolation="nearest")
    for g in used:
        ax.text(g.col + 0.5, g.row - 0.1, g.name, ha="center", va="bottom", fontsize=7, fontweight="bold",
                color=np.array(GOAL_COLOURS[g.role]) / 255 * 0.7)
    handles = [Patch(facecolor=unit_rgb(KIND_COLOURS[k]), edgecolor="grey", label=name) for k, name in KIND_NAMES.items()]
    for role in sorted({g.role for g in used}):
        handles.append(Patch(facecolor=unit_rgb(GOAL_COLOURS[role]), label=f"{role} goal"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=len(handles), fontsize=8,
              frameon=False)
    ax.set_xticks([])
    ax.set_yticks([])
    roles = ", ".join(f"{sum(g.role == r for g in used)} {r}" for r in sorted({g.role for g in used}))
    ax.set_title(f"map {navmap.name}: {navmap.height} x {navmap.width} cells, goals used ({roles})", fontsize=9)
    fig.tight_layout()
    files.save_figure(fig, path)
    plt.close(fig)
    return path
