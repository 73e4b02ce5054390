"""Find the paper's shared data (``../shared/data`` from the repo root) for tests; skip clearly when absent."""

from pathlib import Path

import pytest

from lh_bench.suite.cp_stats import SHARED_DATA_ENV, paper_data_dir

REPO_ROOT = Path(__file__).resolve().parents[1]


def shared_data_file(name: str) -> Path:
    """Path of ``name`` in the shared data directory, or skip the test saying where it was looked for."""
    d = paper_data_dir()
    if d is None or not (d / name).is_file():
        where = REPO_ROOT.parent / "shared" / "data"
        pytest.skip(f"paper data {name} not found in {where} (or ${SHARED_DATA_ENV}); it is not shipped in the repo")
    return d / name
