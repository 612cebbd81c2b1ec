"""Results on disk: every finished cell and every planning result, written at once.

Each record is keyed by the SHA-256 of its own full configuration (the cell, its seed, the
learning parameters, the task and a content hash of the policies it uses), so records of
different configurations never mix. Writes are atomic (a temporary file, then ``os.replace``)
and each file carries its key and a checksum of its content, so a partial or corrupt file is
detected on reading and simply recomputed. The folder's ``run.json`` records the fingerprint
of the configuration; a folder holding another configuration is refused.

A folder that changes under the run (deleted, renamed, replaced) stops it before and after
each write (see lock.py), and a stored array is read only when its header's shape and item
size account for exactly the bytes that follow it (a header may declare any shape).
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import re
import struct
import sys
import zipfile
import zlib
import dataclasses
import functools
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ...support import files
from ...errors import AbsprobError, ResultsError
from . import leftovers
from .cells import Cell
from ..kinds import KINDS, PAPER, stem
from .lock import FolderLock

FORMAT = "absprob-results"
VERSION = 1
RECORD_FOLDERS = ("planning", "cells")  # under the records folder
RUN_FOLDERS = ("figures",)  # under the output folder (written by the report)
CELL_ARRAYS = ("header", "mean", "m2", "final", "steps", "success")
READING_ARRAYS = ("episode_steps", "greedy_ratio", "early")
"""Per-execution readings a cell may carry (cells stored before they existed have none)."""
WINDOW_ARRAYS = ("windows", "window_gain", "window_success")
"""Per execution, the mean gain and success over each window of [evaluation] windows (absent
from cells stored before they were kept: such a cell is computed again)."""
CHOICE_ARRAY = "choice"
"""Per episode, the sum over the block's executions of PRQ-learning's choice probabilities over
the m reused policies and π_l (index m): episodes x (m+1), float32. Kept by the cells of a
method that reuses policies; absent from the others and from cells stored before it was kept."""
RUN_FILES = ("run.json", "config.toml", "REPORT.md", "summary.json", "figures/fig8_map.png", "figures/fig9_map.png",
             *(f"figures/{stem(name)}{suffix}.png" for name, (_, kind, _) in PAPER.items() for suffix in KINDS[kind].figures))
"""The files of fixed names a run writes in its folder (this store, the runner, the report)."""
FIXED_FOLDERS = ("figures", "maps", "planning", "cells")
"""The folders of fixed names under the output folder: never a link or a file."""


def canonical(data: Any) -> str:
    """JSON with sorted keys and no spaces: the text that is hashed."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def sha256(data: Any) -> str:
    text = data if isinstance(data, (str, bytes)) else canonical(data)
    return hashlib.sha256(text.encode("utf-8") if isinstance(text, str) else text).hexdigest()


def policy_hash(policy_dict: dict[str, Any]) -> str:
    """Content hash of a policy (its JSON form)."""
    return sha256(policy_dict)


@dataclass(frozen=True, eq=False)
class CellResult:
    """What a cell keeps: per episode k the mean and the sum of squared deviations (M2) of the
    cumulative average c_k over the block's executions, each execution's final c_K, the
    environment steps taken (for the progress bar and the report), each execution's success
    rate (the share of its episodes that reached the goal) and, per window of episodes
    (``windows``, rows [a, b]), each execution's mean gain and success there."""

    mean: np.ndarray
    m2: np.ndarray
    final: np.ndarray
    steps: int
    success: np.ndarray
    episode_steps: np.ndarray | None = None
    """Per execution, the mean steps of its episodes (an episode that misses the goal counts its H)."""
    greedy_ratio: np.ndarray | None = None
    """Per execution, W/W* of the greedy policy of its final Q on the target (exact evaluation)."""
    early: np.ndarray | None = None
    """Per execution, its c_10 (c_K when K < 10): the early score of the paper's claims."""
    windows: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 2), dtype=np.int64))
    window_gain: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    """executions x windows."""
    window_success: np.ndarray = dataclasses.field(default_factory=lambda: np.zeros((0, 0)))
    choice: np.ndarray | None = None
    """episodes x (m+1), float32: per episode, the sum over the executions of the probabilities
    of choosing each of the m reused policies and π_l (index m); None without reuse."""
    seconds: float = 0.0
    """The worker's wall time computing the cell (0 for a stored one): not stored, not compared."""

    @property
    def count(self) -> int:
        return len(self.final)

    def arrays(self) -> dict[str, np.ndarray]:
        out = {"mean": self.mean, "m2": self.m2, "final": self.final, "steps": np.array([self.steps], dtype=np.int64),
               "success": self.success, "windows": self.windows, "window_gain": self.window_gain,
               "window_success": self.window_success}
        for name in (*READING_ARRAYS, CHOICE_ARRAY):
            if getattr(self, name) is not None:
                out[name] = getattr(self, name)
        return out


