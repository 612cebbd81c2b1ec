"""``absprob learn``: learn a target task with PRQ-learning (paper Fig. 7) reusing a policy
or a library through π-guidance (Fig. 6), or with plain Q-learning (no transfer).

Prints the paper's score, the cumulative average c_k = (1/k) Σ_{i<=k} gain_i (mean over
executions with its 95% Student-t interval, cut to [0, 1], the range of a gain) at a few
episodes, and the exact W of the final greedy policy (greedy w.r.t. Q, ties split
uniformly) beside the optimum W*. Two scales: W (paper eq. 3) = E[γ^t]; a gain Σ γ^h r_h
is γ^(t-1) = W/γ, so c_k is compared with W*/γ, the best expected gain.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import time
from dataclasses import asdict, fields

from typing import TYPE_CHECKING, NamedTuple

from ..support import files
from ..support.checks import LIMITS as RANGES
from ..support.checks import BYTES_PER_EPISODE, STEP_SECONDS, check_memory, check_options, check_work, integer, number
from ..errors import ParameterError
from ..tasks.fallback_names import FALLBACKS
from ..learning.config import REUSE_SCORES, SELECTORS, TIES, LearningConfig
from . import add_domain_options, add_memory_option, check_compile, chosen_domain
import dataclasses
from ..domains.navigation.recorded_map import map_for, recorded_map

if TYPE_CHECKING:  # the heavy modules are imported when a command runs: a fast --help
    import numpy as np

    from ..learning import LearningResult
    from ..planning.fallback import Coverage
    from ..tasks.compiled import CompiledTask
    from ..tasks.policies import AbstractPolicy

ORDER = 40
GAIN_RANGE = (0.0, 1.0)  # a gain Σ γ^h r_h with rewards in {0, 1} reaching the goal once
CHECKPOINTS = (1, 10, 100, 1000)
LIMITS = {name: RANGES[name] for name in ("executions", "episodes", "horizon", "seed", "threads")}
OPTION_HELP = {
    "episodes": "K, episodes per execution",
    "horizon": "H, the most steps of an episode",
    "mu": "μ, Q-learning step size in [0, 1]",
    "gamma": "γ, discount in (0, 1)",
    "epsilon": "ε of ε-greedy, in [0, 1]",
    "psi0": "ψ0, first-step probability of following the reused policy, in [0, 1]",
    "v": "v, per-step decay of ψ, in [0, 1]",
    "tau0": "τ0, initial softmax temperature of the policy choice",
    "delta_tau": "Δτ >= 0, increase of τ per episode",
    "ties": "tie rule of the greedy move: random or first (lowest move index)",
    "reuse_score": "what W_k averages: discounted (the gain), average (reward per step) or undiscounted",
    "q_init": "initial value of every Q entry",
    "count_bonus": "β >= 0 of the count-based exploration bonus β/√n(s, a) in the Q update (0: none)",
    "selector": "policy choice of PRQ-learning: softmax (the paper's τ schedule), ucb (UCB1) or thompson",
    "ucb_c": "c >= 0 of UCB1's bonus c·sqrt(2 ln t / U_k) (--selector ucb)",
    "thompson_sd": "σ > 0 of Thompson sampling's prior N(0.5, σ²) and noise (--selector thompson)",
}
CHOICES = {"ties": TIES, "reuse_score": REUSE_SCORES, "selector": SELECTORS}


def register(subparsers) -> None:
    p = subparsers.add_parser("learn", help="learn a target task: PRQ-learning with a policy or library, or no transfer",
                              description=__doc__.replace("``", ""), formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--map", default=None,
                   help="shipped map name or map file (default: the map the --policy or --library was planned on, "
                        "else fv2006)")
    p.add_argument("--goal", required=True, help="goal name on the map (the target task)")
    source = p.add_mutually_exclusive_group()
    source.add_argument("--policy", metavar="FILE", help="reuse one abstract policy (e.g. the generalized policy)")
    source.add_argument("--library", metavar="FILE", help="reuse a policy library (PRQ-learning chooses among them)")
    p.add_argument("--fallback", choices=FALLBACKS,
                   help="fallback of the reused policies in abstract states they never saw (default: each file's)")
    p.add_argument("--executions", type=integer, default=10, help="independent learning runs (default 10)")
    p.add_argument("--seed", type=integer, default=0, help="seed of all executions (default 0)")
    p.add_argument("--threads", type=integer, help="worker threads (default: all); results do not depend on it")
    defaults = LearningConfig()
    for f in fields(LearningConfig):
        kind = integer if f.name in ("episodes", "horizon") else str if f.name in CHOICES else number
        p.add_argument(f"--{f.name.replace('_', '-')}", dest=f.name, type=kind, default=getattr(defaults, f.name),
                       choices=CHOICES.get(f.name), help=f"{OPTION_HELP[f.name]} (default {getattr(defaults, f.name)})")
    p.add_argument("--save", metavar="FILE.npz", help="write the per-episode arrays (numpy .npz)")
    p.add_argument("--png", metavar="FILE.png", help="write the learning curve with its 95%% confidence band")
    p.add_argument("--json", action="store_true", help="print only one JSON object with the summary")
    p.add_argument("--allow-long", action="store_true",
                   help="run even when the work is estimated beyond an hour (docs/experiments.md)")
    add_domain_options(p)
    add_memory_option(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    check_options(args, LIMITS)
    check_memory(args.executions * args.episodes * BYTES_PER_EPISODE, f"--executions {args.executions} x --episodes {args.episodes}")
    map_note = _choose_map(args)
    # at most every episode runs its whole horizon; the executions spread over the threads
    workers = min(args.executions, args.threads or os.cpu_count() or 1)
    check_work(args.executions * args.episodes * args.horizon * STEP_SECONDS,
               f"--executions {args.executions} x --episodes {args.episodes} x --horizon {args.horizon}",
               args.allow_long, workers)
    config = LearningConfig(**{f.name: getattr(args, f.name) for f in fields(LearningConfig)})
    _check_outputs(args)
    policies, source = _policies(args)
    if args.fallback:
        policies = [p.with_fallback(args.fallback) for p in policies]
    task, covered = _target_task(args, config, policies)
    result, seconds = _learn(task, policies, config, args)
    scores = _scores(task, result)
    if args.save:
        _save(args.save, result, scores, source)
    if args.png:
        _plot(args.png, scores.c, scores.W_star / task.gamma, f"{task.name}: {source}", args.executions, task.gamma)
    if args.json:
        print(json.dumps(_summary(scores, config.episodes, policies, covered)))
        return 0
    print(f"task {task.name}: map {args.map}{map_note}, goal {args.goal}")
    print(f"{source}; {_plural(args.executions, 'execution')} x {_plural(config.episodes, 'episode')}, seed {args.seed}")
    for k, (policy, line) in enumerate(zip(policies, covered)):
        print(f"{_member(k, policy) + ': ' if len(covered) > 1 else ''}{line}")
    steps = int(result.steps.sum())
    print(f"{steps} steps in {seconds:.2f} s ({steps / max(seconds, 1e-9) / 1e6:.1f} M steps/s)")
    _print_scores(scores, config.episodes, task.gamma)
    for name in ("save", "png"):
        if getattr(args, name):
            print(f"{'arrays' if name == 'save' else 'learning curve'} written to {getattr(args, name)}")
    return 0


def _choose_map(args: argparse.Namespace) -> str:
    """Set args.domain and args.map (the policy's own map unless --map is given); for a
    navigation map, refuse compiling it past the memory bound before it is parsed. Returns the
    note on where the map came from, for the report."""
    args.domain = chosen_domain(args)  # a policy of another class than the task's is refused below
    if args.domain == "navigation":
        args.map, origin = map_for(args.map, args.policy or args.library)  # the policy's own map by default
        check_compile(args, extra_bytes=args.executions * args.episodes * BYTES_PER_EPISODE,
                      extra_per_cell=args.executions * 4 * 8)  # first of all; 4 moves: a Q table per execution
    else:  # another class's problems: no map file to weigh, a name its loader reads
        args.map, origin = _class_map(args)
    return {"given": "", "default": " (the default map; choose another with --map)",
            "recorded": f" (the map {args.policy or args.library} was planned on; choose another with --map)"}[origin]


def _check_outputs(args: argparse.Namespace) -> None:
    """Refuse --save and --png files that cannot be written, named as numpy and matplotlib
    will write them (args.save and args.png get the suffixes they add when missing)."""
    for name in ("save", "png"):  # a device, FIFO or link named as given is refused, not suffixed
        value = getattr(args, name)
        if value is not None and os.path.lexists(value) and not os.path.isdir(value):
            files.check_writable(value, f"--{name}")
    # numpy and matplotlib add these suffixes when missing: name the files they will write
    if args.save and not args.save.endswith(".npz") and not os.path.isdir(args.save):
        args.save += ".npz"
    if args.png and not os.path.splitext(args.png)[1] and not os.path.isdir(args.png):
        args.png += ".png"
    for name in ("save", "png"):
        if getattr(args, name) is not None:
            files.check_writable(getattr(args, name), f"--{name}")
    if args.png:
        files.check_picture_format(args.png, "--png")


def _target_task(args: argparse.Namespace, config: LearningConfig,
                 policies: list[AbstractPolicy]) -> tuple[CompiledTask, list[Coverage]]:
    """The target task compiled (under the policies' reading) with its Q tables checked against
    the memory bound, and each policy checked against it and its coverage of it."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..learning.compiled_policies import check_policy
    from ..planning.fallback import coverage
    from ..tasks.compiled import Task, compile_task

    existential = policies[0].existential if policies else False
    task = compile_task(Task(args.map, args.goal, config.gamma, domain_class=args.domain), existential=existential)
    check_memory(args.executions * (args.episodes * BYTES_PER_EPISODE + task.n_states * task.n_moves * 8),
                 f"--executions {args.executions} x --episodes {args.episodes} on {task.name}")
    for k, policy in enumerate(policies):
        check_policy(policy, task, k)  # before the coverage: its message names the policy
    return task, [coverage(p, task) for p in policies]


def _learn(task: CompiledTask, policies: list[AbstractPolicy], config: LearningConfig,
           args: argparse.Namespace) -> tuple[LearningResult, float]:
    """PRQ-learning (or Q-learning without policies) over the executions, and its time in seconds."""

    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..learning import run_learning
    from ..learning.warmup import prepare_kernels

    # compile (or load) the kernels first, with the real argument types: not part of the rate
    prepare_kernels(lambda: run_learning(task, policies, dataclasses.replace(config, episodes=1), 1, 0, 1))
    start = time.perf_counter()
    result = run_learning(task, policies, config, args.executions, args.seed, args.threads)
    return result, time.perf_counter() - start


class _Scores(NamedTuple):
    """How well the executions learned the target task."""

    c: np.ndarray
    """c_k [executions, episodes]: the cumulative average of the episode gains."""
    W: np.ndarray
    """The exact W of each execution's final greedy policy."""
    W_star: float
    """The task's optimum W*."""


def _scores(task: CompiledTask, result: LearningResult) -> _Scores:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import numpy as np

    from ..experiments.stats.statistics import cumulative_average
    from ..planning.evaluation import evaluate_ground_policy, optimal_values

    c = cumulative_average(result.gains)
    W = np.array([evaluate_ground_policy(task, P).W for P in result.greedy_move_probabilities()])
    _, W_star = optimal_values(task)
    return _Scores(c, W, W_star)


def _summary(scores: _Scores, K: int, policies: list[AbstractPolicy], covered: list[Coverage]) -> dict:
    """The --json object."""
    c = scores.c
    return {
        "c10": _ci(c, 10) if K >= 10 else None,
        "c100": _ci(c, 100) if K >= 100 else None,
        "c_last": _ci(c, K),
        "W": float(scores.W.mean()),
        "W_star": scores.W_star,
        "coverage": [{"member": k, "source_tasks": p.metadata.get("source_tasks"), **asdict(c)}
                     for k, (p, c) in enumerate(zip(policies, covered))],
    }


def _print_scores(scores: _Scores, K: int, gamma: float) -> None:
    """c_k at the checkpoints, then the final greedy policy's W beside W*."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..experiments.stats.statistics import mean_ci

    c, W, W_star = scores
    print("cumulative average c_k of the episode gains Σ γ^h r_h (gain scale; mean over executions, "
          "95% CI cut to [0, 1]):")
    for k in sorted({k for k in CHECKPOINTS if k <= K} | {K}):
        ci = _ci(c, k)
        print(f"  k = {k:>6}: {ci['mean']:.4f}  [{_fmt(ci['lo'])}, {_fmt(ci['hi'])}]")
    _, lo, hi = mean_ci(W)
    lo, hi = _clip(lo), _clip(hi)
    print(f"best expected gain W*/γ = {W_star / gamma:.4f} (the scale of c_k; no horizon limit)")
    print(f"final greedy policy (W scale, eq. 3: W = γ · expected gain): W = {W.mean():.4f}  "
          f"[{_fmt(lo)}, {_fmt(hi)}]   W* = {W_star:.4f} ({100 * W.mean() / W_star:.1f}% of W*)")


def _class_map(args) -> tuple[str, str]:
    """--map of another domain class, else the problem the policy file was planned on."""
    if args.map is not None:
        return args.map, "given"
    recorded = recorded_map(args.policy or args.library) if (args.policy or args.library) else None
    if recorded is None:
        raise ParameterError(f"--map is needed: name a problem of the domain class {args.domain!r}")
    return recorded, "recorded"


def _policies(args) -> tuple[list[AbstractPolicy], str]:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..tasks.policies import load_library

    if args.policy:
        return load_library(args.policy), f"PRQ-learning with policy {args.policy}"
    if args.library:
        library = load_library(args.library)
        return library, f"PRQ-learning with library {args.library} ({len(library)} policies)"
    return [], "no transfer (Q-learning)"


def _member(k: int, policy: AbstractPolicy) -> str:
    """"member 0 (fv2006:S1, fv2006:S2)": the index ``absprob library show`` and ``--member`` use."""
    sources = policy.metadata.get("source_tasks")
    if isinstance(sources, list) and sources and all(isinstance(s, str) for s in sources):
        return f"member {k} ({', '.join(sources)})"
    return f"member {k}"


def _ci(c: np.ndarray, k: int) -> dict[str, float | None]:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..experiments.stats.statistics import mean_ci

    mean, lo, hi = mean_ci(c[:, k - 1])
    return {"mean": float(mean), "lo": _finite(_clip(lo)), "hi": _finite(_clip(hi))}


def _clip(x):
    """A t interval of a mean of gains cut to the gains' range [0, 1]: the true mean lies in
    it, so cutting never loses coverage (docs/decisions.md)."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import numpy as np

    return np.clip(x, *GAIN_RANGE)


def _plural(n: int, word: str) -> str:
    return f"{n} {word}{'' if n == 1 else 's'}"


def _finite(x) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None  # one execution: no interval (JSON has no NaN)


def _fmt(x) -> str:
    return "n/a" if x is None or not math.isfinite(float(x)) else f"{float(x):.4f}"


def _save(path: str, result: LearningResult, scores: _Scores, source: str) -> None:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import numpy as np

    c, W, W_star = scores

    files.atomic_write(path, lambda f: np.savez_compressed(
        f, **result.arrays(), cumulative_average=c,
        W_greedy=W, W_star=np.float64(W_star),
        task=np.str_(result.task_name), source=np.str_(source), seed=np.int64(result.seed),
        config=np.str_(json.dumps(result.config.to_dict())),
    ))


def _plot(path: str, c: np.ndarray, best_gain: float, title: str, executions: int, gamma: float) -> None:
    """``best_gain`` = W*/γ: the gain of an episode is γ^(t-1) where W = E[γ^t] (docs/decisions.md)."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import matplotlib
    import numpy as np

    from ..experiments.stats.statistics import mean_ci

    matplotlib.use("Agg")
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import matplotlib.pyplot as plt

    from ..experiments.report.figures import log_episode_axis

    mean, lo, hi = mean_ci(c)
    lo, hi = _clip(lo), _clip(hi)
    k = np.arange(1, c.shape[1] + 1)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    ax.plot(k, mean, label=f"mean c_k over {_plural(executions, 'execution')}")
    if executions > 1:
        ax.fill_between(k, lo, hi, alpha=0.3, label=f"95% confidence band (Student t over {executions} executions)")
    ax.axhline(best_gain, color="grey", linestyle="--", linewidth=1,
               label=f"W*/γ = {best_gain:.3f}: best expected gain (W* = {best_gain * gamma:.3f} on the W scale)")
    log_episode_axis(ax, c.shape[1])
    ax.set_ylabel("c_k: mean discounted gain Σ γ^h r_h of episodes 1..k", fontsize=9)
    ax.set_title(title, fontsize=9)
    ax.legend(loc="best", fontsize=8)
    fig.tight_layout()
    try:
        files.save_figure(fig, path, dpi=110)
    finally:
        plt.close(fig)
