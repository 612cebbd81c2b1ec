"""Tuning of the exploration baselines on the SOURCE tasks only, with one budget for each.

Each baseline without transfer has one parameter and the same budget: ``GRID_SIZE`` values,
each run for ``EXECUTIONS`` executions of K episodes on every source task of
``[knowledge] sources`` (never a target task), and the value of the highest mean c_K over the
sources is chosen (the score the experiments report; a tie goes to the first value of the
grid). The grids, the budget and the rule were fixed before any run (docs/decisions.md):

* ``count_bonus``: β of the bonus β/√n(s, a) (Q starting at β/(1 - γ)), on a decade grid
  0.001, 0.01, 0.1, 1;
* ``optimistic``: the initial value of every Q entry, 0.25, 0.5, 0.75, 1 (1 is the largest any
  Q can hold here: the only reward is 1 on arriving at the goal, which ends the episode).

Run: ``python -m absprob.experiments.studies.tuning --out FILE.json`` (``--scale``, ``--config`` as
``absprob reproduce``). Every execution's seed derives from the root seed and its identity.
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass

import numpy as np

from ...support import files
from ...errors import AbsprobError
from ...learning import LearningConfig, run_learning
from ..run.cells import derived_seed
from ..run.config import COUNT_BONUS, OPTIMISTIC, BaselinesConfig, ReproductionConfig, load_config, scale_config
from ..methods import Method
from ..run.runner import compiled
from ..stats.statistics import cumulative_average

GRIDS = {COUNT_BONUS: (0.001, 0.01, 0.1, 1.0), OPTIMISTIC: (0.25, 0.5, 0.75, 1.0)}
GRID_SIZE = 4
EXECUTIONS = 10
"""Executions per grid value and source task: the budget, equal for every baseline."""
FIELDS = {COUNT_BONUS: "count_beta", OPTIMISTIC: "optimistic_q_init"}
"""The [baselines] key each tuning sets."""
assert all(len(g) == GRID_SIZE for g in GRIDS.values())


@dataclass(frozen=True)
class Tuning:
    """One baseline's grid, the mean c_K over the sources per value, and the value chosen."""

    method: str
    grid: tuple[float, ...]
    scores: tuple[float, ...]
    chosen: float


def source_score(config: ReproductionConfig, learning: LearningConfig, label: str, threads: int | None = None) -> float:
    """The mean over the source tasks of c_K, ``EXECUTIONS`` executions each, without transfer."""
    k, finals = config.knowledge, []
    for source in k.sources:
        task = compiled(k.map, source, learning.gamma, k.existential)
        seed = derived_seed(config.seed, f"tuning/{label}/{source}")
        result = run_learning(task, None, learning, executions=EXECUTIONS, seed=seed, threads=threads)
        finals.append(cumulative_average(result.gains, axis=1)[:, -1].mean())
    return float(np.mean(finals))


def tune(config: ReproductionConfig, method: str, threads: int | None = None) -> Tuning:
    """Score every value of ``method``'s grid on the source tasks; choose the best."""
    scores = []
    for value in GRIDS[method]:
        learning = Method(method, method).learning(config.learning, BaselinesConfig(count_beta=value, optimistic_q_init=value))
        scores.append(source_score(config, learning, f"{method}/{value!r}", threads))
    best = max(range(GRID_SIZE), key=lambda i: (scores[i], -i))
    return Tuning(method, GRIDS[method], tuple(scores), GRIDS[method][best])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m absprob.experiments.studies.tuning", description=__doc__)
    parser.add_argument("--out", required=True, help="the JSON file of the grids, scores and chosen values")
    parser.add_argument("--scale", choices=("quick", "paper"), default="paper")
    parser.add_argument("--config", help="a reproduction configuration (TOML); its sources and learning apply")
    parser.add_argument("--threads", type=int, help="numba threads (results do not depend on it)")
    args = parser.parse_args(argv)
    try:
        files.check_writable(args.out, "--out")
        config = load_config(args.config, scale_config(args.scale)) if args.config else scale_config(args.scale)
        results = [tune(config, m, args.threads) for m in GRIDS]
        reference = source_score(config, config.learning, "no_transfer", args.threads)
    except AbsprobError as e:
        print(f"absprob: error: {e}", file=sys.stderr)
        return 2
    data = {"sources": list(config.knowledge.sources), "map": config.knowledge.map, "executions": EXECUTIONS,
            "episodes": config.learning.episodes, "rule": "highest mean c_K over the sources; ties: the first value",
            "no_transfer_score": reference,
            "tunings": [{"method": t.method, "key": f"baselines.{FIELDS[t.method]}", "grid": list(t.grid),
                         "scores": list(t.scores), "chosen": t.chosen} for t in results]}
    files.atomic_write(args.out, json.dumps(data, indent=1) + "\n")
    print(f"no_transfer (for reference, not tuned): {reference:.4f}")
    for t in results:
        print(f"{t.method}: " + ", ".join(f"{v:g} -> {s:.4f}" for v, s in zip(t.grid, t.scores)) + f"; chosen {t.chosen:g}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
