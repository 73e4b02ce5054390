"""Numba's kernel cache lives in a directory per version of the package's source."""

from __future__ import annotations

import os
import subprocess
import sys

from lh_bench import numba_cache


def test_a_change_of_any_source_file_changes_the_cache_directory(tmp_path, monkeypatch):
    pkg = tmp_path / "cache_probe_pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "sub" / "kernels.py").write_text("X = 1\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    first = numba_cache.source_hash(("cache_probe_pkg",))
    assert numba_cache.source_hash(("cache_probe_pkg",)) == first
    (pkg / "sub" / "kernels.py").write_text("X = 2\n")
    assert numba_cache.source_hash(("cache_probe_pkg",)) != first


def test_numba_uses_the_directory_unless_the_user_chose_one(tmp_path):
    code = (
        "import lh_bench, numba.core.config as c; from lh_bench import numba_cache as n; "
        "print(c.CACHE_DIR); print(n.cache_dir())"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    used, expected = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                                    check=True).stdout.split()  # fmt: skip
    assert used == expected and "lh-bench" in used
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    used, _ = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                             check=True).stdout.split()  # fmt: skip
    assert used == str(tmp_path)
