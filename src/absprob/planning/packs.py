"""The named packs the compiled planner loops take.

:class:`BatchArrays` is every task's layout laid end to end, :class:`Solver` says how the
banded systems are factorised, :class:`PaperRule` holds the settings of a paper-rule run.
Named tuples because numba takes them as arguments (arrays and scalars side by side) and
reads their fields by name at no cost; their classes live at module level so that numba's
on-disk cache can name them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, NamedTuple, Sequence

import numpy as np

if TYPE_CHECKING:
    from ..tasks.compiled import CompiledTask
    from .evaluation import TaskLayout

_FROM_LAYOUT = ("entry_sigma", "entry_size", "entry_state", "ground_entry", "ground_flat", "actions_of", "t_row",
                "t_value", "pattern_of_T", "diagonal", "band_row", "band_col", "order", "R_ordered", "b0_ordered")
"""The fields of BatchArrays that join the TaskLayout attributes of the same name."""
_FROM_TASK = ("alpha_id", "terminal", "sigma")
"""The fields of BatchArrays that join the CompiledTask attributes of the same name."""


class TaskPart(NamedTuple):
    """One task's arrays for planning.kernels: its layout's and its CompiledTask's
    (:meth:`of`, evaluation.task_part), or its slices of a :class:`BatchArrays` (batch.part_of).
    The fields are BatchArrays' of the same names."""

    n_moves: int
    """M, the moves of the task."""
    gamma: float
    """γ of the task."""
    n_pattern: int
    """The slots of I - γT_π's pattern."""
    entry_sigma: np.ndarray
    alpha_id: np.ndarray
    entry_size: np.ndarray
    entry_state: np.ndarray
    ground_entry: np.ndarray
    ground_flat: np.ndarray
    terminal: np.ndarray
    sigma: np.ndarray
    actions_of: np.ndarray
    diagonal: np.ndarray
    t_row: np.ndarray
    t_value: np.ndarray
    pattern_of_T: np.ndarray
    T_indptr: np.ndarray
    T_indices: np.ndarray
    T_data: np.ndarray

    @classmethod
    def of(cls, task: CompiledTask, lay: TaskLayout) -> TaskPart:
        """The task's own arrays (no copies), ``lay`` its layout."""
        return cls(
            n_moves=task.n_moves, gamma=task.gamma, n_pattern=lay.n_pattern, entry_sigma=lay.entry_sigma,
            alpha_id=task.alpha_id, entry_size=lay.entry_size, entry_state=lay.entry_state,
            ground_entry=lay.ground_entry, ground_flat=lay.ground_flat, terminal=task.terminal, sigma=task.sigma,
            actions_of=lay.actions_of, diagonal=lay.diagonal, t_row=lay.t_row, t_value=lay.t_value,
            pattern_of_T=lay.pattern_of_T, T_indptr=task.T.indptr, T_indices=task.T.indices, T_data=task.T.data,
        )


class BatchArrays(NamedTuple):
    """The layouts (:class:`~absprob.planning.evaluation.TaskLayout`) and arrays of n tasks end
    to end. Task j's part of an array is the slice between its offsets, ``x[x_ptr[j]:x_ptr[j + 1]]``
    for the offsets named with each array; the indices in that part are the task's own. Entries
    e are (state, abstract action) pairs of A_α(s), ground actions g their moves."""

    # offsets, int [n + 1]
    entry_ptr: np.ndarray
    """Of the per-entry arrays (entry_sigma, alpha_id, entry_size, entry_state)."""
    ground_ptr: np.ndarray
    """Of the per-ground-action arrays (ground_entry, ground_flat)."""
    t_ptr: np.ndarray
    """Of T's values in COO order (t_row, t_value, pattern_of_T)."""
    state_ptr: np.ndarray
    """Of the per-state arrays (terminal, sigma, actions_of, diagonal, order, R_ordered, b0_ordered, b0)."""
    pattern_ptr: np.ndarray
    """Of the slots of I - γT_π's pattern (band_row, band_col; the values SuperLU is given)."""
    indptr_ptr: np.ndarray
    """Of T's CSR row pointers (T_indptr)."""
    nnz_ptr: np.ndarray
    """Of T's CSR values (T_indices, T_data)."""
    # per task, [n]
    kl: np.ndarray
    """int: sub-diagonals of the band."""
    ku: np.ndarray
    """int: super-diagonals of the band."""
    banded: np.ndarray
    """bool: solved by the banded LU (else SuperLU, from Python)."""
    n_moves: np.ndarray
    """int: M, the moves of the task."""
    gamma: np.ndarray
    """float: γ of the task."""
    # per entry
    entry_sigma: np.ndarray
    """ξ of the entry's state: the policy row it reads."""
    alpha_id: np.ndarray
    """The entry's abstract action: the policy column it reads."""
    entry_size: np.ndarray
    """|A_α(s)|: the entry's ground actions."""
    entry_state: np.ndarray
    """The entry's state."""
    # per ground action
    ground_entry: np.ndarray
    """The ground action's entry."""
    ground_flat: np.ndarray
    """Its row s*M + m of T."""
    # per state
    terminal: np.ndarray
    """bool: the goal states."""
    sigma: np.ndarray
    """ξ(s): the abstract state's id."""
    actions_of: np.ndarray
    """|A_ab(s)|: the state's entries."""
    diagonal: np.ndarray
    """The pattern slot of the state's diagonal element."""
    order: np.ndarray
    """The solver's (reverse Cuthill-McKee) order: position i holds state order[i]."""
    R_ordered: np.ndarray
    """R in the solver's order."""
    b0_ordered: np.ndarray
    """b0 in the solver's order."""
    b0: np.ndarray
    """float: b0 in the task's order (W = b0ᵀV)."""
    # per value of T in COO order
    t_row: np.ndarray
    """Its row s*M + m."""
    t_value: np.ndarray
    """Its probability."""
    pattern_of_T: np.ndarray
    """Its slot in I - γT_π's pattern."""
    # per pattern slot
    band_row: np.ndarray
    """Its row in LAPACK's band storage."""
    band_col: np.ndarray
    """Its column there."""
    # T in CSR form, rows s*M + m
    T_indptr: np.ndarray
    T_indices: np.ndarray
    T_data: np.ndarray

    @classmethod
    def of(cls, tasks: Sequence[CompiledTask], lays: Sequence[TaskLayout]) -> BatchArrays:
        """The tasks' arrays end to end, ``lays`` their layouts."""
        return cls(**_offsets(tasks, lays), **_per_task(tasks, lays), **_end_to_end(tasks, lays))


