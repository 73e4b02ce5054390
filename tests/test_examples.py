"""The examples work as the docs say: the torch learner of docs/learners.md passes the learner checks and runs;
the CP-row comparison of docs/pool.md counts what it says."""

from __future__ import annotations

import json

import pytest
from paths import EXAMPLES

from lh_bench.cli import main
from lh_bench.harness.task_spec import find_task, load_task

LEARNER = f"{EXAMPLES / 'torch_learner.py'}:MLPLearner"


def test_example_learner_passes_the_learner_checks(capsys):
    assert main(["check", "agent", LEARNER, "--learner", "--games", "4"]) == 0
    out = capsys.readouterr().out
    assert "all checks passed" in out and "same_update" in out


@pytest.mark.slow
def test_example_learner_completes_a_smoke_run_and_is_labelled_by_its_class(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # the shipped task by name, from a directory that holds no tasks/
    out = tmp_path / "run"
    code = main(["run", "smoke", "--agent", LEARNER, "--budget", "smoke", "--out", str(out), "--quiet"])
    assert code == 0, capsys.readouterr().err
    results = json.loads((out / "results.json").read_text())
    assert results["status"] == "complete"
    init = json.loads((out / "manifest.json").read_text())["learner_init"][str(results["seeds"][0])]
    assert init["class"] == "MLPLearner" and init["initial"] == "ignored" and init["initial_loaded"] is False
    learner = load_task(find_task("smoke")).learner.id
    assert learner in init["note"]
    capsys.readouterr()
    assert main(["report", str(out), "--format", "md"]) == 0
    table2 = capsys.readouterr().out.split("Table 2")[1]
    assert "MLPLearner (before)" in table2 and "MLPLearner (after)" in table2
    assert learner not in table2


def _load_example(name: str):
    import importlib.util

    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_cp_row_comparison_counts_pairs_apart_by_more_than_their_noise():
    import numpy as np

    rows = _load_example("cp_row_of_weights")
    ids = ["a", "b", "x", "y", "z"]
    mean = np.full((5, 5), 10.0)
    mean[0, 2] = mean[2, 0] = 14.0  # a and b differ with x by 4 points: far beyond 3 s.e.m. of 0.2
    mean[0, 3] = mean[3, 0] = 10.5  # with y by 0.5: within 3 x 0.28
    sem = np.full((5, 5), 0.2)
    r = rows.compare_rows(ids, mean, sem, "a", "b", ["x", "y", "z"])
    assert r["agents"] == 3 and r["differ_by_3_sem"] == 1
    assert r["mean_abs_difference"] == pytest.approx((4.0 + 0.5) / 3)
    with pytest.raises(SystemExit, match="ID=FILE.pt"):
        rows.extra_agent("no-equals-sign.pt", None)


def test_distillation_loss_is_zero_huber_and_full_agreement_on_the_teachers_own_q():
    import torch

    distill = _load_example("distill_narrow_learner")
    T, K, A, noop = 6, 3, 5, 4
    torch.manual_seed(0)
    teacher_q = torch.randn(T, K, A)
    legal = torch.ones(T, K, A)
    legal[..., noop] = 0.0  # every step on turn: the no-op is illegal
    lens = torch.tensor([6, 4, 2])
    same, agree = distill.distill_loss(teacher_q.clone(), teacher_q, legal, lens, noop, q_weight=1.0)
    assert agree == 1.0
    ce_only, _ = distill.distill_loss(teacher_q.clone(), teacher_q, legal, lens, noop, q_weight=0.0)
    assert torch.allclose(same, ce_only)  # no Huber term when the Q values match
    shifted, agree_shifted = distill.distill_loss(teacher_q + 1.0, teacher_q, legal, lens, noop, q_weight=1.0)
    assert agree_shifted == 1.0  # a constant shift keeps every greedy move
    # the Huber term of a shift by 1 is 0.5 per valid step; steps past an item's length count for nothing
    assert torch.allclose(shifted - same, 0.5 * lens.float())
