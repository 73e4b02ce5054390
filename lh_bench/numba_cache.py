"""Where Numba keeps the compiled kernels: a cache directory per version of the package's source.

Numba's ``cache=True`` checks only the source file of the function it compiles, so after an update of a module
whose kernels another module calls (``git pull`` in a clone), a stale cached caller keeps the old callee and gives
wrong results without an error. :func:`configure` therefore points ``NUMBA_CACHE_DIR`` at
``$XDG_CACHE_HOME/lh-bench/numba/<hash>`` (default ``~/.cache``), where ``<hash>`` is a sha256 of every ``.py``
file of the packages that hold kernels: any change of the source gives a fresh cache. A ``NUMBA_CACHE_DIR`` set by
the user is left as it is. It must run before Numba is imported; ``lh_bench/__init__.py`` calls it.
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
from pathlib import Path

KERNEL_PACKAGES = ("lh_bench.suite", "lh_bench.agents", "lh_bench.harness")


def source_hash(packages: tuple[str, ...] = KERNEL_PACKAGES) -> str:
    """16 hex digits: sha256 over (relative path, bytes) of every ``.py`` file under ``packages``, in sorted order."""
    h = hashlib.sha256()
    for name in packages:
        spec = importlib.util.find_spec(name)
        for root in (spec.submodule_search_locations or []) if spec else []:
            base = Path(root)
            for path in sorted(base.rglob("*.py")):
                h.update(f"{name}/{path.relative_to(base).as_posix()}\0".encode())
                h.update(path.read_bytes())
    return h.hexdigest()[:16]


def cache_dir() -> Path:
    """The cache directory of this version of the source (not created here)."""
    base = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return base / "lh-bench" / "numba" / source_hash()


def configure() -> None:
    """Set ``NUMBA_CACHE_DIR`` to :func:`cache_dir` unless the user set it or Numba is already imported."""
    if "NUMBA_CACHE_DIR" in os.environ or "numba" in sys.modules:
        return
    try:
        os.environ["NUMBA_CACHE_DIR"] = str(cache_dir())
    except OSError:
        pass  # an unreadable source tree: Numba's default (__pycache__ beside each module)
