"""How many executions c_10 needs: the power computation behind the c_early twin's size.

The model. A unit u (a building or a layout), its targets t and the executions i of the judging
half: the gap d_uti = μ + β_u + τ_ut + ε_uti, with Var β = σ²_B (between units), Var τ = σ²_T
(between a unit's targets), Var ε = σ²_e (one generalized execution minus one library
execution: the two variances added). The population interval is the hierarchical bootstrap
over units, then targets, then executions (``population_stats.population_gap``), a percentile
interval; each resampled level adds its observed spread, and a level's spread carries the
levels below it once more, so its variance is about

    V(m) = σ²_B / U + 2 σ²_T / (U T) + 3 σ²_e / (U T m)

with U units, T targets each and m judging executions per target, and the half-width is
z · √V(m), z the normal quantile of the level (1.96 at 95 %). The executions needed for a
half-width h are the smallest m with z² V(m) <= h²:

    m >= 3 σ²_e / (U T (h² / z² - σ²_B / U - 2 σ²_T / (U T))).

When the bracket is not positive, the units' and targets' parts alone reach h at U units, and
no number of executions does it: then the units needed (m without bound) are
U >= z² (σ²_B + 2 σ²_T / T) / h², and that is reported instead.

The components, per family, from a study's data. A method's judging mean minus its choosing
mean (the choosing mean is 2 × the mean over all executions − the judging one, the halves being
equal) is taken as the executions' spread: σ²_M = N/2 · mean over units of that difference
squared, N the executions of one half of a unit (T × orderings × executions per ordering / 2).
σ²_e is the generalized policy's σ²_M plus the libraries' (averaged over the libraries not
chosen, whose choosing mean no choice has pushed up). Then σ²_T = (mean over units of the
variance of its per-target gaps) − σ²_e / m, and σ²_B = (variance of the units' gaps) − (that
mean) / T, each truncated at 0 (the raw value kept). With halves by position (the quick study of
2026-12-24, kept as docs/population/pilot-2026-12-24.json) both halves hold the same (target,
ordering) cells, so that difference carries the executions' spread only. With halves by
ordering (every study since) the two halves are other orderings, so σ²_e also carries the
ordering effects (20 times the ordering variance at the quick scale's 2 × 2 × 10 executions a
half), and σ²_B the judging orderings' effect shared by a unit's targets (over 2 orderings at
the quick scale, over 10 at the paper's): both overstate what the paper scale leaves, so the
executions and units they ask are upper bounds.
"""

from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np
from scipy import stats

from ...errors import ParameterError

HALF_WIDTH = 0.005
"""The c_10 population gap's 95 % half-width asked for (issue 29)."""
PILOTS: dict[str, dict[str, Any]] = {
    "buildings": {
        "source": "the quick study of 2026-12-24, halves by ordering (docs/population/quick/population.json)",
        "split": "ordering", "quantity": "c_10", "units": 30, "targets": 10, "executions": 4,
        "execution": 0.004486842046196468, "target": 0.00030988244737441815, "between": 2.9049016434548586e-05,
        "target_raw": 0.00030988244737441815, "between_raw": 2.9049016434548586e-05,
        "observed_half_width": 0.007035554474284116},
    "minigrid": {
        "source": "the quick study of 2026-12-24, halves by ordering (docs/population/quick/population.json)",
        "split": "ordering", "quantity": "c_10", "units": 30, "targets": 10, "executions": 4,
        "execution": 0.021263561380540606, "target": 0.0005518616800286114, "between": 0.0009524051817936552,
        "target_raw": 0.0005518616800286114, "between_raw": 0.0009524051817936552,
        "observed_half_width": 0.017721343455951832},
}
"""Per family, the components the paper scale's twin was declared by: :func:`variance_components`
of the quick study of 2026-12-24 (a test recomputes them from its data; a study records those it
was declared by)."""


