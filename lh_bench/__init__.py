"""lh-bench: the Lifelong Hanabi benchmark (continual coordination with a pool of fixed partners).

The Python API (:mod:`lh_bench.api`; docs/python-api.md): ``lh_bench.run``, ``lh_bench.evaluate``,
``lh_bench.load_results`` and ``lh_bench.Results``, imported on first use so that ``import lh_bench`` stays light.
"""

from .numba_cache import configure as _configure_numba_cache
from .version import __version__

_configure_numba_cache()

API = ("run", "evaluate", "load_results", "Results")
__all__ = ["__version__", *API]


def __getattr__(name: str):
    if name in API:
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'lh_bench' has no attribute {name!r}")
