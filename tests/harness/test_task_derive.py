"""Partner derivation: a hand-checkable matrix, the rules' invariants, and the paper's 100x100 CP matrix."""

from __future__ import annotations

from itertools import combinations

import numpy as np
import pytest
import yaml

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
    LEARNER_CP_TOLERANCE,
    DeriveError,
    _local_search,
    derive_held_out,
    derive_partners,
    mean_cp,
    pair_cp,
    resolve_exclusions,
    symmetrise,
)

LEARNER = "iql_2p_210"
# the paper's scripts (docs/paper-protocol.md), an independent source for the roles column of the agent table
PAPER_EASY = ["iql_2p_310", "vdn_2p_720", "vdn_2p_7140", "iql_op_2p_710", "vdn_op_2p_729"]
PAPER_HARD = ["vdn_op_2p_7771", "vdn_2p_726", "vdn_2p_7140", "iql_op_2p_600", "vdn_2p_720"]


def hand_matrix() -> tuple[np.ndarray, list[str]]:
    """Learner L and a, b, c, d, e. Symmetrised CP with L: a 1, b 4, c 5, d 7, e 11 (a is outside the 3-12
    band); between the others: b~c 20, d~e 18, b~d 2, b~e 3, c~d 4, c~e 1, a~* 0.

    The rows of L and the columns disagree on purpose, so only the symmetrised CP places the agents.
    """
    ids = ["L", "a", "b", "c", "d", "e"]
    pairs = {("L", "a"): 1, ("L", "b"): 4, ("L", "c"): 5, ("L", "d"): 7, ("L", "e"): 11, ("b", "c"): 20,
             ("d", "e"): 18, ("b", "d"): 2, ("b", "e"): 3, ("c", "d"): 4, ("c", "e"): 1}  # fmt: skip
    M = np.zeros((6, 6))
    for (i, j), v in pairs.items():
        M[ids.index(i), ids.index(j)] = v + 1.0
        M[ids.index(j), ids.index(i)] = v - 1.0
    np.fill_diagonal(M, 24.0)
    return M, ids


def test_hand_checked_easy_and_hard():
    M, ids = hand_matrix()
    # candidates b, c, d, e (a is outside the band); median CP with L 6, sets within 1 of it:
    # {b, d} 5.5, {b, e} 7.5 is 1.5 off, {c, d} 6.0, {c, e} 8.0 (2 off), {b, c} 4.5 (1.5 off), {d, e} 9 (3 off)
    # -> easy: the most compatible of {b, d} (2) and {c, d} (4) is {c, d}; hard: {b, d}
    assert derive_partners(M, ids, "L", "easy", 2) == ["d", "c"]  # task order: highest CP with L first
    assert derive_partners(M, ids, "L", "hard", 2) == ["d", "b"]
    assert derive_partners(M, ids, "L", "easy", 2, partner_cp=3.5) == ["d", "c"]  # {c, d} (4) is closest
    assert derive_partners(M, ids, "L", "easy", 2, partner_cp=1.0) == ["d", "b"]  # {b, d} (2)
    assert mean_cp(M, ids, "L", ["d", "c"]) == pytest.approx(6.0)
    assert pair_cp(M, ids, ["b", "c", "d"]) == pytest.approx((20 + 2 + 4) / 3)


def test_the_band_and_exclusions_choose_the_candidates():
    M, ids = hand_matrix()
    assert "a" not in derive_partners(M, ids, "L", "hard", 4)
    assert set(derive_partners(M, ids, "L", "hard", 4)) == {"b", "c", "d", "e"}
    assert "a" in derive_partners(M, ids, "L", "hard", 5, band=(0, 12))
    assert "d" not in derive_partners(M, ids, "L", "easy", 2, exclude=["d"])
    with pytest.raises(DeriveError, match="only 4 candidates have CP 3-12 with the learner"):
        derive_partners(M, ids, "L", "hard", 5)


def test_ties_broken_by_id_and_input_order_irrelevant():
    ids = ["zed", "L", "bob", "amy", "cat"]
    M = np.full((5, 5), 7.0)
    for difficulty in ("easy", "hard"):
        assert derive_partners(M, ids, "L", difficulty, 3) == ["amy", "bob", "cat"]
    rng = np.random.default_rng(3)
    R = rng.uniform(3, 12, size=(9, 9))
    names = [f"agent{i}" for i in range(9)]
    perm = rng.permutation(9)
    for difficulty in ("easy", "hard"):
        expected = derive_partners(R, names, "agent4", difficulty, 4)
        got = derive_partners(R[np.ix_(perm, perm)], [names[i] for i in perm], "agent4", difficulty, 4)
        assert got == expected
        assert derive_partners(R, names, "agent4", difficulty, 4) == expected  # deterministic


