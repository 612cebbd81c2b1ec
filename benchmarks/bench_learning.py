"""Environment steps per second of the learning kernels (docs/learning.md), side by side.

    PYTHONPATH=src python benchmarks/bench_learning.py [--repeats 5] [--executions 4]

On an fv2006 target task (T1) it times run_learning without transfer, with one generalized
policy (AbsProb-PI-multiple over the 20 source tasks) and with a 20-policy library (one
AbsProb-PI policy per source task), beside a bare numba ε-greedy Q-learning loop on the same
arrays and generator, and the plain-Python reference. Figures are medians over repeats,
single-threaded (per core) unless stated; ratios are against the bare loop and the reference.
"""

from __future__ import annotations

import argparse
import statistics
import time

import numba
import numpy as np
from numba import njit

from absprob.learning import LearningConfig, compile_policies, kernels, run_learning, task_arrays
from absprob.learning import reference as ref
from absprob.learning.packs import Buffers, Parameters
from absprob.learning.rng import Xoshiro, categorical, next_double, seed_states, uniform_index
from absprob.learning.stop import stop_flag
from absprob.planning.absprob_pi import absprob_pi, absprob_pi_multiple
from absprob.tasks.compiled import Task, compile_task


@njit(cache=True)
def bare_q_learning(R, terminal, b0_cum, moves_ptr, moves, T_ptr, T_next, T_cum, n_moves,
                    episodes, horizon, mu, gamma, epsilon, rng, Q):
    """The least a tabular ε-greedy Q-learner must do: no recording, no policy choice."""
    ties = np.empty(n_moves, dtype=moves.dtype)
    total = 0
    for _ in range(episodes):
        s = categorical(rng, b0_cum, 0, b0_cum.shape[0])
        h = 0
        while h < horizon and not terminal[s]:
            lo, hi = moves_ptr[s], moves_ptr[s + 1]
            if next_double(rng) < epsilon:
                a = moves[lo + uniform_index(rng, hi - lo)]
            else:  # greedy, ties broken uniformly at random (docs/learning.md)
                best, count = -np.inf, 0
                for i in range(lo, hi):
                    q = Q[s, moves[i]]
                    if q > best:
                        best, count = q, 0
                    if q == best:
                        ties[count] = moves[i]
                        count += 1
                a = ties[uniform_index(rng, count)]
            row = s * n_moves + a
            s2 = T_next[categorical(rng, T_cum, T_ptr[row], T_ptr[row + 1])]
            target = R[s2]
            if not terminal[s2]:
                best = -np.inf
                for i in range(moves_ptr[s2], moves_ptr[s2 + 1]):
                    best = max(best, Q[s2, moves[i]])
                target += gamma * best
            Q[s, a] += mu * (target - Q[s, a])
            s = s2
            h += 1
        total += h
    return total


def median_rate(fn, repeats: int) -> tuple[float, int]:
    rates, steps = [], 0
    for _ in range(repeats):
        start = time.perf_counter()
        steps = fn()
        rates.append(steps / (time.perf_counter() - start))
    return statistics.median(rates), steps


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--executions", type=int, default=4)
    parser.add_argument("--episodes", type=int, default=2000)
    args = parser.parse_args()

    target = compile_task(Task("fv2006", "T1"))
    sources = [compile_task(Task("fv2006", f"S{i}")) for i in range(1, 21)]
    t0 = time.perf_counter()
    generalized = absprob_pi_multiple(sources).policy
    library = [absprob_pi(t).policy for t in sources]
    print(f"policies planned in {time.perf_counter() - t0:.1f} s (generalized + 20 library policies)")

    config = LearningConfig(episodes=args.episodes)
    env = task_arrays(target)
    N = args.executions

    def kernel(policies, threads=1):
        """The parallel driver alone, on arrays prepared beforehand (as the bare loop is)."""
        pols = compile_policies(policies or [], target)
        parameters = Parameters.of(config)

        def go():
            numba.set_num_threads(threads)
            out = Buffers.allocate(N, env, pols.m, config)
            kernels.run_executions(env, pols, parameters, seed_states(1, N), out, stop_flag())
            return int(out.steps.sum())

        return go

    def end_to_end(policies):
        return lambda: int(run_learning(target, policies, config, N, seed=1, threads=1).steps.sum())

    def bare():
        total = 0
        for state in seed_states(1, N):
            Q = np.zeros((env.n_states, env.n_moves))
            total += bare_q_learning(env.R, env.terminal, env.b0_cum, env.moves_ptr, env.moves, env.T_ptr,
                                     env.T_next, env.T_cum, env.n_moves, config.episodes, config.horizon,
                                     config.mu, config.gamma, config.epsilon, state, Q)
        return total

    ref_config = config.replace(episodes=100)
    ref_policies = compile_policies([generalized], target)

    def reference():
        trace = ref.prq_learning(env, ref_policies, ref_config, Xoshiro(seed_states(1, 1)[0]))
        return sum(e.steps for e in trace.episodes)

    for warm in (kernel(None), kernel([generalized]), kernel(library), kernel(None, 2), bare, end_to_end(None)):
        warm()  # compile / load the caches outside the timings
    rows = [
        ("bare numba ε-greedy Q-learning loop", bare),
        ("kernel: no transfer", kernel(None)),
        ("kernel: generalized policy (m = 1)", kernel([generalized])),
        ("kernel: 20-policy library (m = 20)", kernel(library)),
        (f"kernel: no transfer, {min(2, numba.config.NUMBA_NUM_THREADS)} threads", kernel(None, min(2, numba.config.NUMBA_NUM_THREADS))),
        ("run_learning: no transfer (incl. preparation)", end_to_end(None)),
        ("run_learning: 20-policy library (incl. prep.)", end_to_end(library)),
        ("Python reference: generalized policy", reference),
    ]
    rates = {}
    print(f"fv2006:T1, {N} executions x {config.episodes} episodes (reference: 1 x {ref_config.episodes}), "
          f"median of {args.repeats}, 1 thread unless stated")
    print(f"{'':46}{'M steps/s':>11}{'vs bare':>10}{'vs reference':>14}")
    measured = [(name, *median_rate(fn, args.repeats if fn is not reference else max(1, args.repeats // 2)))
                for name, fn in rows]
    for name, rate, _ in measured:
        rates[name] = rate
    bare_rate, ref_rate = rates[rows[0][0]], rates[rows[-1][0]]
    for name, rate, _steps in measured:
        print(f"{name:46}{rate / 1e6:>11.2f}{rate / bare_rate:>10.2f}{rate / ref_rate:>14.0f}")


if __name__ == "__main__":
    main()
