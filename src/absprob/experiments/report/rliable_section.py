"""The rliable measures of a transfer experiment in REPORT.md: the IQM of each method with its
interval, the performance profiles, and the probability of improvement of the generalized
policy over each other method, all of the normalised score c_K / (W*/γ) of each execution
(W*: the target's optimum, so 1 is the best expected gain on the target)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...domains import domain_source
from .. import kinds
from ..run.config import GENERALIZED, EvaluationConfig
from ..stats.inference import iqm_intervals, performance_profiles, probability_of_improvement
from ..claims.measures import FINAL, GAIN, Measures
from .rliable_figures import improvement_figure, iqm_figure, profile_figure
from ..run.runner import optimal_value

THRESHOLDS = np.linspace(0.0, 1.0, 21)
"""The thresholds τ of the performance profiles: the normalised score from 0 to the optimum in
steps of 0.05 (rliable evaluates every threshold in every resample: more cost seconds per method)."""
FIGURES = ("iqm", "profile", "improvement")


def scores(exp: Any, experiment: str, measures: Measures, gamma: float, existential: bool,
           domain: str = "navigation") -> dict[str, np.ndarray]:
    """Per method the runs x targets matrix of c_K / (W*/γ) (the executions of all orderings)."""
    source = domain_source(domain)

    def best_gain(map_name: str, goal: str, gamma: float, existential: bool) -> float:
        """W*/γ of a target: its best expected gain."""
        return float(optimal_value(map_name, goal, gamma, existential, source) / gamma)

    out = {}
    for m in exp.methods:
        nested = measures.nested(experiment, m, exp.n, list(exp.targets), GAIN, FINAL)
        out[m] = np.stack([np.concatenate(nested[t]) / best_gain(exp.map, t, gamma, existential)
                           for t in exp.targets], axis=1)
    return out


def rliable_section(exp: Any, experiment: str, title: str, measures: Measures, evaluation: EvaluationConfig,
                    figures: Path, gamma: float, existential: bool,
                    domain: str = "navigation") -> tuple[str, dict[str, Any]]:
    """The section's Markdown and its numbers (for summary.json)."""
    resampling = evaluation.resampling()
    matrix = scores(exp, experiment, measures, gamma, existential, domain)
    runs, tasks = next(iter(matrix.values())).shape
    iqm = iqm_intervals(matrix, resampling)
    profiles = performance_profiles(matrix, THRESHOLDS, resampling)
    stem = kinds.stem(experiment)
    paths = [iqm_figure(figures / f"{stem}_iqm.png", iqm, resampling, runs, tasks),
             profile_figure(figures / f"{stem}_profile.png", profiles, THRESHOLDS, resampling, runs, tasks)]
    improvement = {}
    if GENERALIZED in matrix and len(matrix) > 1:
        improvement = {m: probability_of_improvement(matrix[GENERALIZED], matrix[m], resampling)
                       for m in matrix if m != GENERALIZED}
        paths.append(improvement_figure(figures / f"{stem}_improvement.png", improvement, GENERALIZED, resampling,
                                        runs, tasks))
    table = "\n".join(f"| {m} | {v[0]:.3f} | [{v[1]:.3f}, {v[2]:.3f}] | "
                      + (f"{improvement[m][0]:.3f} [{improvement[m][1]:.3f}, {improvement[m][2]:.3f}]"
                         if m in improvement else "—") + " |" for m, v in iqm.items())
    text = (f"### {title}: rliable measures\n\n"
            f"The normalised score c_K / (W*/γ) of every execution ({runs} runs x {tasks} targets; W* the target's "
            "optimum): the interquartile mean (IQM), the performance profile, and the probability that a run of the "
            "generalized policy scores above a run of each other method on a target, with rliable's stratified "
            f"bootstrap ({resampling.resamples:,} resamples, seed {resampling.seed}, {100 * resampling.level:g} % "
            "percentile intervals; the targets are kept, so these intervals treat them as fixed).\n\n"
            "| method | IQM | interval | P(generalized > method) |\n| --- | --- | --- | --- |\n" + table + "\n\n"
            + "\n".join(f"![{p.stem}](figures/{p.name})" for p in paths) + "\n")
    numbers = {"iqm": {m: list(v) for m, v in iqm.items()},
               "improvement": {m: list(v) for m, v in improvement.items()}}
    return text, numbers
