"""Where a result came from: the git commit of the code and the versions of the packages it ran with."""

from __future__ import annotations

import platform
import subprocess
from importlib import metadata
from pathlib import Path

#: the repository root of a source checkout (the folder holding ``lh_bench/``)
SOURCE_ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("lh-bench", "numpy", "numba", "torch", "pyyaml", "jsonschema")


def git(*args: str) -> str | None:
    """``git ARGS`` run in the source checkout, stripped stdout; None outside a checkout or on any failure."""
    try:
        out = subprocess.run(["git", *args], cwd=SOURCE_ROOT, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def git_dirty() -> bool | None:
    """Whether tracked files differ from the commit (None when git cannot tell)."""
    status = git("status", "--porcelain", "--untracked-files=no")
    return None if status is None else bool(status)


def git_commit() -> str:
    """``HEAD``'s hash with ``+dirty`` when tracked files differ, or ``unknown``."""
    head = git("rev-parse", "HEAD")
    if not head:
        return "unknown"
    return head + ("+dirty" if git_dirty() else "")


def package_versions() -> dict[str, str | None]:
    """Python's version and those of the packages that decide the numbers."""
    out: dict[str, str | None] = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = None
    return out
