"""Stable-Baselines3 agents in MiniGrid's task with and without fv2006's generalized policy as
a prior (docs/minigrid.md, "Stable-Baselines3"): success rate from MiniGrid's start against
environment steps, the mean and a 95 % interval over seeds.

    PYTHONPATH=src python examples/sb3_minigrid.py

Needs the extras ``absprob[minigrid,sb3]``. Writes docs/minigrid/sb3-curves.png and
docs/minigrid/sb3-curves.json (every run's curve, the intervals, the command, the wall time,
the versions, the seeds and the settings). Two worker processes, one torch thread each.

* Knowledge: AbsProb-PI-multiple on fv2006's 20 sources (defaults, uniform fallback), a
  building MiniGrid never drew.
* The task: ``MiniGridNavigationEnv``'s default, MiniGrid's own: a layout per reset, MiniGrid's
  start, step limit and reward; one environment step is one compass move. Training episodes
  draw their layout uniformly from seeds 0-79; the evaluation runs one episode on each of the
  held-out layout seeds 80-99. No layout seed is 100 or more.
* What the agents see (``Sight``): the 11 abstract atoms and the 7x7 cells around the agent,
  north up, each marked wall, door or goal (one-hot), as the moves are compass moves. The
  abstract policy reads the ground state.
* The four agents: DQN; DQN with π-guidance (``PiGuidedDQN``, the paper's ψ0 = 1, v = 0.95);
  MaskablePPO with the environment's own mask (the moves the map allows); MaskablePPO with the
  abstract policy's mask (``AbstractPolicyGuide``: the moves the policy gives more than 0.05,
  the planner's ε, so the moves only ε-softness gives are left out; never opened).
* Settings, fixed before the run: MaskablePPO has rl-baselines3-zoo's MiniGrid PPO settings
  (n_steps 128, batch 64, 10 epochs, learning rate 2.5e-4, γ 0.99, GAE λ 0.95, clip 0.2, no
  entropy bonus) on 4 envs instead of the zoo's 8 and without its observation normalisation;
  DQN has SB3's defaults but for what its 1e6-step defaults do not fit in 12,000 steps: a
  buffer that keeps every step, learning from step 1,000, the target network copied every
  1,000 steps, ε falling from 1 to 0.05 over the first quarter.
* Evaluation every 2,000 steps (and before the first): one episode per held-out layout, the
  agent acting stochastically as rl-baselines3-zoo evaluates MiniGrid agents (MaskablePPO
  samples its policy within its mask; DQN takes its greedy move, or with probability 0.05 a
  uniform one). A success ends on the goal tile. The interval at each point is Student's t
  95 % interval over the 5 seeds' success rates (mean ± t · sd/√5), drawn clipped to [0, 1].
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field, replace
from importlib import metadata
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from joblib import Parallel, delayed
from scipy import stats

from absprob.envs.guidance import AbstractPolicyGuide
from absprob.envs.minigrid import MiniGridNavigationEnv
from absprob.planning import AbsProbPIConfig, absprob_pi_multiple
from absprob.support import files
from absprob.tasks.compiled import Task, compile_task
from absprob.tasks.policies import AbstractPolicy

ROOT = Path(__file__).resolve().parents[1]
METHODS = ("DQN", "DQN π-guided", "MaskablePPO", "MaskablePPO abstract mask")
PRIOR = {"DQN": "DQN π-guided", "MaskablePPO": "MaskablePPO abstract mask"}  # without -> with the prior
HELD_OUT = 100  # layout seeds from here on are never used (docs/decisions.md)
VERSIONS = ("absprob", "stable-baselines3", "sb3-contrib", "torch", "gymnasium", "minigrid", "numpy", "scipy")


@dataclass(frozen=True)
class Config:
    """The run, fixed before it was first made."""

    envs: tuple[str, ...] = ("MiniGrid-FourRooms-v0", "MiniGrid-MultiRoom-N2-S4-v0")
    """MiniGrid's FourRooms, and the MultiRoom an agent can learn within the budget: uniform moves
    already reach N2-S4's goal often, where they reached none of 100 N4-S5 layouts in a pilot
    (rl-baselines3-zoo lists N4-S5 as unsolved by PPO in 10^7 steps)."""
    seeds: tuple[int, ...] = (0, 1, 2, 3, 4)
    """Run seeds: SB3's seed (network, exploration) and the draws of the training layouts."""
    steps: int = 12_000
    """Environment steps (compass moves) per run."""
    eval_every: int = 2_000
    """Steps between evaluations."""
    train_layouts: tuple[int, ...] = tuple(range(80))
    """MiniGrid layout seeds of the training episodes (each reset draws one uniformly)."""
    eval_layouts: tuple[int, ...] = tuple(range(80, 100))
    """MiniGrid layout seeds of the evaluation: one episode each from MiniGrid's start."""
    min_probability: float = AbsProbPIConfig().epsilon
    """The abstract mask keeps the moves the policy gives more than this: the planner's ε (0.05),
    above the probability ε-softness alone gives a move."""
    eval_epsilon: float = 0.05
    """DQN's probability of a uniform move at evaluation (its final ε)."""
    psi0: float = 1.0
    """π-guidance's ψ0 (the paper's)."""
    v: float = 0.95
    """π-guidance's v (the paper's)."""
    ppo_envs: int = 4
    """MaskablePPO's environments (one DummyVecEnv)."""
    ppo: dict[str, Any] = field(default_factory=lambda: {
        "n_steps": 128, "batch_size": 64, "n_epochs": 10, "learning_rate": 2.5e-4, "gamma": 0.99,
        "gae_lambda": 0.95, "clip_range": 0.2, "ent_coef": 0.0})
    """MaskablePPO's arguments (rl-baselines3-zoo's MiniGrid settings)."""
    dqn: dict[str, Any] = field(default_factory=lambda: {
        "buffer_size": 12_000, "learning_starts": 1_000, "target_update_interval": 1_000,
        "exploration_fraction": 0.25})
    """DQN's arguments beside SB3's defaults (fitted to the 12,000 steps)."""
    workers: int = 2
    """Worker processes."""


