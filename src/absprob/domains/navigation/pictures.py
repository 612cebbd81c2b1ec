"""Pictures of a policy on a navigation task: the most likely move in every cell.

A stochastic abstract policy is hard to read as a table of abstract states; drawn on a map
(text or PNG) it shows at a glance where it leads. The navigation specifics (cells, doors,
goals) stay in this module; the map drawing itself is :mod:`absprob.domains.navigation.render`'s.

The task is only used through its attributes and methods (``CompiledTask`` is named for the
annotations alone), so that this module, below the compiled-task layer, imports none of it.
"""

from __future__ import annotations

import os
from typing import TYPE_CHECKING, cast

import numpy as np

from .mapfile import NavMap
from ...support import files
from ...errors import ParameterError
from .render import KIND_COLOURS, KIND_NAMES, Cell, map_rgb, map_text, unit_rgb

if TYPE_CHECKING:
    from ...tasks.compiled import CompiledTask

ARROWS = {"N": "^", "E": ">", "S": "v", "W": "<"}
GOAL_MARK = "G"
UNSEEN_MARK = "?"
VECTORS = {"N": (0.0, -1.0), "E": (1.0, 0.0), "S": (0.0, 1.0), "W": (-1.0, 0.0)}  # (dx, dy), y down


def most_likely_moves(task: CompiledTask, move_probs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(best move index, its probability) per state; -1 where the agent does not act (goal)."""
    P = task.check_move_probabilities(move_probs)
    best = np.argmax(P, axis=1)
    prob = P[np.arange(task.n_states), best]
    best[prob <= 0] = -1
    return best, prob


def _cells(task: CompiledTask) -> list[Cell]:
    """The (row, col) of every state of a navigation task (its labels)."""
    return [cast(Cell, label) for label in task.labels]


def _check_map(task: CompiledTask, navmap: NavMap) -> None:
    if tuple(task.labels) != tuple(navmap.cells):
        raise ParameterError(f"task {task.name} is not a task on map {navmap.name}: its ground states differ")


def policy_ascii(task: CompiledTask, navmap: NavMap, move_probs: np.ndarray, unseen: np.ndarray | None = None) -> str:
    """The map with the most likely move (^ > v <) in every free cell and the goal as G;
    cells flagged in ``unseen`` (abstract state never seen by the policy) as ?."""
    _check_map(task, navmap)
    best, _ = most_likely_moves(task, move_probs)
    moves = task.domain_class.moves
    marks: dict[Cell, str] = {}
    for s, cell in enumerate(_cells(task)):
        if task.terminal[s]:
            marks[cell] = GOAL_MARK
        elif unseen is not None and unseen[s]:
            marks[cell] = UNSEEN_MARK
        elif best[s] >= 0:
            marks[cell] = ARROWS[moves[best[s]]]
    return map_text(navmap, marks)


def policy_png(
    task: CompiledTask, navmap: NavMap, move_probs: np.ndarray, path: str | os.PathLike, title: str | None = None,
    unseen: np.ndarray | None = None,
) -> None:
    """A PNG: cells shaded by kind, one arrow per cell for the most likely move coloured by its
    probability (with a colour bar), goals labelled with their names, the task's goal in red;
    cells flagged in ``unseen`` framed in orange; a legend of the cell kinds, goals and frames."""
    # start-up: matplotlib only for a PNG (the text picture needs none)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # start-up, as above
    from matplotlib.patches import Patch  # start-up, as above

    _check_map(task, navmap)
    best, prob = most_likely_moves(task, move_probs)
    moves = task.domain_class.moves
    background = map_rgb(navmap, cell_pixels=8)
    fig, ax = plt.subplots(figsize=(max(4.0, navmap.width * 0.32), max(3.5, navmap.height * 0.32 + 0.6)))
    ax.imshow(background, extent=(0, navmap.width, navmap.height, 0), interpolation="nearest")
    acting = np.flatnonzero(best >= 0)
    cells = _cells(task)
    xs = np.array([cells[s][1] + 0.5 for s in acting])
    ys = np.array([cells[s][0] + 0.5 for s in acting])
    vec = np.array([VECTORS[moves[best[s]]] for s in acting]).reshape(-1, 2)
    arrows = ax.quiver(xs - 0.3 * vec[:, 0], ys - 0.3 * vec[:, 1], vec[:, 0], vec[:, 1], prob[acting],
                       cmap="viridis_r", clim=(0.0, 1.0), angles="xy", scale_units="xy", scale=1 / 0.6,
                       width=0.004, headwidth=4)
    bar = fig.colorbar(arrows, ax=ax, fraction=0.03, pad=0.01)
    bar.set_label("probability of the most likely move", fontsize=7)
    bar.ax.tick_params(labelsize=6)
    for s in np.flatnonzero(unseen) if unseen is not None else ():
        row, col = cells[s]
        ax.add_patch(plt.Rectangle((col + 0.05, row + 0.05), 0.9, 0.9, fill=False, edgecolor="tab:orange", lw=1.2))
    goal_cell = task.labels[int(np.flatnonzero(task.terminal)[0])] if task.terminal.any() else None
    for g in navmap.goals:  # other goals' names small in the cell corner, the task's goal in red
        if g.cell == goal_cell:
            ax.text(g.col + 0.5, g.row + 0.5, g.name, ha="center", va="center", fontsize=7, color="red",
                    fontweight="bold", bbox={"boxstyle": "round,pad=0.1", "fc": "white", "ec": "red", "lw": 0.5})
        else:
            ax.text(g.col + 0.5, g.row + 0.02, g.name, ha="center", va="top", fontsize=5, color="navy",
                    bbox={"boxstyle": "round,pad=0.05", "fc": "white", "ec": "none", "alpha": 0.7})
    handles = [Patch(facecolor=unit_rgb(KIND_COLOURS[k]), edgecolor="grey", label=name) for k, name in KIND_NAMES.items()]
    goal_name = next((g.name for g in navmap.goals if g.cell == goal_cell), None)
    handles += [Patch(facecolor="white", edgecolor="red", label=f"{goal_name or 'G'}: the task's goal (red)"),
                Patch(facecolor="white", edgecolor="navy", lw=0.5, label="other goals of the map (names in navy)")]
    if unseen is not None:
        handles.append(Patch(facecolor="none", edgecolor="tab:orange", lw=1.2,
                             label=f"abstract state the policy never saw ({int(np.count_nonzero(unseen))} cells)"))
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.005), ncol=(len(handles) + 1) // 2,
              fontsize=7, frameon=False)
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(title or f"{task.name}: most likely move in every cell", fontsize=8)
    fig.tight_layout()
    try:
        files.save_figure(fig, path, dpi=150)
    finally:
        plt.close(fig)
