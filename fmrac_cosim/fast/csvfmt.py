"""CSV rows formatted in compiled code (glibc ``strfromd``, ``%.17g``), written per chunk.

Python's ``repr`` costs about half a microsecond per number, more than the whole compiled
step at 1 kHz; ``%.17g`` is exact (it round-trips) and is what the C floor writes. The loop
appends each row to the chunk's byte buffer as it is recorded (:func:`append_row`, which
advances ``SINK[C_POS]``); Python writes the buffer after each chunk (:meth:`ChunkCsv.flush`).
If foreign code crashes the process in between, :mod:`.crashsafe` writes the formatted rows
first, so the CSV holds every row recorded, as on the generic path.
"""

from __future__ import annotations

import ctypes
import os
from pathlib import Path

import numpy as np
from numba import njit

from ..fmi.native import ccall

_FORMAT = ctypes.create_string_buffer(b"%.17g")
_CHARS_PER_VALUE = 26  # "%.17g" needs at most 24 characters, plus the separator
# the process's CSV sink (one run at a time, see crashsafe): rows on, addresses of strfromd
# and of the format, file descriptor, address of the byte buffer, bytes formatted, written
C_ON, C_STRFROMD, C_FORMAT, C_FD, C_BUF, C_POS, C_DONE = range(7)
SINK = np.zeros(7, dtype=np.int64)


def strfromd_address() -> int:
    """The address of libc's ``strfromd`` (glibc >= 2.25); ``LookupError`` if it is missing."""
    try:
        fn = ctypes.CDLL(None).strfromd
    except AttributeError:
        raise LookupError("libc has no strfromd") from None
    return ctypes.cast(fn, ctypes.c_void_p).value or 0


@njit(cache=True)
def append_row(sink: np.ndarray, row: np.ndarray, out: np.ndarray) -> None:
    """``row`` as a CSV line appended to ``out`` (bytes) at ``sink[C_POS]``, which advances."""
    pos, base, strfromd, fmt = sink[C_POS], out.ctypes.data, sink[C_STRFROMD], sink[C_FORMAT]
    for j in range(row.size):
        if j:
            out[pos] = 44  # ","
            pos += 1
        pos += ccall(strfromd, (base + pos, np.int64(out.size - pos), fmt, row[j]))
    out[pos] = 10  # "\n"
    sink[C_POS] = pos + 1


class ChunkCsv:
    """``OUTDIR/<name>.csv`` like :class:`fmrac_cosim.observers.CsvWriter` (time, then the
    columns); rows are appended by the compiled loop to ``out`` and written by :meth:`flush`."""

    def __init__(self, path: Path, max_rows: int, n_columns: int) -> None:
        self.path = Path(path)
        self._fd: int | None = None
        self.out = np.zeros(max(1, max_rows) * (n_columns * _CHARS_PER_VALUE + 1), np.uint8)
        self._strfromd = strfromd_address()

    def open(self, columns: list[str]) -> None:
        """Create the file, write the header and point ``SINK`` at it."""
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o666)
        os.write(self._fd, (",".join(["time", *columns]) + "\n").encode())
        fmt, buffer = ctypes.addressof(_FORMAT), self.out.ctypes.data
        SINK[:] = (1, self._strfromd, fmt, self._fd, buffer, 0, 0)

    def write(self, row: np.ndarray) -> None:
        """One row from Python (``row``: time then the columns), written at once."""
        append_row(SINK, row, self.out)
        self.flush()

    def flush(self) -> None:
        """Write the rows appended since the last flush."""
        assert self._fd is not None
        view = memoryview(self.out)
        while SINK[C_DONE] < SINK[C_POS]:
            SINK[C_DONE] += os.write(self._fd, view[SINK[C_DONE] : SINK[C_POS]])
        SINK[C_POS] = SINK[C_DONE] = 0

    def close(self) -> None:
        if self._fd is not None:
            self.flush()
            os.close(self._fd)
            self._fd = None
        SINK[:] = 0
