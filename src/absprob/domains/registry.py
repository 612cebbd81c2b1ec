"""The registry of domain classes: one record per class, looked up by name everywhere.

A record says how a task of the class is made: read a problem (a map file, a shipped name,
or whatever the class's loader accepts), list its goals, turn (problem, goal) into a
:class:`~absprob.domains.base.GroundModel`, and name the task. The compiler
(:mod:`absprob.tasks`), the policy reader, the Gymnasium environments and the experiment
configurations find a class only here, so a class registered from a user's own module
works wherever the shipped ones do (docs/domains.md).

The shipped classes are registered on first lookup (importing their packages costs a
little, and the command line imports this module). A record registered from a module
outside the package remembers that module's file, so that a worker process of an
experiment, which has not imported it, can import it again (:func:`domain_source`,
:func:`require_domain`).
"""

from __future__ import annotations

import contextlib
import contextvars
import dataclasses
import hashlib
import importlib
import importlib.util
import os
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

from ..support.checks import cut, shown
from ..errors import ParameterError
from ..relational import DomainClass
from .base import GroundModel, file_label

Problem = Any
"""Whatever a domain class's loader returns (a NavMap, a TerrainMap, a user's own object)."""


def _no_shipped() -> dict[str, Path]:
    return {}


@dataclass(frozen=True)
class DomainRecord:
    """One domain class and how its tasks are made.

    ``load(ref)`` reads a problem from a reference (a shipped name or a file path for the
    grid classes); ``goals(problem)`` names its goals; ``ground_model(problem, goal)`` is
    the ground RMDP of one task. The optional fields have defaults that suit a class whose
    problems have no name line: see :meth:`task_name` and :meth:`source`.
    """

    name: str
    domain_class: DomainClass
    load: Callable[[str], Problem]
    goals: Callable[[Problem], tuple[str, ...]]
    ground_model: Callable[[Problem, str], GroundModel]
    shipped: Callable[[], Mapping[str, Path]] = _no_shipped
    """The problem files shipped with the class, by name (a reference that is one of these
    names is read from there)."""
    name_task: Callable[[str, Problem, str], str] | None = None
    """(reference, problem, goal) -> the task's name; unset: ``LABEL:GOAL``, LABEL the
    problem's ``name`` attribute when it has a non-empty one, else the file label."""
    draw: Callable[[Problem], str] | None = None
    """A text picture of a problem (the Gymnasium env's "ansi" render shows it)."""
    env: str | Callable[..., Any] | None = None
    """The Gymnasium environment class of the class's tasks, or its ``"module:Class"`` entry
    point; unset: the generic :class:`absprob.envs.domain.DomainEnv`."""
    default_problem: str | None = None
    """The problem an environment or a command uses when none is named; unset: one must be."""
    default_goal: str | None = None
    """The goal an environment uses when none is named; unset: one must be."""
    map_figure: Callable[[Path, str, Sequence[str]], Path] | None = None
    """(path, problem reference, goal names) -> the picture of the problem with those goals
    marked, written to ``path`` (the report's Figs. 8 and 9); unset: the report draws none."""
    place_goals: Callable[[str, int, str], tuple[str, str]] | None = None
    """(problem reference, seed, rule) -> (file name, file text) of the problem with its goals
    placed at random under ``rule`` (``[placement] seed``); unset: placement is refused."""
    origin: str | None = field(default=None, compare=False)
    """The file of the module that registered the record (set by :func:`register_domain`)."""

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ParameterError(f"domain record name = {self.name!r} must be an identifier (letters, digits, _)")
        if not isinstance(self.domain_class, DomainClass):
            raise ParameterError(f"domain record {self.name!r}: domain_class must be a DomainClass, "
                                 f"got {type(self.domain_class).__name__}")
        if self.domain_class.name != self.name:
            raise ParameterError(f"domain record {self.name!r} holds the domain class {self.domain_class.name!r}: "
                                 "the two names must be the same (policy files name the class)")
        for hook in ("load", "goals", "ground_model", "shipped"):
            if not callable(getattr(self, hook)):
                raise ParameterError(f"domain record {self.name!r}: {hook} must be callable")
        for hook in ("map_figure", "place_goals", "name_task", "draw"):
            if getattr(self, hook) is not None and not callable(getattr(self, hook)):
                raise ParameterError(f"domain record {self.name!r}: {hook} must be callable or unset")
        for default in ("default_problem", "default_goal"):
            if getattr(self, default) is not None and not isinstance(getattr(self, default), str):
                raise ParameterError(f"domain record {self.name!r}: {default} must be a string or unset")

    def task_name(self, ref: str, problem: Problem, goal: str) -> str:
        """The name of the task (reference, goal): unique per problem file and goal."""
        if self.name_task is not None:
            return self.name_task(ref, problem, goal)
        label = getattr(problem, "name", None)
        if not isinstance(label, str) or not label:
            label = file_label(ref, dict(self.shipped()))
        return f"{label}:{goal}"

    def source(self, ref: str) -> Path | None:
        """The file a reference reads (a shipped problem or an existing file), else None (a
        problem the loader builds in code)."""
        shipped = self.shipped()
        if ref in shipped:
            return Path(shipped[ref])
        try:
            return Path(ref) if Path(ref).is_file() else None
        except (OSError, ValueError):
            return None

    def check_goal(self, problem: Problem, goal: str, where: str = "") -> None:
        """ParameterError unless ``goal`` is one of the problem's goals."""
        known = tuple(self.goals(problem))
        if goal not in known:
            listed = ", ".join(known[:40]) + (", ..." if len(known) > 40 else "") or "none"
            label = cut(str(getattr(problem, "name", "") or "the problem"))
            raise ParameterError(f"{where + ': ' if where else ''}unknown goal {shown(goal)} on map {label}; "
                                 f"its goals are {listed}")


