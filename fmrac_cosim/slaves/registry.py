"""Python slave types by name: built-in ones, and user slaves given as ``module:Class``."""

from __future__ import annotations

import importlib

from .python_slave import PythonSlave

BUILTIN_SLAVES: dict[str, str] = {
    "reference_model": "fmrac_cosim.slaves.controllers:ReferenceModelSlave",
    "fmrac": "fmrac_cosim.slaves.controllers:FmracSlave",
    "rac": "fmrac_cosim.slaves.controllers:RacSlave",
    "pd": "fmrac_cosim.slaves.simple:PDController",
    "signal": "fmrac_cosim.slaves.simple:SignalSource",
}


def resolve_slave_class(type_name: str) -> type[PythonSlave]:
    """The class for ``type_name``; raise ``LookupError`` with a one-line reason."""
    target = BUILTIN_SLAVES.get(type_name, type_name)
    module_name, sep, class_name = target.partition(":")
    if not sep:
        known = ", ".join(sorted(BUILTIN_SLAVES))
        raise LookupError(
            f"unknown slave type {type_name!r}; expected one of {known} or module:Class"
        )
    try:
        module = importlib.import_module(module_name)
    except ImportError as exc:
        raise LookupError(f"cannot import module {module_name!r} ({exc})") from exc
    cls = getattr(module, class_name, None)
    if not (isinstance(cls, type) and issubclass(cls, PythonSlave)):
        raise LookupError(f"{target!r} is not a PythonSlave subclass")
    return cls
