"""``published:NAME`` sources: the result sets lh-bench ships, for ``report`` and ``compare``."""

from __future__ import annotations

import shutil

import pytest
from paths import REPO

from lh_bench.cli import main
from lh_bench.errors import LhBenchError
from lh_bench.reports import results_io


@pytest.fixture
def shipped(tmp_path, monkeypatch):
    root = tmp_path / "published"
    shutil.copytree(REPO / "docs" / "results" / "table1-lite", root / "demo")
    monkeypatch.setattr(results_io, "PUBLISHED_DIR", root)
    return root


def test_published_names_resolve_to_the_shipped_folders(shipped):
    assert results_io.published_names() == ["demo"]
    assert results_io.resolve_source("published:demo") == (shipped / "demo").resolve()
    assert results_io.resolve_source("published:demo/ER-seed10/") == (shipped / "demo" / "ER-seed10").resolve()
    assert len(results_io.find_results("published:demo")) == 3
    assert str(results_io.resolve_source("runs/x")) == "runs/x"  # anything else is a path
    for bad in ("published:", "published:nothing", "published:../demo", "published:demo/../../x"):
        with pytest.raises(LhBenchError, match=r"no such published result set \(shipped: demo\)"):
            results_io.resolve_source(bad)


def test_report_and_compare_take_published_sets(shipped, capsys):
    assert main(["report", "published:demo", "--tables", "1"]) == 0
    assert "Naive" in capsys.readouterr().out
    er = str(REPO / "docs" / "results" / "table1-lite" / "ER-seed10")
    assert main(["compare", er, "published:demo/ER-seed10"]) == 0
    assert main(["compare", er, "published:missing"]) == 2
    assert "no such published result set" in capsys.readouterr().err


def test_the_shipped_sets_are_valid_runs():
    """Every shipped set loads (schema-checked) and is complete: what users compare against."""
    for name in results_io.published_names():
        runs = results_io.load_sources([f"published:{name}"])
        assert runs and all(r.state == "complete" for r in runs), name
        assert all(r.manifest and r.spec for r in runs), f"{name}: every run ships its manifest.json and spec.yaml"