class LayoutSeeds(gym.Wrapper):
    """Each reset draws the MiniGrid layout seed uniformly from ``layouts`` (its own generator,
    seeded with ``seed``); a seed given to reset is ignored (SB3 passes its own)."""

    def __init__(self, env: gym.Env, layouts: tuple[int, ...], seed: int):
        super().__init__(env)
        self.layouts = layouts
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        return self.env.reset(seed=int(self.rng.choice(self.layouts)), options=options)


class Sight(gym.ObservationWrapper):
    """The abstract atoms and the 7x7 cells around the agent, north up, each one-hot as a wall
    (lava too, and beyond the grid), a door or the goal tile (all 0: a free cell), read from
    MiniGrid's grid: one float vector, from ``MiniGridNavigationEnv(observation="atoms")``."""

    KINDS = {"wall": 1, "lava": 1, "door": 2, "goal": 3}

    def __init__(self, env: gym.Env, radius: int = 3):
        super().__init__(env)
        self.radius = radius
        side = 2 * radius + 1
        atoms: Any = env.observation_space
        self.observation_space = spaces.Box(0.0, 1.0, (atoms.n + 3 * side * side,), np.float32)
        self._layout: Any = None
        self._kinds = np.zeros((0, 0), dtype=np.int8)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        minigrid = self.env.unwrapped.minigrid
        if self.env.unwrapped.layout is not self._layout:  # a new layout: its cells once
            self._layout, r = self.env.unwrapped.layout, self.radius
            grid = minigrid.grid
            self._kinds = np.ones((grid.height + 2 * r, grid.width + 2 * r), dtype=np.int8)
            for x in range(grid.width):
                for y in range(grid.height):
                    obj = grid.get(x, y)
                    self._kinds[y + r, x + r] = 0 if obj is None else self.KINDS.get(obj.type, 0)
        x, y = (int(v) for v in minigrid.agent_pos)
        window = self._kinds[y:y + 2 * self.radius + 1, x:x + 2 * self.radius + 1]
        return np.concatenate([observation.astype(np.float32),
                               (window[..., None] == np.array([1, 2, 3])).ravel().astype(np.float32)])


