"""The fast path: supported closed loops run in one numba-compiled loop (issue 6).

``run_fast(config, outdir)`` has ``run_config``'s contract and returns a RunReport whose
``path`` is ``"fast"``; it raises :class:`FastPathUnsupported` (a ``NotImplementedError``)
for a config it does not cover (see :mod:`fmrac_cosim.fast.plan`), before any file is written.
"""

from ._cache import refresh as _refresh_cache

_refresh_cache()

from .plan import FastPathUnsupported  # noqa: E402
from .run import FastRunReport, run_fast  # noqa: E402

__all__ = ["FastPathUnsupported", "FastRunReport", "run_fast"]