class Store:
    """The output folder of one configuration. Its planning and cell records live under
    ``records`` (default: the folder itself): they are keyed by their full inputs, so one
    records folder can serve several configurations, each reusing what another computed."""

    def __init__(self, root: str | Path, fingerprint: dict[str, Any], records: str | Path | None = None,
                 run_files: tuple[str, ...] = ()):
        self.root = Path(root)
        self.records = Path(records) if records is not None else self.root
        self.fingerprint = fingerprint
        self.digest = sha256(fingerprint)
        # before any work, not after it (``run_files``: the figures of a user's experiments)
        files.check_replaceable(self.root, RUN_FILES + run_files, FIXED_FOLDERS)
        self._lock = FolderLock(self.root)  # one run per folder; released when the process dies
        try:
            files.make_folder(self.records, ResultsError, "the records folder")
            self._records_identity = files.folder_identity(self.records)
            for folder, names in ((self.records, RECORD_FOLDERS), (self.root, RUN_FOLDERS)):
                for name in names:  # before any work, not when the first result is written
                    if os.path.lexists(folder / name) and not (folder / name).is_dir():
                        raise ResultsError("a file stands where absprob keeps a folder: move it away, or choose "
                                           "another --out", str(folder / name))
            self._claim()
            for folder in {self.root, self.records}:  # left by killed runs (only those of dead processes)
                files.remove_temporaries(folder)
            leftovers.clean_and_record(self.root)
        except BaseException:
            self._lock.release()
            raise
        self.reads = 0
        self.writes = 0
        self.warnings: list[str] = []

    def close(self) -> None:
        self._lock.release()

    def check(self) -> None:
        """Raise unless the output and records folders are the ones the run opened."""
        self._lock.check()
        if self.records != self.root and files.folder_identity(self.records) != self._records_identity:
            raise ResultsError(f"the records folder {self.records} was deleted, renamed or replaced during the run: "
                               f"start the run again with absprob reproduce --out {self.root}", str(self.records))

    def _write(self, path: Path, data: bytes) -> None:
        """One record written, the folders checked before (nothing lands in a new folder of the
        same name) and after (a folder moved during the write)."""
        self.check()
        files.make_folder(path.parent, ResultsError, "the records folder")
        files.atomic_write(path, data)
        self.check()
        self.writes += 1

    def __enter__(self) -> "Store":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()

    def _warn(self, path: Path, why: str) -> None:
        message = f"{path}: {why}; the cell is computed again"
        self.warnings.append(message)
        print(f"absprob: warning: {message}", file=sys.stderr)

    def _claim(self) -> None:
        """Refuse a folder that holds another configuration's results; mark it as ours."""
        marker = self.root / "run.json"
        if marker.exists():
            try:
                data = files.load_json(marker, ResultsError, "the run marker", files.MAX_CONFIG_BYTES)
                theirs = data["fingerprint"]
            except (AbsprobError, KeyError, TypeError):
                raise ResultsError(f"{marker} is not a readable absprob run marker: delete it, or choose another --out",
                                   str(marker)) from None
            if sha256(theirs) != self.digest:
                field = _first_difference(self.fingerprint, theirs)
                raise ResultsError(
                    f"the output folder {self.root} holds results of another configuration ({field}); "
                    "choose another --out, or delete the folder to start again", str(marker))
            return
        files.atomic_write(marker, (canonical({"format": FORMAT, "version": VERSION, "fingerprint": self.fingerprint}) + "\n").encode())

    # -- planning records (JSON) ---------------------------------------------------------------

    def json_path(self, kind: str, name: str, key: dict[str, Any]) -> Path:
        return files.inside(self.records, self.records / "planning" / kind / f"{name}-{sha256(key)[:16]}.json")

    def load_json(self, kind: str, name: str, key: dict[str, Any]) -> Any | None:
        """The payload stored under this key, or None when missing, partial or corrupt."""
        path = self.json_path(kind, name, key)
        if not path.exists():
            return None
        try:
            data = files.load_json(path, ResultsError, "the planning record")
            payload = data["payload"]
            if data["format"] != FORMAT or data["key_sha256"] != sha256(key) or data["sha256"] != sha256(payload):
                return None
        except (AbsprobError, KeyError, TypeError):
            return None
        self.reads += 1
        return payload

    def save_json(self, kind: str, name: str, key: dict[str, Any], payload: Any) -> None:
        record = {"format": FORMAT, "version": VERSION, "kind": kind, "key": key, "key_sha256": sha256(key),
                  "payload": payload, "sha256": sha256(payload)}
        self._write(self.json_path(kind, name, key), json.dumps(record, indent=1).encode("utf-8"))

    # -- cell records (npz) --------------------------------------------------------------------

    def cell_path(self, cell: Cell, key: dict[str, Any], digest: str | None = None) -> Path:
        """Where the cell's record under ``key`` is (``digest``: sha256(key), when the caller has it)."""
        name = cell.identity.replace("/", "_")
        digest = sha256(key) if digest is None else digest
        return files.inside(self.records, self.records / "cells" / stem(cell.experiment) / f"{name}-{digest[:16]}.npz")

    def load_cell(self, cell: Cell, key: dict[str, Any], windows: tuple[tuple[int, int], ...] = (),
                  options: int | None = None, need_choice: bool = False) -> CellResult | None:
        """The stored result of the cell under this key, or None when missing, corrupt, of an
        older format (without the success rates or the per-window means) or kept for other
        ``windows``: such a cell is computed again (with a warning naming why). ``options``:
        m+1 of a cell that reuses m policies, the columns its ``choice`` must have when it
        keeps one (None: not checked against m); with ``need_choice`` (the report reads it) a
        cell stored without ``choice`` is computed again too, otherwise it is read without."""
        digest = sha256(key)  # once: the file's name and its header's check
        path = self.cell_path(cell, key, digest)
        if not os.path.lexists(path):
            return None
        if not path.is_file() or path.is_symlink():
            raise ResultsError(f"the stored cell {path} is not a regular file: remove it, and it will be computed again",
                               str(path))
        try:
            data = files.read_bytes(path, ResultsError, "the stored cell", files.MAX_CELL_BYTES)
            arrays = read_arrays(data, CELL_ARRAYS, optional=READING_ARRAYS + WINDOW_ARRAYS + (CHOICE_ARRAY,))
            if any(name not in arrays for name in WINDOW_ARRAYS):
                self._warn(path, "it was stored without the per-window means of [evaluation] windows (an older format)")
                return None
            header = files.parse_json(str(arrays.pop("header")[()]), str(path), ResultsError)
        except (AbsprobError, OSError, ValueError, KeyError, EOFError, *ARCHIVE_ERRORS) as e:
            self._warn(path, f"unreadable ({(str(e).splitlines() or [type(e).__name__])[0][:120]})")
            return None
        if not isinstance(header, dict) or not isinstance(header.get("checksums"), dict):
            self._warn(path, "its header is broken (not an object with checksums)")
            return None
        if header.get("format") != FORMAT or header.get("key_sha256") != digest:
            self._warn(path, "its header belongs to another cell or format")
            return None
        if any(header["checksums"].get(n) != _array_hash(a) for n, a in arrays.items()):
            self._warn(path, "its content does not match its checksums")
            return None
        if arrays["final"].shape != (cell.executions,) or arrays["success"].shape != (cell.executions,) \
                or arrays["mean"].shape != (cell.episodes,) or arrays["steps"].shape != (1,) \
                or any(arrays[n].shape != (cell.executions,) for n in READING_ARRAYS if n in arrays):
            self._warn(path, "its arrays have the wrong shapes")
            return None
        wanted = np.array(windows, dtype=np.int64).reshape(-1, 2)
        if arrays["windows"].shape != wanted.shape or not np.array_equal(arrays["windows"], wanted):
            self._warn(path, f"its windows {arrays['windows'].tolist()} are not [evaluation] windows {wanted.tolist()}")
            return None
        if len(wanted) and any(arrays[n].shape != (cell.executions, len(wanted)) for n in ("window_gain", "window_success")):
            self._warn(path, "its per-window means have the wrong shapes")
            return None
        choice = arrays.get(CHOICE_ARRAY)
        if choice is not None and (choice.ndim != 2 or choice.shape[0] != cell.episodes
                                   or (options is not None and choice.shape[1] != options)):
            self._warn(path, f"its choice probabilities have the shape {choice.shape}, not "
                             f"({cell.episodes}, {options if options is not None else 'm+1'})")
            return None
        if choice is None and need_choice:
            self._warn(path, "it was stored without the choice probabilities of PRQ-learning (an older format)")
            return None
        self.reads += 1
        return CellResult(arrays["mean"], arrays["m2"], arrays["final"], int(arrays["steps"][0]), arrays["success"],
                          episode_steps=arrays.get("episode_steps"), greedy_ratio=arrays.get("greedy_ratio"),
                          early=arrays.get("early"), windows=arrays["windows"], window_gain=arrays["window_gain"],
                          window_success=arrays["window_success"], choice=choice)

    def save_cell(self, cell: Cell, key: dict[str, Any], result: CellResult) -> Path:
        arrays = result.arrays()
        digest = sha256(key)  # once: the header's check and the file's name
        header = {"format": FORMAT, "version": VERSION, "kind": "cell", "cell": cell.identity, "key": key,
                  "key_sha256": digest, "checksums": {n: _array_hash(a) for n, a in arrays.items()}}
        buffer = io.BytesIO()
        np.savez(buffer, header=np.array(json.dumps(header)), **arrays)  # type: ignore[arg-type]  # numpy's stub: **arrays vs allow_pickle
        path = self.cell_path(cell, key, digest)
        self._write(path, buffer.getvalue())
        return path


