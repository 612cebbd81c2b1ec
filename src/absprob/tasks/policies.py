"""Stochastic abstract policies π_ab(σ, α) and libraries of them (paper §II-C).

A policy is keyed by canonical abstract states, so it applies to any task of its domain
class; on a task it becomes arrays through the task's registry ids. An abstract state the
policy has never seen gets the uniform distribution over A_ab(σ) (the paper's rule).

File format (JSON, documented in docs/policy-format.md)::

    {"format": "absprob-policy", "version": 1, "domain_class": "navigation",
     "existential": false, "abstract_actions": [...],
     "policy": {"<abstract state>": {"<abstract action>": p, ...}, ...},
     "metadata": {...}}

with two optional fields of the fallback: ``"fallback"`` (absent: ``"uniform"``) and
``"existential_policy"`` (same shape as ``"policy"``, keyed by existential readings).

A library is ``{"format": "absprob-library", "version": 1, "policies": [<policy>, ...],
"metadata": {...}}``.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from typing import Any, Iterable, Mapping

import numpy as np

from ..support import files
from ..domains import domain_class
from ..support.checks import cut, shown
from ..errors import AbsprobError, PolicyFileError
from .fallback import FallbackLookup
from .fallback_names import FALLBACKS, check_fallback
from ..relational import AbstractState, DomainClass, conjunction, is_variable
from ..relational.domain_class import abstract_actions_of
from .compiled import AbstractRegistry, CompiledTask

POLICY_FORMAT = "absprob-policy"
LIBRARY_FORMAT = "absprob-library"
VERSION = 1
TOLERANCE = 1e-6  # how far from 1 the probabilities of one abstract state may sum
MAX_STATE_ATOMS = 256  # a navigation state has a dozen; bounds the canonicalisation of a file's key
MAX_CHECKED_STATES = 100_000  # keys of policy files remembered as checked (see _PolicyReader.checked_state)
_CHECKED_STATES: dict[tuple[int, str, bool], tuple[DomainClass, AbstractState, tuple[str, ...]]] = {}


def domain_class_named(name: str) -> DomainClass:
    """The registered domain class of that name (the shipped ones or a user's, see
    :func:`absprob.domains.register_domain`)."""
    return domain_class(name)


@dataclass(eq=False)
class AbstractPolicy:
    """π_ab as a table {σ key: probabilities over the class's abstract actions}."""

    domain_class: DomainClass
    table: dict[tuple, np.ndarray] = field(default_factory=dict)
    existential: bool = False
    metadata: dict[str, Any] = field(default_factory=dict)
    fallback: str = "uniform"
    """What an unseen abstract state gets: "uniform" (the paper's), "existential", "nearest", "nearest-strict" or "nearest-blend"."""
    existential_table: dict[tuple, np.ndarray] = field(default_factory=dict)
    """π per existential reading of the seen abstract states (what "existential" looks up)."""

    def __post_init__(self) -> None:
        check_fallback(self.fallback)

    def fallback_lookup(self) -> FallbackLookup:
        """The lookup of unseen abstract states (built once per table and fallback)."""
        stamp = (self.fallback, len(self.table), len(self.existential_table))
        cached = getattr(self, "_fallback_lookup", None)
        if cached is None or cached[0] != stamp:
            cached = (stamp, FallbackLookup(self.domain_class, self.table, self.existential_table, self.fallback, self.existential))
            self._fallback_lookup = cached
        return cached[1]

    def with_fallback(self, fallback: str) -> "AbstractPolicy":
        """The same policy with another fallback for unseen abstract states (its existential table kept)."""
        return AbstractPolicy(self.domain_class, self.table, self.existential, dict(self.metadata), fallback,
                              self.existential_table)

    @property
    def n_actions(self) -> int:
        return len(self.domain_class.abstract_actions)

    def __len__(self) -> int:
        return len(self.table)

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, AbstractPolicy)
            and self.domain_class.name == other.domain_class.name
            and self.existential == other.existential
            and self.table.keys() == other.table.keys()
            and all(np.array_equal(p, other.table[k]) for k, p in self.table.items())
            and self.metadata == other.metadata
            and self.fallback == other.fallback
            and self.existential_table.keys() == other.existential_table.keys()
            and all(np.array_equal(p, other.existential_table[k]) for k, p in self.existential_table.items())
        )

    def probabilities(self, sigma: AbstractState) -> np.ndarray:
        """π_ab(σ, ·); for a σ never seen, the policy's fallback (default uniform over A_ab(σ))."""
        return self.fallback_lookup().resolve(sigma.key)[0]

    # -- arrays over a registry ------------------------------------------------------------

    def to_matrix(self, registry: AbstractRegistry, needed: Iterable[int] | None = None) -> np.ndarray:
        """[n_abstract_states, n_abstract_actions]; unseen σ uniform over A_ab(σ), or what the
        policy's fallback finds (only in the rows ``needed``, default all: a fallback lookup costs)."""
        self._check_registry(registry)
        mask = registry.action_mask()
        counts = mask.sum(axis=1, keepdims=True)
        matrix = np.divide(mask, counts, out=np.zeros(mask.shape), where=counts > 0)
        for key, p in self.table.items():
            sid = registry.get(AbstractState(key))
            if sid is not None and sid < len(matrix):  # a state another thread added since the mask
                matrix[sid] = p
        if self.fallback != "uniform":
            lookup = self.fallback_lookup()
            for sid in range(len(registry)) if needed is None else needed:
                key = registry.state(int(sid)).key
                if key not in self.table:
                    matrix[int(sid)] = lookup.resolve(key)[0]
        return matrix

    @classmethod
    def from_matrix(
        cls, registry: AbstractRegistry, matrix: np.ndarray, rows: Iterable[int] | None = None, **metadata: Any
    ) -> "AbstractPolicy":
        """Keep the given rows (default: all) of a matrix over registry ids."""
        rows = range(len(registry)) if rows is None else rows
        table = {registry.state(int(i)).key: np.array(matrix[int(i)], dtype=np.float64) for i in rows}
        return cls(registry.domain_class, table, registry.existential, dict(metadata))

    def entry_probabilities(self, task: CompiledTask) -> np.ndarray:
        """π_ab(ξ(s), α) for every (s, α) entry of the task, aligned with ``task.alpha_id``."""
        matrix = self.to_matrix(task.registry, np.unique(task.sigma))
        return matrix[task.sigma[task.entry_state], task.alpha_id]

    def _check_registry(self, registry: AbstractRegistry) -> None:
        if registry.domain_class.name != self.domain_class.name or registry.existential != self.existential:
            raise AbsprobError(
                f"policy of domain class {self.domain_class.name!r} (existential={self.existential}) "
                f"cannot be applied to tasks of {registry.domain_class.name!r} "
                f"(existential={registry.existential})"
            )

    # -- JSON ---------------------------------------------------------------------------------

    def to_dict(self) -> dict[str, Any]:
        names = self.domain_class.abstract_actions
        out = {
            "format": POLICY_FORMAT,
            "version": VERSION,
            "domain_class": self.domain_class.name,
            "existential": self.existential,
            "abstract_actions": list(names),
            "policy": {
                str(AbstractState(key)): {names[a]: float(p[a]) for a in np.flatnonzero(p)}
                for key, p in sorted(self.table.items(), key=lambda kv: str(AbstractState(kv[0])))
            },
            "metadata": self.metadata,
        }
        # written only when set, so a policy at the paper's defaults keeps its exact bytes (and hash)
        if self.fallback != "uniform":
            out["fallback"] = self.fallback
        if self.existential_table:
            out["existential_policy"] = _table_dict(self.existential_table, names)
        return out

    @classmethod
    def from_dict(cls, data: Any, path: str = "<policy>", where: str = "") -> "AbstractPolicy":
        return _PolicyReader(path, where).policy(data)

    def save(self, path: str | os.PathLike) -> None:
        _write_json(path, self.to_dict())

    @classmethod
    def load(cls, path: str | os.PathLike) -> "AbstractPolicy":
        data = _read_json(path)
        if isinstance(data, dict) and data.get("format") == LIBRARY_FORMAT:
            raise PolicyFileError(f"{path} holds a policy library, not a single policy (use load_library)", str(path))
        return cls.from_dict(data, str(path))


