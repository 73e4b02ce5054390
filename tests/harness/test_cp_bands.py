"""Band statistics of a CP matrix: a hand-checkable matrix, and the paper's published matrix."""

import json

import numpy as np
import pytest

from lh_bench.cli import main
from lh_bench.harness.pool import cp_bands, cp_io


def hand_matrix():
    """Four agents in groups X (a, b) and Y (c, d); symmetrised pair CPs a-b 21, a-c 1, a-d 4, b-c 12, b-d 7,
    c-d 16 (the rows and columns of a-c disagree on purpose: only the mean counts)."""
    ids = ["a", "b", "c", "d"]
    S = {("a", "b"): 21, ("a", "c"): 1, ("a", "d"): 4, ("b", "c"): 12, ("b", "d"): 7, ("c", "d"): 16}
    M = np.full((4, 4), 20.0)
    for (x, y), v in S.items():
        i, j = ids.index(x), ids.index(y)
        M[i, j], M[j, i] = v + 0.5, v - 0.5
    return M, ids, {"a": "X", "b": "X", "c": "Y", "d": "Y"}


def test_histogram_by_hand():
    M, ids, groups = hand_matrix()
    h = cp_bands.band_histogram(M)
    assert (h.agents, h.pairs) == (4, 6)
    assert h.shares == pytest.approx([1 / 6, 1 / 6, 1 / 6, 1 / 6, 1 / 6, 1 / 6])  # 1 | 4 | 7 | 12 | 16 | 21
    assert h.share_5_15 == pytest.approx(2 / 6) and h.share_15_25 == pytest.approx(2 / 6)
    assert h.mean == pytest.approx(61 / 6) and h.median == pytest.approx(9.5)
    g = cp_bands.group_means(M, groups, ids)
    assert (g.within, g.between) == pytest.approx((18.5, 6.0)) and g.ratio == pytest.approx(6 / 18.5)
    assert (g.within_pairs, g.between_pairs) == (2, 4)


def test_learner_view_by_hand():
    M, ids, groups = hand_matrix()
    v = cp_bands.learner_view(M, ids, "b", groups)
    assert v.others == 3 and v.counts == (0, 0, 1, 1, 0, 1)  # 7, 12, 21
    assert v.share_3_12 == pytest.approx(1 / 3) and v.per_group_3_12 == {"Y": 1}
    assert v.groups_3_12 == 1 and v.share_5_15 == pytest.approx(2 / 3)
    with pytest.raises(ValueError, match="not in the matrix"):
        cp_bands.learner_view(M, ids, "zz", groups)


def test_convention_clusters_by_hand():
    # self-play 20 each; a-b 13 (> 0.6 x 20 = 12: linked), b-c 12 (not linked: at most 60%), c-d 15, a-d 3
    M = np.full((4, 4), 0.0)
    np.fill_diagonal(M, 20.0)
    for (i, j), v in {(0, 1): 13.0, (1, 2): 12.0, (2, 3): 15.0, (0, 3): 3.0}.items():
        M[i, j] = M[j, i] = v
    ids = ["a", "b", "c", "d"]
    assert cp_bands.convention_clusters(M, ids, ids) == [["a", "b"], ["c", "d"]]
    assert cp_bands.convention_clusters(M, ids, ["d", "a"]) == [["d"], ["a"]]
    M[1, 2] = 16.0  # asymmetric: the symmetrised 14 links b and c, so all four are one cluster
    assert cp_bands.convention_clusters(M, ids, ids) == [["a", "b", "c", "d"]]
    assert cp_bands.convention_clusters(M, ids, ids, share=0.9) == [["a"], ["b"], ["c"], ["d"]]
    with pytest.raises(ValueError, match="not in the matrix: zz"):
        cp_bands.convention_clusters(M, ids, ["a", "zz"])


def test_band_edges():
    assert cp_bands.band_shares([0.0, 2.0, 25.0, 24.99], [(0, 2), (2, 5), (20, 25)]).tolist() == [0.25, 0.25, 0.5]


def test_the_paper_matrix():
    """The published 100x100 matrix: the shares the benchmark's targets are compared with."""
    M, ids = cp_io.read_cp_csv(cp_io.PAPER_CP)
    table = cp_io.read_agent_table(cp_io.PAPER_AGENTS)
    h = cp_bands.band_histogram(M)
    assert h.pairs == 4950
    assert [round(100 * s, 1) for s in h.shares] == [17.1, 6.7, 10.5, 15.4, 32.9, 17.5]
    assert round(h.mean, 2) == 12.62 and round(h.median, 2) == 15.09
    g = cp_bands.group_means(M, cp_io.method_groups(table), ids)
    assert (round(g.within, 2), round(g.between, 2)) == (13.94, 12.49)
    v = cp_bands.learner_view(M, ids, "iql_2p_210", cp_io.method_groups(table))
    assert v.groups_3_12 == 10 and 0.70 < v.share_3_12 < 0.73


def test_pool_stats_bands_json(capsys):
    assert main(["pool", "stats", "--bands", "--vs-paper", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert set(out) == {"this", "paper"}
    assert out["paper"]["learner"]["learner"] == "iql_2p_210"
    assert len(out["this"]["histogram"]["shares"]) == len(cp_bands.BANDS)
    from lh_bench.harness.pool.manifest import load_pool

    pool = load_pool()
    learned = sorted(a for a in pool.ids if pool.get(a).kind == "learned")
    clusters = out["this"]["learned_clusters"]  # each learned agent of the pool in exactly one cluster
    assert sorted(a for c in clusters for a in c) == learned and len(clusters) >= 2
    assert "learned_clusters" not in out["paper"]


def test_shipped_matrix_is_a_graded_spectrum():
    """The targets for the shipped matrix (symmetrised, diagonal excluded): at least 25% of pairs at CP 5-15 and
    30% at 15-25, the mean between families at least half the mean within, and the default learner with at
    least 40% of the pool at CP 3-12, from at least 4 families."""
    from lh_bench.harness.pool.crossplay import load_default_cp
    from lh_bench.harness.pool.manifest import load_pool

    pool, m = load_pool(), load_default_cp()
    assert m.ids == pool.ids
    groups = pool.groups("family")
    h = cp_bands.band_histogram(m.mean)
    assert h.share_5_15 >= 0.25 and h.share_15_25 >= 0.30, h
    assert cp_bands.group_means(m.mean, groups, m.ids).ratio >= 0.5
    view = cp_bands.learner_view(m.mean, m.ids, pool.default_learner, groups)
    assert view.share_3_12 >= 0.40 and view.groups_3_12 >= 4, view


def test_shipped_learned_agents_hold_three_convention_clusters():
    """At least 8 learned agents, each with self-play >= 15 (its manifest figure, deals 1..1000), in at least 3
    clusters whose agents score at most 60% of their self-play with the other clusters' (shipped matrix)."""
    from lh_bench.harness.pool.crossplay import load_default_cp
    from lh_bench.harness.pool.manifest import load_pool

    pool, m = load_pool(), load_default_cp()
    learned = [a for a in pool.ids if pool.get(a).kind == "learned"]
    assert len(learned) >= 8
    assert all(float(pool.get(a).extra["self_play_greedy"]) >= 15.0 for a in learned)
    clusters = cp_bands.convention_clusters(m.mean, m.ids, learned)
    assert len(clusters) >= 3, clusters
