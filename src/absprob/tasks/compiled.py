"""Compiled tasks: a task ⟨D, R, G, b0⟩ as the flat arrays that planning and learning use.

A :class:`Task` is plain data (which map, which goal, γ); :func:`compile_task` turns it into a
:class:`CompiledTask` once: sparse transitions, R, b0, the abstract-state id of every ground
state and A_α(s) as CSR-style flat arrays. Abstract-state ids come from an
:class:`AbstractRegistry` keyed by the canonical form, so one abstract policy (an array over
registry ids) applies to every task of the domain class, on any map.
"""

from __future__ import annotations

import dataclasses
import gc
import os
import threading
from contextlib import contextmanager
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Hashable, NamedTuple

import numpy as np

from ..domains.base import GroundModel
from ..domains import domain_record
from ..support.checks import check_range, cut
from ..errors import AbsprobError, ParameterError
from ..support.memo import memoize
from ..relational import AbstractState, DomainClass, available_abstract_actions

if TYPE_CHECKING:
    import scipy.sparse as sp


ROW_TOLERANCE = 1e-6  # how far from 1 the move or α probabilities of one state may sum


class AbstractRegistry:
    """Abstract states of one domain class (under one reading of the variables), numbered in
    the order they are first met. Also records A_ab(σ), which must be the same for every
    ground state of σ (checked). Safe under threads: cells compiled at once in one process
    grow it together."""

    def __init__(self, domain_class: DomainClass, existential: bool = False):
        self.domain_class = domain_class
        self.existential = existential
        self._ids: dict[tuple, int] = {}
        self._states: list[AbstractState] = []
        self._actions: list[tuple[int, ...]] = []
        self._lock = threading.Lock()
        self._mask = np.zeros((0, len(domain_class.abstract_actions)), dtype=bool)  # action_mask() so far

    def __getstate__(self) -> dict:
        """A snapshot without the lock (locks do not pickle) and without the mask cache, so
        that pickle and copy.deepcopy work; a copy is a registry of its own from then on."""
        with self._lock:
            state = {k: v for k, v in self.__dict__.items() if k not in ("_lock", "_mask")}
            return {**state, "_ids": dict(self._ids), "_states": list(self._states), "_actions": list(self._actions)}

    def __setstate__(self, state: dict) -> None:
        self.__dict__.update(state)
        self._lock = threading.Lock()
        self._mask = np.zeros((0, len(self.domain_class.abstract_actions)), dtype=bool)

    def __len__(self) -> int:
        return len(self._states)

    def __contains__(self, state: AbstractState | str) -> bool:
        return self._key(state) in self._ids

    def _key(self, state: AbstractState | str) -> tuple:
        if isinstance(state, str):
            state = self.domain_class.parse_abstract(state, self.existential)
        return state.key

    def add(self, state: AbstractState, alphas: tuple[int, ...], where: str = "") -> int:
        """The id of σ, registering it (with its abstract actions) on first sight."""
        sid = self._ids.get(state.key)
        if sid is None:
            with self._lock:
                sid = self._ids.get(state.key)
                if sid is None:
                    sid = len(self._states)
                    self._states.append(state)
                    self._actions.append(alphas)
                    self._ids[state.key] = sid  # last: a reader that finds the id finds the state
        if self._actions[sid] != alphas:
            names = self.domain_class.abstract_actions
            raise AbsprobError(
                f"abstract state {state} has abstract actions "
                f"{[names[a] for a in alphas]} in {where or 'a ground state'} but "
                f"{[names[a] for a in self._actions[sid]]} elsewhere: A_ab(σ) must not depend on the ground state"
            )
        return sid

    def id_of(self, state: AbstractState | str) -> int:
        try:
            return self._ids[self._key(state)]
        except KeyError:
            raise KeyError(f"abstract state {state} is not in the registry of {self.domain_class.name!r}") from None

    def get(self, state: AbstractState | str) -> int | None:
        return self._ids.get(self._key(state))

    def state(self, sid: int) -> AbstractState:
        return self._states[sid]

    def actions(self, sid: int) -> tuple[int, ...]:
        """A_ab(σ) as abstract-action indices of the domain class."""
        return self._actions[sid]

    def action_mask(self) -> np.ndarray:
        """bool [n_abstract_states, n_abstract_actions]: which α belong to A_ab(σ) (a new array;
        the rows are built once each, as states are only ever appended)."""
        with self._lock:  # a snapshot: another thread may be adding states
            known = len(self._mask)
            if known < len(self._actions):
                grown = np.zeros((len(self._actions), self._mask.shape[1]), dtype=bool)
                grown[:known] = self._mask
                for sid in range(known, len(self._actions)):
                    grown[sid, list(self._actions[sid])] = True
                self._mask = grown
            return self._mask.copy()


