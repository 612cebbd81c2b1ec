"""A run's maps by what they hold, never by where their files lie.

The records' keys, the run's fingerprint (run.json) and the report name a map file by its label
(the file's stem) and the SHA-256 of its text; a shipped map, or a problem its domain class
builds in code, by its name as given ("fv2006"). So a run folder moved or copied elsewhere
(with its placed maps under ``maps/``), or a map file of one's own moved with its text
unchanged, keeps every key and a resume reads every record back, while a map file whose text
changed gets new keys and nothing stored for the old text is read back. The jobs still receive
the files' absolute paths (a worker may run in another folder): only what is stored or shown
names no path.
"""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any, Callable

from ...domains import domain_record
from ...support.memo import memoize
from ...tasks.compiled import file_stamp


def map_file(ref: str, domain: str = "navigation") -> Path | None:
    """The file a map reference reads when it is a file of the user's (a placed map, a
    building, a map of one's own); None for a shipped name or a problem built in code."""
    record = domain_record(domain)
    return None if ref in record.shipped() else record.source(ref)


def map_label(ref: str, domain: str = "navigation") -> str:
    """The name a map goes by in keys and titles: a shipped name as given, a file's stem."""
    path = map_file(ref, domain)
    return ref if path is None else path.stem


def map_sha256(ref: str, domain: str = "navigation") -> str:
    """Content hash of a map, read once per run unless the file changes (see tasks.file_stamp)."""
    return _map_sha256(ref, file_stamp(ref), domain)


@memoize(maxsize=64)
def _map_sha256(ref: str, stamp: tuple[int, int] | None, domain: str) -> str:
    path = domain_record(domain).source(ref)
    # a problem its loader builds in code is known by its name (docs/domains.md)
    text = f"{domain}:{ref}" if path is None else path.read_text(encoding="utf-8")
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def map_key(ref: str, domain: str = "navigation") -> dict[str, str]:
    """The ``map`` and ``map_sha256`` entries of a record's key."""
    return {"map": map_label(ref, domain), "map_sha256": map_sha256(ref, domain)}


def map_identity(ref: str, domain: str = "navigation") -> str | dict[str, str]:
    """A map field as the run's fingerprint holds it: a shipped name as given, a file as its
    label and content hash (so moving the file, or the run folder, changes nothing)."""
    if map_file(ref, domain) is None:
        return ref
    return {"name": map_label(ref, domain), "sha256": map_sha256(ref, domain)}


def shown_map(ref: str, folder: str | os.PathLike, domain: str = "navigation") -> str:
    """A map field as a run folder's report shows it: a shipped name as given, a file by its
    path relative to ``folder`` (its own placed maps: ``maps/NAME.map``)."""
    path = map_file(ref, domain)
    if path is None:
        return ref
    try:
        return Path(os.path.relpath(os.path.abspath(path), os.path.abspath(folder))).as_posix()
    except ValueError:  # another drive (Windows): no relative path exists
        return path.name


def each_map(data: Any, change: Callable[[str], Any]) -> Any:
    """A configuration's data (``to_dict``) with every ``map`` field replaced by ``change(map)``."""
    if isinstance(data, dict):
        return {k: change(v) if k == "map" and isinstance(v, str) else each_map(v, change) for k, v in data.items()}
    return data
