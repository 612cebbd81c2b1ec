"""Learning in a target task, the user-facing way: many executions of PRQ-learning (or of
Q-learning without transfer) at once, seeded, on any number of threads."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import numba
import numpy as np

from ..errors import ParameterError
from ..tasks.policies import AbstractPolicy
from ..tasks.compiled import CompiledTask
from .compiled_policies import CompiledPolicies, compile_policies, task_arrays
from .config import LearningConfig
from .kernels import run_executions
from .packs import Buffers, Parameters
from .rng import seed_states
from .stop import run_interruptibly

RECORDABLE = ("W", "probabilities")


@dataclass(frozen=True, eq=False)
class LearningResult:
    """N executions of K episodes on one task with a set of m policies.

    ``chosen[i, k]`` is the index of the policy reused in episode k of execution i: 0..m-1 the
    given policies, m the policy being learned π_l (ε-greedy Q-learning). Without transfer
    m = 0, so every entry is 0 (= π_l). ``W_trace`` / ``probabilities`` ([N, K, m+1]) are the
    W_k after each episode and the choice probabilities used in it, when recorded.
    """

    task_name: str
    config: LearningConfig
    seed: int
    gains: np.ndarray
    steps: np.ndarray
    reached: np.ndarray
    chosen: np.ndarray
    Q: np.ndarray
    W: np.ndarray
    U: np.ndarray
    avail: np.ndarray = field(repr=False)
    """bool [S, M]: the moves one can act with (available, not at the goal)."""
    W_trace: np.ndarray | None = None
    probabilities: np.ndarray | None = None

    @property
    def executions(self) -> int:
        return self.gains.shape[0]

    @property
    def m(self) -> int:
        return self.W.shape[1] - 1

    def greedy_move_probabilities(self) -> np.ndarray:
        """[N, S, M]: each execution's greedy policy w.r.t. its final Q over the available moves,
        ties split uniformly (as the paper's argmax breaks them at random) or, with
        ``config.ties == "first"``, all on the lowest tied move index; goal rows are zero."""
        Q = np.where(self.avail[None], self.Q, -np.inf)
        best = Q.max(axis=2, keepdims=True)
        ties = (Q == best) & self.avail[None]
        if self.config.ties == "first":
            ties = ties & (np.cumsum(ties, axis=2) == 1)
        counts = ties.sum(axis=2, keepdims=True)
        return np.divide(ties, counts, out=np.zeros(ties.shape), where=counts > 0)

    def arrays(self) -> dict[str, np.ndarray]:
        """The per-episode arrays, for saving."""
        out = {"gains": self.gains, "steps": self.steps, "reached": self.reached, "chosen": self.chosen,
               "W": self.W, "U": self.U}
        if self.W_trace is not None:
            out["W_trace"] = self.W_trace
        if self.probabilities is not None:
            out["probabilities"] = self.probabilities
        return out


def run_learning(
    task: CompiledTask,
    policies: list[AbstractPolicy] | CompiledPolicies | None,
    config: LearningConfig | None = None,
    executions: int = 1,
    seed: int = 0,
    threads: int | None = None,
    record: Iterable[str] = (),
) -> LearningResult:
    """PRQ-learning with ``policies`` (π-guidance for reuse), or Q-learning without transfer
    when ``policies`` is None or empty (``policies`` may be given compiled on the task, by
    :func:`~absprob.learning.compiled_policies.compile_policies`). Execution i uses the i-th
    child of ``SeedSequence(seed)``, so results depend only on the seed, never on ``threads``.
    Ctrl-C stops every execution within a block of episodes and raises KeyboardInterrupt here
    (:mod:`~absprob.learning.stop`)."""
    config = LearningConfig() if config is None else config
    _check_int("executions", executions, 1)
    _check_int("seed", seed, 0)
    record = tuple(record)
    for name in record:
        if name not in RECORDABLE:
            raise ParameterError(f"record = {name!r} is not recordable (choose from {', '.join(RECORDABLE)})")
    if threads is not None:
        _check_int("threads", threads, 1)
        if threads > numba.config.NUMBA_NUM_THREADS:
            raise ParameterError(f"threads = {threads} exceeds the {numba.config.NUMBA_NUM_THREADS} threads numba can use")
    if abs(config.gamma - task.gamma) > 1e-12:
        raise ParameterError(f"gamma = {config.gamma} of the learning config differs from gamma = {task.gamma} of task {task.name}")
    env = task_arrays(task)
    if isinstance(policies, CompiledPolicies):
        pols = policies
        if pols.probabilities.shape[1] != len(task.alpha_id) or not np.array_equal(pols.alpha_ptr, task.alpha_ptr):
            raise ParameterError(f"the compiled policies are not of task {task.name}: compile them on it")
    else:
        pols = compile_policies(list(policies or []), task)
    record_W, record_P = "W" in record, "probabilities" in record
    out = Buffers.allocate(executions, env, pols.m, config, record_W, record_P)
    parameters, states = Parameters.of(config, record_W, record_P), seed_states(seed, executions)
    run_interruptibly(lambda stop: run_executions(env, pols, parameters, states, out, stop),
                      numba.get_num_threads() if threads is None else threads)
    return LearningResult(
        task_name=task.name, config=config, seed=seed, gains=out.gains, steps=out.steps, reached=out.reached,
        chosen=out.chosen, Q=out.Q, W=out.W, U=out.U, avail=task.avail & ~task.terminal[:, None],
        W_trace=out.W_trace if record_W else None, probabilities=out.P_trace if record_P else None,
    )


def _check_int(name: str, value: object, low: int) -> None:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise ParameterError(f"{name} = {value!r} must be an integer >= {low}")