def _offsets(tasks: Sequence[CompiledTask], lays: Sequence[TaskLayout]) -> dict[str, np.ndarray]:
    return {
        "entry_ptr": _cumulative([len(t.alpha_id) for t in tasks]),
        "ground_ptr": _cumulative([len(lay.ground_entry) for lay in lays]),
        "t_ptr": _cumulative([len(lay.t_row) for lay in lays]),
        "state_ptr": _cumulative([t.n_states for t in tasks]),
        "pattern_ptr": _cumulative([lay.n_pattern for lay in lays]),
        "indptr_ptr": _cumulative([t.T.shape[0] + 1 for t in tasks]),
        "nnz_ptr": _cumulative([t.T.nnz for t in tasks]),
    }


def _per_task(tasks: Sequence[CompiledTask], lays: Sequence[TaskLayout]) -> dict[str, np.ndarray]:
    return {
        "kl": np.array([lay.kl for lay in lays], dtype=np.int64),
        "ku": np.array([lay.ku for lay in lays], dtype=np.int64),
        "banded": np.array([lay.banded for lay in lays]),
        "n_moves": np.array([t.n_moves for t in tasks], dtype=np.int64),
        "gamma": np.array([t.gamma for t in tasks], dtype=np.float64),
    }


def _end_to_end(tasks: Sequence[CompiledTask], lays: Sequence[TaskLayout]) -> dict[str, np.ndarray]:
    joined = {name: np.concatenate([getattr(lay, name) for lay in lays]) for name in _FROM_LAYOUT}
    joined.update({name: np.concatenate([getattr(t, name) for t in tasks]) for name in _FROM_TASK})
    joined["b0"] = np.concatenate([t.b0 for t in tasks]).astype(np.float64)
    joined["T_indptr"] = np.concatenate([t.T.indptr for t in tasks])
    joined["T_indices"] = np.concatenate([t.T.indices for t in tasks])
    joined["T_data"] = np.concatenate([t.T.data for t in tasks])
    return joined


def _cumulative(sizes: list[int]) -> np.ndarray:
    """The offsets of parts of these sizes laid end to end: 0, then the running sums."""
    return np.concatenate([[0], np.cumsum(sizes)]).astype(np.int64)


class Solver(NamedTuple):
    """How the banded systems of a batch are factorised and solved."""

    dgbtrf: int
    """The address of LAPACK's dgbtrf (planning.lapack.DGBTRF)."""
    dgbtrs: int
    """The address of LAPACK's dgbtrs (planning.lapack.DGBTRS)."""
    compiled_lu: np.ndarray
    """bool [n]: task j factorised and solved by planning.bandlu (LAPACK's numbers, checked on
    this machine), else by LAPACK."""
    workspace: tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]
    """Where bandlu.factor records the factors' non-zeros (bandlu.workspace, sized for the
    largest task)."""
    signals: int
    """The address of CPython's PyErr_CheckSignals (planning.lapack.CHECK_SIGNALS): the paper
    rule's loop asks it between iterations whether Ctrl-C was pressed."""


class PaperRule(NamedTuple):
    """The settings of a paper-rule run (batch.paper_rule_run)."""

    epsilon: float
    """ε of the ε-greedy policies π_{α,ε}."""
    mask: np.ndarray
    """bool [n_sigma, n_alpha]: A_ab(σ), the abstract actions of each abstract state."""
    soft: np.ndarray
    """float [n_sigma, n_alpha]: the ε/|A_ab(σ)| part of every π_{α,ε}(σ)."""
    acting: np.ndarray
    """int: the abstract states with at least one abstract action."""
    reverse: bool
    """Ties of the argmax of G go to the last abstract action (else the first)."""
    max_iterations: int
    """The most iterations."""
    tolerance: float
    """The least rise of Σ_j W_j that counts as progress for the patience stop."""
    patience: int
    """Iterations without progress that stop the run."""
