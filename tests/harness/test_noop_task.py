"""The no-op task (lh_bench.harness.noop_task, ``lh-bench pool noop``) and ``pool train --budget cpu_value``
settings at a CI size: the measurement machinery, not a score."""

from __future__ import annotations

import json

import numpy as np
import pytest
import yaml

from lh_bench.agents.r2d2.agent import load_r2d2_policy, sha256_file
from lh_bench.harness.noop_settings import NoopSettings
from lh_bench.harness.noop_task import measure_before, run_noop

TINY = dict(updates=6, batch=4, target_sync=3, replay=64, burn_in=16, games=8, act_steps=4, eval_games=16,
            td_games=8, curve_every=3, curve_games=8)  # fmt: skip


@pytest.fixture(scope="module")
def learner(tmp_path_factory):
    """A tiny value-recipe agent made by ``pool train`` (BC warm start, anchored RL, per-eval checkpoints)."""
    from lh_bench.commands.pool_train import main

    out = tmp_path_factory.mktemp("w")
    argv = ["--method", "iql", "--budget", "smoke", "--seed", "3", "--out", str(out), "--quiet", "--init", "bc:iggi",
            "--id", "tiny", "--save-evals", "--td-games", "16"]  # fmt: skip
    sets = ["recipe=value", "hidden=32", "bc_updates=3", "bc_games=16", "bc_num_games=8", "total_updates=4",
            "eval_every=2", "rl_anchor_weight=1.0", "rl_anchor_final=1.0", "rl_anchor_updates=4",
            "eval_games=8"]  # fmt: skip
    for s in sets:
        argv += ["--set", s]
    assert main(argv) == 0
    return out


def test_pool_train_value_recipe_writes_td_and_checkpoints(learner):
    entry = yaml.safe_load((learner / "learned.yaml").read_text())["agents"][0]
    assert entry["config"]["recipe"] == "value" and entry["updates"] == 4 and entry["bc_updates"] == 3
    assert np.isfinite(entry["own_td_per_step"]) and entry["own_td_per_step"] >= 0 and entry["own_td_games"] == 16
    assert entry["command"].endswith("--td-games 16 --save-evals") and "--set recipe=value" in entry["command"]
    assert entry["sha256"] == sha256_file(learner / "tiny.pt")
    assert (learner / "tiny.u2.pt").is_file() and (learner / "tiny.u4.pt").is_file()


def test_noop_run_measures_before_after_and_td(learner):
    w = learner / "tiny.pt"
    sha = sha256_file(w)
    s = NoopSettings(lr=1e-3, **TINY)
    before = measure_before(w, sha, s)
    row = run_noop(w, sha, s, before=before, log=lambda m: None)
    assert row["before"] == before and before["xp"] == before["sp"]  # before training: the frozen copy is itself
    for k in ("sp", "xp", "td_per_step", "td_per_seq"):
        assert np.isfinite(row["after"][k])
    assert row["sp_change"] == pytest.approx(row["after"]["sp"] - before["sp"])
    assert row["own_td_ratio"] == pytest.approx(row["after"]["td_per_step"] / before["td_per_step"])
    assert [c["update"] for c in row["curve"]] == [3]  # every curve_every updates, not at the end
    assert np.isfinite(row["train_td_first200"]) and np.isfinite(row["train_td_last200"])
    assert row["passed"] == (row["sp_kept"] and row["td_flat_or_falling"])
    assert row["settings"]["lr"] == 1e-3 and row["env_steps"] > 0
    assert sha256_file(w) == sha  # the weights file is read, never written
    # deterministic: the same settings give the same figures
    again = run_noop(w, sha, s, before=before, log=lambda m: None)
    assert again["after"] == row["after"] and again["train_td_last200"] == row["train_td_last200"]


def test_noop_command_writes_json_lines(learner, tmp_path, capsys):
    from lh_bench import cli

    out = tmp_path / "noop.jsonl"
    argv = ["pool", "noop", str(learner / "tiny.pt"), "--lr", "1e-3", "5e-3", "--out", str(out), "--quiet"]
    for k, v in TINY.items():
        argv += [f"--{k.replace('_', '-')}", str(v)]
    rc = cli.main(argv)
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert [r["settings"]["lr"] for r in rows] == [1e-3, 5e-3]
    assert rc == (0 if all(r["passed"] for r in rows) else 1)
    text = capsys.readouterr().out
    assert "own TD loss per step" in text and text.count("lr ") == 2
    measure_only = cli.main(["pool", "noop", str(learner / "tiny.pt"), "--updates", "0", "--eval-games", "8",
                             "--td-games", "4"])  # fmt: skip
    assert measure_only == 0
    assert cli.main(["pool", "noop", "no-such-agent"]) == 2
    assert cli.main(["pool", "noop", "iggi"]) == 2  # a rule agent


def test_load_trainable_keeps_the_weights(learner):
    from lh_bench.agents.r2d2.pair_actor import frozen_copy, load_trainable

    w = learner / "tiny.pt"
    src = load_r2d2_policy(w, None)
    ag = load_trainable(w, None, method="iql", lr=1e-3)
    fz = frozen_copy(w)
    for a, b, c in zip(src.online.parameters(), ag.online.parameters(), fz.online.parameters()):
        assert np.array_equal(a.detach().numpy(), b.detach().numpy()) and not c.requires_grad
    assert ag.config.torch_threads == 1 and ag.lr == 1e-3
