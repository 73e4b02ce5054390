"""The examples of docs/learners.md work as the docs say: the torch learner passes the learner checks and runs."""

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
