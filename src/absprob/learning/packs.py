"""The learning parameters and the output buffers of the learning kernels, as named tuples.

Every kernel of :mod:`absprob.learning.kernels` takes four packs: the task
(:class:`~absprob.learning.compiled_policies.TaskArrays`), the policies
(:class:`~absprob.learning.compiled_policies.CompiledPolicies`), the :class:`Parameters` and the
:class:`Buffers` it writes. Named tuples because numba takes them as arguments (arrays and
scalars side by side) and reads their fields by name at no cost; their classes live at module
level so that numba's on-disk cache can name them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .compiled_policies import TaskArrays
from .config import REUSE_SCORES, SELECTORS, TIES, LearningConfig


class Parameters(NamedTuple):
    """A :class:`~absprob.learning.config.LearningConfig` as the kernels read it: its numbers,
    its string switches as int codes (their index in ``config.TIES`` / ``config.REUSE_SCORES``
    / ``config.SELECTORS``, named by the constants of :mod:`~absprob.learning.kernels`), and
    what to record."""

    episodes: int
    """K: episodes per execution."""
    horizon: int
    """H: the most steps of an episode."""
    mu: float
    """μ: Q-learning step size."""
    gamma: float
    """γ: discount of the Q-learning target and of the gain."""
    epsilon: float
    """ε of the ε-greedy moves."""
    psi0: float
    """ψ0: probability of following the past policy at an episode's first step."""
    v: float
    """v: per-step decay of ψ."""
    tau0: float
    """τ0: initial softmax temperature."""
    delta_tau: float
    """Δτ: increase of τ after every episode."""
    ties: int
    """Code of the tie rule (kernels.RANDOM_TIES, FIRST_TIE)."""
    reuse_score: int
    """Code of what W_k averages (kernels.DISCOUNTED, AVERAGE, UNDISCOUNTED)."""
    selector: int
    """Code of the policy choice (kernels.SOFTMAX, UCB, THOMPSON)."""
    count_bonus: float
    """β of the count-based bonus (0: none)."""
    ucb_c: float
    """c of UCB1's bonus."""
    thompson_sd: float
    """σ of Thompson sampling's prior and noise."""
    record_W: bool
    """Whether to write W after each episode into ``Buffers.W_trace``."""
    record_P: bool
    """Whether to write each episode's choice probabilities into ``Buffers.P_trace``."""

    @classmethod
    def of(cls, config: LearningConfig, record_W: bool = False, record_P: bool = False) -> Parameters:
        return cls(
            episodes=int(config.episodes), horizon=int(config.horizon), mu=float(config.mu),
            gamma=float(config.gamma), epsilon=float(config.epsilon), psi0=float(config.psi0), v=float(config.v),
            tau0=float(config.tau0), delta_tau=float(config.delta_tau), ties=TIES.index(config.ties),
            reuse_score=REUSE_SCORES.index(config.reuse_score), selector=SELECTORS.index(config.selector),
            count_bonus=float(config.count_bonus), ucb_c=float(config.ucb_c),
            thompson_sd=float(config.thompson_sd), record_W=bool(record_W), record_P=bool(record_P),
        )


class Buffers(NamedTuple):
    """What N executions of K episodes write, row i of every array for execution i (m reused
    policies, options 0..m-1 and π_l = m)."""

    Q: np.ndarray
    """float [N, S, M]: the Q tables, filled with ``q_init`` before the first episode."""
    counts: np.ndarray
    """int [N, S, M]: n(s, a) of the count-based bonus; [N, 1, 1] and unused without it."""
    gains: np.ndarray
    """float [N, K]: each episode's gain Σ γ^h r_h."""
    steps: np.ndarray
    """int [N, K]: each episode's steps."""
    reached: np.ndarray
    """bool [N, K]: whether each episode ended at the goal."""
    chosen: np.ndarray
    """int [N, K]: the option each episode followed."""
    W: np.ndarray
    """float [N, m+1]: the reuse scores W_k, running means of the episodes' scores."""
    U: np.ndarray
    """int [N, m+1]: the episodes each option was chosen for."""
    W_trace: np.ndarray
    """float [N, K, m+1]: W after each episode, when recorded ([N, 1, m+1] otherwise)."""
    P_trace: np.ndarray
    """float [N, K, m+1]: each episode's choice probabilities, when recorded ([N, 1, m+1] otherwise)."""

    @classmethod
    def allocate(cls, executions: int, task: TaskArrays, m: int, config: LearningConfig,
                 record_W: bool = False, record_P: bool = False) -> Buffers:
        N, K, S, M = executions, config.episodes, task.n_states, task.n_moves
        return cls(
            Q=np.full((N, S, M), config.q_init, dtype=np.float64),
            counts=np.zeros((N, S, M) if config.count_bonus > 0 else (N, 1, 1), dtype=np.int64),
            gains=np.zeros((N, K)),
            steps=np.zeros((N, K), dtype=np.int64),
            reached=np.zeros((N, K), dtype=np.bool_),
            chosen=np.zeros((N, K), dtype=np.int64),
            W=np.zeros((N, m + 1)),
            U=np.zeros((N, m + 1), dtype=np.int64),
            W_trace=np.zeros((N, K if record_W else 1, m + 1)),
            P_trace=np.zeros((N, K if record_P else 1, m + 1)),
        )
