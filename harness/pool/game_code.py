"""A content hash of the code that decides the games of a cross-play matrix.

A CP matrix is cached and reused by the pool entries of its agents; those say nothing about the engine, the rule
agents' code or the learned agents' network code, so a matrix kept across a change of any of them would be
stale. :func:`game_code_hash` is the sha256 over the source of every module that plays the games: the engine
(``lh_bench.suite``), the agents (``lh_bench.agents``) and the harness modules that drive learned agents.
"""

from __future__ import annotations

import hashlib
from functools import cache
from importlib.util import find_spec
from pathlib import Path

#: packages whose every ``.py`` file is hashed
GAME_PACKAGES = ("lh_bench.suite", "lh_bench.agents")
#: single modules that play games with learned agents
GAME_MODULES = ("lh_bench.harness.evaluate", "lh_bench.harness.play", "lh_bench.harness.pool.learned_pairs")


def _sources() -> list[tuple[str, Path]]:
    """(name relative to ``lh_bench``, path) of every hashed source file, sorted by name."""
    out: list[tuple[str, Path]] = []
    for pkg in GAME_PACKAGES:
        spec = find_spec(pkg)
        for root in spec.submodule_search_locations or []:
            for p in Path(root).rglob("*.py"):
                out.append((f"{pkg}/{p.relative_to(root).as_posix()}", p))
    for mod in GAME_MODULES:
        spec = find_spec(mod)
        out.append((mod, Path(spec.origin)))
    return sorted(out)


@cache
def game_code_hash() -> str:
    """sha256 hex digest (16 characters) over the names and bytes of the game-playing source files."""
    h = hashlib.sha256()
    for name, path in _sources():
        h.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()[:16]
