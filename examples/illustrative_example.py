"""The illustrative example of Koga, Freire & Costa (2014), §IV-C, Figs. 3-5.

Plans π1 on source task 1, π2 on source task 2 (AbsProb-PI) and the generalized policy πg on
both at once (AbsProb-PI-multiple), then evaluates every policy exactly (eq. 3) on the two
source tasks and the two target tasks. Walk-through: docs/tutorial.md.

    python examples/illustrative_example.py [--figures DIR]

With ``--figures DIR`` it also draws the four tasks with each policy's most likely actions
(docs/figures/tutorial/ holds the drawings the tutorial shows).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from absprob.domains.terrain import TERRAIN, load_terrain
from absprob.planning import evaluate, optimal_values
from absprob.planning.absprob_pi import absprob_pi, absprob_pi_multiple
from absprob.tasks.compiled import Task, compile_task

TERRAINS = ("dirt", "sand", "grass", "rocks")
ARROW = {"north": "^", "east": ">", "south": "v", "west": "<"}


def main(figures: Path | None = None) -> None:
    names = ["task1", "task2", "task3", "task4"]
    for name in names:
        print(f"{name}:\n{load_terrain(name).draw()}\n")
    tasks = [compile_task(Task(name, "goal", gamma=0.95, domain_class="terrain")) for name in names]

    policies = {
        "pi1": absprob_pi(tasks[0]).policy,
        "pi2": absprob_pi(tasks[1]).policy,
        "pig": absprob_pi_multiple(tasks[:2]).policy,
    }

    print("pi(sigma, alpha) for alpha = north east south west; * = most likely action")
    for name, policy in policies.items():
        for terrain in TERRAINS:
            p = policy.probabilities(TERRAIN.parse_abstract(f"{terrain}(X0)"))
            best = TERRAIN.abstract_actions[int(np.argmax(p))]
            shown = "  ".join(f"{q:.3f}" for q in p)
            tie = "  (tie: uniform, never acted on)" if np.count_nonzero(p == p.max()) > 1 else ""
            print(f"  {name}  {terrain + '(X0)':10s} {shown}   * {best} {ARROW[best]}{tie}")
        print()

    print("W = b0 . V_pi (exact, eq. 3)")
    print(f"  {'':8s}" + "".join(f"{n:>9s}" for n in names))
    for name, policy in policies.items():
        print(f"  {name:8s}" + "".join(f"{evaluate(t, policy).W:9.4f}" for t in tasks))
    uniform = tasks[0].registry.action_mask() / len(TERRAIN.abstract_actions)
    print(f"  {'uniform':8s}" + "".join(f"{evaluate(t, uniform).W:9.4f}" for t in tasks))
    print(f"  {'W*':8s}" + "".join(f"{optimal_values(t)[1]:9.4f}" for t in tasks))
    if figures is not None:
        draw(names, policies, figures)


COLOURS = {"dirt": "#ffffff", "sand": "#f2dc9b", "grass": "#b5d99c", "rocks": "#8c8c8c"}
GREEK = {"pi1": "π1", "pi2": "π2", "pig": "πg"}  # file names stay ASCII, pictures say π
DELTA = {"north": (0, 0.3), "east": (0.3, 0), "south": (0, -0.3), "west": (-0.3, 0)}


def draw(names: list[str], policies: dict, folder: Path) -> None:
    """One figure per policy: the four tasks, cells coloured by terrain, thin walls thick,
    an arrow for the most likely action in every non-goal cell (as in the paper's Fig. 4)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D
    from matplotlib.patches import Patch

    folder.mkdir(parents=True, exist_ok=True)
    for label, policy in policies.items():
        fig, axes = plt.subplots(1, len(names), figsize=(3 * len(names), 2.2))
        for ax, name in zip(axes, names):
            tmap = load_terrain(name)
            for (r, c) in tmap.cells:
                y = tmap.height - 1 - r
                terrain = tmap.terrain((r, c))
                ax.add_patch(plt.Rectangle((c, y), 1, 1, facecolor=COLOURS[terrain], edgecolor="#cccccc"))
                for move, ((x0, y0), (x1, y1)) in enumerate((((0, 1), (1, 1)), ((1, 0), (1, 1)), ((0, 0), (1, 0)), ((0, 0), (0, 1)))):
                    if tmap.wall((r, c), move):
                        ax.plot([c + x0, c + x1], [y + y0, y + y1], color="black", lw=3)
                if (r, c) == tmap.goal:
                    ax.add_patch(plt.Circle((c + 0.5, y + 0.5), 0.25, fill=False, lw=2))
                    continue
                p = policy.probabilities(TERRAIN.parse_abstract(f"{terrain}(X0)"))
                dx, dy = DELTA[TERRAIN.abstract_actions[int(np.argmax(p))]]
                ax.arrow(c + 0.5 - dx / 2, y + 0.5 - dy / 2, dx, dy, head_width=0.12, length_includes_head=True)
            ax.set_xlim(-0.05, tmap.width + 0.05)
            ax.set_ylim(-0.05, tmap.height + 0.05)
            ax.set_aspect("equal")
            ax.axis("off")
            ax.set_title(name)
        handles = [Patch(facecolor=COLOURS[t], edgecolor="#888888", label=t) for t in TERRAINS]
        handles += [Line2D([], [], color="black", lw=3, label="wall"),
                    Line2D([], [], marker="o", color="black", fillstyle="none", lw=0, ms=9, label="goal"),
                    Line2D([], [], marker=r"$\rightarrow$", color="black", lw=0, ms=10, label="most likely action")]
        fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False,
                   bbox_to_anchor=(0.5, -0.12))
        fig.suptitle(f"most likely action of {GREEK.get(label, label)} in each cell", y=1.06)
        fig.savefig(folder / f"{label}.png", dpi=90, bbox_inches="tight")
        plt.close(fig)
        print(f"wrote {folder / f'{label}.png'}")


if __name__ == "__main__":
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--figures", type=Path, help="also draw the policies into this folder")
    main(parser.parse_args().figures)