def read_arrays(data: bytes, names: tuple[str, ...], optional: tuple[str, ...] = ()) -> dict[str, np.ndarray]:
    """The named arrays of an ``.npz`` held in ``data`` (and those of ``optional`` it has). Each
    ``.npy`` header is read first and its shape times item size must be exactly the bytes after
    it (numpy would otherwise allocate whatever a broken header declares); object arrays are
    refused. Before anything is inflated, the sizes the members declare must add up to at most
    :data:`MAX_INFLATION` times the archive's bytes and :data:`files.MAX_CELL_BYTES` (np.savez
    stores its members uncompressed; a member that inflates far beyond its bytes is a bomb).
    Each member is read once and its header parsed once (a resume reads every cell)."""
    out = {}
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        members = {info.filename: info for info in archive.infolist()}
        wanted = names + tuple(n for n in optional if f"{n}.npy" in members)
        declared = sum(members[f"{n}.npy"].file_size for n in wanted if f"{n}.npy" in members)
        bound = min(MAX_INFLATION * len(data), files.MAX_CELL_BYTES)
        if declared > bound:
            raise ValueError(f"its members declare {declared} bytes once inflated, from {len(data)} bytes stored "
                             f"(at most {bound}): refused unread")
        for name in wanted:
            raw = _member(data, archive, members, f"{name}.npy")
            shape, fortran, dtype, start = _npy_header(raw, name)
            if dtype.hasobject:
                raise ValueError(f"{name}.npy holds Python objects")
            declared, actual = math.prod(shape) * dtype.itemsize, len(raw) - start
            if declared != actual:
                raise ValueError(f"{name}.npy declares shape {shape} of {dtype.itemsize}-byte items "
                                 f"({declared} bytes) but holds {actual} bytes")
            array = np.frombuffer(raw, dtype=dtype, offset=start).reshape(shape, order="F" if fortran else "C")
            out[name] = array.copy()  # writable and owning its memory, as np.load gives
    return out