@memoize()
def default_registry(domain_class: DomainClass, existential: bool = False) -> AbstractRegistry:
    """The process-wide registry of a domain class; results never depend on its numbering,
    only on the canonical keys."""
    return AbstractRegistry(domain_class, existential)


@dataclass(frozen=True)
class Task:
    """A task as data: a map (shipped name or file path), a goal name on it, and γ."""

    map: str
    goal: str
    gamma: float = 0.95
    domain_class: str = "navigation"

    def __post_init__(self) -> None:
        check_range("gamma", self.gamma, 0.0, 1.0, low_open=True, high_open=True)

    @property
    def name(self) -> str:
        """``MAP:GOAL``, the name of the compiled task too. MAP is the map's ``name`` line when
        it has one (the shipped maps do), else its file's absolute path without the suffix:
        two files of one stem in different folders are two names. The task's domain class
        names it (terrain tasks end in ``:goal``); reading it reads the map once per process
        (see :func:`problem_of`)."""
        return task_name(self)


@dataclass(frozen=True, eq=False)
class CompiledTask:
    """The arrays of one task. S ground states, M primitive moves, E (state, α) pairs with
    A_α(s) non-empty, G ground actions in all.

    Entries of state s are ``alpha_ptr[s]:alpha_ptr[s+1]``; entry e has abstract action
    ``alpha_id[e]`` and covers the ground actions ``ground_ptr[e]:ground_ptr[e+1]``, whose
    primitive moves are ``ground_move[...]`` (a move may repeat when two ground actions of one
    α mean the same move). Row ``s*M + m`` of ``T`` is the distribution after move m in s;
    rows of goal states and of unavailable moves are empty.
    """

    name: str
    domain_class: DomainClass
    gamma: float
    model: GroundModel = field(repr=False)
    registry: AbstractRegistry = field(repr=False)
    labels: tuple[Hashable, ...] = field(repr=False)
    R: np.ndarray = field(repr=False)
    b0: np.ndarray = field(repr=False)
    terminal: np.ndarray = field(repr=False)
    avail: np.ndarray = field(repr=False)
    T: "sp.csr_matrix" = field(repr=False)
    sigma: np.ndarray = field(repr=False)
    alpha_ptr: np.ndarray = field(repr=False)
    alpha_id: np.ndarray = field(repr=False)
    ground_ptr: np.ndarray = field(repr=False)
    ground_move: np.ndarray = field(repr=False)

    @property
    def n_states(self) -> int:
        return len(self.labels)

    @property
    def n_moves(self) -> int:
        return len(self.domain_class.moves)

    @property
    def goals(self) -> tuple[int, ...]:
        return self.model.goals

    def state_of(self, label: Hashable) -> int:
        try:
            return self.labels.index(label)
        except ValueError:
            raise KeyError(f"{label!r} is not a ground state of task {self.name}") from None

    def abstract_state(self, s: int) -> AbstractState:
        """ξ(s)."""
        return self.registry.state(int(self.sigma[s]))

    def atoms(self, s: int) -> frozenset:
        return self.model.state_atoms[s]

    @cached_property
    def entry_state(self) -> np.ndarray:
        """The ground state s of every (s, α) entry, aligned with ``alpha_id``."""
        return np.repeat(np.arange(self.n_states), np.diff(self.alpha_ptr))

    def check_move_probabilities(self, move_probs: np.ndarray) -> np.ndarray:
        """The matrix as float64, or ParameterError: shape [S, M], finite, >= 0, zero on
        unavailable moves, rows of non-terminal states with any move summing to 1."""
        P = np.asarray(move_probs, dtype=np.float64)
        S, M = self.n_states, self.n_moves
        if P.shape != (S, M):
            raise ParameterError(f"move probabilities for task {self.name} must have shape ({S}, {M}), got {P.shape}")
        if not np.all(np.isfinite(P)) or np.any(P < 0):
            s, m = (int(i[0]) for i in np.nonzero(~np.isfinite(P) | (P < 0)))
            raise ParameterError(f"move probability P[{s}, {m}] = {P[s, m]} in task {self.name} must be finite and >= 0")
        off = ~self.avail & (P > 0) & ~self.terminal[:, None]
        if off.any():
            s, m = (int(i[0]) for i in np.nonzero(off))
            raise ParameterError(
                f"move probability of {self.domain_class.moves[m]} in state {self.labels[s]} of task {self.name} "
                f"is {P[s, m]}, but that move is not available there"
            )
        sums = P.sum(axis=1)
        acting = ~self.terminal & self.avail.any(axis=1)
        bad = np.flatnonzero(acting & (np.abs(sums - 1.0) > ROW_TOLERANCE))
        if len(bad):
            s = int(bad[0])
            raise ParameterError(f"move probabilities of state {self.labels[s]} of task {self.name} sum to {sums[s]:.9g}, not 1")
        P = P.copy()
        P[self.terminal] = 0.0
        return P


