"""Processes a run started die with it, even when it is killed with SIGKILL.

Ray's local cluster (``ray.init`` without an address) is a tree of processes under the run:
the GCS server and the raylet share its fate (Ray sets ``PR_SET_PDEATHSIG`` on them), but the
agents the raylet starts (``ray::DashboardAgent``, ``ray::RuntimeEnvAgent``) outlive it. A
reaper is a small process in its own session (a SIGKILL of the run's process group spares it)
that lists, every ``INTERVAL`` seconds, the processes the run started since the reaper began;
when the run dies without saying ``stop`` (its end of the reaper's stdin closes), the reaper
kills each of them that is still the same process (same start time), their children, and any
process whose command line names the run's Ray session, for FINAL_SECONDS.

Needs Linux's ``/proc`` to find the processes; elsewhere the reaper starts and does nothing.
This file runs as a script (``python -I reaper.py PID``): only the standard library, no
package imports, so it starts in a few tens of milliseconds.
"""

from __future__ import annotations

import os
import re
import select
import signal
import subprocess
import sys
import time
from pathlib import Path

INTERVAL = 0.5  # seconds between two looks at the run's processes
FINAL_SECONDS = 3.0  # after the run died: how long to keep killing what it (or its raylet) started
PROC = Path("/proc")


class Reaper:
    """The handle the run keeps: :meth:`stop` on a normal end (the processes are then the
    run's own business), nothing to do when the run dies."""

    def __init__(self) -> None:
        self._process = subprocess.Popen([sys.executable, "-I", __file__, str(os.getpid())], stdin=subprocess.PIPE,
                                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)

    @property
    def pid(self) -> int:
        return self._process.pid

    def stop(self) -> None:
        try:
            assert self._process.stdin is not None
            self._process.stdin.write(b"stop\n")
            self._process.stdin.close()
        except OSError:  # already gone
            pass
        try:
            self._process.wait(timeout=5)
        except subprocess.TimeoutExpired:
            self._process.kill()
            self._process.wait()


def _table() -> dict[int, tuple[int, str]]:
    """pid -> (parent pid, start time) of every live process."""
    out = {}
    for entry in PROC.iterdir() if PROC.is_dir() else ():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except (OSError, IndexError):
                continue
            if fields[0] not in ("Z", "X"):
                out[int(entry.name)] = (int(fields[1]), fields[19])  # ppid, starttime (fields 4 and 22 of stat)
    return out


def _descendants(roots: set[int], table: dict[int, tuple[int, str]]) -> set[int]:
    out: set[int] = set()
    frontier = set(roots)
    while frontier:
        frontier = {p for p, (parent, _) in table.items() if parent in frontier} - out
        out |= frontier
    return out


def reap(parent: int, interval: float = INTERVAL) -> None:
    """Watch ``parent``'s new processes until told to stop; kill them if it dies first."""
    me = os.getpid()
    table = _table()
    before = _descendants({parent}, table)
    seen: dict[int, str] = {}
    while True:
        ready, _, _ = select.select([sys.stdin], [], [], interval)
        if ready:
            line = sys.stdin.readline()
            if line.strip() == "stop":
                return
            if not line:  # the run's end of the pipe closed: it is gone
                break
        if os.getppid() != parent:  # handed to another parent: the run is gone
            break
        table = _table()
        for pid in _descendants({parent}, table) - before - {me}:
            seen.setdefault(pid, table[pid][1])
    # Kill, and look again for a while: a process the raylet started after the last look (an
    # agent, a worker) is not on the list, and once its parent is gone it is no longer among
    # anyone's descendants; it still names the run's Ray session on its command line.
    until = time.monotonic() + FINAL_SECONDS
    while True:
        table = _table()
        still = {pid for pid, started in seen.items() if pid in table and table[pid][1] == started}
        targets = (still | _descendants(still, table) | _of_session(parent, table)) - {me}
        for pid in targets:
            try:
                os.kill(pid, signal.SIGKILL)
            except OSError:
                pass
        if time.monotonic() > until:
            return
        time.sleep(INTERVAL / 5)


def _of_session(parent: int, table: dict[int, tuple[int, str]]) -> set[int]:
    """The processes whose command line names a Ray session folder started by ``parent``
    (Ray names it ``session_<date>_<time>_<microseconds>_<pid of the process that started it>``)."""
    mark = re.compile(rf"/session_[0-9_-]+_{parent}(/|\x00|$)")
    out = set()
    for pid in table:
        try:
            line = (PROC / str(pid) / "cmdline").read_bytes().decode("utf-8", "replace")
        except OSError:
            continue
        if mark.search(line):
            out.add(pid)
    return out


if __name__ == "__main__":
    reap(int(sys.argv[1]))
