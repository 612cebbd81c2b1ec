"""One run per output folder: an advisory lock on ``<folder>/.lock``.

Two ``absprob reproduce`` runs on one folder would both compute every missing cell; the second
is refused at once with a line naming the folder and the process holding it. The lock is an
``flock`` on an open file, so the system releases it when the holder dies, even by SIGKILL:
a crashed run never blocks the resume. Within one process the lock is re-entrant (a test or a
script may open the store of a folder it is already using).

The lock also remembers which folder it was taken on (device and inode): :meth:`FolderLock.check`
refuses to go on once the folder was deleted, renamed or replaced, or the lock file removed,
since the results written from then on would land in a folder no lock protects.
"""

from __future__ import annotations

import os
import stat
import threading
from pathlib import Path

from ...support import files
from ...errors import ResultsError

try:
    import fcntl
except ImportError:  # not POSIX: no lock (documented in docs/decisions.md)
    fcntl = None  # type: ignore[assignment]

LOCK_NAME = ".lock"
_held: dict[str, list] = {}  # real path -> [file descriptor, holders, folder identity] in this process
_guard = threading.Lock()


class FolderLock:
    """Held from construction until :meth:`release` (or until the object is collected)."""

    def __init__(self, folder: str | Path):
        files.make_folder(folder, ResultsError, "the output folder")
        self.folder = Path(folder)
        self.path = os.path.realpath(os.path.join(folder, LOCK_NAME))
        self._released = False
        with _guard:
            if self.path in _held:
                _held[self.path][1] += 1
                return
            identity = files.folder_identity(os.path.dirname(self.path))
            fd = _acquire(self.path, self.folder)
            _held[self.path] = [fd, 1, identity]

    def check(self) -> None:
        """Raise unless the folder is still the one locked and still holds the lock file."""
        with _guard:
            entry = _held.get(self.path)
        if entry is None or self._released:
            return
        fd, _, identity = entry
        if files.folder_identity(os.path.dirname(self.path)) != identity:
            raise ResultsError(f"the output folder {self.folder} was deleted, renamed or replaced during the run, so "
                               "what follows would be lost: stop other programs from moving it, and start the run "
                               f"again with absprob reproduce --out {self.folder}", str(self.folder))
        try:
            same = os.path.samestat(os.stat(self.path), os.fstat(fd))
        except OSError:
            same = False
        if not same:
            raise ResultsError(f"the lock file {self.path} was removed or replaced during the run, so another run "
                               f"could share the folder: start the run again with absprob reproduce --out {self.folder}",
                               str(self.folder))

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
    _refuse_odd_lock(path)
    try:
        # O_NONBLOCK and O_NOFOLLOW: a pipe or a link slipped in after the look above cannot block or redirect
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0)
                     | getattr(os, "O_CLOEXEC", 0), 0o644)
    except OSError as e:
        raise ResultsError(f"cannot lock the output folder {folder}: {e.strerror}", str(folder)) from None
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        _refuse_odd_lock(path)
    if fcntl is None:
        return fd
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        holder = os.pread(fd, 64, 0).decode("ascii", "replace").strip() or "unknown"
        os.close(fd)
        raise ResultsError(f"the output folder {folder} is in use by another absprob run (process {holder}): "
                           "wait for it to finish, or choose another --out", str(folder)) from None
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode(), 0)
    except OSError as e:
        os.close(fd)
        why = "the disk is full" if e.errno in files.FULL_DISK else e.strerror
        raise ResultsError(f"cannot lock the output folder {folder}: {why} (the lock file {path} holds the "
                           "process id of the run)", str(folder)) from None
    return fd


def _refuse_odd_lock(path: str) -> None:
    """A lock path that exists as anything but a regular file is left alone and named."""
    try:
        mode = os.lstat(path).st_mode
    except FileNotFoundError:
        return
    except OSError as e:
        raise ResultsError(f"cannot look at the lock file {path}: {e.strerror}", path) from None
    if not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "a link" if stat.S_ISLNK(mode) else "a pipe, device or socket"
        raise ResultsError(f"the lock file {path} is {kind}, not a regular file: remove it, and start the run again",
                           path)
