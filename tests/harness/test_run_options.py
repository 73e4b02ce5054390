"""``lh-bench run`` options: ``--set``, ``--learner-arg``, ``--seeds``, ``metrics.csv`` and ``--log tensorboard``."""

from __future__ import annotations

import csv
import json

import pytest
from cl_helpers import LEARNER, write_task

from lh_bench.cli import main
from lh_bench.commands.run import parse_seeds
from lh_bench.errors import LhBenchError
from lh_bench.harness.task_spec import apply_overrides, parse_assignments


def test_assignments_are_read_as_yaml_and_set_at_their_path():
    pairs = parse_assignments(["a.b=8", "a.c=false", "d=[x, y]", "e=text", "f.0=z"], "--set")
    assert pairs == [("a.b", 8), ("a.c", False), ("d", ["x", "y"]), ("e", "text"), ("f.0", "z")]
    assert parse_assignments(["lr=3e-4", "n=1E3", "s=e3"], "--learner-arg") == [("lr", 3e-4), ("n", 1e3), ("s", "e3")]
    data = {"a": {"b": 1, "keep": 2}, "f": ["y"], "g": 3}
    assert apply_overrides(data, pairs) == []
    assert data == {"a": {"b": 8, "keep": 2, "c": False}, "f": ["z"], "g": 3, "d": ["x", "y"], "e": "text"}
    assert apply_overrides(data, [("g.h", 1)]) == [(("g",), "--set g.h: 3 is not a mapping")]
    for bad in ("nokey", "=1", "a b=1", "a..b=1"):
        with pytest.raises(LhBenchError, match="expected KEY=VALUE"):
            parse_assignments([bad], "--set")
    with pytest.raises(LhBenchError, match="the value is not YAML"):
        parse_assignments(["a=[1"], "--set")


def test_seeds_take_numbers_and_ranges():
    assert parse_seeds(["1", "4-6", "9"]) == [1, 4, 5, 6, 9]
    for bad, why in (["x"], "a number or a range"), (["3-1"], "empty range"), (["1", "0-2"], "given twice"):
        with pytest.raises(LhBenchError, match=why):
            parse_seeds(bad)


def _run(task, out, *extra):
    return main(["run", str(task), "--agent", LEARNER, "--budget", "smoke", "--out", str(out), "--quiet", *extra])


def test_set_learner_arg_seeds_in_one_run_with_metrics_csv(tmp_path, capsys):
    task = write_task(tmp_path / "t.yaml")
    out = tmp_path / "run"
    code = _run(task, out, "--seeds", "3", "4", "--set", "budget.epochs_per_task=1", "--set", "evaluation.games=8",
                "--learner-arg", "epsilon=0.5")  # fmt: skip
    assert code == 0, capsys.readouterr().err
    results = json.loads((out / "results.json").read_text())
    assert results["seeds"] == [3, 4] and results["budget"]["epochs_per_task"] == 1
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["learner_args"] == {"epsilon": 0.5}
    assert manifest["overrides"] == ["budgets.smoke.epochs_per_task=1", "evaluation.games=8"]
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    rows = list(csv.DictReader((out / "metrics.csv").open()))
    train = [r for r in rows if r["phase"] == "train"]
    epochs = [e for e in events if e["event"] == "epoch"]
    assert len(epochs) == 4  # 2 seeds x 2 tasks x 1 epoch
    assert {(r["seed"], r["task"], r["partner"]) for r in train if r["metric"] == "train_score"} == {
        (s, t, p) for s in ("3", "4") for t, p in (("1", "piers"), ("2", "iggi"))
    }
    for e in epochs:  # every diagnostic of every epoch is a row
        for name, value in e["diagnostics"].items():
            match = [r for r in train if r["seed"] == str(e["seed"]) and r["task"] == str(e["task"] + 1)
                     and r["metric"] == name]  # fmt: skip
            assert len(match) == 1 and float(match[0]["value"]) == pytest.approx(value)
    evals = [e for e in events if e["event"] == "evaluation"]
    zs = [r for r in rows if r["phase"] == "zero_shot"]
    assert len(zs) == len(evals) * 3 and {r["agent"] for r in zs} == {"piers", "iggi", "initial_self"}
    assert [float(r["value"]) for r in zs[:3]] == pytest.approx(evals[0]["zero_shot"])
    held = [r for r in rows if r["phase"] == "held_out"]
    ends = {(s["seed"], t["task"]): t["mean"] for s in results["per_seed"] for t in s["held_out"]["end_of_task"]}
    assert len(held) == len(ends) == 4 and {r["agent"] for r in held} == {"outer"}  # 2 seeds x 2 task ends
    for r in held:
        assert float(r["value"]) == pytest.approx(ends[(int(r["seed"]), int(r["task"]) - 1)][0])
    # a resume with another learner argument is not the same run
    assert _run(task, out, "--seeds", "3", "4", "--resume", "--learner-arg", "epsilon=0.2") == 2
    assert "different learner_args" in capsys.readouterr().err