def success(terminated: bool, info: dict[str, Any]) -> bool:
    return bool(terminated and not info["lava"])


def success_rate(model: Any, env: gym.Env, config: Config, rng: np.random.Generator) -> float:
    """One episode from MiniGrid's start on each evaluation layout, acting as the docstring says."""
    from sb3_contrib import MaskablePPO  # optional: absprob[sb3]

    wins = 0
    for k in config.eval_layouts:
        obs, _ = env.reset(seed=k)
        while True:
            if isinstance(model, MaskablePPO):
                mask = env.get_wrapper_attr("action_masks")()
                action = model.predict(obs, action_masks=mask, deterministic=False)[0]
            elif rng.random() < config.eval_epsilon:
                action = rng.integers(env.action_space.n)
            else:
                action = model.predict(obs, deterministic=True)[0]
            obs, _, terminated, truncated, info = env.step(int(action))
            if terminated or truncated:
                wins += success(terminated, info)
                break
    return wins / len(config.eval_layouts)


def curve_callback(evaluate: Any, every: int) -> Any:
    """An SB3 callback: the evaluation before the first step and every ``every`` steps, with
    the training episodes' successes between two evaluations."""
    from stable_baselines3.common.callbacks import BaseCallback  # optional: absprob[sb3]

    class Curve(BaseCallback):
        def __init__(self) -> None:
            super().__init__()
            self.points: list[dict[str, Any]] = []
            self.next = every
            self.episodes = self.wins = 0

        def _point(self) -> None:
            self.points.append({"step": int(self.num_timesteps), "success": evaluate(self.model),
                                "training_episodes": self.episodes, "training_successes": self.wins})
            self.episodes = self.wins = 0

        def _on_training_start(self) -> None:
            self._point()

        def _on_step(self) -> bool:
            for info, done in zip(self.locals["infos"], self.locals["dones"]):
                if done:
                    self.episodes += 1
                    self.wins += success(not info.get("TimeLimit.truncated", False), info)
            if self.num_timesteps >= self.next:
                self._point()
                self.next += every
            return True

    return Curve()


def make_envs(env_id: str, n: int) -> tuple[list[MiniGridNavigationEnv], MiniGridNavigationEnv]:
    """The training envs and the evaluation env of one (environment, method): made once and
    reused by its seeds, so each layout compiles once per process (27 ms on FourRooms); every
    run resets them with its own layout seeds."""
    make = lambda: MiniGridNavigationEnv(env_id, observation="atoms")
    return [make() for _ in range(n)], make()


def run(env_id: str, method: str, seed: int, policy: AbstractPolicy, config: Config,
        made: tuple[list[MiniGridNavigationEnv], MiniGridNavigationEnv]) -> list[dict[str, Any]]:
    """One learning run: its evaluation points."""
    from sb3_contrib import MaskablePPO  # optional: absprob[sb3]
    from stable_baselines3 import DQN
    from stable_baselines3.common.vec_env import DummyVecEnv

    from absprob.envs.sb3 import PiGuidedDQN

    prior = method in PRIOR.values()
    trains, evaluation = made

    def view(env: MiniGridNavigationEnv) -> gym.Env:
        return Sight(AbstractPolicyGuide(env, policy, config.min_probability) if prior else env)

    venv = DummyVecEnv([lambda env=env, i=i: LayoutSeeds(view(env), config.train_layouts, 1000 * seed + i)
                        for i, env in enumerate(trains)])
    if method.startswith("MaskablePPO"):
        model: Any = MaskablePPO("MlpPolicy", venv, seed=seed, device="cpu", **config.ppo)
    elif prior:
        model = PiGuidedDQN("MlpPolicy", venv, psi0=config.psi0, v=config.v, seed=seed, device="cpu", **config.dqn)
    else:
        model = DQN("MlpPolicy", venv, seed=seed, device="cpu", **config.dqn)
    rng = np.random.default_rng(seed)
    watched = view(evaluation)
    callback = curve_callback(lambda m: success_rate(m, watched, config, rng), config.eval_every)
    model.learn(config.steps, callback=callback)
    return callback.points


