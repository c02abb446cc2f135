"""The fast path: a run as one numba-compiled master loop (issue 6; docs/fast_path.md).

``run_fast(config, outdir)`` has ``run_config``'s contract and returns a RunReport whose
``path`` is ``"fast"``: FMUs (FMI 2/3, ME with our RK4 or CS, optionally under a linear map)
and Python slaves with a compiled form (every built-in slave, kernel slaves), coupled
Gauss-Seidel or Jacobi, with scenario events; the same results as the generic path. It raises
:class:`FastPathUnsupported` (a ``NotImplementedError``) for anything else (see
:mod:`fmrac_cosim.fast.plan`), before any file is written.
"""

from .._jit_cache import refresh as _refresh_cache

_refresh_cache("fast", ("fast/*.py",))

from .plan import FastPathUnsupported  # noqa: E402
from .run import FastRunReport, run_fast  # noqa: E402

__all__ = ["FastPathUnsupported", "FastRunReport", "run_fast"]