def _objective(S, li, difficulty):
    target = np.median(S[li, 1:])
    sign = 1.0 if difficulty == "easy" else -1.0

    def f(pair_mean, learner_mean):
        return sign * pair_mean - 100.0 * np.maximum(0.0, np.abs(learner_mean - target) - LEARNER_CP_TOLERANCE)

    return f


def test_the_search_finds_the_best_and_the_worst_sets():
    """On random matrices the local search agrees with trying every set."""
    for seed in range(6):
        rng = np.random.default_rng(seed)
        R = rng.uniform(0, 25, size=(13, 13))
        R[0, 1:] = R[1:, 0] = rng.uniform(3, 12, size=12)
        names = [f"p{i:02d}" for i in range(13)]
        S = (R + R.T) / 2
        target = np.median(S[0, 1:])
        best = {}
        for combo in combinations(range(1, 13), 4):
            if abs(S[0, list(combo)].mean() - target) > 1.0:
                continue
            pp = np.mean([S[a, b] for a, b in combinations(combo, 2)])
            best["easy"] = max(best.get("easy", (-1, None)), (pp, combo))
            best["hard"] = min(best.get("hard", (99, None)), (pp, combo))
        for difficulty, (pp, combo) in best.items():
            assert set(derive_partners(R, names, "p00", difficulty, 4)) == {names[i] for i in combo}, (seed, difficulty)
            local = _local_search(S, list(range(1, 13)), 0, 4, _objective(S, 0, difficulty))
            got = np.mean([S[a, b] for a, b in combinations(local, 2)])
            assert abs(got - pp) <= 0.05 * pp, (seed, difficulty, got, pp)  # the local search nearly as good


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
    with pytest.raises(DeriveError, match="3 partners requested but only 2 candidates"):
        derive_partners(M, ids, "L", "easy", 3, exclude=["b"], taken=["c"])
    with pytest.raises(DeriveError, match="not in the CP matrix"):
        derive_partners(M, ids, "nobody", "easy", 1)
    with pytest.raises(DeriveError, match="square"):
        derive_partners(M[:, :4], ids, "L", "easy", 1)
    with pytest.raises(DeriveError, match="lo < hi"):
        derive_partners(M, ids, "L", "easy", 1, band=(5, 5))
    bad = M.copy()
    bad[1, 2] = np.nan
    with pytest.raises(DeriveError, match="non-finite"):
        derive_partners(bad, ids, "L", "easy", 1)


def test_held_out_agents_come_from_unseen_groups_and_seen_ones_apart():
    M, ids = hand_matrix()
    groups = {"L": "G0", "a": "X", "b": "X", "c": "Y", "d": "Y", "e": "G0"}
    # partner d: seen groups G0 (the learner's) and Y; unseen X holds a (1), b (4)
    assert derive_held_out(M, ids, "L", 2, partners=["d"], groups=groups) == ["a", "b"]
    assert derive_held_out(M, ids, "L", 2, partners=["d"], groups=groups, seen=True) == ["e", "c"]  # G0, then Y
    with pytest.raises(DeriveError, match="3 held-out agents of unseen groups requested but only 2 remain"):
        derive_held_out(M, ids, "L", 3, partners=["d"], groups=groups)
    # without groups every agent is its own group: all but learner and partners, alternating low/high CP
    assert derive_held_out(M, ids, "L", 4, partners=["d"]) == ["a", "b", "c", "e"]


def test_the_learners_own_group_leads_the_seen_agents_so_intra_cp_is_defined():
    M, ids = hand_matrix()
    # the learner's group Z sorts after the partner's group Y, yet its member e comes first
    groups = {"L": "Z", "a": "X", "b": "X", "c": "Y", "d": "Y", "e": "Z"}
    assert derive_held_out(M, ids, "L", 1, partners=["d"], groups=groups, seen=True) == ["e"]
    assert derive_held_out(M, ids, "L", 2, partners=["d"], groups=groups, seen=True) == ["e", "c"]
    # the unseen list is in name order as before
    assert derive_held_out(M, ids, "L", 2, partners=["d"], groups=groups) == ["a", "b"]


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


