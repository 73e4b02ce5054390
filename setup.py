"""Package discovery for setuptools (metadata lives in pyproject.toml).

Each top-level folder of the repository is one sub-package of the single import namespace ``lh_bench``
(``suite/`` is ``lh_bench.suite``, ...). Every folder below them is listed as a package, data folders included,
so that their files are installed and setuptools has nothing to warn about.
"""

import os

from setuptools import setup

ROOTS = {"lh_bench": "lh_bench", "lh_bench.suite": "suite", "lh_bench.agents": "agents",
         "lh_bench.harness": "harness", "lh_bench.reports": "reports", "lh_bench.tasks": "tasks"}  # fmt: skip
DATA = ["*.yaml", "*.json", "*.csv", "*.pt", "*.md", "*.npz", "*.txt"]


def packages() -> list[str]:
    out = []
    for name, folder in ROOTS.items():
        for dirpath, dirnames, _ in os.walk(folder):
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__" and not d.startswith("."))
            rel = os.path.relpath(dirpath, folder)
            out.append(name if rel == "." else f"{name}.{rel.replace(os.sep, '.')}")
    return out


PACKAGES = packages()
setup(package_dir=ROOTS, packages=PACKAGES, package_data={p: DATA for p in PACKAGES})
