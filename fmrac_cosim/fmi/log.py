"""Collecting an FMU's log messages, so that an error can quote them."""

from __future__ import annotations

import itertools
import weakref
from collections import deque
from ctypes import byref

from fmpy import calloc, fmi2, free

STATUS_NAMES = ("OK", "Warning", "Discard", "Error", "Fatal", "Pending")  # by fmi2Status/fmi3Status


def status_label(status: int) -> str:
    """The name of an FMI status, or the number if it is none of them."""
    return STATUS_NAMES[status] if 0 <= status < len(STATUS_NAMES) else str(status)


class FmuLog:
    """The last ``size`` messages an FMU logged; owns the callbacks passed at instantiation."""

    def __init__(self, size: int = 20) -> None:
        self.lines: deque[str] = deque(maxlen=size)
        self.key = next(_KEYS)
        _LOGS[self.key] = self
        self._fmi2_callbacks: fmi2.fmi2CallbackFunctions | None = None
        self._fmi3_callback: object = None

    def add(self, status: int, category: bytes | None, message: bytes | None) -> None:
        text = (message or b"").decode("utf-8", "replace").strip()
        self.lines.append(f"[{status_label(status)}] {text}")

    def tail(self, n: int = 3) -> str:
        """The last ``n`` messages joined on one line ('' if there are none)."""
        return " | ".join(list(self.lines)[-n:])

    def fmi2_callbacks(self) -> fmi2.fmi2CallbackFunctions:
        """A callbacks struct whose messages reach this log (formatted by fmpy's proxy)."""
        if self._fmi2_callbacks is None:
            callbacks = fmi2.fmi2CallbackFunctions()
            callbacks.logger = _FMI2_DISPATCH
            callbacks.allocateMemory = fmi2.fmi2CallbackAllocateMemoryTYPE(calloc)
            callbacks.freeMemory = fmi2.fmi2CallbackFreeMemoryTYPE(free)
            callbacks.componentEnvironment = self.key
            _add_proxy(callbacks)
            self._fmi2_callbacks = callbacks
        return self._fmi2_callbacks

    def fmi3_logger(self):  # noqa: ANN201
        """A Python callable for fmpy's FMI 3 ``logMessage`` argument."""

        def log_message(env, status, category, message):  # noqa: ANN001
            self.add(status, category, message)

        self._fmi3_callback = log_message
        return log_message


# fmpy's C proxy (it formats the variadic message) keeps ONE logger in a C global, set by every
# addLoggerProxy call. So every struct gets the same module-level dispatcher, which lives as
# long as the process and routes each message by componentEnvironment to its FmuLog.
_KEYS = itertools.count(1)
_LOGS: weakref.WeakValueDictionary[int, FmuLog] = weakref.WeakValueDictionary()


def _dispatch(env, instance, status, category, message):  # noqa: ANN001
    log = _LOGS.get(env) if env else None
    if log is not None:
        log.add(status, category, message)
    else:  # an FMU instantiated by fmpy itself in this process: print as fmpy does
        print(f"[{status_label(status)}] {(message or b'').decode('utf-8', 'replace')}")


_FMI2_DISPATCH = fmi2.fmi2CallbackLoggerTYPE(_dispatch)


def _add_proxy(callbacks: fmi2.fmi2CallbackFunctions) -> None:
    try:
        from fmpy.logging import addLoggerProxy

        addLoggerProxy(byref(callbacks))
    except Exception:  # noqa: BLE001 - without the proxy, messages stay unformatted
        pass