ARCHIVE_ERRORS = (zipfile.BadZipFile, zipfile.LargeZipFile, struct.error, zlib.error, NotImplementedError, RuntimeError)
"""What zipfile raises on a broken archive besides OSError and ValueError: a damaged header or
directory (struct.error), a damaged deflated member (zlib.error), a compression it does not
know (NotImplementedError), an encrypted member (RuntimeError)."""
MAX_INFLATION = 16
"""The most a stored archive's members may declare, as a multiple of the archive's size."""
_LOCAL_HEADER = struct.Struct("<4s22xHH")  # a zip member's local header: signature, then name and extra lengths


def _member(data: bytes, archive: zipfile.ZipFile, members: dict[str, zipfile.ZipInfo], name: str) -> bytes:
    """The bytes of one member: sliced out of ``data`` when stored uncompressed (as np.savez
    writes), its CRC checked as zipfile would; otherwise, or if anything is unexpected,
    zipfile reads it (and raises on a broken archive)."""
    info = members.get(name)
    if info is None:
        raise KeyError(f"There is no item named {name!r} in the archive")
    at = info.header_offset
    if info.compress_type == zipfile.ZIP_STORED and 0 <= at and at + _LOCAL_HEADER.size <= len(data):
        signature, name_length, extra_length = _LOCAL_HEADER.unpack_from(data, at)
        start = at + _LOCAL_HEADER.size + name_length + extra_length
        raw = data[start:start + info.compress_size]
        if signature == b"PK\x03\x04" and len(raw) == info.file_size and zlib.crc32(raw) == info.CRC:
            return raw
    return archive.read(name)  # checks the member's CRC