def _table_dict(table: dict[tuple, np.ndarray], names: tuple[str, ...]) -> dict[str, dict[str, float]]:
    return {
        str(AbstractState(key)): {names[a]: float(p[a]) for a in np.flatnonzero(p)}
        for key, p in sorted(table.items(), key=lambda kv: str(AbstractState(kv[0])))
    }


def save_library(policies: list[AbstractPolicy], path: str | os.PathLike, **metadata: Any) -> None:
    _write_json(path, library_to_dict(policies, **metadata))


def library_to_dict(policies: list[AbstractPolicy], **metadata: Any) -> dict[str, Any]:
    return {"format": LIBRARY_FORMAT, "version": VERSION, "policies": [p.to_dict() for p in policies], "metadata": metadata}


def load_library(path: str | os.PathLike) -> list[AbstractPolicy]:
    """A library file, or a single policy file read as a library of one."""
    data = _read_json(path)
    reader = _PolicyReader(str(path))
    if isinstance(data, dict) and data.get("format") == POLICY_FORMAT:
        return [reader.policy(data)]
    reader.expect(data, dict, "the file")
    reader.header(data, LIBRARY_FORMAT)
    reader.metadata(data, "the file")
    items = reader.field(data, "policies", list, "the file")
    if not items:
        reader.fail("field 'policies' is empty: a library holds at least one policy")
    return [_PolicyReader(str(path), f"policies[{i}]").policy(item) for i, item in enumerate(items)]


