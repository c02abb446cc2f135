"""Parameter sweeps and Monte Carlo campaigns on dask.distributed (``fmrac-cosim sweep``).

``sweep:`` in a config (:mod:`.spec`) -> run points with stable ids (:mod:`.points`) -> one
dask task per point (:mod:`.worker`, :mod:`.execute`) -> ``OUTDIR/runs/<run_id>/`` and
``OUTDIR/summary.csv`` (:mod:`.campaign`, :mod:`.summary`) -> figures (:mod:`.plots`).

The names below are imported on first use, so that registering the CLI stays cheap.
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "Campaign": "campaign",
    "SweepReport": "campaign",
    "prepare": "campaign",
    "run_sweep": "campaign",
    "RunPoint": "points",
    "expand": "points",
    "run_id": "points",
    "SweepSpec": "spec",
    "parse_sweep": "spec",
    "Summary": "summary",
    "read_summary": "summary",
    "RunRecord": "worker",
    "RunTask": "worker",
    "run_point": "worker",
}
__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> Any:
    if name not in _EXPORTS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    return getattr(importlib.import_module(f".{_EXPORTS[name]}", __name__), name)
