"""The package's version (ground layer: modules read it from here, not from the ``lh_bench`` package itself, which
also names the Python API)."""

__version__ = "0.1.0"
