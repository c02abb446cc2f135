"""The CSV header's column names: what a header line can hold, unique.

``fmpy.util.read_csv`` (and the FMI cross-check format it reads) splits the header at every
comma and strips quotes, so a variable named ``q[1,1]`` (an FMI 3 array element) or holding a
quote or a line break would shift every later column. Such characters are replaced
(``,`` -> ``;``, ``"`` -> ``'``, line breaks -> space), and a name that then collides gets
``#2``, ``#3``...; the metadata records every changed name (``csv_columns``: CSV column ->
variable).
"""

from __future__ import annotations

from collections.abc import Sequence

_UNSAFE = str.maketrans({",": ";", '"': "'", "\n": " ", "\r": " "})


def csv_columns(names: Sequence[str]) -> list[str]:
    """The header names for ``names`` (same order), safe and unique."""
    taken: set[str] = {"time"}
    out = []
    for name in names:
        safe = base = name.translate(_UNSAFE)
        n = 1
        while safe in taken:
            n += 1
            safe = f"{base}#{n}"
        taken.add(safe)
        out.append(safe)
    return out


def renamed(names: Sequence[str]) -> dict[str, str]:
    """CSV column -> variable, for the names the header could not hold as they are."""
    return {safe: name for safe, name in zip(csv_columns(names), names) if safe != name}
