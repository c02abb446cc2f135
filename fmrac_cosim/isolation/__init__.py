"""``isolation: process``: an FMU component in a child process (see :mod:`.slave`)."""

from .slave import IsolatedSlave

__all__ = ["IsolatedSlave"]
