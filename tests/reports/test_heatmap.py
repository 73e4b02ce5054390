"""The cross-play heatmap: ordering by group, and a non-empty PNG for the paper's matrix."""

import numpy as np
import pytest

from lh_bench.harness.pool import cp_io
from lh_bench.reports.heatmap import group_order, plot_cp_heatmap

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def test_group_order():
    perm, blocks = group_order(["b2", "a1", "b1", "c1", "a0"], ["B", "A", "B", "C", "A"])
    assert perm.tolist() == [4, 1, 2, 0, 3]  # a0 a1 | b1 b2 | c1
    assert blocks == [("A", 0, 2), ("B", 2, 4), ("C", 4, 5)]
    with pytest.raises(ValueError):
        group_order(["x", "y"], ["A"])


def test_small_heatmap_with_ids(tmp_path):
    pytest.importorskip("matplotlib")
    M = np.arange(16, dtype=float).reshape(4, 4)
    out = plot_cp_heatmap(M, ["a", "b", "c", "d"], {"a": "X", "b": "Y", "c": "X", "d": "Y"}, tmp_path / "s.png", "t")
    assert out.read_bytes().startswith(PNG_MAGIC)
    with pytest.raises(ValueError, match="float\\[3, 3\\]"):
        plot_cp_heatmap(M, ["a", "b", "c"], ["X"] * 3, tmp_path / "bad.png")


def test_paper_heatmap_png(tmp_path):
    pytest.importorskip("matplotlib")
    M, ids = cp_io.read_cp_csv(cp_io.PAPER_DIR / "paper_cp_100.csv")
    groups = cp_io.method_groups(cp_io.read_agent_table(cp_io.PAPER_DIR / "paper_pool_agents.csv"))
    out = plot_cp_heatmap(M, ids, groups, tmp_path / "sub" / "paper_cp.png", "Paper pool: 100 agents, 10 methods")
    data = out.read_bytes()
    assert data.startswith(PNG_MAGIC) and len(data) > 20_000