_NPY_HEADER = re.compile(r"\{'descr': '([<>|=]?[a-zA-Z][0-9]*)', 'fortran_order': (True|False), "
                         r"'shape': \(((?:[0-9]+, ?)*[0-9]*)\), \} *\n")


def _npy_header(raw: bytes, name: str) -> tuple[tuple[int, ...], bool, np.dtype, int]:
    """(shape, fortran order, dtype, where the data starts) of one ``.npy`` file's bytes. The
    header numpy writes is matched exactly and read without evaluating it; any other header
    goes to numpy's own reader (which evaluates it as a Python literal, safely, and slowly)."""
    if raw[:6] == b"\x93NUMPY" and raw[6:8] in (b"\x01\x00", b"\x02\x00"):  # the headers numpy writes
        size_bytes = 2 if raw[6] == 1 else 4
        start = 8 + size_bytes + int.from_bytes(raw[8:8 + size_bytes], "little")
        parsed = _parsed_header(raw[8 + size_bytes:start])
        if parsed is not None:
            return (*parsed, start)
    f = io.BytesIO(raw)
    version = np.lib.format.read_magic(f)
    if version not in ((1, 0), (2, 0)):
        raise ValueError(f"{name}.npy has the unknown format version {version}")
    size_bytes = 2 if version == (1, 0) else 4
    start = f.tell() + size_bytes + int.from_bytes(raw[f.tell():f.tell() + size_bytes], "little")
    match = _NPY_HEADER.fullmatch(raw[f.tell() + size_bytes:start].decode("latin1"))
    if match is not None:
        shape = tuple(int(n) for n in match.group(3).split(",") if n.strip())
        return shape, match.group(2) == "True", np.dtype(match.group(1)), start
    read_header = np.lib.format.read_array_header_1_0 if version == (1, 0) else np.lib.format.read_array_header_2_0
    shape, fortran, dtype = read_header(f)
    return shape, fortran, dtype, f.tell()


@functools.lru_cache(maxsize=256)  # a run's cells have a handful of distinct headers
def _parsed_header(header: bytes) -> tuple[tuple[int, ...], bool, np.dtype] | None:
    """(shape, fortran order, dtype) of a header in numpy's exact form, or None."""
    match = _NPY_HEADER.fullmatch(header.decode("latin1"))
    if match is None:
        return None
    return tuple(int(n) for n in match.group(3).split(",") if n.strip()), match.group(2) == "True", np.dtype(match.group(1))


def _array_hash(array: np.ndarray) -> str:
    a = np.ascontiguousarray(array)
    return hashlib.sha256(a.dtype.str.encode() + str(a.shape).encode() + a.tobytes()).hexdigest()


def _first_difference(ours: Any, theirs: Any, prefix: str = "") -> str:
    if isinstance(ours, dict) and isinstance(theirs, dict):
        for key in sorted(set(ours) | set(theirs)):
            if ours.get(key) != theirs.get(key):
                return _first_difference(ours.get(key), theirs.get(key), f"{prefix}{key}.")
    return f"{prefix.rstrip('.')}: {ours!r} here, {theirs!r} there"
