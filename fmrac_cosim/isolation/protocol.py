"""The messages between an isolated slave and its child: opcodes, and exceptions as bytes.

A request is an opcode byte and its payload (packed floats, raw float64 values, a handle-set
number, or a pickle); a reply starts with ``OK`` (then the payload) or ``ERROR`` (then the
exception as :func:`pack_error` wrote it, rebuilt by :func:`rebuild_error`). A master step
is one round trip: ``STEP`` carries the inputs set before it and asks for the outputs read
after it. Before each call the child writes its opcode into a one-byte progress file, so a
crash or a hang is named by the call that was running.
"""

from __future__ import annotations

import pickle
import struct
import traceback
from importlib import import_module
from typing import Any

from ..errors import SimulationError

# opcodes (parent -> child); replies start with OK or ERROR
INPUT_HANDLE, OUTPUT_HANDLE, PARAMETER = b"h", b"H", b"p"
SETUP, START, BIND, SET, STEP, GET, END = b"u", b"s", b"b", b"i", b"d", b"o", b"e"
READY, OK, ERROR = b"R", b"K", b"E"
TWO = struct.Struct("<dd")
ID = struct.Struct("<I")
NO_ID = b"\xff\xff\xff\xff"  # "no handle set" in a STEP request
# STEP = STEP, t, dt (TWO), the handle set to read after the step, the handle set to write
# before it (ID or NO_ID each), then the values to write: one round trip per master step
STEP_HEADER = 1 + TWO.size + 2 * ID.size
CALL_NAMES = {
    INPUT_HANDLE[0]: "input_handle",
    OUTPUT_HANDLE[0]: "output_handle",
    PARAMETER[0]: "set_parameter",
    SETUP[0]: "setup",
    START[0]: "start_simulation",
    BIND[0]: "bind",
    SET[0]: "set_inputs",
    STEP[0]: "do_step",
    GET[0]: "get_outputs",
    END[0]: "end_simulation",
}  # by the byte the child writes to its progress file before each call


class RemoteTraceback(Exception):
    """The child's traceback, attached as the cause of an exception re-raised here."""

    def __str__(self) -> str:
        return str(self.args[0])


def rebuild_error(data: bytes) -> BaseException:
    """The child's exception as the same type with the same message (else a SimulationError)."""
    module, qualname, args, state, text = pickle.loads(data)
    try:
        cls: Any = import_module(module)
        for part in qualname.split("."):
            cls = getattr(cls, part)
        if not (isinstance(cls, type) and issubclass(cls, BaseException)):
            raise TypeError(qualname)
        exc = cls.__new__(cls)
        exc.args = args
        exc.__dict__.update(state)
    except Exception:
        exc = SimulationError(f"{qualname}: {args[0] if args else ''}", state.get("time"))
    exc.__cause__ = RemoteTraceback(text)
    return exc


def pack_error(exc: BaseException) -> bytes:
    """``ERROR`` + the exception's class, args, attributes and traceback (message only if the
    attributes do not pickle)."""
    cls = type(exc)
    text = "".join(traceback.format_exception(exc))
    try:
        state = pickle.dumps((cls.__module__, cls.__qualname__, exc.args, dict(vars(exc)), text))
        pickle.loads(state)
        return ERROR + state
    except Exception:
        message = (str(exc),)
        return ERROR + pickle.dumps((cls.__module__, cls.__qualname__, message, {}, text))
