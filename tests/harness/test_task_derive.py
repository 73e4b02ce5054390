"""Partner derivation: a hand-checkable matrix, the rules' invariants, and the paper's 100x100 CP matrix."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest

from lh_bench.cli import main
from lh_bench.harness import task_spec
from lh_bench.harness.pool.cp_io import (
    PAPER_AGENTS,
    PAPER_CP,
    method_label,
    read_agent_table,
    read_cp_csv,
    read_method_groups,
    task_roles,
)
from lh_bench.harness.task_derive import (
    DeriveError,
    derive_held_out,
    derive_partners,
    mean_cp,
    resolve_exclusions,
    symmetrise,
)

LEARNER = "iql_2p_210"
# the paper's scripts (docs/paper-protocol.md), an independent source for the roles column of the agent table
PAPER_EASY = ["iql_2p_310", "vdn_2p_720", "vdn_2p_7140", "iql_op_2p_710", "vdn_op_2p_729"]
PAPER_HARD = ["vdn_op_2p_7771", "vdn_2p_726", "vdn_2p_7140", "iql_op_2p_600", "vdn_2p_720"]


def hand_matrix() -> tuple[np.ndarray, list[str]]:
    """Learner L and a, b, c, d. Symmetrised CP with L: a 1, b 2, c 3, d 10; a~b 20, c~d 4, b~d 6, others 0.

    The rows of L and the columns disagree on purpose, so only the symmetrised CP makes ``a`` the farthest.
    """
    ids = ["L", "a", "b", "c", "d"]
    S = np.zeros((5, 5))
    for (i, j), v in {("a", "b"): 20, ("c", "d"): 4, ("b", "d"): 6, ("L", "d"): 10}.items():
        S[ids.index(i), ids.index(j)] = S[ids.index(j), ids.index(i)] = v
    M = S.copy()
    for agent, (row, col) in {"a": (1.5, 0.5), "b": (0.0, 4.0), "c": (6.0, 0.0)}.items():
        M[0, ids.index(agent)], M[ids.index(agent), 0] = row, col
    np.fill_diagonal(M, 24.0)
    return M, ids


def test_hand_checked_hard_easy():
    M, ids = hand_matrix()
    # hard, w = 0.5: a (1); then c: .5*3 + .5*0 = 1.5 beats d: .5*10 + .5*0 = 5 and b: .5*2 + .5*20 = 11;
    # then d: .5*10 + .5*max(0, 4) = 7 beats b: .5*2 + .5*max(20, 0) = 11
    assert derive_partners(M, ids, "L", "hard", 3) == ["a", "c", "d"]
    assert derive_partners(M, ids, "L", "hard", 3, diversity_weight=0.0) == ["a", "b", "c"]  # plain lowest CP
    assert derive_partners(M, ids, "L", "easy", 2) == ["d", "c"]
    assert derive_partners(M, ids, "L", "hard", 2, exclude=["a"]) == ["b", "c"]
    assert mean_cp(M, ids, "L", ["a", "c", "d"]) == pytest.approx((1 + 3 + 10) / 3)


def test_symmetrised_not_one_sided():
    M, ids = hand_matrix()
    assert np.allclose(symmetrise(M), symmetrise(M).T)
    # row-only CP would start with b (0), column-only with c (0); symmetrised it is a (1)
    assert derive_partners(M, ids, "L", "hard", 1) == ["a"]
    assert derive_partners(M.T, ids, "L", "hard", 1) == ["a"]


def test_ties_broken_by_id_and_input_order_irrelevant():
    ids = ["zed", "L", "bob", "amy", "cat"]
    M = np.full((5, 5), 7.0)
    for difficulty in ("easy", "hard"):
        assert derive_partners(M, ids, "L", difficulty, 3) == ["amy", "bob", "cat"]
    rng = np.random.default_rng(3)
    R = rng.uniform(0, 20, size=(9, 9))
    names = [f"agent{i}" for i in range(9)]
    perm = rng.permutation(9)
    for difficulty in ("easy", "hard"):
        expected = derive_partners(R, names, "agent4", difficulty, 4)
        got = derive_partners(R[np.ix_(perm, perm)], [names[i] for i in perm], "agent4", difficulty, 4)
        assert got == expected
        assert derive_partners(R, names, "agent4", difficulty, 4) == expected  # deterministic


def test_easy_is_the_best_subset_and_hard_w0_the_worst():
    rng = np.random.default_rng(11)
    R = rng.uniform(0, 25, size=(8, 8))
    names = [f"p{i}" for i in range(8)]
    S = (R + R.T) / 2
    others = [n for n in names if n != "p0"]
    means = {c: np.mean([S[0, names.index(a)] for a in c]) for c in combinations(others, 3)}
    assert set(derive_partners(R, names, "p0", "easy", 3)) == set(max(means, key=means.get))
    assert set(derive_partners(R, names, "p0", "hard", 3, diversity_weight=0.0)) == set(min(means, key=means.get))


def test_exclusion_rules():
    ids = ["a1", "a2", "b1", "b2", "c1"]
    groups = {"a1": "SAD", "a2": "SAD+OP", "b1": "VDN+AUX", "b2": "VDN", "c1": "IQL+AUX+OP"}
    assert resolve_exclusions(["sad"], ids, groups) == {"a1"}  # the whole name, case-insensitive
    assert resolve_exclusions(["has:sad"], ids, groups) == {"a1", "a2"}
    assert resolve_exclusions(["has:AUX", "b2"], ids, groups) == {"b1", "c1", "b2"}
    assert resolve_exclusions(["has:OP", "VDN+AUX"], ids, groups) == {"a2", "c1", "b1"}
    with pytest.raises(DeriveError, match="unknown agent or group 'OP'"):
        resolve_exclusions(["OP"], ids, groups)
    with pytest.raises(DeriveError, match="no group contains 'MAPPO'"):
        resolve_exclusions(["has:MAPPO"], ids, groups)
    with pytest.raises(DeriveError, match="needs agent groups"):
        resolve_exclusions(["has:SAD"], ids, None)


def test_derive_errors():
    M, ids = hand_matrix()
    with pytest.raises(DeriveError, match="unknown difficulty 'medium'"):
        derive_partners(M, ids, "L", "medium", 2)
    with pytest.raises(DeriveError, match="5 partners requested but only 4 candidates remain"):
        derive_partners(M, ids, "L", "hard", 5)
    with pytest.raises(DeriveError, match="3 partners requested but only 2 candidates remain"):
        derive_partners(M, ids, "L", "easy", 3, exclude=["a"], taken=["b"])
    with pytest.raises(DeriveError, match="not in the CP matrix"):
        derive_partners(M, ids, "nobody", "easy", 1)
    with pytest.raises(DeriveError, match="square"):
        derive_partners(M[:, :4], ids, "L", "easy", 1)
    bad = M.copy()
    bad[1, 2] = np.nan
    with pytest.raises(DeriveError, match="non-finite"):
        derive_partners(bad, ids, "L", "easy", 1)


def test_held_out_spreads_over_groups():
    M, ids = hand_matrix()
    groups = {"a": "X", "b": "X", "c": "Y", "d": "Y"}
    # X sorted by CP with L: a (1), b (2) -> a, b; Y: c (3), d (10) -> c, d; round-robin X, Y
    assert derive_held_out(M, ids, "L", 4, groups=groups) == ["a", "c", "b", "d"]
    assert derive_held_out(M, ids, "L", 2, taken=["a"], groups=groups) == ["b", "c"]
    # one group: lowest, highest, then the middle
    assert derive_held_out(M, ids, "L", 3, taken=["b"]) == ["a", "d", "c"]


# ---------------------------------------------------------------------------------------------------------------
# the paper's data


@pytest.fixture(scope="module")
def paper():
    cp, agents = PAPER_CP, PAPER_AGENTS
    M, ids = read_cp_csv(cp)
    return M, ids, read_method_groups(agents), task_roles(read_agent_table(agents)), cp, agents


def test_paper_groups_match_agent_names(paper):
    M, ids, groups, *_ = paper
    assert M.shape == (100, 100) and len(groups) == 100
    # naming convention {method}_2p_{seed} (docs/paper-protocol.md): an independent source of the method
    for agent, group in groups.items():
        assert group == agent.split("_2p_")[0].upper().replace("_", "+"), agent
    sizes = {g: list(groups.values()).count(g) for g in set(groups.values())}
    assert sizes == {g: 10 for g in sizes} and len(sizes) == 10
    assert method_label("vdn", 1, 1, 0.25) == "SAD+AUX+OP"


def test_paper_roles_recovered(paper):
    *_, roles, _, _ = paper
    assert roles["easy"] == PAPER_EASY and roles["hard"] == PAPER_HARD
    assert roles["learner(easy+hard)"] == [LEARNER]


def test_paper_matrix_hard_is_farther_than_easy(paper):
    M, ids, groups, roles, _, _ = paper
    exclude = ["has:SAD", "has:AUX"]  # as the paper did for partners
    hard = derive_partners(M, ids, LEARNER, "hard", 5, exclude, groups)
    easy = derive_partners(M, ids, LEARNER, "easy", 5, exclude, groups)
    for agent in hard + easy:
        assert "sad" not in agent and "aux" not in agent and agent != LEARNER
    hard_cp, easy_cp = mean_cp(M, ids, LEARNER, hard), mean_cp(M, ids, LEARNER, easy)
    assert hard_cp < easy_cp
    # hard starts with the candidate farthest from the learner
    S = symmetrise(M)
    li = ids.index(LEARNER)
    cands = [a for a in ids if a != LEARNER and "sad" not in a and "aux" not in a]
    assert hard[0] == min(cands, key=lambda a: S[li, ids.index(a)])
    # the paper's own lists are candidates too: the easy rule cannot be farther than them, nor hard closer
    assert set(roles["easy"]) <= set(cands) and set(roles["hard"]) <= set(cands)
    assert easy_cp >= mean_cp(M, ids, LEARNER, roles["easy"])
    assert hard_cp <= mean_cp(M, ids, LEARNER, roles["hard"])
    overlap = {"easy": sorted(set(easy) & set(roles["easy"])), "hard": sorted(set(hard) & set(roles["hard"]))}
    print(f"derived hard {hard} mean {hard_cp:.2f}; easy {easy} mean {easy_cp:.2f}; overlap with paper {overlap}")


def test_cli_make_writes_a_valid_spec(paper, tmp_path, capsys, monkeypatch):
    M, ids, groups, _, cp, agents = paper
    monkeypatch.setattr(task_spec, "pool_info", lambda: task_spec.PoolInfo(ids=frozenset(ids), groups=groups))
    out = tmp_path / "tasks" / "hard.yaml"
    argv = ["tasks", "make", "--difficulty", "hard", "--partners", "5", "--cp", str(cp), "--groups", str(agents)]
    argv += ["--exclude-method-with", "sad,aux", "--held-out", "10", "--out", str(out)]
    assert main(argv) == 0
    text = out.read_text()
    assert text.startswith("# Generated by: lh-bench tasks make --difficulty hard --partners 5")
    spec = task_spec.load_task(out, known_agents=set(ids))
    assert list(spec.partners) == derive_partners(M, ids, LEARNER, "hard", 5, ["has:SAD", "has:AUX"], groups)
    assert spec.learner.id == LEARNER and spec.derived_from["difficulty"] == "hard"
    assert len(spec.held_out) == 10 and len({groups[a] for a in spec.held_out}) == 10  # one per method
    assert not set(spec.held_out) & (set(spec.partners) | {LEARNER})
    capsys.readouterr()
    assert main(["validate", str(out)]) == 0
    assert capsys.readouterr().out.strip() == "ok: 1 task(s) valid"
    assert main(argv) == 2  # exists, no --force
    assert "exists (use --force to overwrite)" in capsys.readouterr().err


def test_cli_make_errors_are_one_line(paper, tmp_path, capsys):
    *_, cp, agents = paper
    base = ["tasks", "make", "--difficulty", "easy", "--cp", str(cp)]
    cases = [
        (["--partners", "3", "--exclude", "SAD"], "unknown agent or group 'SAD' (no agent groups were given)"),
        (["--partners", "300"], "300 partners requested but only 99 candidates remain after exclusions"),
        (["--partners", "3", "--learner", "nobody"], "the learner 'nobody' is not in the CP matrix"),
        (["--partners", "0"], "--partners must be >= 1, got 0"),
    ]
    for extra, message in cases:
        assert main(base + extra) == 2, extra
        err = capsys.readouterr().err
        assert err.strip() == f"lh-bench: error: {message}" and "Traceback" not in err
    # group names work once the agent table is given: SAD is exactly the 10 SAD agents
    assert main(base + ["--partners", "89", "--groups", str(agents), "--exclude", "SAD"]) == 0
    assert main(base + ["--partners", "90", "--groups", str(agents), "--exclude", "SAD"]) == 2
