"""Ctrl-C in a fresh interpreter: a script's call interrupted after a second by a SIGALRM handler
that raises KeyboardInterrupt, as Ctrl-C's does, with this checkout's absprob on the path."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import absprob


def interrupted_call(setup: str, call: str, after: str, timeout: float) -> subprocess.CompletedProcess:
    """Run ``setup`` (lines of Python), then ``call`` with the alarm set to raise KeyboardInterrupt
    one second on, and ``after`` (one expression statement) when it does; stdout and stderr kept."""
    script = (setup + "import signal\n"
              "def interrupt(*_):\n"
              "    raise KeyboardInterrupt\n"
              "signal.signal(signal.SIGALRM, interrupt)\n"
              "signal.setitimer(signal.ITIMER_REAL, 1.0)\n"
              "try:\n"
              f"    {call}\n"
              "except KeyboardInterrupt:\n"
              f"    {after}\n")
    return subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=timeout,
                          env={"PYTHONPATH": str(Path(absprob.__file__).resolve().parents[1]), "PATH": ""})