def test_bad_options_are_one_line_and_write_nothing(tmp_path, capsys):
    task = write_task(tmp_path / "t.yaml")
    out = tmp_path / "never"
    cases = [
        (["--set", "budget.num_envs=x"], "budgets.smoke.num_envs: expected an integer >= 1, got 'x'"),
        (["--set", "budgets.smoke.nope=1"], "budgets.smoke.nope: unknown key"),
        (["--learner-arg", "epsilonn=1"], "takes no keyword 'epsilonn' (it takes: seed, budget, config, lr"),
        (["--learner-arg", "budget=1"], "'budget' is passed by the harness"),
        (["--log", "mlflow"], "--log 'mlflow': unknown logger (expected one of tensorboard, wandb)"),
    ]
    for extra, message in cases:
        assert _run(task, out, *extra) == 2
        err = capsys.readouterr().err
        assert message in err and len(err.strip().splitlines()) == 1, err
    with pytest.raises(SystemExit) as usage:  # a usage error: argparse's one line
        _run(task, out, "--seed", "1", "--seeds", "2")
    assert usage.value.code == 2 and "--seeds: not allowed with argument --seed" in capsys.readouterr().err
    assert not out.exists()


def test_log_tensorboard_writes_event_files_per_seed(tmp_path, capsys):
    pytest.importorskip("tensorboard")
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    task = write_task(tmp_path / "t.yaml")
    out = tmp_path / "run"
    assert _run(task, out, "--seed", "5", "--log", "tensorboard", "--set", "budget.epochs_per_task=1") == 0
    acc = EventAccumulator(str(out / "tensorboard" / "seed5"))
    acc.Reload()
    tags = set(acc.Tags()["scalars"])
    assert {"train/train_score", "zero_shot/piers", "zero_shot/iggi", "few_shot/initial_self"} <= tags
    assert [s.step for s in acc.Scalars("train/train_score")] == [1, 2]  # the global epoch of each task's epoch


def test_tensorboard_shows_the_epochs_redone_after_a_resume_once(tmp_path):
    pytest.importorskip("tensorboard")
    from tensorboard.backend.event_processing.event_accumulator import EventAccumulator

    from lh_bench.harness.run_log import TensorBoardLog

    def log(epochs, score):  # one process's epochs of task 0 (8 epochs per task), then it ends
        tb = TensorBoardLog(tmp_path, ["piers"], 8)
        for e in epochs:
            tb({"event": "epoch", "seed": 3, "task": 0, "epoch": e, "train_score": score + e})
        tb.close()

    log(range(1, 6), 0.0)  # killed after epoch 5; the last checkpoint was after epoch 2
    log(range(3, 9), 100.0)  # --resume redoes epochs 3-5, then goes on
    acc = EventAccumulator(str(tmp_path / "tensorboard" / "seed3"), purge_orphaned_data=True)
    acc.Reload()
    points = [(s.step, s.value) for s in acc.Scalars("train/train_score")]
    assert points == [(1, 1.0), (2, 2.0)] + [(e, 100.0 + e) for e in range(3, 9)]


class FakeWandb:
    """Stands in for the wandb package: records every run's init keywords, logged values and finish."""

    def __init__(self):
        self.runs = []

    def init(self, **kw):
        run = type("Run", (), {})()
        run.kw, run.logged, run.finished = kw, [], False
        run.log = lambda values, step: run.logged.append((step, dict(values)))
        run.finish = lambda: setattr(run, "finished", True)
        self.runs.append(run)
        return run


def test_log_wandb_logs_the_metrics_csv_values_per_seed(tmp_path, monkeypatch):
    import sys

    fake = FakeWandb()
    monkeypatch.setitem(sys.modules, "wandb", fake)
    monkeypatch.setenv("WANDB_PROJECT", "my-project")
    task = write_task(tmp_path / "t.yaml")
    out = tmp_path / "run"
    assert _run(task, out, "--seeds", "5", "6", "--log", "wandb", "--set", "budget.epochs_per_task=1") == 0
    assert [r.kw["config"]["seed"] for r in fake.runs] == [5, 6] and all(r.finished for r in fake.runs)
    first = fake.runs[0].kw
    assert first["project"] == "my-project" and first["group"] == "run" and first["resume"] == "allow"
    assert first["id"].startswith("run-seed5-") and first["id"] != fake.runs[1].kw["id"]
    assert first["config"]["budget"]["epochs_per_task"] == 1 and first["config"]["agent"] == LEARNER
    with open(out / "metrics.csv", newline="") as f:
        rows = [r for r in csv.DictReader(f) if r["seed"] == "5" and r["value"] != ""]
    logged = {(step, tag): v for step, values in fake.runs[0].logged for tag, v in values.items()}
    for r in rows:  # every value of metrics.csv, under the TensorBoard tag, at its global epoch
        tag = f"train/{r['metric']}" if r["phase"] == "train" else f"{r['phase']}/{r['agent']}"
        assert logged[(int(r["global_epoch"]), tag)] == pytest.approx(float(r["value"]))
    assert len(logged) == len(rows)


def test_log_wandb_without_the_package_names_the_extra(tmp_path, monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "wandb", None)  # import wandb raises ImportError
    task = write_task(tmp_path / "t.yaml")
    assert _run(task, tmp_path / "run", "--log", "wandb") == 2
    assert "--log wandb needs the wandb package: pip install 'lh-bench[wandb]'" in capsys.readouterr().err
    assert not (tmp_path / "run").exists()


def test_a_learner_in_another_encoding_than_the_tasks_is_warned_about(tmp_path, capsys):
    task = write_task(tmp_path / "t.yaml")  # encoding hle
    out = tmp_path / "run"
    assert _run(task, out, "--set", "encoding=sad", "--set", "budget.epochs_per_task=1") == 0
    err = capsys.readouterr().err
    assert "plays in encoding 'hle', the task's is 'sad'" in err
    init = json.loads((out / "manifest.json").read_text())["learner_init"]["3"]
    assert init["encoding"] == "hle" and "not the task's 'sad'" in init["encoding_note"]
