"""Effects of a full factorial design on a per-target quantity (main effects, two-way
interactions), with random-effects intervals.

A design is every combination of the levels of its factors; the first level of each factor is
the reference (the paper's level). A two-level factor's main effect is the usual ±1 contrast,
the mean of the quantity over the design points at its second level minus the mean over those
at its first; a factor of more levels has one such contrast per further level (that level
against the reference, averaged over all the other factors). The two-way interaction of levels
(a, b) of factors (A, B) is the ±1 contrast of the product code x_A·x_B over the points whose A
is the reference or a and whose B is the reference or b: half the difference between A's
effect at B = b and at B = reference, the usual definition.

Each effect is a fixed weighted sum over the design points, so it is computed per target (and
per library ordering when every point has the same orderings), and its interval comes from the
hierarchical bootstrap of :mod:`.inference` over the per-target contrasts: targets (then
orderings) are the random effects.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Mapping, Sequence

import numpy as np

from ...errors import ParameterError
from .inference import Estimate, Nested, Resampling, hierarchical_mean


@dataclass(frozen=True)
class Effect:
    """One main effect (``factors`` of length 1) or two-way interaction (length 2): the factors,
    the non-reference level of each, the weight of every design point and the estimate."""

    factors: tuple[str, ...]
    levels: tuple[str, ...]
    weights: np.ndarray
    estimate: Estimate

    @property
    def name(self) -> str:
        return " × ".join(f"{f}={v}" for f, v in zip(self.factors, self.levels))


def design(levels: Mapping[str, Sequence[str]]) -> list[dict[str, str]]:
    """Every combination of the levels, the last factor varying fastest (itertools.product)."""
    if len(levels) < 1:
        raise ParameterError("a factorial design needs at least one factor")
    for factor, values in levels.items():
        if len(values) < 2:
            raise ParameterError(f"--factorial {factor}: needs two or more levels, got {len(values)}")
        if len(set(values)) != len(values):
            raise ParameterError(f"--factorial {factor}: a level is given twice")
    names = list(levels)
    return [dict(zip(names, combo)) for combo in itertools.product(*(levels[f] for f in names))]


def design_matrix(levels: Mapping[str, Sequence[str]]) -> np.ndarray:
    """Design points x factors, each entry the index of the point's level (0 = reference)."""
    return np.array([[list(levels[f]).index(p[f]) for f in levels] for p in design(levels)], dtype=int)


def contrast_weights(levels: Mapping[str, Sequence[str]]) -> list[tuple[tuple[str, ...], tuple[str, ...], np.ndarray]]:
    """(factors, levels, weight per design point) of every main effect then every two-way
    interaction; each weight vector sums to zero and applied to the points' values gives the
    effect."""
    x = design_matrix(levels)
    names = list(levels)
    out: list[tuple[tuple[str, ...], tuple[str, ...], np.ndarray]] = []
    for i, f in enumerate(names):
        for j in range(1, len(levels[f])):
            code = np.where(x[:, i] == j, 1.0, np.where(x[:, i] == 0, -1.0, 0.0))
            out.append(((f,), (levels[f][j],), _normalised(code)))
    for (i, f), (k, g) in itertools.combinations(enumerate(names), 2):
        for j in range(1, len(levels[f])):
            for m in range(1, len(levels[g])):
                a = np.where(x[:, i] == j, 1.0, np.where(x[:, i] == 0, -1.0, 0.0))
                b = np.where(x[:, k] == m, 1.0, np.where(x[:, k] == 0, -1.0, 0.0))
                out.append(((f, g), (levels[f][j], levels[g][m]), _normalised(a * b)))
    return out


def _normalised(code: np.ndarray) -> np.ndarray:
    """±1 codes (0: the point is not in this contrast) as weights: mean at + minus mean at −."""
    plus, minus = (code > 0).sum(), (code < 0).sum()
    return np.where(code > 0, 1.0 / plus, np.where(code < 0, -1.0 / minus, 0.0))


def per_target_contrast(weights: np.ndarray, points: Sequence[Nested]) -> Nested:
    """The weighted sum over design points, per target: per library ordering (each ordering's
    mean over its executions) when every point has the same number of orderings for that
    target, else of the per-target means (orderings weighted equally). Every point must have
    the same targets."""
    if len(points) != len(weights):
        raise ParameterError(f"{len(points)} design points for {len(weights)} weights")
    return _contrast(weights, _ordering_means(points))


def _ordering_means(points: Sequence[Nested]) -> dict[str, list[np.ndarray]]:
    """Per target, each point's means over the executions of each ordering (what every contrast
    weighs, so a design's effects compute them once). Every point must have the same targets."""
    targets = sorted(points[0])
    for k, p in enumerate(points):
        if sorted(p) != targets:
            raise ParameterError(f"design point {k + 1} has targets {sorted(p)}, the first has {targets}")
    return {t: [np.array([float(np.mean(a)) for a in p[t]]) for p in points] for t in targets}


def _contrast(weights: np.ndarray, means: Mapping[str, Sequence[np.ndarray]]) -> Nested:
    out: dict[str, list[np.ndarray]] = {}
    for t, per_point in means.items():
        if len({len(m) for m in per_point}) == 1:
            total = sum(w * m for w, m in zip(weights, per_point))
            out[t] = [np.array([v]) for v in np.atleast_1d(total)]
        else:
            out[t] = [np.array([sum(w * float(m.mean()) for w, m in zip(weights, per_point))])]
    return out


def factorial_effects(levels: Mapping[str, Sequence[str]], points: Sequence[Nested],
                      resampling: Resampling) -> list[Effect]:
    """Main effects and two-way interactions of a per-target quantity, ``points`` in the order
    of :func:`design`, each with its hierarchical-bootstrap interval over targets (and
    orderings)."""
    contrasts = contrast_weights(levels)
    if contrasts and len(points) != len(contrasts[0][2]):
        raise ParameterError(f"{len(points)} design points for {len(contrasts[0][2])} weights")
    means = _ordering_means(points)
    return [Effect(factors, values, w, hierarchical_mean(_contrast(w, means), resampling))
            for factors, values, w in contrasts]
