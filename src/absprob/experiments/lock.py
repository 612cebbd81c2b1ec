"""One run per output folder: an advisory lock on ``<folder>/.lock``.

Two ``absprob reproduce`` runs on one folder would both compute every missing cell; the second
is refused at once with a line naming the folder and the process holding it. The lock is an
``flock`` on an open file, so the system releases it when the holder dies, even by SIGKILL:
a crashed run never blocks the resume. Within one process the lock is re-entrant (a test or a
script may open the store of a folder it is already using).
"""

from __future__ import annotations

import os
import threading
from pathlib import Path

from ..errors import ResultsError

try:
    import fcntl
except ImportError:  # not POSIX: no lock (documented in docs/decisions.md)
    fcntl = None  # type: ignore[assignment]

LOCK_NAME = ".lock"
_held: dict[str, list] = {}  # real path -> [file descriptor, holders] in this process
_guard = threading.Lock()


class FolderLock:
    """Held from construction until :meth:`release` (or until the object is collected)."""

    def __init__(self, folder: str | Path):
        try:
            Path(folder).mkdir(parents=True, exist_ok=True)
        except OSError as e:
            raise ResultsError(f"cannot use {folder} as the output folder: {e.strerror}", str(folder)) from None
        self.path = os.path.realpath(os.path.join(folder, LOCK_NAME))
        self._released = False
        with _guard:
            if self.path in _held:
                _held[self.path][1] += 1
                return
            fd = _acquire(self.path, Path(folder))
            _held[self.path] = [fd, 1]

    def release(self) -> None:
        with _guard:
            if self._released:
                return
            self._released = True
            entry = _held.get(self.path)
            if entry is None:
                return
            entry[1] -= 1
            if entry[1] == 0:
                del _held[self.path]
                os.close(entry[0])  # closing the descriptor releases the flock

    def __enter__(self) -> "FolderLock":
        return self

    def __exit__(self, *exc: object) -> None:
        self.release()

    def __del__(self) -> None:
        try:
            self.release()
        except Exception:
            pass


def _acquire(path: str, folder: Path) -> int:
    try:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | getattr(os, "O_CLOEXEC", 0), 0o644)
    except OSError as e:
        raise ResultsError(f"cannot lock the output folder {folder}: {e.strerror}", str(folder)) from None
    if fcntl is None:
        return fd
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
        os.close(fd)
        raise ResultsError(f"the output folder {folder} is in use by another absprob run (process {holder}): "
                           "wait for it to finish, or choose another --out", str(folder)) from None
    os.ftruncate(fd, 0)
    os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    return fd