def _write_json(path: str | os.PathLike, data: Mapping[str, Any]) -> None:
    try:
        text = json.dumps(data, indent=1) + "\n"
    except (TypeError, ValueError) as e:  # before touching the disk: nothing half-written
        raise AbsprobError(f"cannot write {path}: the policy's metadata is not JSON data ({e})") from None
    files.atomic_write(path, text)


def _read_json(path: str | os.PathLike) -> Any:
    return files.load_json(path, PolicyFileError, "policy file")


class _PolicyReader:
    """Validates a policy object, naming the file, the field and the value at fault."""

    def __init__(self, path: str, where: str = ""):
        self.path, self.where = path, where

    def fail(self, message: str) -> None:
        prefix = f"{self.where}: " if self.where else ""
        raise PolicyFileError(prefix + message, self.path)

    def expect(self, value: Any, kind: type | tuple, what: str) -> None:
        if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
            names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
            self.fail(f"{what} must be a JSON {_json_name(names)}, got {json.dumps(value)[:60]}")

    def field(self, data: dict, name: str, kind: type | tuple, what: str) -> Any:
        if name not in data:
            self.fail(f"missing field {name!r} in {what}")
        self.expect(data[name], kind, f"field {name!r}")
        return data[name]

    def header(self, data: dict, fmt: str) -> None:
        got = self.field(data, "format", str, "the policy" if fmt == POLICY_FORMAT else "the file")
        if got != fmt:
            self.fail(f"field 'format' is {shown(got)}, expected {fmt!r}")
        version = self.field(data, "version", int, "the file")
        if version != VERSION:
            self.fail(f"field 'version' is {version}, this absprob reads version {VERSION}")

    def abstract_state(self, dc: DomainClass, text: str, existential: bool) -> AbstractState:
        """Vocabulary, arities and background knowledge first: only a sensible conjunction of
        bounded size reaches the canonicalisation."""
        try:
            atoms = conjunction(text)
        except AbsprobError as e:
            self.fail(f"abstract state {shown(text)}: {e}")
        if len(atoms) > MAX_STATE_ATOMS:
            self.fail(f"abstract state {shown(text)} has {len(atoms)} atoms, more than the {MAX_STATE_ATOMS} "
                      "a policy file may give one abstract state")
        ground = sorted({t for a in atoms for t in a.args if not is_variable(t)})
        if ground:
            self.fail(f"abstract state {shown(text)}: {cut(', '.join(ground))} is a constant; abstract states are "
                      "written with variables (upper-case, e.g. X0)")
        problems = dc.vocabulary_problems(atoms) or dc.state_problems(atoms)
        if problems:
            self.fail(f"abstract state {shown(text)}: {problems[0]}")
        try:
            return dc.parse_abstract(text, existential)
        except AbsprobError as e:
            self.fail(f"abstract state {shown(text)}: {e}")
        raise AssertionError("unreachable")

    def checked_state(self, dc: DomainClass, text: str, existential: bool) -> tuple[AbstractState, tuple[str, ...]]:
        """The abstract state of a key of the file and its A_ab, checked once per process for
        each (domain class, spelling, reading): the same keys recur in every policy of a run."""
        known = _CHECKED_STATES.get((id(dc), text, existential))
        if known is None or known[0] is not dc:
            sigma = self.abstract_state(dc, text, existential)  # raises, naming the file, if it is not sound
            known = (dc, sigma, abstract_actions_of(dc, sigma.key))
            if len(_CHECKED_STATES) >= MAX_CHECKED_STATES:
                _CHECKED_STATES.clear()
            _CHECKED_STATES[(id(dc), text, existential)] = known
        return known[1], known[2]

    def policy(self, data: Any) -> AbstractPolicy:
        self.expect(data, dict, "the policy")
        self.header(data, POLICY_FORMAT)
        try:
            dc = domain_class_named(self.field(data, "domain_class", str, "the policy"))
        except AbsprobError as e:
            self.fail(f"field 'domain_class': {e}")
        names = dc.abstract_actions
        actions_in = self.field(data, "abstract_actions", list, "the policy")
        if actions_in != list(names):
            self.fail(f"field 'abstract_actions' is {json.dumps(actions_in)[:120]}, but domain class {dc.name!r} has "
                      f"the abstract actions {json.dumps(list(names))}")
        existential = self.field(data, "existential", bool, "the policy")
        table_in = self.field(data, "policy", dict, "the policy")
        metadata = self.metadata(data, "the policy")
        table = self.table(dc, table_in, existential)
        fallback = data.get("fallback", "uniform")
        try:
            check_fallback(fallback)
        except AbsprobError:
            self.fail(f"field 'fallback' is {json.dumps(fallback)[:60]}, expected one of {', '.join(FALLBACKS)}")
        extra = data.get("existential_policy", {})
        self.expect(extra, dict, "field 'existential_policy'")
        existential_table = self.table(dc, extra, True)
        return AbstractPolicy(dc, table, existential, metadata, fallback, existential_table)

    def metadata(self, data: dict, what: str) -> dict[str, Any]:
        """The metadata object, required; the keys absprob writes and reads back (METADATA) have
        their types, any other key is free-form."""
        metadata = self.field(data, "metadata", dict, what)
        for key, kind in METADATA.items():
            if key in metadata and not _is_kind(metadata[key], kind):
                self.fail(f"field 'metadata.{key}' must be {kind}, got {cut(json.dumps(metadata[key]), 60)}")
        return metadata

    def table(self, dc: DomainClass, table_in: dict, existential: bool) -> dict[tuple, np.ndarray]:
        """The probabilities per abstract state of one table of the file, checked."""
        names = dc.abstract_actions
        table = {}
        for text, probs in table_in.items():
            sigma, avail = self.checked_state(dc, text, existential)
            self.expect(probs, dict, f"the probabilities of abstract state {shown(text)}")
            p = np.zeros(len(names))
            for alpha, value in probs.items():
                if alpha not in names:
                    self.fail(f"abstract state {shown(text)}: {shown(alpha)} is not an abstract action of domain class {dc.name!r} (known: {', '.join(names)})")
                self.expect(value, (int, float), f"probability of {shown(alpha)} in abstract state {shown(text)}")
                if isinstance(value, int) and abs(value) > 1e300:
                    value = math.inf if value > 0 else -math.inf  # a JSON integer too large for a float
                if not math.isfinite(value) or value < 0:
                    self.fail(f"abstract state {shown(text)}: probability of {shown(alpha)} is {value}, it must be >= 0")
                if value > 0 and alpha not in avail:
                    self.fail(f"abstract state {shown(text)}: {shown(alpha)} is not available there (A_ab = {', '.join(avail) or 'none'})")
                p[names.index(alpha)] = float(value)
            total = p.sum()
            if avail and abs(total - 1.0) > TOLERANCE:
                self.fail(f"abstract state {shown(text)}: probabilities sum to {total:.9g}, not 1")
            if sigma.key in table:
                self.fail(f"abstract state {shown(text)} appears twice (as another spelling of {sigma})")
            table[sigma.key] = p
        return table


