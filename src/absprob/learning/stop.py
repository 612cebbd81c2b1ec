"""Ctrl-C during learning: the kernels stop within a block of episodes of every execution.

CPython runs a signal handler only in the main thread, between bytecodes, and a compiled
``prange`` cannot ask it (``PyErr_CheckSignals`` wants the GIL, which the parallel threads do
not hold). So :func:`run_interruptibly` runs the kernel, compiled ``nogil``, on a worker thread
while the main thread waits in Python, where the handler's KeyboardInterrupt arrives at once.
The main thread then raises a stop flag, which every execution reads between blocks of episodes
(:func:`stopped`; the blocks: ``kernels.STOP_STEPS``, ``kernels.STOP_EPISODES``), waits for the
kernel to return and raises the KeyboardInterrupt again: the buffers the kernel was filling are
dropped with the call.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor, wait
from typing import Callable

import numba
import numpy as np
from numba import njit, types
from numba.extending import intrinsic


def stop_flag() -> np.ndarray:
    """uint8 [1]: the flag of one kernel call, lowered (0); 1 asks the kernel to stop."""
    return np.zeros(1, dtype=np.uint8)


@intrinsic
def _load_relaxed(typingctx, flag):
    """``flag[0]`` read anew at every call (an atomic load of LLVM's "monotonic" order, a plain
    move on x86 and ARM): a plain read may be kept in a register for the whole loop, as another
    thread's store is invisible to the compiler. Numba has no atomics on the CPU, hence this."""

    def codegen(context, builder, signature, args):
        array = context.make_array(signature.args[0])(context, builder, args[0])
        return builder.load_atomic(array.data, "monotonic", 1)

    return types.uint8(flag), codegen


@njit(cache=True, inline="always")
def stopped(flag):
    """Whether the flag of :func:`stop_flag` was raised."""
    return _load_relaxed(flag) != 0


def _kernel_thread() -> ThreadPoolExecutor:
    return ThreadPoolExecutor(max_workers=1, thread_name_prefix="absprob-learning")


_KERNEL_THREAD = _kernel_thread()
"""The kernels' one worker thread, started at the first call and kept: a thread per call would
start numba's threads anew for each call. One call at a time in a process, as compiled calls
that hold the GIL are: numba's workqueue threading layer aborts when two threads launch
parallel kernels at once."""


def _forget_the_parents_thread() -> None:
    global _KERNEL_THREAD
    _KERNEL_THREAD = _kernel_thread()  # a forked child has no copy of the parent's thread


if hasattr(os, "register_at_fork"):  # POSIX: Windows has no fork
    os.register_at_fork(after_in_child=_forget_the_parents_thread)


def _call(kernel: Callable[[np.ndarray], object], flag: np.ndarray, threads: int) -> None:
    numba.set_num_threads(threads)  # numba's thread count is per calling thread
    kernel(flag)


def run_interruptibly(kernel: Callable[[np.ndarray], object], threads: int) -> None:
    """``kernel(flag)`` (a ``nogil`` kernel that returns soon after ``flag`` is raised) on the
    kernels' thread with ``threads`` numba threads; Ctrl-C raises the flag and, once the kernel
    has returned, KeyboardInterrupt here. An exception of the kernel is raised here too."""
    flag = stop_flag()
    done = _KERNEL_THREAD.submit(_call, kernel, flag, threads)
    try:
        done.result()
    except KeyboardInterrupt:
        flag[0] = 1
        wait([done])
        raise
