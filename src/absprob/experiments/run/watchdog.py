"""Local workers exit when the process that started them dies.

loky keeps its worker processes (and its resource tracker) alive when the parent is killed
with SIGKILL: they wait for work that never comes. Each worker runs this watchdog from loky's
``initializer``: a daemon thread that notices the parent is gone (the worker was handed over
to another parent) and ends the worker within ``INTERVAL`` seconds. The resource tracker then
sees its last client go and exits too. Portable (no ``prctl``); costs one wake-up per interval.
"""

from __future__ import annotations

import os
import threading
import time

from ...support.files import process_alive

INTERVAL = 0.5  # seconds between two looks at the parent
_started = threading.Event()


def watch_parent(parent: int, interval: float = INTERVAL) -> None:
    """End this process soon after ``parent`` (its parent at start) is gone."""
    if _started.is_set():
        return
    _started.set()

    def watch() -> None:
        while True:
            if os.getppid() != parent or not process_alive(parent):
                os._exit(1)  # no clean-up: the parent that wanted the results is gone
            time.sleep(interval)

    threading.Thread(target=watch, name="absprob-parent-watchdog", daemon=True).start()
