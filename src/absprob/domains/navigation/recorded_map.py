"""The map a policy or library file was planned on, as the default ``--map`` of the commands
that use the file (``policy show``, ``learn``).

``absprob plan`` and ``absprob library`` record the ``--map`` they were given in the file's
metadata (``"map"``), as typed: a shipped map name or a path relative to the folder they ran
in. That path is looked up from the current folder first, then from the policy file's folder.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from ...support import files
from ...errors import ParameterError, PolicyFileError
from .mapfile import shipped_maps

DEFAULT_MAP = "fv2006"


def recorded_map(path: str, member: int | None = None) -> str | None:
    """The ``"map"`` of a policy file's metadata, or of a library's (a member's own wins), or None."""
    data = files.load_json(path, PolicyFileError, "policy file")
    if not isinstance(data, dict):
        return None
    candidates = []
    members = data.get("policies")
    if isinstance(members, list):
        for k, item in enumerate(members):
            if (member is None or k == member) and isinstance(item, dict) and isinstance(item.get("metadata"), dict):
                candidates.append(item["metadata"].get("map"))
    meta = data.get("metadata")
    candidates.append(meta.get("map") if isinstance(meta, dict) else None)
    found = [m for m in candidates if isinstance(m, str) and m]
    return found[0] if found else None


def _located(recorded: str, policy_path: str) -> str | None:
    """A map name or path as one that loads from here (a shipped name, a file from the current
    folder, else from the policy file's folder), or None when it is not found."""
    if recorded in shipped_maps() or os.path.isfile(recorded):
        return recorded
    beside = Path(policy_path).parent / recorded
    return str(beside) if not Path(recorded).is_absolute() and beside.is_file() else None


def _identity(name_or_path: str) -> str:
    """What two spellings of one map share: the shipped file or the file's real path."""
    shipped = shipped_maps()
    path = shipped[name_or_path] if name_or_path in shipped else Path(name_or_path)
    return str(path.resolve()) if path.exists() else Path(name_or_path).stem


def map_for(given: str | None, policy_path: str | None, member: int | None = None) -> tuple[str, str]:
    """The map to use and where it came from ("given", "recorded" or "default").

    No ``--map``: the file's recorded map (ParameterError if it cannot be found), else the
    default map. A ``--map`` that differs from the recorded map is used, with a note on stderr.
    """
    recorded = recorded_map(policy_path, member) if policy_path else None
    if given is None:
        if recorded is None:
            return DEFAULT_MAP, "default"
        located = _located(recorded, policy_path or "")
        if located is None:
            raise ParameterError(f"{policy_path} was planned on map {recorded!r}, which is not found (neither a "
                                 f"shipped map nor a file from here or beside {policy_path}): give the map with --map")
        return located, "recorded"
    if recorded is not None and _located(given, "") is not None:  # a --map that does not load: its own error
        located = _located(recorded, policy_path or "")
        if _identity(given) != _identity(located or recorded):
            print(f"absprob: note: {policy_path} was planned on map {recorded}, not on {given}", file=sys.stderr)
    return given, "given"