_BUILTIN = {"navigation": "absprob.domains.navigation.record", "terrain": "absprob.domains.terrain.record",
            "objects": "absprob.domains.objects.record"}
"""The shipped classes: the module that defines each one's RECORD (imported on first lookup)."""
_RECORDS: dict[str, DomainRecord] = {}
_LOCK = threading.RLock()


def register_domain(record: DomainRecord, replace: bool = False) -> DomainRecord:
    """Register a domain class under its name and return the record as stored (with its
    ``origin``). Registering an equal record again is a no-op; another record under a name
    already taken is refused unless ``replace`` (a module run again, as a notebook cell is,
    passes ``replace=True``)."""
    if not isinstance(record, DomainRecord):
        raise ParameterError(f"register_domain takes a DomainRecord, got {type(record).__name__}")
    if record.origin is None:
        module = sys.modules.get(getattr(record.ground_model, "__module__", "") or "")
        origin = getattr(module, "__file__", None)
        name = str(getattr(module, "__name__", ""))
        if origin is not None and name != "__main__" and not name.startswith("absprob."):  # a script cannot be imported again
            record = dataclasses.replace(record, origin=str(origin))
    with _LOCK:
        if record.name in _BUILTIN and record.name not in _RECORDS:  # a shipped name is taken, loaded or not
            _load_builtin(record.name)
        held = _RECORDS.get(record.name)
        if held is not None and not replace and held != record:
            raise ParameterError(f"a domain class named {record.name!r} is registered already "
                                 f"(from {held.origin or 'absprob'}): choose another name, or pass replace=True")
        _RECORDS[record.name] = record
        return record


def _load_builtin(name: str) -> DomainRecord:
    module = importlib.import_module(_BUILTIN[name])
    record: DomainRecord = module.RECORD
    _RECORDS.setdefault(name, record)
    return _RECORDS[name]


def registered_domains() -> tuple[str, ...]:
    """The names of the registered domain classes (the shipped ones first)."""
    with _LOCK:
        return tuple(dict.fromkeys([*_BUILTIN, *_RECORDS]))


def domain_record(name: str) -> DomainRecord:
    """The record of a registered domain class; a one-line error naming the registered ones."""
    with _LOCK:
        record = _RECORDS.get(name) if isinstance(name, str) else None
        if record is None and isinstance(name, str) and name in _BUILTIN:
            record = _load_builtin(name)
    if record is None:
        raise ParameterError(f"unknown domain class {name!r} (registered: {', '.join(registered_domains())}; "
                             "a class of your own is registered with absprob.domains.register_domain)")
    return record


def domain_source(name: str) -> tuple[str, str | None]:
    """(name, file of the module that registered it): what :func:`require_domain` needs to
    find the class in a process that has not imported that module."""
    return name, domain_record(name).origin


def require_domain(source: tuple[str, str | None]) -> DomainRecord:
    """The record of ``source`` (from :func:`domain_source`), importing the registering
    module from its file first when this process does not know the class yet."""
    name, origin = source
    with _LOCK:
        known = name in _RECORDS or name in _BUILTIN
    if not known and origin is not None:
        _import_file(origin)
    return domain_record(name)


def _user_module_name(origin: str) -> str:
    """The name a user's module file is imported under (one per absolute path)."""
    return "absprob_user_" + "".join(c if c.isalnum() else "_" for c in os.path.splitext(os.path.abspath(origin))[0])


def _import_file(origin: str) -> None:
    module_name = _user_module_name(origin)
    if module_name in sys.modules:
        return
    spec = importlib.util.spec_from_file_location(module_name, origin)
    if spec is None or spec.loader is None:
        raise ParameterError(f"cannot import the module that registered a domain class: {origin}")
    module = importlib.util.module_from_spec(spec)
    sys.modules[module_name] = module
    try:
        spec.loader.exec_module(module)
    except Exception:
        del sys.modules[module_name]
        raise


_TRUSTED: contextvars.ContextVar[bool] = contextvars.ContextVar("absprob_trusted_modules", default=False)


@contextlib.contextmanager
def trusted_modules(trust: bool = True) -> Iterator[None]:
    """Inside the block, a module named by a configuration is imported (its code runs); outside
    it only a module this process has imported already is accepted (``--trust-config``)."""
    token = _TRUSTED.set(bool(trust))
    try:
        yield
    finally:
        _TRUSTED.reset(token)


