"""``lh-bench run``: kill -9 and --resume give the uninterrupted results; bad learners fail in one line, resumably."""

from __future__ import annotations

import json
import time

import pytest
from cl_helpers import BAD_LEARNERS, LEARNER, cli, kill9, start_cli, write_task

from lh_bench.cli import main
from lh_bench.harness.run_dir import RunDir, validate_results

RUN = ["--budget", "smoke", "--seed", "3", "--quiet"]


def _results(path):
    return json.loads((path / "results.json").read_text())


def _metrics(results):
    """Everything but the agent's name and source (which differ between a learner and its broken subclass)."""
    return {k: v for k, v in results.items() if k not in ("agent", "code")}


def _wait_for(path, proc, timeout=240.0):
    t0 = time.monotonic()
    while not path.exists():
        assert proc.poll() is None, f"the run ended before {path.name} appeared: {proc.stderr.read()}"
        assert time.monotonic() - t0 < timeout, f"{path} did not appear"
        time.sleep(0.01)


@pytest.mark.slow
def test_kill9_twice_then_resume_equals_uninterrupted(tmp_path):
    task = write_task(tmp_path / "task.yaml", smoke={"epochs_per_task": 3})
    assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(tmp_path / "ref")]) == 0  # in-process
    out = tmp_path / "killed"
    ckpt = out / "checkpoints" / "seed3"
    for first_missing in ("ckpt_000001.pt", "ckpt_000004.pt"):  # kill during task 1, then again during task 2
        resume = ["--resume"] if (out / "manifest.json").exists() else []
        keep = ["--keep-checkpoints", "all"]
        proc = start_cli("run", str(task), "--agent", LEARNER, *RUN, "--out", str(out), *keep, *resume)
        _wait_for(ckpt / first_missing, proc)
        assert proc.poll() is None
        kill9(proc)
        partial = RunDir(out).read_results()
        assert partial is None or partial["status"] == "running"
    assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(out), "--resume"]) == 0
    assert _results(out) == _results(tmp_path / "ref")
    events = RunDir(out).events.read()
    assert sum(e["event"] == "resume" for e in events) == 2
    epochs = [(e["task"], e["epoch"]) for e in events if e["event"] == "epoch"]
    assert epochs == [(k, e) for k in range(2) for e in range(1, 4)]  # no epoch logged twice, none missing
    manifest = json.loads((out / "manifest.json").read_text())
    assert len(manifest["resumes"]) == 2 and manifest["git"]["commit"]
    again = cli("run", str(task), "--agent", LEARNER, *RUN, "--out", str(out))  # in a subprocess
    assert again.returncode == 2 and again.stderr.strip().endswith("already holds a run; add --resume to continue "
                                                                   "it or choose another --out")  # fmt: skip


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """An uninterrupted in-process run of the good learner."""
    tmp = tmp_path_factory.mktemp("ref")
    task = write_task(tmp / "task.yaml")
    assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(tmp / "ref")]) == 0
    return task, _results(tmp / "ref")


@pytest.mark.parametrize("kind", list(BAD_LEARNERS))
def test_bad_learner_stops_with_one_line_and_stays_resumable(kind, reference, tmp_path, capsys, monkeypatch):
    task, ref = reference
    cls, reason = BAD_LEARNERS[kind]
    agent = f"cl_helpers:{cls}"
    out = tmp_path / kind
    args = ["run", str(task), "--agent", agent, *RUN, "--out", str(out), "--timeout", "3"]
    capsys.readouterr()
    assert main(args) == 1
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1, err
    assert err.startswith(f"lh-bench: error: agent {agent}: seed 3, task 2/2 (partner ")
    assert "epoch 1/2, training, step " in err and reason in err and "resumable with --resume" in err
    rd = RunDir(out)
    partial = rd.read_results()
    validate_results(partial)
    assert partial["status"] == "failed" and len(partial["per_seed"][0]["checkpoints"]) == 2
    assert partial["error"]["exit_code"] == 1 and partial["error"]["message"] in err
    assert rd.events.read()[-1]["event"] == "error"
    if kind in ("raise", "hang"):  # the same learner, no longer broken, resumes to the uninterrupted results
        monkeypatch.setenv("LH_TEST_BREAK", "0")
        assert main(args + ["--resume"]) == 0
        assert _metrics(_results(out)) == _metrics(ref)


def test_resume_refuses_a_different_run(reference, tmp_path, capsys):
    task, _ = reference
    out = tmp_path / "x"
    assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(out)]) == 0
    capsys.readouterr()
    assert main(["run", str(task), "--agent", LEARNER, "--budget", "smoke", "--seed", "4", "--quiet", "--out",
                 str(out), "--resume"]) == 2  # fmt: skip
    assert "different seeds" in capsys.readouterr().err
    assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(tmp_path / "none"), "--resume"]) == 2
    assert "holds no run to resume" in capsys.readouterr().err
