"""CSV rows of a chunk formatted in compiled code (glibc ``strfromd``, ``%.17g``).

Python's ``repr`` costs about half a microsecond per number, more than the whole compiled
step at 1 kHz; ``%.17g`` is exact (it round-trips) and is what the C floor writes.
"""

from __future__ import annotations

import ctypes
from pathlib import Path
from typing import TextIO

import numpy as np
from numba import njit

from .ffi import ccall

_FORMAT = ctypes.create_string_buffer(b"%.17g")
_CHARS_PER_VALUE = 26  # "%.17g" needs at most 24 characters, plus the separator


def strfromd_address() -> int:
    """The address of libc's ``strfromd`` (glibc >= 2.25); ``LookupError`` if it is missing."""
    try:
        fn = ctypes.CDLL(None).strfromd
    except AttributeError:
        raise LookupError("libc has no strfromd") from None
    return ctypes.cast(fn, ctypes.c_void_p).value or 0


@njit(cache=True)
def format_rows(strfromd: int, fmt: int, rows: np.ndarray, out: np.ndarray) -> int:
    """Rows as CSV lines into ``out`` (bytes); returns the number of bytes written."""
    pos = 0
    base = out.ctypes.data
    for i in range(rows.shape[0]):
        for j in range(rows.shape[1]):
            if j:
                out[pos] = 44  # ","
                pos += 1
            pos += ccall(strfromd, (base + pos, np.int64(out.size - pos), fmt, rows[i, j]))
        out[pos] = 10  # "\n"
        pos += 1
    return pos


class ChunkCsv:
    """``OUTDIR/<name>.csv`` like :class:`fmrac_cosim.observers.CsvWriter`, written a chunk
    of rows at a time (each chunk flushed)."""

    def __init__(self, path: Path, max_rows: int, n_columns: int) -> None:
        self.path = Path(path)
        self._file: TextIO | None = None
        self._address = strfromd_address()
        self._fmt = ctypes.addressof(_FORMAT)
        self._out = np.zeros(max(1, max_rows) * n_columns * _CHARS_PER_VALUE, dtype=np.uint8)

    def open(self, columns: list[str]) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._file = open(self.path, "w", encoding="utf-8", newline="\n")  # noqa: SIM115
        self._file.write(",".join(["time", *columns]) + "\n")
        self._file.flush()

    def write(self, rows: np.ndarray) -> None:
        """``rows``: time then the columns."""
        assert self._file is not None
        n = format_rows(self._address, self._fmt, rows, self._out)
        self._file.buffer.write(self._out[:n].tobytes())  # type: ignore[attr-defined]
        self._file.flush()

    def close(self) -> None:
        if self._file is not None:
            self._file.close()
            self._file = None
