"""Shared-memory entries a killed run left behind are removed by the next run on its folder.

loky's semaphores (``/dev/shm/sem.loky-PID-*``) and joblib's memory-mapping folders
(``joblib_memmapping_folder_PID_*``, in ``/dev/shm`` or the temporary folder) are named after
the process that made them and removed by it, or by loky's resource tracker, at its end. A
SIGKILL of the whole process group kills the tracker too, and the entries stay until reboot.
Each run writes its process id into ``<out>/.processes``; the next run on the folder removes
the entries of every listed process that is gone, and only those: entries of other users'
runs, or of a run still alive, are never touched.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
from pathlib import Path

from ...support import files

PROCESSES = ".processes"
SHARED = (Path("/dev/shm"), Path(tempfile.gettempdir()))
_ENTRY = re.compile(r"(?:sem\.loky-|joblib_memmapping_folder_)([0-9]+)[-_].*")


def clean_and_record(folder: Path) -> int:
    """Remove the entries of the gone processes ``folder/.processes`` lists, and list this
    one instead; returns how many entries were removed."""
    path = folder / PROCESSES
    try:
        listed = {int(word) for word in path.read_text(encoding="ascii").split() if word.isdigit()}
    except (OSError, UnicodeDecodeError):
        listed = set()
    gone = {pid for pid in listed if not files.process_alive(pid)}
    removed = remove_entries(gone) if gone else 0
    keep = sorted((listed - gone) | {os.getpid()})  # a live listed pid may be another process now: kept for later
    files.atomic_write(path, "".join(f"{pid}\n" for pid in keep), sync=False)
    return removed


def remove_entries(pids: set[int], places: tuple[Path, ...] | None = None) -> int:
    """Remove the loky and joblib entries of the processes ``pids`` (default places: SHARED)."""
    removed = 0
    for place in SHARED if places is None else places:
        try:
            entries = list(os.scandir(place))
        except OSError:
            continue
        for entry in entries:
            m = _ENTRY.fullmatch(entry.name)
            if m is None or int(m.group(1)) not in pids:
                continue
            try:
                if entry.is_dir(follow_symlinks=False):
                    shutil.rmtree(entry.path)
                else:
                    os.remove(entry.path)
                removed += 1
            except OSError:
                pass
    return removed
