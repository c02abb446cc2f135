"""Compiled kernels' support (being moved; see fmrac_cosim.master.compiled)."""

from ._cache import refresh as _refresh_cache

_refresh_cache()
