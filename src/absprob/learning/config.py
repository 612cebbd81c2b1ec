"""The learning parameters of the paper's target-task experiments (§VI-B), as one record."""

from __future__ import annotations

from dataclasses import MISSING, asdict, dataclass, field, fields
from typing import Any

from ..support.checks import LIMITS, VALUE_LIMITS, check_range, shown
from ..errors import ParameterError

TIES = ("random", "first")
"""How an argmax over moves breaks ties: uniformly at random, or the lowest move index."""
REUSE_SCORES = ("discounted", "average", "undiscounted")
"""What PRQ-learning's W_k averages: Σ γ^h r_h, Σ r_h / steps, or Σ r_h of the episode."""
SELECTORS = ("softmax", "ucb", "thompson")
"""How PRQ-learning chooses the policy of an episode: the paper's softmax of τW_k, UCB1 on
the reuse scores, or Thompson sampling of a Gaussian posterior on each option's mean score."""

# Every reuse score lies in [0, 1]: rewards are 1 on arriving at the goal, 0 elsewhere, and the
# goal ends the episode, so the gain, the reward per step and Σ r_h are all in [0, 1]. The
# selectors' constants are scaled to that range (docs/decisions.md, Learning).
UCB_C = 1.0
"""c of UCB1's bonus c·sqrt(2 ln t / n_k): the width of the score range, Auer et al.'s UCB1
for rewards in [0, 1]."""
THOMPSON_PRIOR_MEAN = 0.5
"""Prior mean of each option's mean reuse score: the middle of [0, 1]."""
THOMPSON_SD = 0.5
"""The Thompson model's standard deviation, of the prior and of one episode's known noise alike
(so the prior weighs as one observation): half the range [0, 1], the largest standard deviation
any score in [0, 1] can have. ``LearningConfig.thompson_sd`` may set another."""
DEFAULT_OMITTED = "omit_at_default"
"""Field metadata: the field is left out of ``to_dict`` (and of experiment keys) while at its
default, so records written before it existed keep their keys."""


@dataclass(frozen=True)
class LearningConfig:
    """Parameters of Q-learning, π-guidance (Fig. 6) and PRQ-learning (Fig. 7).

    Defaults are the paper's: K = 2000, H = 100, μ = 0.05, γ = 0.95, ε = 0.05, ψ0 = 1,
    v = 0.95, τ0 = 0, Δτ = 0.005. ``ties``, ``reuse_score`` and ``q_init`` are switches of
    choices the paper leaves open (docs/decisions.md); their defaults are this implementation's
    first reading. ``selector`` offers other policy choices beside the paper's softmax.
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
    selector: str = field(default="softmax", metadata={DEFAULT_OMITTED: True})
    """How each episode's policy is chosen among the m reused ones and π_l: ``"softmax"``
    exp(τW_k)/Σ exp(τW_p) (the paper's Fig. 7, τ0 and Δτ apply), ``"ucb"`` UCB1 (each option
    once, then argmax W_k + c·sqrt(2 ln t / U_k), no draw), ``"thompson"`` the argmax of one
    draw from each option's Gaussian posterior on its mean score (docs/learning.md)."""

    ucb_c: float = field(default=UCB_C, metadata={DEFAULT_OMITTED: True})
    """c of UCB1's bonus c·sqrt(2 ln t / U_k) (``selector = "ucb"``); the default 1 is UCB1's own
    for scores in [0, 1]. Larger explores the options longer."""
    thompson_sd: float = field(default=THOMPSON_SD, metadata={DEFAULT_OMITTED: True})
    """σ of Thompson sampling's Gaussian model (``selector = "thompson"``): the prior N(0.5, σ²)
    and the known noise σ of one episode's score, so an option's draw has standard deviation
    σ/sqrt(1 + U_k). Larger explores the options longer."""
    count_bonus: float = field(default=0.0, metadata={DEFAULT_OMITTED: True})
    """β of a count-based exploration bonus (MBIE-EB's form): each Q update's target gets
    β/√n(s, a) added to the reward, n(s, a) the updates of (s, a) so far, this one included;
    0 (the default) adds nothing. The reported gains and the reuse scores stay the rewards'."""

    def __post_init__(self) -> None:
        for name in ("episodes", "horizon"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(f"{name} = {shown(value)} must be an integer >= 1")
            check_range(name, value, *LIMITS[name])  # what the kernels' counters hold
        for name in ("mu", "epsilon", "psi0", "v"):
            check_range(name, _number(name, getattr(self, name)), 0.0, 1.0)
        check_range("gamma", _number("gamma", self.gamma), 0.0, 1.0, low_open=True, high_open=True)
        if _number("thompson_sd", self.thompson_sd) <= 0:
            raise ParameterError(f"thompson_sd = {shown(self.thompson_sd)} must be > 0 (a standard deviation)")
        for name in ("tau0", "delta_tau", "q_init", "count_bonus", "ucb_c", "thompson_sd"):
            check_range(name, _number(name, getattr(self, name)), *VALUE_LIMITS[name])
        _choice("ties", self.ties, TIES)
        _choice("reuse_score", self.reuse_score, REUSE_SCORES)
        _choice("selector", self.selector, SELECTORS)

    def replace(self, **changes: Any) -> "LearningConfig":
        """A copy with some fields changed (validated again)."""
        unknown = set(changes) - {f.name for f in fields(self)}
        if unknown:
            raise ParameterError(f"unknown learning parameter(s): {', '.join(sorted(unknown))}")
        return LearningConfig(**{**asdict(self), **changes})

    def to_dict(self) -> dict[str, Any]:
        """Every field, but those marked ``DEFAULT_OMITTED`` only when they differ from their default."""
        return {name: value for name, value in asdict(self).items() if not omitted_at_default(self, name)}


def omitted_at_default(record: Any, name: str) -> bool:
    """Whether field ``name`` of the dataclass ``record`` is marked ``DEFAULT_OMITTED`` and holds its default."""
    f = next(f for f in fields(record) if f.name == name)
    if not f.metadata.get(DEFAULT_OMITTED):
        return False
    default = f.default_factory() if f.default is MISSING and f.default_factory is not MISSING else f.default
    return bool(getattr(record, name) == default)


def _number(name: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f"{name} = {shown(value)} must be a number")
    return float(value)


def _choice(name: str, value: Any, allowed: tuple[str, ...]) -> None:
    if not isinstance(value, str) or value not in allowed:
        raise ParameterError(f"{name} = {shown(value)} is not one of {', '.join(repr(a) for a in allowed)}")