def runs(env_id: str, method: str, policy_data: dict[str, Any], config: Config) -> list[dict[str, Any]]:
    """Every seed of one (environment, method), in one worker."""
    import torch

    torch.set_num_threads(1)
    policy = AbstractPolicy.from_dict(policy_data)
    made = make_envs(env_id, config.ppo_envs if method.startswith("MaskablePPO") else 1)
    out = []
    for seed in config.seeds:
        began = time.perf_counter()
        points = run(env_id, method, seed, policy, config, made)
        out.append({"env": env_id, "method": method, "seed": seed, "seconds": time.perf_counter() - began,
                    "points": points})
        print(f"{env_id} {method} seed {seed}: {[p['success'] for p in points]}", flush=True)
    return out


def policy_alone(env_id: str, policy: AbstractPolicy, config: Config) -> list[float]:
    """The abstract policy acting by itself on the evaluation layouts, once per seed."""
    env = AbstractPolicyGuide(MiniGridNavigationEnv(env_id), policy)
    rates = []
    for seed in config.seeds:
        rng, wins = np.random.default_rng(seed), 0
        for k in config.eval_layouts:
            env.reset(seed=k)
            while True:
                p = env.move_distribution()
                _, _, terminated, truncated, info = env.step(int(rng.choice(len(p), p=p / p.sum())))
                if terminated or truncated:
                    wins += success(terminated, info)
                    break
        rates.append(wins / len(config.eval_layouts))
    return rates


def t_interval(values: list[float]) -> dict[str, float]:
    """Mean and Student's t 95 % interval over the seeds (the mean itself when they agree)."""
    x = np.asarray(values, dtype=float)
    mean, sem = float(x.mean()), float(x.std(ddof=1) / np.sqrt(len(x)))
    if sem == 0.0:
        return {"mean": mean, "low": mean, "high": mean}
    low, high = stats.t.interval(0.95, len(x) - 1, loc=mean, scale=sem)
    return {"mean": mean, "low": float(low), "high": float(high)}


def aggregate(results: list[dict[str, Any]], config: Config) -> dict[str, Any]:
    """Per environment and method, two curves with the mean and interval at every point: the
    evaluation's success rate, and the training episodes' (those that ended since the point
    before); the start, the mean over the run's evaluations, the end and the training episodes'
    mean over the run. Per environment and algorithm, the same for the difference with the prior
    minus without it, paired by seed."""
    curves, summary, differences = [], [], []
    evaluation, training = {}, {}
    for r in results:
        key = (r["env"], r["method"], r["seed"])
        evaluation[key] = [p["success"] for p in r["points"]]
        training[key] = [p["training_successes"] / p["training_episodes"] for p in r["points"][1:]]
    for env_id in config.envs:
        for method in METHODS:
            steps = {tuple(p["step"] for p in r["points"]) for r in results if (r["env"], r["method"]) == (env_id, method)}
            assert len(steps) == 1, f"{env_id} {method}: the seeds were evaluated at different steps"
            at = list(next(iter(steps)))
            evals = np.array([evaluation[env_id, method, seed] for seed in config.seeds])
            trains = np.array([training[env_id, method, seed] for seed in config.seeds])
            curves.append({"env": env_id, "method": method, "steps": at,
                           "points": [t_interval(list(column)) for column in evals.T],
                           "training_steps": at[1:], "training_points": [t_interval(list(c)) for c in trains.T]})
            summary.append({"env": env_id, "method": method, **_summary(evals, trains)})
        for plain, guided in PRIOR.items():
            pair = [np.array([table[env_id, guided, s] for s in config.seeds])
                    - np.array([table[env_id, plain, s] for s in config.seeds]) for table in (evaluation, training)]
            differences.append({"env": env_id, "with": guided, "without": plain, **_summary(*pair)})
    return {"curves": curves, "summary": summary, "differences": differences}


