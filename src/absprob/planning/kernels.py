"""numba loops of the planner's inner step: the system I - γT_π of a policy and the gradient.

Each function does exactly the arithmetic of a numpy expression, in the same order, so the
results are the same to the last bit (tests/planning/test_kernels.py compares each with its
numpy expression): ``np.bincount`` adds its weights one by one in input order,
and scipy's CSR product sums each row in stored order from 0.0, which the loops below repeat.
No fastmath: LLVM contracts nothing into fused multiply-adds without it.
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def system_values(matrix, part):
    """The values of I - γT_π in the task's fixed pattern, for the policy matrix π[σ, α]:
    the move probabilities of the grounding (terminal rows zero), then the pattern's sums.
    ``part`` is the task's :class:`~absprob.planning.packs.TaskPart`."""
    # the pack's fields as locals, read once per call
    entry_sigma, alpha_id, entry_size, terminal = part.entry_sigma, part.alpha_id, part.entry_size, part.terminal
    ground_entry, ground_flat, diagonal = part.ground_entry, part.ground_flat, part.diagonal
    t_row, t_value, pattern_of_T = part.t_row, part.t_value, part.pattern_of_T
    n_moves, n_pattern = part.n_moves, part.n_pattern
    n_flat = terminal.shape[0] * n_moves
    P = np.zeros(n_flat)
    for g in range(ground_entry.shape[0]):
        e = ground_entry[g]
        P[ground_flat[g]] += matrix[entry_sigma[e], alpha_id[e]] / entry_size[e]
    for s in range(terminal.shape[0]):
        if terminal[s]:
            for m in range(n_moves):
                P[s * n_moves + m] = 0.0
    data = np.zeros(n_pattern)
    for k in range(t_row.shape[0]):
        data[pattern_of_T[k]] += P[t_row[k]] * t_value[k]
    factor = -part.gamma
    for k in range(n_pattern):
        data[k] = data[k] * factor
    for k in range(diagonal.shape[0]):
        data[diagonal[k]] += 1.0
    return data


@njit(cache=True)
def fill_band(data, band_row, band_col, band):
    """LAPACK's band storage of the matrix (``band`` zeroed, Fortran order for dgbtrf)."""
    for k in range(data.shape[0]):
        band[band_row[k], band_col[k]] = data[k]


@njit(cache=True)
def gradient(V, C, matrix, part, epsilon):
    """G_j(σ, α) (flat, σ * n_alpha + α) and the occupancy per σ of one task, ``part`` its
    :class:`~absprob.planning.packs.TaskPart`: the loops of absprob_pi.gradient's bincounts
    (see its docstring for the formula)."""
    # the pack's fields as locals, read once per call
    T_indptr, T_indices, T_data = part.T_indptr, part.T_indices, part.T_data
    ground_entry, ground_flat, entry_size, entry_state = part.ground_entry, part.ground_flat, part.entry_size, part.entry_state
    entry_sigma, alpha_id, actions_of, terminal, sigma = (part.entry_sigma, part.alpha_id, part.actions_of, part.terminal,
                                                          part.sigma)
    gamma = part.gamma
    n_sigma, n_alpha = matrix.shape
    n_rows = T_indptr.shape[0] - 1
    move_value = np.empty(n_rows)
    for r in range(n_rows):  # T @ V, as scipy's csr_matvec
        total = 0.0
        for jj in range(T_indptr[r], T_indptr[r + 1]):
            total += T_data[jj] * V[T_indices[jj]]
        move_value[r] = total
    n_entries = entry_state.shape[0]
    q = np.zeros(n_entries)
    for g in range(ground_entry.shape[0]):
        q[ground_entry[g]] += move_value[ground_flat[g]]
    for e in range(n_entries):
        q[e] = q[e] / entry_size[e]
    S = terminal.shape[0]
    sum_q = np.zeros(S)
    expected_q = np.zeros(S)
    for e in range(n_entries):
        sum_q[entry_state[e]] += q[e]
    for e in range(n_entries):
        expected_q[entry_state[e]] += matrix[entry_sigma[e], alpha_id[e]] * q[e]
    keep = 1.0 - epsilon
    G = np.zeros(n_sigma * n_alpha)
    for e in range(n_entries):
        s = entry_state[e]
        delta = gamma * (keep * q[e] + epsilon * sum_q[s] / actions_of[s] - expected_q[s])
        weight = (0.0 if terminal[s] else C[s]) * delta
        G[entry_sigma[e] * n_alpha + alpha_id[e]] += weight
    occupancy = np.zeros(n_sigma)
    for s in range(S):
        occupancy[sigma[s]] += 0.0 if terminal[s] else C[s]
    return G, occupancy