@contextmanager
def _collector_paused():
    """Compiling allocates a few small objects per ground state and frees none, so the cyclic
    garbage collector would only rescan every task already held (20 % of a large compile,
    and growing with the tasks held); it is paused meanwhile and restored after."""
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def compile_model(
    model: GroundModel, gamma: float = 0.95, *, existential: bool = False, registry: AbstractRegistry | None = None
) -> CompiledTask:
    """Check every ground state against B, abstract it, and lay the task out as arrays."""
    with _collector_paused():
        return _compile_model(model, gamma, existential, registry)


def _compile_model(model: GroundModel, gamma: float, existential: bool, registry: AbstractRegistry | None) -> CompiledTask:
    check_range("gamma", gamma, 0.0, 1.0, low_open=True, high_open=True)
    registry = _registry_of(model, existential, registry)
    sigma, entries, avail = _abstract_states(model, registry, existential)
    T = _transitions(model, avail)
    terminal = np.zeros(model.n_states, dtype=bool)
    terminal[list(model.goals)] = True
    return CompiledTask(
        name=model.name,
        domain_class=model.domain_class,
        gamma=float(gamma),
        model=model,
        registry=registry,
        labels=model.labels,
        R=terminal.astype(np.float64),
        b0=_start_distribution(model, terminal),
        terminal=terminal,
        avail=avail,
        T=T,
        sigma=sigma,
        alpha_ptr=entries.alpha_ptr,
        alpha_id=entries.alpha_id,
        ground_ptr=entries.ground_ptr,
        ground_move=entries.ground_move,
    )


def _registry_of(model: GroundModel, existential: bool, registry: AbstractRegistry | None) -> AbstractRegistry:
    """The registry given, checked to be of the model's domain class and reading; else the
    process-wide one."""
    dc = model.domain_class
    if registry is None:
        return default_registry(dc, existential)
    if registry.domain_class != dc or registry.existential != existential:
        raise ParameterError(
            f"registry is for domain class {registry.domain_class.name!r} (existential={registry.existential}), "
            f"task {model.name} needs {dc.name!r} (existential={existential})"
        )
    return registry


class _Entries(NamedTuple):
    """The (s, α) entries of a task as flat int32 arrays (see :class:`CompiledTask`)."""

    alpha_ptr: np.ndarray
    alpha_id: np.ndarray
    ground_ptr: np.ndarray
    ground_move: np.ndarray


def _abstract_states(model: GroundModel, registry: AbstractRegistry,
                     existential: bool) -> tuple[np.ndarray, _Entries, np.ndarray]:
    """Every ground state checked against B and abstracted: ξ(s) as a registry id, the
    entries of A_α(s), and which moves are available where (bool [S, M])."""
    dc = model.domain_class
    S, M = model.n_states, len(dc.moves)
    predicates = dc.action_predicates
    sigma = np.empty(S, dtype=np.int32)
    alpha_ptr: list[int] = [0]
    alpha_id: list[int] = []
    ground_ptr: list[int] = [0]
    ground_move: list[int] = []
    avail = np.zeros((S, M), dtype=bool)
    # States alike up to a renaming of constants share B's verdict, ξ(s) and A_ab(σ): checked and
    # abstracted once per shape (a navigation map of 10,000 cells has a few hundred shapes)
    seen: dict[tuple, tuple[int, tuple[int, ...]]] = {}
    for s, (atoms, acts) in enumerate(zip(model.state_atoms, model.actions)):
        move_of = {a: m for a, m in acts}
        shape = dc.shape(atoms, [a for a, _ in acts])
        known = seen.get(shape) if shape is not None else None
        if known is None:
            where = f"{model.name} #{s} {model.labels[s]}"
            dc.check(atoms, [a for a, _ in acts], where)
            covered = available_abstract_actions(dc, move_of)
            alphas = tuple(dc.alpha_index(alpha) for alpha in covered)
            sid = registry.add(dc.abstract(atoms, existential), alphas, where)
            if shape is not None:
                seen[shape] = (sid, alphas)
            groups = list(covered.values())
        else:
            sid, alphas = known
            groups = [[a for a in move_of if a.predicate == predicates[alpha]] for alpha in alphas]
        sigma[s] = sid
        for alpha, ground in zip(alphas, groups):
            alpha_id.append(alpha)
            ground_move.extend(move_of[a] for a in sorted(ground))
            ground_ptr.append(len(ground_move))
        alpha_ptr.append(len(alpha_id))
        for _, m in acts:
            avail[s, m] = True
    entries = _Entries(*(np.asarray(x, dtype=np.int32) for x in (alpha_ptr, alpha_id, ground_ptr, ground_move)))
    return sigma, entries, avail