def _resolved(spec: str, where: str, relative_to: str | os.PathLike | None) -> tuple[str, bool]:
    """(the module's name, or its file's absolute path; whether it is a file), without importing."""
    if not isinstance(spec, str) or not spec.strip():
        raise ParameterError(f"{where} = {shown(spec)} must name a module or a .py file")
    if spec.endswith(".py") or os.sep in spec or "/" in spec:
        path = Path(spec).expanduser()
        if relative_to is not None and not path.is_absolute():
            path = Path(relative_to) / path
        return str(path.resolve()), True
    return spec, False


def _imported(resolved: str, is_file: bool) -> bool:
    return (_user_module_name(resolved) if is_file else resolved) in sys.modules


def module_digest(spec: str) -> str | None:
    """SHA-256 of the source of a module named as :func:`import_module_of` returns it (a file's
    absolute path, or the name of an imported module with a file); None when it has none."""
    path: str | None = spec if os.path.isabs(spec) else getattr(sys.modules.get(spec), "__file__", None)
    if path is None or not os.path.isfile(path):
        return None
    with open(path, "rb") as handle:
        return hashlib.sha256(handle.read()).hexdigest()


def import_configured_module(spec: str, where: str, relative_to: str | os.PathLike | None = None,
                             sha256: str | None = None) -> str:
    """A module a configuration names (``domain_module``): accepted when this process has
    imported it already (``--domain-module`` names it, or the user's own code imported it: then
    nothing runs now), imported inside :func:`trusted_modules`, refused in one line otherwise.
    A module whose source no longer has the ``sha256`` a run recorded is refused first, whoever
    consents. Returns what :func:`import_module_of` returns."""
    resolved, is_file = _resolved(spec, where, relative_to)
    if is_file and not Path(resolved).is_file():
        raise ParameterError(f"{where} = {shown(spec)}: no such file ({resolved})")
    if sha256 is not None and is_file and module_digest(resolved) != sha256:
        raise ParameterError(f"{where} = {shown(spec)}: {resolved} is not the module this run was made with (its "
                             "SHA-256 differs from domain_module_sha256): restore that file, or start a new --out")
    if _imported(resolved, is_file):
        return resolved
    if not _TRUSTED.get():
        shown_path = f" ({resolved})" if is_file and resolved != spec else ""
        raise ParameterError(f"{where} = {shown(spec)}{shown_path} names code the configuration would run: it is not "
                             f"imported unless the command line says so: --domain-module {cut(spec)} (or "
                             "--trust-config, only for a file you trust)")
    return import_module_of(spec, where, relative_to)


def import_module_of(spec: str, where: str, relative_to: str | os.PathLike | None = None) -> str:
    """Import a user's module by its name (``my_domains``) or its file (``my_domains.py``, a
    path; relative to ``relative_to`` when given), so that its ``register_domain(...)`` calls
    run; returns the module name or the file's absolute path, as given again it imports nothing
    twice. Every failure is one ParameterError naming ``where`` (an option or a key)."""
    resolved, is_file = _resolved(spec, where, relative_to)
    if is_file:
        path = Path(resolved)
        if not path.is_file():
            raise ParameterError(f"{where} = {shown(spec)}: no such file ({path})")
        try:
            _import_file(str(path))
        except Exception as e:  # the user's code: its error, in one line
            raise ParameterError(f"{where} = {shown(spec)}: importing {path} failed: {type(e).__name__}: {cut(str(e))}") from None
        return str(path)
    try:
        with _without_current_folder():
            importlib.import_module(spec)
    except ModuleNotFoundError as e:
        if e.name is not None and (spec == e.name or spec.startswith(e.name + ".")):
            beside = Path(spec.split(".")[0] + ".py")
            how = (f"the current folder is not searched: give the file, {beside}" if beside.is_file() else
                   "give a module on the Python path, or the path of its .py file")
            raise ParameterError(f"{where} = {shown(spec)}: no module of that name is importable ({how})") from None
        raise ParameterError(f"{where} = {shown(spec)}: importing it failed: {e}") from None
    except Exception as e:
        raise ParameterError(f"{where} = {shown(spec)}: importing it failed: {type(e).__name__}: {cut(str(e))}") from None
    return spec


@contextlib.contextmanager
def _without_current_folder() -> Iterator[None]:
    """A module named (not a file) is looked up on the Python path without the current folder
    that ``python -m`` (or ``-c``) puts first: a file there runs only when the user gives its
    path (a folder the user puts on PYTHONPATH stays)."""
    saved = sys.path[:]
    if saved and saved[0] in {"", ".", os.getcwd()}:
        sys.path[:] = saved[1:]
    try:
        yield
    finally:
        sys.path[:] = saved


def check_registers(spec: str, name: str, where: str) -> None:
    """ParameterError unless the domain class ``name`` is registered (after importing ``spec``)."""
    if name not in registered_domains():
        raise ParameterError(f"{where} = {shown(spec)} registers no domain class {shown(name)} "
                             f"(registered: {', '.join(registered_domains())})")
