"""Keep numba's on-disk cache consistent across modules.

numba's ``cache=True`` checks only the source file of the function it loads; a compiled
function that calls one of another module keeps a stale copy when that module changes. Before
the functions of a group of modules are loaded, :func:`refresh` drops the cached code of every
module of the group if any of their sources changed since the group's stamp.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
#: the control laws and the slaves whose kernels compile them in
LAWS = ("control/*.py", "slaves/controllers.py", "slaves/simple.py")


def refresh(group: str = "laws", patterns: Sequence[str] = LAWS) -> None:
    """Delete the ``.nbi``/``.nbc`` files of the modules ``patterns`` (relative to the package)
    when their sources differ from the stamp of ``group``."""
    sources = sorted(path for pattern in patterns for path in PACKAGE.glob(pattern))
    digest = hashlib.sha256()
    for path in sources:
        digest.update(str(path.relative_to(PACKAGE)).encode() + b"\0" + path.read_bytes())
    stamp = PACKAGE / "__pycache__" / f"{group}_sources.sha256"
    try:
        if stamp.read_text() == digest.hexdigest():
            return
    except OSError:
        pass
    try:
        for path in sources:
            for suffix in ("nbi", "nbc"):
                for cached in (path.parent / "__pycache__").glob(f"{path.stem}.*.{suffix}"):
                    cached.unlink(missing_ok=True)
        stamp.parent.mkdir(exist_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:  # a read-only install: numba falls back to compiling in memory
        pass