def variance_components(data: Mapping[str, Any], quantity: str = "c_10", family: str | None = None) -> dict[str, Any]:
    """σ²_e, σ²_T and σ²_B (module docstring) of a study's data, over one family's maps (all of
    them when ``family`` is None)."""
    c = data["config"]
    units = [u for u in data["buildings"] if family is None or u.get("family", "buildings") == family]
    if len(units) < 2:
        raise ParameterError(f"the variance components need at least 2 maps{f' of {family}' if family else ''}, "
                             f"got {len(units)}")
    population = data["families"][family] if family and "families" in data else data["population"]
    T, libraries = c["targets"], c["libraries"]
    half = T * c["orderings"] * (c["executions"] // c["orderings"]) // 2  # N: executions of one half of a unit
    m = half // T  # judging executions per target
    gen, lib = [], []
    for u in units:
        gap, means = u["gaps"][quantity], u["means"][quantity]
        judging = gap["judging"]
        difference = {k: judging[k] - (2 * means[k] - judging[k]) for k in judging}
        gen.append(difference["generalized"] ** 2)
        lib.append(np.mean([difference[name] ** 2 for name in libraries if name != gap["chosen"] and name in difference]))
    execution = half / 2 * (float(np.mean(gen)) + float(np.mean(lib)))
    spread = float(np.mean([np.var(u["gaps"][quantity]["per_unit"], ddof=1) for u in units]))
    gaps = [u["gaps"][quantity]["estimate"] for u in units]
    target_raw = spread - execution / m
    between_raw = float(np.var(gaps, ddof=1)) - spread / T
    return {"split": c.get("split", "position"), "quantity": quantity, "units": len(units), "targets": T,
            "executions": m, "execution": execution, "target": max(target_raw, 0.0),
            "between": max(between_raw, 0.0), "target_raw": target_raw, "between_raw": between_raw,
            "observed_half_width": (population[quantity]["high"] - population[quantity]["low"]) / 2}


def half_width(components: Mapping[str, float], units: int, targets: int, executions: float,
               level: float = 0.95) -> float:
    """z · √V(m) of the module docstring."""
    z = stats.norm.ppf(0.5 + level / 2)
    V = (components["between"] / units + 2 * components["target"] / (units * targets)
         + 3 * components["execution"] / (units * targets * executions))
    return float(z * math.sqrt(V))


def executions_needed(components: Mapping[str, Any], units: int, targets: int, judging_orderings: int,
                      block: int, minimum: int, h: float = HALF_WIDTH, level: float = 0.95) -> dict[str, Any]:
    """The judging executions per target for a half-width ``h`` at ``units`` units, and the
    executions per ordering that gives (``judging_orderings`` orderings judge; rounded up to a
    multiple of ``block``, at least ``minimum``); or, when no number of executions reaches
    ``h``, the units that would (``reachable`` False, ``per_ordering`` the minimum)."""
    z = stats.norm.ppf(0.5 + level / 2)
    room = h * h / (z * z) - components["between"] / units - 2 * components["target"] / (units * targets)
    out: dict[str, Any] = {"half_width": h, "level": level, "z": float(z), "units": units, "targets": targets,
                           "judging_orderings": judging_orderings, "block": block, "minimum": minimum,
                           "components": dict(components)}
    if room <= 0:
        need = z * z * (components["between"] + 2 * components["target"] / targets) / (h * h)
        return {**out, "reachable": False, "units_needed": math.ceil(need), "executions_per_target": None,
                "per_ordering_needed": None, "per_ordering": minimum,
                "half_width_at": half_width(components, units, targets, judging_orderings * minimum, level)}
    m = 3 * components["execution"] / (units * targets * room)
    per_ordering = max(minimum, block * math.ceil(math.ceil(m / judging_orderings) / block))
    return {**out, "reachable": True, "executions_per_target": m, "per_ordering_needed": math.ceil(m / judging_orderings),
            "per_ordering": per_ordering,
            "half_width_at": half_width(components, units, targets, judging_orderings * per_ordering, level)}


__all__ = ["HALF_WIDTH", "PILOTS", "executions_needed", "half_width", "variance_components"]
