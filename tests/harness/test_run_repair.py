"""Resume repairs what a kill leaves: a half-written or NUL-padded events.jsonl is cut back to its last complete
line, a log shorter than its checkpoint is not padded, temp files are removed; the run then ends as an
uninterrupted one does. And what a folder given as --out is (harness/run_repair.py)."""

from __future__ import annotations

import json
import shutil

import pytest
from cl_helpers import LEARNER, write_task

from lh_bench.cli import main
from lh_bench.harness.run_lock import LOCK_NAME
from lh_bench.harness.run_repair import inspect_dir, repair_events, valid_events_length

RUN = ["--budget", "smoke", "--seed", "3", "--quiet", "--keep-checkpoints", "all"]
BROKEN = "cl_helpers:RaisingLearner"


def _metrics(results):
    """Everything but the agent's name and source (a broken subclass of the reference learner differs there)."""
    return {k: v for k, v in results.items() if k not in ("agent", "code")}


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """(task, a complete run of LinearQLearner, a run of RaisingLearner that failed in task 2)."""
    tmp = tmp_path_factory.mktemp("repair")
    task = write_task(tmp / "task.yaml")
    assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(tmp / "ref")]) == 0
    assert main(["run", str(task), "--agent", BROKEN, *RUN, "--out", str(tmp / "failed")]) == 1
    return task, tmp / "ref", tmp / "failed"


def _damage_and_resume(runs, tmp_path, monkeypatch, capsys, damage):
    task, ref, failed = runs
    out = tmp_path / "run"
    shutil.copytree(failed, out)
    damage(out)
    monkeypatch.setenv("LH_TEST_BREAK", "0")
    capsys.readouterr()
    assert main(["run", str(task), "--agent", BROKEN, *RUN, "--out", str(out), "--resume"]) == 0, capsys.readouterr()
    raw = (out / "events.jsonl").read_bytes()
    assert b"\x00" not in raw and raw.endswith(b"\n")
    events = [json.loads(line) for line in raw.decode().splitlines()]  # every line is JSON
    assert events[-1]["event"] == "run_end"
    assert _metrics(json.loads((out / "results.json").read_text())) == _metrics(
        json.loads((ref / "results.json").read_text())
    )
    return json.loads((out / "manifest.json").read_text())["resumes"][-1].get("repairs", [])


def _append(data: bytes):
    def damage(out):
        with open(out / "events.jsonl", "ab") as fh:
            fh.write(data)

    return damage


@pytest.mark.parametrize(
    "name, damage",
    [
        ("half-written last line", _append(b'{"event": "epoch", "ta')),
        ("NUL bytes", _append(b"\x00" * 64)),
        ("a line that is not JSON", _append(b"garbage\n")),
    ],
)
def test_a_damaged_log_tail_is_cut_and_the_run_resumes(runs, tmp_path, monkeypatch, capsys, name, damage):
    repairs = _damage_and_resume(runs, tmp_path, monkeypatch, capsys, damage)
    assert any(r.startswith("events.jsonl: cut ") for r in repairs), repairs


def test_a_log_shorter_than_its_checkpoint_is_not_padded_with_nul(runs, tmp_path, monkeypatch, capsys):
    def damage(out):
        path = out / "events.jsonl"
        size = path.stat().st_size
        with open(path, "r+b") as fh:
            fh.truncate(size // 3)  # mid-line, and before the latest checkpoint's offset

    repairs = _damage_and_resume(runs, tmp_path, monkeypatch, capsys, damage)
    assert any(r.startswith("events.jsonl: cut ") for r in repairs)


def test_leftover_temp_files_are_removed(runs, tmp_path, monkeypatch, capsys):
    def damage(out):
        (out / "checkpoints" / "seed3" / "ckpt_000009.pt.tmp-12345").write_bytes(b"half a checkpoint")
        (out / "results.json.tmp-777").write_text("{")

    repairs = _damage_and_resume(runs, tmp_path, monkeypatch, capsys, damage)
    assert sorted(repairs) == ["removed checkpoints/seed3/ckpt_000009.pt.tmp-12345", "removed results.json.tmp-777"]
    assert not list((tmp_path / "run").rglob("*.tmp-*"))


def test_valid_events_length_and_repair(tmp_path):
    path = tmp_path / "events.jsonl"
    good = b'{"event": "a"}\n{"event": "b"}\n'
    for tail, cut in ((b"", None), (b'{"ev', 4), (b"\x00\x00", 2), (b"[1]\n", 4), (b'{"x": 1}', 8)):
        path.write_bytes(good + tail)
        assert valid_events_length(path) == len(good)
        message = repair_events(path)
        assert (message is None) == (cut is None) and path.read_bytes() == good
        if cut:
            assert message == f"events.jsonl: cut {cut} byte(s) after the last complete line"


def test_what_a_folder_holds(tmp_path):
    assert inspect_dir(tmp_path / "none").kind == "absent"
    (tmp_path / "file").write_text("x")
    assert inspect_dir(tmp_path / "file").kind == "not_dir"
    d = tmp_path / "d"
    d.mkdir()
    assert inspect_dir(d).kind == "empty"
    (d / LOCK_NAME).write_text("")
    (d / "x.tmp-3").write_text("")
    assert inspect_dir(d).kind == "empty"
    (d / "spec.yaml").write_text("id: x\n")
    (d / "checkpoints").mkdir()
    assert inspect_dir(d).kind == "leftover"  # killed between spec.yaml and manifest.json
    (d / "manifest.json").write_text("{broken")
    assert inspect_dir(d).kind == "damaged"
    (d / "manifest.json").write_text('{"lh_bench_run": 1}')
    assert inspect_dir(d).kind == "run"
    (d / "manifest.json").unlink()
    (d / LOCK_NAME).unlink()
    assert inspect_dir(d).kind == "foreign"  # spec.yaml without lh-bench's lock: maybe the user's
    (d / LOCK_NAME).write_text("")
    (d / "checkpoints" / "a.pt").write_bytes(b"x")
    assert inspect_dir(d).kind == "foreign"
