"""lh-bench: the Lifelong Hanabi benchmark (continual coordination with a pool of fixed partners)."""

from .numba_cache import configure as _configure_numba_cache

__version__ = "0.1.0"

_configure_numba_cache()
