"""The learning parameters of the paper's target-task experiments (§VI-B), as one record."""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields
from typing import Any

from ..checks import LIMITS, check_range, shown
from ..errors import ParameterError

TIES = ("random", "first")
"""How an argmax over moves breaks ties: uniformly at random, or the lowest move index."""
REUSE_SCORES = ("discounted", "average", "undiscounted")
"""What PRQ-learning's W_k averages: Σ γ^h r_h, Σ r_h / steps, or Σ r_h of the episode."""


@dataclass(frozen=True)
class LearningConfig:
    """Parameters of Q-learning, π-guidance (Fig. 6) and PRQ-learning (Fig. 7).

    Defaults are the paper's: K = 2000, H = 100, μ = 0.05, γ = 0.95, ε = 0.05, ψ0 = 1,
    v = 0.95, τ0 = 0, Δτ = 0.005. The last three fields are switches of choices the paper
    leaves open (docs/decisions.md); their defaults are this implementation's first reading.
    """

    episodes: int = 2000
    """K: episodes per execution (one learning run in the target task)."""
    horizon: int = 100
    """H: the most steps of an episode; it also ends on reaching the goal."""
    mu: float = 0.05
    """μ: Q-learning step size."""
    gamma: float = 0.95
    """γ: discount of the Q-learning target and of the episode gain Σ γ^h r_h."""
    epsilon: float = 0.05
    """ε: probability of a uniformly random available move in ε-greedy choices."""
    psi0: float = 1.0
    """ψ0: probability of following the past policy at the first step of a π-guidance episode."""
    v: float = 0.95
    """v: per-step decay of ψ (ψ ← ψ·v), so the past policy's influence fades within an episode."""
    tau0: float = 0.0
    """τ0: initial softmax temperature of the policy choice (0 = uniform choice)."""
    delta_tau: float = 0.005
    """Δτ: increase of τ after every episode, so the choice grows greedier in W."""
    ties: str = "random"
    """Tie rule of every argmax over moves (the greedy move, ε-greedy's exploit branch):
    ``"random"`` uniform among the tied moves, ``"first"`` the lowest move index (no draw).
    The max of the Q-learning target is a value, so no rule applies to it."""
    reuse_score: str = "discounted"
    """What W_k averages per episode: ``"discounted"`` Σ γ^h r_h (the gain), ``"average"``
    Σ r_h / steps taken (0 for an episode of no step), ``"undiscounted"`` Σ r_h. The reported
    gains stay the discounted ones whatever this is."""
    q_init: float = 0.0
    """Initial value of every Q entry (finite); entries of the goal are never read."""

    def __post_init__(self) -> None:
        for name in ("episodes", "horizon"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(f"{name} = {shown(value)} must be an integer >= 1")
            check_range(name, value, *LIMITS[name])  # what the kernels' counters hold
        for name in ("mu", "epsilon", "psi0", "v"):
            check_range(name, _number(name, getattr(self, name)), 0.0, 1.0)
        check_range("gamma", _number("gamma", self.gamma), 0.0, 1.0, low_open=True, high_open=True)
        check_range("tau0", _number("tau0", self.tau0))  # finite, as every checked number
        check_range("delta_tau", _number("delta_tau", self.delta_tau), 0.0)
        check_range("q_init", _number("q_init", self.q_init))
        _choice("ties", self.ties, TIES)
        _choice("reuse_score", self.reuse_score, REUSE_SCORES)

    def replace(self, **changes: Any) -> "LearningConfig":
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise ParameterError(f"unknown learning parameter(s): {', '.join(sorted(unknown))}")
        return LearningConfig(**{**asdict(self), **changes})

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name} = {shown(value)} must be a number")
    return float(value)


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> None:
    if not isinstance(value, str) or value not in allowed:
        raise ParameterError(f"{name} = {shown(value)} is not one of {', '.join(repr(a) for a in allowed)}")
