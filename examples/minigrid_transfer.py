"""fv2006's generalized policy against plain Q-learning, learning in MiniGrid itself
(docs/minigrid.md): PolicyGuidedQAgent on MiniGridNavigationEnv, counted in MiniGrid
episodes and scored by MiniGrid's own reward.

    PYTHONPATH=src python examples/minigrid_transfer.py --out docs/minigrid

Knowledge: AbsProb-PI-multiple on the 20 sources of fv2006 (defaults, uniform fallback).
Per environment, method and seed: the layout of that seed (fixed for the run), the agent
seeded with it, episode k reset with seed k from a start cell uniform over the free cells
(``start="uniform"``), not MiniGrid's start. Writes ``curves.csv`` (one row per episode), ``summary.csv`` and
``curves.png`` into ``--out``. Needs the extra ``absprob[minigrid]``; about 2 minutes on a
loaded 2-core machine (planning the policy is half of it).
"""

from __future__ import annotations

import argparse
import csv
import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from absprob.support import files
from absprob.envs.agents import PolicyGuidedQAgent
from absprob.envs.minigrid import MiniGridNavigationEnv
from absprob.planning import absprob_pi_multiple
from absprob.tasks.compiled import Task, compile_task

METHODS = ("Q-learning", "PRQ fv2006 generalized")


@dataclass(frozen=True)
class Config:
    """The run, fixed before it was first made."""

    envs: tuple[str, ...] = ("MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N6-v0")
    """MiniGrid environments, each at its own max_steps (FourRooms 100, MultiRoom-N6 120)."""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """Layout seed and agent seed of each run."""
    episodes: int = 500
    """MiniGrid episodes per run."""
    window: int = 25
    """Episodes per point of the plotted curve (a moving mean)."""
    early: int = 50
    """The summary's first episodes."""
    late: int = 100
    """The summary's last episodes."""


def run(env_id: str, seed: int, policies: list, config: Config) -> list[tuple[float, int]]:
    """(MiniGrid return, MiniGrid steps) of every episode of one learning run."""
    env = MiniGridNavigationEnv(env_id, layout_seed=seed, start="uniform")  # the setting of the committed curves
    agent = PolicyGuidedQAgent(env.task, policies, seed=seed)
    out = []
    for k in range(config.episodes):
        obs, info = env.reset(seed=k)
        total = 0.0
        while True:
            action = agent.act(obs)
            next_obs, reward, terminated, truncated, info = env.step(action)
            agent.update(obs, action, reward, next_obs, terminated)
            obs, total = next_obs, total + reward
            if terminated or truncated:
                agent.end_episode()
                break
        out.append((total, info["step_count"]))
    return out


def summary(rows: list[dict], config: Config) -> list[dict]:
    """Per environment and method: the mean over seeds of the mean return of the first
    ``early`` and the last ``late`` episodes, and the seeds' range of the latter."""
    table = []
    for env_id in config.envs:
        for method in METHODS:
            early, late = [], []
            for seed in config.seeds:
                r = np.array([float(x["return"]) for x in rows
                              if x["env"] == env_id and x["method"] == method and int(x["seed"]) == seed])
                early.append(r[:config.early].mean())
                late.append(r[-config.late:].mean())
            table.append({"env": env_id, "method": method, "seeds": len(config.seeds),
                          f"mean return, episodes 1-{config.early}": f"{np.mean(early):.3f}",
                          f"mean return, last {config.late}": f"{np.mean(late):.3f}",
                          "last, lowest seed": f"{min(late):.3f}", "last, highest seed": f"{max(late):.3f}"})
    return table


def _csv(rows: list[dict]) -> str:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def plot(rows: list[dict], config: Config, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(config.envs), figsize=(5 * len(config.envs), 3.6), squeeze=False)
    kernel = np.ones(config.window) / config.window
    for ax, env_id in zip(axes[0], config.envs):
        for method in METHODS:
            curves = np.array([[float(x["return"]) for x in rows
                                if x["env"] == env_id and x["method"] == method and int(x["seed"]) == seed]
                               for seed in config.seeds])
            smooth = np.array([np.convolve(c, kernel, mode="valid") for c in curves])
            episodes = np.arange(config.window, config.episodes + 1)
            line, = ax.plot(episodes, smooth.mean(axis=0), label=method)
            ax.fill_between(episodes, smooth.min(axis=0), smooth.max(axis=0), color=line.get_color(), alpha=0.2)
        ax.set_title(env_id)
        ax.set_xlabel("MiniGrid episode")
        ax.set_ylabel(f"MiniGrid return (mean of {config.window} episodes)")
        ax.set_ylim(0, 1)
    axes[0][0].legend(loc="upper left", fontsize=8)
    fig.suptitle(f"mean over {len(config.seeds)} seeds; band: lowest to highest seed", fontsize=9)
    fig.tight_layout()
    files.save_figure(fig, path, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("minigrid-curves"), help="output folder")
    args = parser.parse_args()
    config = Config()
    args.out.mkdir(parents=True, exist_ok=True)
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    generalized = absprob_pi_multiple(sources).policy
    rows = []
    for env_id in config.envs:
        for method, policies in zip(METHODS, ([], [generalized])):
            for seed in config.seeds:
                for k, (ret, steps) in enumerate(run(env_id, seed, policies, config)):
                    rows.append({"env": env_id, "method": method, "seed": seed, "episode": k + 1,
                                 "return": f"{ret:.6f}", "minigrid_steps": steps})
                print(f"{env_id} {method} seed {seed} done", flush=True)
    files.atomic_write(args.out / "curves.csv", _csv(rows))
    table = summary(rows, config)
    files.atomic_write(args.out / "summary.csv", _csv(table))
    plot(rows, config, args.out / "curves.png")
    print("\n| " + " | ".join(table[0]) + " |\n" + "| --- " * len(table[0]) + "|")
    for row in table:
        print("| " + " | ".join(str(v) for v in row.values()) + " |")


if __name__ == "__main__":
    main()