NAMES = "an array of strings"
MAP_RECORDS = "an array of objects {name: string, sha256: string, goals: array of strings}"
METADATA = {
    "planner": "a string", "source_tasks": NAMES, "epsilon": "a number", "iterations": "an integer",
    "objective": "a number", "step": "a string", "gap": "a number", "map": "a string", "gamma": "a number",
    "converged": "a boolean", "delta": "a number", "order": NAMES, "entered": NAMES, "kind": "a string",
    "rule": "a string", "groups": "an array of arrays of strings", "maps": MAP_RECORDS, "buildings": "an integer",
    "building_seed": "an integer",
}
"""The metadata keys absprob's planners and library builders write (``library show`` prints
them), by the JSON type each must have."""


def _is_kind(value: Any, kind: str) -> bool:
    if kind == "a string":
        return isinstance(value, str)
    if kind == "a boolean":
        return isinstance(value, bool)
    if kind == "an integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if kind == "a number":
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind == NAMES:
        return isinstance(value, list) and all(isinstance(v, str) for v in value)
    if kind == MAP_RECORDS:
        return isinstance(value, list) and all(
            isinstance(v, dict) and set(v) == {"name", "sha256", "goals"} and isinstance(v["name"], str)
            and isinstance(v["sha256"], str) and _is_kind(v["goals"], NAMES) for v in value)
    return isinstance(value, list) and all(_is_kind(v, NAMES) for v in value)


def _json_name(python_name: str) -> str:
    return {"dict": "object", "list": "array", "str": "string", "int": "integer", "float": "number",
            "bool": "boolean"}.get(python_name, python_name).replace("int or float", "number")
