"""Keep numba's on-disk cache consistent across this package's modules.

numba's ``cache=True`` checks only the source file of the function it loads; a kernel that
calls a kernel of another module keeps a stale copy when that module changes. Before the
kernels are imported, drop every cached kernel if any source file of this package changed.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

HERE = Path(__file__).resolve().parent


def refresh() -> None:
    """Delete ``__pycache__/*.nbi|*.nbc`` when the package's sources differ from the stamp."""
    digest = hashlib.sha256()
    for path in sorted(HERE.glob("*.py")):
        digest.update(path.name.encode() + b"\0" + path.read_bytes())
    cache, stamp = HERE / "__pycache__", HERE / "__pycache__" / "fast_sources.sha256"
    try:
        if stamp.read_text() == digest.hexdigest():
            return
    except OSError:
        pass
    try:
        cache.mkdir(exist_ok=True)
        for path in [*cache.glob("*.nbi"), *cache.glob("*.nbc")]:
            path.unlink(missing_ok=True)
        stamp.write_text(digest.hexdigest())
    except OSError:  # a read-only install: numba falls back to compiling in memory
        pass