def test_tasks_derived_from_the_paper_matrix(paper):
    """The paper's learner and matrix, SAD and AUX agents excluded as the paper did. Its hand-picked tasks: easy
    learner-partner CP 6.84, between partners 13.03; hard 6.03 and 5.59 (both within the 3-12 band)."""
    M, ids, groups, roles, _, _ = paper
    exclude = ["has:SAD", "has:AUX"]
    hard = derive_partners(M, ids, LEARNER, "hard", 5, exclude, groups)
    easy = derive_partners(M, ids, LEARNER, "easy", 5, exclude, groups)
    S = symmetrise(M)
    li = ids.index(LEARNER)
    for agent in hard + easy:
        assert "sad" not in agent and "aux" not in agent and 3 <= S[li, ids.index(agent)] < 12
    assert pair_cp(M, ids, roles["easy"]) == pytest.approx(13.03, abs=0.01)
    assert pair_cp(M, ids, roles["hard"]) == pytest.approx(5.59, abs=0.01)
    # the derived hard task is as incompatible as the paper's, the derived easy one more compatible than its
    assert pair_cp(M, ids, hard) == pytest.approx(5.74, abs=0.01)
    assert pair_cp(M, ids, easy) == pytest.approx(20.95, abs=0.01)
    assert (round(mean_cp(M, ids, LEARNER, hard), 2), round(mean_cp(M, ids, LEARNER, easy), 2)) == (7.47, 9.13)
    # aiming the easy rule at the paper's 13.03 gives a set that close
    near = derive_partners(M, ids, LEARNER, "easy", 5, exclude, groups, partner_cp=13.03)
    assert abs(pair_cp(M, ids, near) - 13.03) < 0.1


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
    partner_groups = {groups[a] for a in spec.partners} | {groups[LEARNER]}
    assert len(spec.held_out) == 10 and not {groups[a] for a in spec.held_out} & partner_groups  # unseen groups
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
        (
            ["--partners", "300"],
            "300 partners requested but only 71 candidates have CP 3-12 with the learner after exclusions",
        ),
        (["--partners", "3", "--learner", "nobody"], "the learner 'nobody' is not in the CP matrix"),
        (["--partners", "0"], "--partners must be >= 1, got 0"),
    ]
    for extra, message in cases:
        assert main(base + extra) == 2, extra
        err = capsys.readouterr().err
        assert err.strip() == f"lh-bench: error: {message}" and "Traceback" not in err
    # group names work once the agent table is given: SAD is exactly the 10 SAD agents
    assert main(base + ["--partners", "3", "--groups", str(agents), "--exclude", "SAD"]) == 0


def test_make_without_a_learner_uses_the_pools_default_learner(tmp_path, capsys):
    from lh_bench.harness.pool.manifest import load_pool

    out = tmp_path / "t.yaml"
    assert main(["tasks", "make", "--difficulty", "hard", "--partners", "3", "--out", str(out)]) == 0
    learner = load_pool().default_learner
    assert out.read_text().splitlines()[0].endswith(f"--partners 3 --learner {learner}")
    assert task_spec.load_task(out).learner.id == learner


def test_make_takes_your_own_policy_from_a_cp_matrix_of_pool_cp(tmp_path, capsys, monkeypatch):
    """A CP CSV written by ``pool cp --agents ... my.py:Agent`` names the policy by its code reference; the task
    derived from it names it as a partner, and validates once the code is allowed."""
    ids = ["r2d2-iql-t1-s1", "piers", "mine.py:Mine", "gr-noooo-onnnn-co-s5"]
    M = np.array([[17, 5, 8, 11], [5, 16, 3, 6], [8, 3, 12, 2], [11, 6, 2, 20]], dtype=float)
    cp = tmp_path / "cp.csv"
    cp.write_text(",".join([""] + ids) + "\n" + "\n".join(",".join([a] + [f"{x:g}" for x in row])
                                                          for a, row in zip(ids, M)) + "\n")  # fmt: skip
    monkeypatch.chdir(tmp_path)
    argv = ["tasks", "make", "--cp", "cp.csv", "--learner", "r2d2-iql-t1-s1", "--difficulty", "hard"]
    assert main(argv + ["--partners", "3", "--out", "t.yaml"]) == 0
    spec = yaml.safe_load((tmp_path / "t.yaml").read_text())
    assert spec["partners"] == ["gr-noooo-onnnn-co-s5", "mine.py:Mine", "piers"]  # CP 11, 8, 5 with the learner
    capsys.readouterr()
    assert main(["validate", "t.yaml"]) == 2
    assert "partners[1]: 'mine.py:Mine' is code; pass --allow-code" in capsys.readouterr().err
    assert main(["validate", "t.yaml", "--allow-code"]) == 0