def _summary(evals: np.ndarray, trains: np.ndarray) -> dict[str, dict[str, float]]:
    return {"start": t_interval(list(evals[:, 0])), "mean": t_interval(list(evals.mean(axis=1))),
            "end": t_interval(list(evals[:, -1])), "training_mean": t_interval(list(trains.mean(axis=1)))}


def plot(data: dict[str, Any], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    config = data["settings"]
    envs = config["envs"]
    fig, axes = plt.subplots(len(envs), 2 * len(PRIOR), figsize=(17, 3.6 * len(envs)), squeeze=False, sharex=True,
                             sharey=True)
    for row, env_id in zip(axes, envs):
        alone = t_interval(data["policy_alone"][env_id])["mean"]
        panels = [(plain, guided, kind) for plain, guided in PRIOR.items() for kind in ("evaluation", "training")]
        for ax, (plain, guided, kind) in zip(row, panels):
            for method, colour in ((plain, "tab:blue"), (guided, "tab:orange")):
                curve = next(c for c in data["curves"] if (c["env"], c["method"]) == (env_id, method))
                steps, points = ((curve["steps"], curve["points"]) if kind == "evaluation"
                                 else (curve["training_steps"], curve["training_points"]))
                low = np.clip([p["low"] for p in points], 0, 1)
                high = np.clip([p["high"] for p in points], 0, 1)
                ax.plot(steps, [p["mean"] for p in points], color=colour, marker="o", markersize=3, label=method)
                ax.fill_between(steps, low, high, color=colour, alpha=0.25, linewidth=0)
            if kind == "evaluation":
                ax.axhline(alone, color="grey", linestyle=":", label="abstract policy alone")
                ax.set_title(f"{env_id}\n{plain}: held-out layouts, evaluated", fontsize=9)
            else:
                ax.set_title(f"{env_id}\n{plain}: training episodes (layouts 0-79)", fontsize=9)
            ax.set_ylim(-0.02, 1.02)
            ax.grid(alpha=0.3)
            ax.legend(loc="upper left", fontsize=7)
        row[0].set_ylabel("success rate from MiniGrid's start")
    for ax in axes[-1]:
        ax.set_xlabel("environment steps (compass moves)")
    n = len(config["seeds"])
    fig.suptitle(f"Evaluated: one episode on each held-out layout {config['eval_layouts'][0]}-"
                 f"{config['eval_layouts'][-1]} at each point; training: the episodes that ended since the point "
                 f"before. Mean over {n} seeds, band: Student's t 95 % interval", fontsize=10)
    fig.tight_layout()
    files.save_figure(fig, path, dpi=100)
    plt.close(fig)


def table(data: dict[str, Any]) -> str:
    """The markdown tables docs/minigrid.md quotes."""
    def cell(x: dict[str, float], signed: bool = False) -> str:
        """Mean [low, high]; a success rate's interval clipped to [0, 1], as the figure draws it."""
        f = "{:+.2f}" if signed else "{:.2f}"
        low, high = (x["low"], x["high"]) if signed else (max(x["low"], 0.0), min(x["high"], 1.0))
        return f"{f.format(x['mean'])} [{f.format(low)}, {f.format(high)}]"

    def columns(r: dict[str, Any], signed: bool = False) -> str:
        return " | ".join(cell(r[k], signed) for k in ("start", "mean", "end", "training_mean"))

    steps = f"{data['settings']['steps']:,}"
    head = f"| start | mean over the run | end ({steps} steps) | training episodes, mean over the run |"
    lines = [f"| env | agent {head}", "| --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['env']} | {r['method']} | {columns(r)} |" for r in data["summary"]]
    lines += ["", f"| env | with the prior minus without {head}", "| --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {r['env']} | {r['with']} − {r['without']} | {columns(r, True)} |" for r in data["differences"]]
    return "\n".join(lines)


def versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in VERSIONS:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    try:
        git = lambda *a: subprocess.run(["git", *a], cwd=ROOT, capture_output=True, text=True, check=True).stdout
        out["commit"] = git("rev-parse", "HEAD").strip()
        out["code changed since the commit"] = bool(git("status", "--porcelain", "--", "src", "examples").strip())
    except (OSError, subprocess.CalledProcessError):
        out["commit"] = "unknown"
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", type=Path, default=ROOT / "docs" / "minigrid" / "sb3-curves.json")
    parser.add_argument("--png", type=Path, default=ROOT / "docs" / "minigrid" / "sb3-curves.png")
    parser.add_argument("--steps", type=int, help="steps per run (a quick look; the committed run: the default)")
    parser.add_argument("--seeds", type=int, help="run seeds 0..N-1 (a quick look; the committed run: 5)")
    parser.add_argument("--eval-every", type=int, help="steps between evaluations (the committed run: 2,000)")
    parser.add_argument("--plot-only", action="store_true", help="draw --png again from --json, run nothing")
    args = parser.parse_args()
    if args.plot_only:
        data = json.loads(args.json.read_text(encoding="utf-8"))
        plot(data, args.png)
        print(table(data))
        return
    config = Config()
    if args.steps is not None:
        config = replace(config, steps=args.steps, dqn={**config.dqn, "buffer_size": args.steps})
    if args.seeds is not None:
        config = replace(config, seeds=tuple(range(args.seeds)))
    if args.eval_every is not None:
        config = replace(config, eval_every=args.eval_every)
    assert max(config.train_layouts + config.eval_layouts) < HELD_OUT, "layout seeds from 100 on are held out"
    assert not set(config.train_layouts) & set(config.eval_layouts), "the evaluation layouts are held out of training"
    began, load = time.perf_counter(), os.getloadavg()
    policy = absprob_pi_multiple([compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]).policy
    planned = time.perf_counter() - began
    jobs = [(env_id, method) for env_id in config.envs for method in METHODS]
    results = [r for batch in Parallel(n_jobs=config.workers)(
        delayed(runs)(env_id, method, policy.to_dict(), config) for env_id, method in jobs) for r in batch]
    data: dict[str, Any] = {
        "command": " ".join(["PYTHONPATH=src python examples/sb3_minigrid.py", *sys.argv[1:]]),
        "seconds": None, "planning_seconds": planned, "load_average_before": list(load),
        "cpus": os.cpu_count(), "versions": versions(), "settings": asdict(config),
        "interval": "Student's t 95 % over the seeds: mean ± t(0.975, n-1) · sd/√n (the mean when sd = 0)",
        "policy_alone": {env_id: policy_alone(env_id, policy, config) for env_id in config.envs},
        **aggregate(results, config), "runs": results}
    plot(data, args.png)
    data["seconds"] = time.perf_counter() - began  # the whole command but writing this file
    data["load_average_after"] = list(os.getloadavg())
    files.atomic_write(args.json, json.dumps(data, indent=1, ensure_ascii=False) + "\n")
    print(table(data))
    print(f"\n{data['seconds']:.0f} s ({planned:.0f} s planning the policy); load average before "
          f"{load[0]:.2f}, after {data['load_average_after'][0]:.2f}", file=sys.stderr)


if __name__ == "__main__":
    main()
