"""The messages between an isolated slave and its child: opcodes, and exceptions as bytes.

A request is an opcode byte and its payload (packed floats, raw float64 values, a handle-set
number, or a pickle); a reply starts with ``OK`` (then the payload) or ``ERROR`` (then the
exception as :func:`pack_error` wrote it, rebuilt by :func:`rebuild_error`).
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
