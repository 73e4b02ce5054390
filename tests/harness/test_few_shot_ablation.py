"""``lh-bench fewshot``: the run's own few-shot round, again with other numbers of updates."""

from __future__ import annotations

import json

import pytest

from lh_bench.cli import main
from lh_bench.errors import LhBenchError
from lh_bench.harness.few_shot_ablation import ABLATION_FILE, few_shot_ablation


@pytest.fixture(scope="module")
def finished_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("fsa") / "run"
    argv = ["run", "smoke", "--agent", "lh_bench.agents.baselines:Naive", "--budget", "smoke", "--seed", "10"]
    assert main(argv + ["--out", str(out), "--quiet"]) == 0
    return out


def test_zero_and_the_runs_own_updates_reproduce_its_recorded_rows(finished_run):
    results = json.loads((finished_run / "results.json").read_text())
    seed = results["per_seed"][0]
    budget_updates = results["budget"]["few_shot_updates"]
    ab = few_shot_ablation(finished_run, [0, budget_updates, 5])
    (entry,) = ab["per_seed"]
    assert entry["seed"] == 10 and ab["agents"] == results["eval_agents"]
    assert entry["checkpoint"] == max(c["index"] for c in seed["checkpoints"] if c["end_of_task"])
    assert entry["rows"]["0"]["mean"] == seed["zero_shot"]["mean"][-1]  # the checkpoint's learner, no update
    assert entry["rows"][str(budget_updates)]["mean"] == seed["few_shot"]["mean"][-1]  # the run's own round
    T = len(results["partners"])
    assert entry["rows"]["5"]["few_shot_A"] == pytest.approx(sum(entry["rows"]["5"]["mean"][:T]) / T / 25)
    assert entry["recorded_few_shot_A"] == seed["final"]["few_shot.A"]
    assert few_shot_ablation(finished_run, [5])["per_seed"][0]["rows"]["5"] == entry["rows"]["5"]  # reproducible


def test_the_command_writes_once_and_refuses_bad_input(finished_run, tmp_path, capsys):
    assert main(["fewshot", str(finished_run), "--updates", "0", "3"]) == 0
    out = capsys.readouterr().out
    assert "few-shot A" in out and "run's own" in out
    written = json.loads((finished_run / ABLATION_FILE).read_text())
    assert written["updates"] == [0, 3] and written["format"] == 1
    assert main(["fewshot", str(finished_run), "--updates", "1"]) == 2
    assert "exists (use --force to replace it)" in capsys.readouterr().err
    assert json.loads((finished_run / ABLATION_FILE).read_text()) == written  # untouched
    from lh_bench.reports.grouping import group_runs
    from lh_bench.reports.results_io import load_sources

    (loaded,) = load_sources([str(finished_run)])
    assert loaded.few_shot_ablation == {10: {0: written["per_seed"][0]["rows"]["0"]["few_shot_A"],
                                             3: written["per_seed"][0]["rows"]["3"]["few_shot_A"]}}  # fmt: skip
    (g,) = group_runs([loaded])
    assert g.seeds[0]["few_shot_ablation"] == loaded.few_shot_ablation[10]
    assert main(["fewshot", str(finished_run), "--updates", "1", "--force"]) == 0
    assert main(["fewshot", str(tmp_path), "--updates", "1"]) == 2
    assert "not a run directory (no spec.yaml)" in capsys.readouterr().err
    with pytest.raises(LhBenchError, match="no complete seed"):
        few_shot_ablation(finished_run, [1], seeds=[99])
    with pytest.raises(LhBenchError, match="numbers of updates >= 0"):
        few_shot_ablation(finished_run, [-1])


def test_learner_args_change_the_round_and_go_to_their_own_file(finished_run, tmp_path, capsys):
    results = json.loads((finished_run / "results.json").read_text())
    seed = results["per_seed"][0]
    u = str(results["budget"]["few_shot_updates"])
    own = finished_run / ABLATION_FILE
    before = own.read_bytes() if own.exists() else None
    assert main(["fewshot", str(finished_run), "--updates", u, "--learner-arg", "few_shot_lr=1e-12"]) == 2
    assert "give --out FILE" in capsys.readouterr().err
    out = tmp_path / "lr.json"
    argv = ["fewshot", str(finished_run), "--updates", u, "--learner-arg", "few_shot_lr=1e-12", "--out", str(out)]
    assert main(argv) == 0
    ab = json.loads(out.read_text())
    assert ab["learner_args"] == {"few_shot_lr": 1e-12}
    row = ab["per_seed"][0]["rows"][u]["mean"]
    assert row == seed["zero_shot"]["mean"][-1]  # steps of 1e-12 leave fp32 weights as they are
    assert row != seed["few_shot"]["mean"][-1]  # the run's own round, at its rate, moved the learner
    assert (own.read_bytes() if own.exists() else None) == before  # the run's own ablation untouched
    assert main(argv) == 2 and "exists (use --force" in capsys.readouterr().err
    assert main(argv[:-1] + [str(tmp_path / "no" / "lr.json")]) == 2
    assert "its folder does not exist" in capsys.readouterr().err
