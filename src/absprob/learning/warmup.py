"""The first call of the learning kernels compiles them (about 6 s on an idle core), later processes load
them from numba's on-disk cache (about a second). :func:`prepare_kernels` does either before
any timing starts and says so when the cache is cold, so a rate reported afterwards is the
kernels' own."""

from __future__ import annotations

import sys
import time
from typing import Callable, TextIO

from .kernels import run_executions

NOTICE = "compiling the learning kernels (first use, a few seconds)"


def kernels_cached() -> bool:
    """True when numba's cache index of the kernel lists a compiled version for this source
    (the index is stamped with the source file's time and size, so an edited kernel reads as
    not cached). Numba's cache classes are not public API: if they change, say cached, so the
    notice is never shown wrongly."""
    try:
        return bool(run_executions._cache._cache_file._load_index())
    except Exception:  # noqa: BLE001 - any change of numba's internals
        return True


def prepare_kernels(warm_call: Callable[[], object], stream: TextIO | None = None) -> float:
    """Run ``warm_call`` (a tiny call of the kernels with the real argument types) unless the
    kernels are ready in this process; print :data:`NOTICE` first when that means compiling.
    Returns the seconds spent."""
    if run_executions.signatures:  # compiled or loaded already in this process
        return 0.0
    if not kernels_cached():
        print(NOTICE, file=sys.stderr if stream is None else stream, flush=True)
    start = time.perf_counter()
    warm_call()
    return time.perf_counter() - start
