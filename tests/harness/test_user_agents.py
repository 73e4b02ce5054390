"""A user's own policy wherever an agent id goes: a task's partner and held-out agent, ``pool cp --agents``,
``lh-bench eval``; results.json records its source's sha256."""

from __future__ import annotations

import json

import numpy as np
import pytest
from cl_helpers import LEARNER, write_task
from paths import HELPERS

from lh_bench.cli import main
from lh_bench.files import sha256_file
from lh_bench.harness.agent_eval import cp_row, place_in_matrix
from lh_bench.harness.pool.crossplay import CPMatrix

USER = f"{HELPERS / 'user_policies.py'}:PiersCopy"


def test_a_user_policy_is_a_partner_and_held_out_agent_with_its_source_hash(tmp_path, capsys):
    task = write_task(tmp_path / "t.yaml", partners=("iggi", USER), held_out=("user_policies:PiersCopy",))
    out = tmp_path / "run"
    args = ["run", str(task), "--agent", LEARNER, "--out", str(out), "--quiet", "--set", "budget.epochs_per_task=1"]
    assert main(args) == 2
    assert f"partners[1]: '{USER}' is code; pass --allow-code" in capsys.readouterr().err
    assert main([*args, "--allow-code"]) == 0, capsys.readouterr().err
    results = json.loads((out / "results.json").read_text())
    assert results["partners"] == ["iggi", USER] and results["held_out"] == ["user_policies:PiersCopy"]
    digest = sha256_file(HELPERS / "user_policies.py")
    assert results["code"] == {
        USER: {"file": str(HELPERS / "user_policies.py"), "sha256": digest},
        "user_policies:PiersCopy": {"file": str(HELPERS / "user_policies.py"), "sha256": digest},
    }  # lh-bench's own learner is named by the manifest's commit, not here


def test_pool_cp_takes_user_policies_on_the_matrix_deals(tmp_path, capsys):
    out = tmp_path / "cp.csv"
    args = ["pool", "cp", "--agents", "piers", "r2d2-iql-t1-s1", USER, "--games", "40", "--quiet", "--out", str(out)]
    assert main(args) == 0, capsys.readouterr().err
    lines = out.read_text().splitlines()
    assert lines[0] == f",piers,r2d2-iql-t1-s1,{USER}"
    M = np.array([[float(x) for x in line.split(",")[1:]] for line in lines[1:]])
    assert M[2, 1] == M[1, 2] == M[0, 1]  # the copy of piers with the learned agent: piers' number exactly
    assert M[2, 0] == M[0, 2] and M[2, 2] > 10  # piers with its copy, the copy's self-play: a working convention
    meta = json.loads(out.with_suffix(".json").read_text())
    assert meta["agent_hashes"][USER] == f"source:{sha256_file(HELPERS / 'user_policies.py')}"


def test_eval_prints_and_saves_the_row_and_its_place(tmp_path, capsys):
    out = tmp_path / "row.json"
    assert main(["eval", USER, "--against", "iggi", "r2d2-iql-t1-s1", "--games", "40", "--out", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "self-play (two instances)" in printed and "no place in the shipped matrix" in printed  # 40 != 500
    saved = json.loads(out.read_text())
    assert [r["partner"] for r in saved["rows"]] == ["iggi", "r2d2-iql-t1-s1"]
    piers = cp_row("piers", ["iggi", "r2d2-iql-t1-s1"], games=40)
    assert [r["mean"] for r in saved["rows"]] == [r["mean"] for r in piers]  # it plays as piers does
    assert main(["eval", USER, "--against", "nobody", "--games", "4"]) == 2
    assert "agent 'nobody': unknown pool id" in capsys.readouterr().err
    assert main(["eval", "piers", "--against", "piers", "--games", "4"]) == 2
    assert "no partner besides piers itself" in capsys.readouterr().err
    assert main(["eval", USER, "--against", "iggi", "--games", "4", "--heatmap", str(tmp_path / "h.png")]) == 2
    assert "--heatmap needs --against pool" in capsys.readouterr().err and not (tmp_path / "h.png").exists()


def test_place_in_matrix_ranks_a_row_among_the_pool_rows():
    m = CPMatrix(["a", "b", "c"], np.array([[9.0, 1, 2], [1, 9, 6], [2, 6, 9]]), np.zeros((3, 3)), 1, 0)
    rows = [{"partner": p, "mean": v} for p, v in (("a", 5.0), ("b", 3.0), ("c", 4.0))]
    place = place_in_matrix(rows, m)
    # means over the same partners, each agent's own column left out: a 1.5, b 3.5, c 4.0; the row's mean 4.0
    assert place == {"mean": 4.0, "partners": 3, "rank": 1, "of": 4, "above": None, "below": ("c", 4.0)}
    assert place_in_matrix([{"partner": "zz", "mean": 1.0}], m) is None


@pytest.mark.parametrize("bad", [["--games", "1"], ["--seed", "-1"]])
def test_eval_refuses_bad_numbers(bad, capsys):
    assert main(["eval", "piers", "--against", "iggi", *bad]) == 2
    assert len(capsys.readouterr().err.strip().splitlines()) == 1