def _transitions(model: GroundModel, avail: np.ndarray) -> "sp.csr_matrix":
    """T [S*M, S]: row s*M + m the outcomes of move m in s, empty in goal states and for
    unavailable moves; every available move of a non-goal state has outcomes summing to 1,
    and only available moves have any."""
    dc = model.domain_class
    S, M = model.n_states, len(dc.moves)
    rows, cols, vals = [], [], []
    goals = set(model.goals)
    for s in range(S):
        if s in goals:
            continue
        per_move = model.outcomes[s]
        for m in range(M):
            outs = per_move[m]
            if not outs:
                if avail[s, m]:
                    raise AbsprobError(f"{model.name}: move {dc.moves[m]} is available in state {model.labels[s]} "
                                       "but has no outcome (its transition row would be empty)")
                continue
            if not avail[s, m]:
                raise AbsprobError(f"{model.name}: move {dc.moves[m]} has outcomes in state {model.labels[s]} but no action means it")
            total = sum(p for _, p in outs)
            if abs(total - 1.0) > 1e-12:
                raise AbsprobError(f"{model.name}: outcomes of move {dc.moves[m]} in {model.labels[s]} sum to {total}, not 1")
            rows.extend([s * M + m] * len(outs))
            for t, p in outs:
                cols.append(t)
                vals.append(p)
    import scipy.sparse as sp  # here, not at the top: `absprob map show` prints before it needs SciPy

    T = sp.csr_matrix((vals, (rows, cols)), shape=(S * M, S))
    T.sum_duplicates()
    return T


def _start_distribution(model: GroundModel, terminal: np.ndarray) -> np.ndarray:
    """b0: the model's, checked to be a distribution off the goals; else uniform over the
    non-goal states."""
    S = model.n_states
    if model.b0 is None:
        b0 = (~terminal).astype(np.float64)
        if not b0.any():
            raise AbsprobError(f"task {model.name} has no non-goal state: b0 is uniform over the "
                               f"non-goal states, so there is nowhere to start (the map needs a cell besides the goal)")
        b0 /= b0.sum()
        return b0
    b0 = np.asarray(model.b0, dtype=np.float64)
    if b0.shape != (S,) or not np.all(np.isfinite(b0)) or (b0 < 0).any() or abs(b0.sum() - 1.0) > 1e-9:
        raise AbsprobError(f"{model.name}: b0 must be {S} non-negative probabilities summing to 1, "
                           f"got shape {b0.shape} summing to {b0.sum() if b0.size else 0}")
    if (b0[terminal] > 0).any():
        raise AbsprobError(f"{model.name}: b0 puts probability on a goal state, where an episode is empty")
    return b0


@memoize(maxsize=64)
def _problem(domain: str, name: str, stamp: tuple[int, int] | None) -> Any:
    try:
        return domain_record(domain).load(name)
    except AbsprobError:
        raise
    except (OSError, LookupError, TypeError, ValueError) as e:  # a user's loader refusing the reference its own way
        raise ParameterError(f"domain class {domain!r} cannot read the problem {cut(name)}: {e}") from None


def file_stamp(name: str) -> tuple[int, int] | None:
    """(mtime, size) of a map file, so an edited file is parsed again; None for shipped names."""
    try:
        st = os.stat(name)
    except (OSError, ValueError):  # no such file, or a name no file can have (a NUL)
        return None
    return (st.st_mtime_ns, st.st_size)


def problem_of(task: Task) -> Any:
    """The problem (map) of a task as its domain class's loader reads it, once per process
    (per file and stamp: an edited file is read again)."""
    ref = str(task.map)
    stamp = file_stamp(ref)
    shipped = ref in domain_record(task.domain_class).shipped()
    return _problem(task.domain_class, os.path.abspath(ref) if stamp is not None and not shipped else ref, stamp)


def task_name(task: Task) -> str:
    """The name the task's domain class gives it (:meth:`DomainRecord.task_name`)."""
    return domain_record(task.domain_class).task_name(str(task.map), problem_of(task), task.goal)


def ground_model(task: Task) -> GroundModel:
    """The ground model of a task, through its domain class (maps parsed once per process)."""
    record = domain_record(task.domain_class)
    problem = problem_of(task)
    record.check_goal(problem, task.goal)
    return record.ground_model(problem, task.goal)


def compile_task(task: Task, *, existential: bool = False, registry: AbstractRegistry | None = None) -> CompiledTask:
    """Compile a task (map + goal + γ) into arrays, named as the task is (:attr:`Task.name`)."""
    with _collector_paused():
        model = ground_model(task)
        name = task.name
        if model.name != name:  # a map file without a name line: its path, not its stem
            model = dataclasses.replace(model, name=name)
        return compile_model(model, task.gamma, existential=existential, registry=registry)
