"""Cross-play statistics: hand-checkable matrices, and the paper's 100x100 matrix (values of docs/paper-protocol.md
§4.4 recomputed here with plain loops, then compared with both the library and the published numbers)."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lh_bench.harness.pool import cp_io, cp_stats
from lh_bench.harness.pool.cp_io import read_cp_csv as load_cp_csv
from lh_bench.harness.pool.cp_stats import agent_cp, group_cp, inter_cp, intra_cp, self_play

# rows = partner (weight_1), columns = agent; deliberately asymmetric so a transposed reading gives other numbers
M4 = np.array(
    [
        [10.0, 1.0, 2.0, 3.0],
        [4.0, 11.0, 5.0, 6.0],
        [7.0, 8.0, 12.0, 9.0],
        [13.0, 14.0, 15.0, 16.0],
    ]
)
IDS4 = ["a0", "a1", "b0", "b1"]
G4 = ["A", "A", "B", "B"]


def test_tiny_matrix_by_hand():
    assert self_play(M4).tolist() == [10, 11, 12, 16]
    assert intra_cp(M4, G4).tolist() == [4, 1, 15, 9]  # M[1,0], M[0,1], M[3,2], M[2,3]
    assert inter_cp(M4, G4).tolist() == [10, 11, 3.5, 4.5]  # outside the group, e.g. (M[2,0] + M[3,0]) / 2
    assert inter_cp(M4, G4, held_out=[1, 3]).tolist() == [8.5, 12.5, 10, 11]  # self counted, like the notebook
    assert inter_cp(M4, G4, held_out=[1, 3], include_self=False).tolist() == [8.5, 14, 10, 6]
    per = agent_cp(M4, IDS4, {"a0": "A", "a1": "A", "b0": "B", "b1": "B"}, held_out=["a1", "b1"])
    assert per.row("b0") == {"id": "b0", "group": "B", "sp": 12, "intra": 15, "inter": 10}
    ga, gb = group_cp(M4, IDS4, G4)
    assert (ga.group, ga.n, ga.sp, ga.intra, ga.inter) == ("A", 2, 10.5, 2.5, 10.5)
    assert (gb.group, gb.sp, gb.intra, gb.inter, gb.inter_std) == ("B", 14, 12, 4, 0.5)


def test_singletons_and_bad_input():
    assert np.isnan(intra_cp(M4, ["A", "B", "C", "C"])[:2]).all()
    assert np.isnan(inter_cp(M4, ["A"] * 4)).all()  # nobody outside the group
    with pytest.raises(ValueError, match="square"):
        self_play(np.zeros((2, 3)))
    with pytest.raises(ValueError, match="one label per agent"):
        agent_cp(M4, IDS4, ["A", "B"])
    with pytest.raises(ValueError, match="unknown held-out"):
        agent_cp(M4, IDS4, G4, held_out=["zz"])
    with pytest.raises(ValueError, match="duplicates"):
        inter_cp(M4, G4, held_out=[1, 1])


@settings(max_examples=30, deadline=None)
@given(st.integers(2, 7), st.integers(1, 3), st.integers(0, 2**31 - 1))
def test_matches_plain_loops_on_random_matrices(n, k, seed):
    rng = np.random.default_rng(seed)
    M = rng.uniform(0, 25, (n, n))
    g = [f"g{int(x)}" for x in rng.integers(0, k, n)]
    ho = sorted(rng.choice(n, size=int(rng.integers(1, n + 1)), replace=False).tolist())
    intra, inter_ho, inter_out = intra_cp(M, g), inter_cp(M, g, ho), inter_cp(M, g)
    for a in range(n):
        same = [M[b][a] for b in range(n) if b != a and g[b] == g[a]]
        other = [M[t][a] for t in range(n) if g[t] != g[a]]
        assert np.isclose(intra[a], sum(same) / len(same)) if same else np.isnan(intra[a])
        assert np.isclose(inter_out[a], sum(other) / len(other)) if other else np.isnan(inter_out[a])
        assert np.isclose(inter_ho[a], sum(M[t][a] for t in ho) / len(ho))


# --------------------------------------------------------------------------------------------- the paper's data
SECTION6_HELD_OUT = (
    "iql_2p_510 iql_2p_7 iql_op_2p_612 iql_op_2p_6140 vdn_aux_2p_941 vdn_aux_2p_970 sad_op_2p_1 sad_op_2p_2501 "
    "sad_aux_op_2p_1 sad_aux_op_2p_25001 sad_aux_2p_1 sad_aux_2p_20001 sad_2p_1 sad_2p_2006 iql_aux_2p_800 "
    "iql_aux_2p_811 vdn_2p_726 vdn_2p_740 vdn_op_2p_727 vdn_op_2p_77111"
).split()

# docs/paper-protocol.md#sp-intra-cp-and-inter-cp: method, SP, Intra, Inter-20
PUBLISHED = {
    "IQL": (23.73, 13.83, 14.40),
    "IQL+AUX": (23.64, 20.64, 17.19),
    "IQL+OP": (23.68, 15.65, 14.84),
    "SAD": (23.80, 3.12, 7.36),
    "SAD+AUX": (23.83, 20.14, 17.01),
    "SAD+AUX+OP": (23.83, 19.82, 16.77),
    "SAD+OP": (23.65, 7.48, 10.20),
    "VDN": (23.88, 7.59, 10.91),
    "VDN+AUX": (23.94, 21.87, 17.77),
    "VDN+OP": (23.72, 9.25, 11.77),
}
PREFIX_METHOD = {
    "iql": "IQL",
    "iql_aux": "IQL+AUX",
    "iql_op": "IQL+OP",
    "sad": "SAD",
    "sad_aux": "SAD+AUX",
    "sad_aux_op": "SAD+AUX+OP",
    "sad_op": "SAD+OP",
    "vdn": "VDN",
    "vdn_aux": "VDN+AUX",
    "vdn_op": "VDN+OP",
}


@pytest.fixture(scope="module")
def paper():
    M, ids = load_cp_csv(cp_io.PAPER_DIR / "paper_cp_100.csv")
    table = cp_io.read_agent_table(cp_io.PAPER_DIR / "paper_pool_agents.csv")
    return M, ids, table


def test_paper_files_are_consistent(paper):
    M, ids, table = paper
    assert M.shape == (100, 100) and len(set(ids)) == 100
    assert set(table) == set(ids)
    sem, sem_ids = load_cp_csv(cp_io.PAPER_DIR / "paper_cp_100_sem.csv")
    assert sem_ids == ids and sem.shape == M.shape and (sem >= 0).all() and sem.max() < 0.2
    # the method derived from the table's columns agrees with the naming convention {method}_2p_{seed}
    groups = cp_io.method_groups(table)
    for a in ids:
        assert groups[a] == PREFIX_METHOD[a.rsplit("_2p_", 1)[0]], a
    counts = {m: sum(1 for a in ids if groups[a] == m) for m in cp_stats.METHODS}
    assert counts == dict.fromkeys(cp_stats.METHODS, 10)


def test_held_out_list_from_roles_is_section_6(paper):
    _, _, table = paper
    held = cp_io.agents_with_role(table, cp_io.HELD_OUT_ROLE)
    assert sorted(held) == sorted(SECTION6_HELD_OUT) and len(held) == 20
    assert len(cp_io.agents_with_role(table, cp_io.UNSEEN_ROLE)) == 20
    assert cp_io.agents_with_role(table, "learner") == ["iql_2p_210"]


def test_learner_iql_2p_210(paper):
    M, ids, table = paper
    groups = cp_io.method_groups(table)
    l = ids.index("iql_2p_210")
    # independent plain-python computation, column l
    iql = [b for b in range(100) if groups[ids[b]] == "IQL" and b != l]
    assert len(iql) == 9
    held = [ids.index(t) for t in SECTION6_HELD_OUT]
    loop_intra = sum(M[b][l] for b in iql) / 9
    loop_inter = sum(M[t][l] for t in held) / 20
    per = agent_cp(M, ids, groups, held_out=SECTION6_HELD_OUT).row("iql_2p_210")
    assert per["sp"] == pytest.approx(M[l][l]) and per["intra"] == pytest.approx(loop_intra)
    assert per["inter"] == pytest.approx(loop_inter)
    # the published values (3 decimals)
    assert round(per["sp"], 3) == 23.891
    assert round(per["intra"], 3) == 8.682
    assert round(per["inter"], 3) == 8.257
    unseen = cp_io.agents_with_role(table, cp_io.UNSEEN_ROLE)
    assert round(agent_cp(M, ids, groups, held_out=unseen).row("iql_2p_210")["inter"], 3) == 8.325


def test_method_table(paper):
    M, ids, table = paper
    groups = cp_io.method_groups(table)
    held = [ids.index(t) for t in SECTION6_HELD_OUT]
    lib = {g.group: g for g in group_cp(M, ids, groups, held_out=SECTION6_HELD_OUT)}
    assert sorted(lib) == sorted(PUBLISHED)
    for method, (sp_pub, intra_pub, inter_pub) in PUBLISHED.items():
        members = [i for i in range(100) if groups[ids[i]] == method]
        sp = sum(M[i][i] for i in members) / len(members)
        pairs = [M[b][a] for a in members for b in members if a != b]
        intra = sum(pairs) / len(pairs)
        inter = sum(sum(M[t][a] for t in held) / len(held) for a in members) / len(members)
        got = lib[method]
        assert (got.sp, got.intra, got.inter) == pytest.approx((sp, intra, inter), abs=1e-9), method
        assert (round(sp, 2), round(intra, 2), round(inter, 2)) == (sp_pub, intra_pub, inter_pub), method
