"""LAPACK's banded LU (``dgbtrf``) and solve (``dgbtrs``) callable from numba.

They are the routines ``scipy.linalg.lapack.dgbtrf``/``dgbtrs`` call, reached through
scipy's Cython LAPACK, so a compiled loop gets the same numbers without a Python call per
task. The function's address is an argument, not a compile-time constant: numba cannot cache
a function that holds a ctypes pointer (the address changes from process to process), so an
intrinsic turns the address into a call at run time and the kernels stay cached on disk.
"""

from __future__ import annotations

import ctypes

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import get_cython_function_address, intrinsic

DGBTRF = get_cython_function_address("scipy.linalg.cython_lapack", "dgbtrf")
DGBTRS = get_cython_function_address("scipy.linalg.cython_lapack", "dgbtrs")
PLAIN, TRANSPOSED = ord("N"), ord("T")  # dgbtrs's TRANS: solve with A or with Aᵀ
CHECK_SIGNALS = ctypes.cast(ctypes.pythonapi.PyErr_CheckSignals, ctypes.c_void_p).value or 0
"""The address of CPython's ``PyErr_CheckSignals``, which a compiled loop holding the GIL calls
between iterations (:func:`signalled`) so that Ctrl-C stops it at once."""


@intrinsic
def _call_int(typingctx, address):
    """Call the ``int (void)`` function at ``address`` and return its result."""

    def codegen(context, builder, signature, args):
        function_type = ir.FunctionType(ir.IntType(32), [])
        function = builder.inttoptr(args[0], function_type.as_pointer())
        return builder.call(function, [])

    return types.int32(address), codegen


@njit(cache=True)
def signalled(address):
    """Whether a signal handler raised (Ctrl-C's KeyboardInterrupt, then pending in the
    interpreter): ``PyErr_CheckSignals`` at ``address`` runs the handlers and says so. Only
    for loops that hold the GIL (every njit loop here but the learning kernels' prange)."""
    return _call_int(address) != 0


@intrinsic
def _call(typingctx, address, arrays):
    """Call the void function at ``address`` with the data of these arrays as its pointer
    arguments (Fortran passes every argument by reference). The arrays, not bare addresses,
    are passed so that they stay alive until the call returns."""
    n = len(arrays)

    def codegen(context, builder, signature, args):
        target, values = args
        byte = ir.IntType(8).as_pointer()
        function = builder.inttoptr(target, ir.FunctionType(ir.VoidType(), [byte] * n).as_pointer())
        pointers = []
        for i, kind in enumerate(signature.args[1]):
            array = context.make_array(kind)(context, builder, builder.extract_value(values, i))
            pointers.append(builder.bitcast(array.data, byte))
        builder.call(function, pointers)
        return context.get_dummy_value()

    return types.void(address, arrays), codegen


@njit(cache=True)
def gbtrf(address, band, n, kl, ku, ldab, piv):
    """dgbtrf on ``band`` (LAPACK's band storage, column-major, ldab x n, overwritten by the
    factors); returns LAPACK's info (0: done)."""
    ints = np.array([n, kl, ku, ldab, 0], dtype=np.int32)
    _call(address, (ints[0:], ints[0:], ints[1:], ints[2:], band, ints[3:], piv, ints[4:]))
    return ints[4]


@njit(cache=True)
def gbtrs(address, transpose, band, n, kl, ku, ldab, piv, b):
    """dgbtrs with the factors of :func:`gbtrf`: solves in place A x = b, or Aᵀ x = b when
    ``transpose`` is TRANSPOSED; returns LAPACK's info."""
    ints = np.array([n, kl, ku, 1, ldab, 0], dtype=np.int32)
    trans = np.array([transpose], dtype=np.uint8)
    _call(address, (trans, ints[0:], ints[1:], ints[2:], ints[3:], band, ints[4:], piv, b, ints[0:], ints[5:]))
    return ints[5]
