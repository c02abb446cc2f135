"""Calling C functions by address from numba-compiled code, and the FMU's function table.

:func:`ccall` ``(address, (arg, ...))`` calls the C function at ``address`` with the given
arguments (``int64``: pointers and ``size_t``, ``int32``: ``int``, ``float64``: ``double``)
and returns its ``int`` result. Addresses are plain integers, so kernels using it cache.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

# fmi2 functions the fast loop calls, in the order of the address table
FMI2_FUNCTIONS = (
    "fmi2SetTime",
    "fmi2SetContinuousStates",
    "fmi2GetDerivatives",
    "fmi2GetEventIndicators",
    "fmi2GetContinuousStates",
    "fmi2CompletedIntegratorStep",
    "fmi2SetReal",
    "fmi2GetReal",
    "fmi2EnterEventMode",
    "fmi2NewDiscreteStates",
    "fmi2EnterContinuousTimeMode",
)


@intrinsic
def ccall(typingctx, address, args):  # noqa: ANN001, ANN201
    """``int f(args...)`` at ``address`` (an integer); ``args`` a tuple of int64/int32/float64."""
    if not isinstance(address, types.Integer) or not isinstance(args, types.BaseTuple):
        return None
    sig = types.int32(address, args)

    def codegen(context, builder, signature, llargs):  # noqa: ANN001, ANN202
        fn_address, packed = llargs
        arg_types = [context.get_value_type(t) for t in args.types]
        fnty = ir.FunctionType(ir.IntType(32), arg_types)
        fn = builder.inttoptr(fn_address, fnty.as_pointer())
        values = [builder.extract_value(packed, i) for i in range(len(args.types))]
        return builder.call(fn, values)

    return sig, codegen


def function_table(raw: Callable[[str], Any], component: ctypes.c_void_p) -> np.ndarray:
    """``[component, address of each of FMI2_FUNCTIONS]`` as int64 (``raw``: name -> ctypes fn)."""
    addresses = [ctypes.cast(raw(name), ctypes.c_void_p).value for name in FMI2_FUNCTIONS]
    handle = component.value if isinstance(component, ctypes.c_void_p) else component
    return np.array([handle, *addresses], dtype=np.int64)
