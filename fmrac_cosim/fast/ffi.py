"""Calling C functions by address from numba-compiled code, and the FMU's function table.

:func:`ccall` ``(address, (arg, ...))`` calls the C function at ``address`` with the given
arguments (``int64``: pointers and ``size_t``, ``int32``: ``int`` and ``bool``, ``float64``:
``double``) and returns its ``int`` result. :func:`f64_view` ``(address, n)`` is a float64
array over memory given by address (a slave's own numpy arrays). Addresses are plain
integers, so the kernels using them cache.
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import numpy as np
from llvmlite import ir
from numba import carray, njit, types
from numba.extending import intrinsic

# the functions the compiled loop calls, in the order of the address table (index - 1)
FUNCTIONS = {
    2: (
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
        "fmi2DoStep",
    ),
    3: (
        "fmi3SetTime",
        "fmi3SetContinuousStates",
        "fmi3GetContinuousStateDerivatives",
        "fmi3GetEventIndicators",
        "fmi3GetContinuousStates",
        "fmi3CompletedIntegratorStep",
        "fmi3SetFloat64",
        "fmi3GetFloat64",
        "fmi3EnterEventMode",
        "fmi3UpdateDiscreteStates",
        "fmi3EnterContinuousTimeMode",
        "fmi3DoStep",
    ),
}
N_FUNCTIONS = 12
_CS_FUNCTIONS = (7, 8, 12)  # SetReal, GetReal, DoStep (1-based table indices)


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


@intrinsic
def unmanaged(typingctx, array):  # noqa: ANN001, ANN201
    """``array`` without its reference count (a borrowed view): numba then needs no atomic
    increments and decrements for it and the views taken from it (the caller keeps it alive)."""
    if not isinstance(array, types.Array):
        return None

    def codegen(context, builder, signature, llargs):  # noqa: ANN001, ANN202
        source = context.make_array(array)(context, builder, value=llargs[0])
        view = context.make_array(array)(context, builder)
        for name in ("nitems", "itemsize", "data", "shape", "strides"):
            setattr(view, name, getattr(source, name))
        view.meminfo = context.get_constant_null(types.MemInfoPointer(array.dtype))
        view.parent = context.get_constant_null(types.pyobject)
        return view._getvalue()

    return array(array), codegen


def _pointer_to(dtype: types.Type):  # noqa: ANN202
    """A compiled ``(address) -> dtype*``: an integer address as a typed pointer."""
    ptr = types.CPointer(dtype)

    @intrinsic
    def pointer(typingctx, address):  # noqa: ANN001, ANN202
        if not isinstance(address, types.Integer):
            return None

        def codegen(context, builder, signature, llargs):  # noqa: ANN001, ANN202
            return builder.inttoptr(llargs[0], context.get_value_type(ptr))

        return ptr(address), codegen

    return pointer


_f64_pointer, _i64_pointer = _pointer_to(types.float64), _pointer_to(types.int64)


@njit(cache=True)
def i64_view(address: int, n: int) -> np.ndarray:
    """An int64 array of ``n`` elements over the memory at ``address``."""
    return carray(_i64_pointer(address), n)


@njit(cache=True)
def f64_view(address: int, n: int) -> np.ndarray:
    """A float64 array of ``n`` elements over the memory at ``address``."""
    return carray(_f64_pointer(address), n)


def address_of(raw: Callable[[str], Any], name: str) -> int:
    """The address of the library function ``name`` (``raw``: name -> ctypes function)."""
    return ctypes.cast(raw(name), ctypes.c_void_p).value or 0


def _handle(component: Any) -> int:
    return component.value if isinstance(component, ctypes.c_void_p) else int(component or 0)


def fmu_table(instance: Any) -> np.ndarray:
    """``[component, address of each of FUNCTIONS[version]]`` (0: not used by its interface)."""
    names = FUNCTIONS[instance.fmi_version]
    cs = instance.kind == "co_simulation"
    wanted = _CS_FUNCTIONS if cs else tuple(range(1, 12))
    table = np.zeros(1 + N_FUNCTIONS, dtype=np.int64)
    table[0] = _handle(instance.component)
    for i in wanted:
        table[i] = address_of(instance.raw, names[i - 1])
    return table
