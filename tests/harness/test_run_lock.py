"""The run directory's lock: one process at a time, the holder named, released by kill -9, and the race of two
simultaneous starts (exactly one wins each time: 40 trials of the lock itself, 3 through the CLI); SIGTERM and
readers' view of a killed run."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest
from cl_helpers import LEARNER, cli, kill9, start_cli, write_task

from lh_bench.cli import main
from lh_bench.harness.run_lock import LOCK_NAME, RunBusy, RunLock, lock_holder
from lh_bench.reports.results_io import load_results_file

RUN = ["--budget", "smoke", "--seed", "3", "--quiet"]
LONG = {"epochs_per_task": 400}  # a run that lasts minutes: the tests stop it


def _wait(predicate, proc, what: str, timeout: float = 300.0) -> None:
    t0 = time.monotonic()
    while not predicate():
        if proc is not None and proc.poll() is not None:
            pytest.fail(f"the run ended before {what}: {proc.stderr.read()}")
        if time.monotonic() - t0 > timeout:
            pytest.fail(f"{what} did not happen within {timeout:.0f} s")
        time.sleep(0.02)


def _training(out):
    """True once the run in ``out`` logged its first epoch (its signal handlers are in place)."""
    try:
        return '"event": "epoch"' in (out / "events.jsonl").read_text()
    except OSError:
        return False


def _racer(path):
    """A python process that, once it reads a line on stdin, tries ``path``'s lock (retrying for 0.2 s) and prints
    ``won`` (then holds it until killed) or ``busy PID``."""
    code = (
        "import sys, time; from lh_bench.harness.run_lock import RunLock, RunBusy; "
        "print('ready', flush=True); sys.stdin.readline()\n"
        f"try:\n    RunLock({str(path)!r}, wait=0.2).acquire()\n"
        "except RunBusy as exc:\n    print('busy', exc.pid, flush=True); sys.exit(2)\n"
        "print('won', flush=True); time.sleep(3600)"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "ready"
    return proc


def _release(proc) -> list[str]:
    """Let a :func:`_racer` try its lock; its answer (``["won"]`` or ``["busy", PID]``)."""
    proc.stdin.write("go\n")
    proc.stdin.flush()
    return proc.stdout.readline().split()


def _holder_process(path):
    """A python process that holds ``path``'s lock until killed; returns it once it holds it."""
    proc = _racer(path)
    assert _release(proc) == ["won"]
    return proc


def test_the_lock_names_its_holder_and_the_kernel_frees_it(tmp_path):
    assert lock_holder(tmp_path / "none") is None
    with RunLock(tmp_path / "a") as lock:
        assert lock.path == tmp_path / "a" / LOCK_NAME
        assert lock_holder(tmp_path / "a") == os.getpid()
        with pytest.raises(RunBusy, match=f"PID {os.getpid()}"):
            RunLock(tmp_path / "a", wait=0.2).acquire()
    assert lock_holder(tmp_path / "a") is None and (tmp_path / "a" / LOCK_NAME).read_text() == ""
    proc = _holder_process(tmp_path / "b")
    assert lock_holder(tmp_path / "b") == proc.pid
    kill9(proc)  # no cleanup ran: the kernel released the lock
    assert lock_holder(tmp_path / "b") is None
    with RunLock(tmp_path / "b"):
        assert lock_holder(tmp_path / "b") == os.getpid()


@pytest.mark.slow
def test_a_live_run_refuses_a_second_run_and_a_resume_then_kill9_leaves_it_resumable(tmp_path, capsys):
    task = write_task(tmp_path / "task.yaml", smoke=LONG)
    out = tmp_path / "run"
    proc = start_cli("run", str(task), "--agent", LEARNER, *RUN, "--out", str(out))
    _wait(lambda: (out / "results.json").exists(), proc, "the first checkpoint")
    capsys.readouterr()
    for extra in ([], ["--resume"]):
        assert main(["run", str(task), "--agent", LEARNER, *RUN, "--out", str(out), *extra]) == 2
        err = capsys.readouterr().err.strip()
        assert err == (f"lh-bench: error: {out} is in use by another lh-bench process (PID {proc.pid}, holding "
                       f"{out / LOCK_NAME}); wait for it to end or choose another --out")  # fmt: skip
    kill9(proc)
    assert lock_holder(out) is None
    assert json.loads((out / "results.json").read_text())["status"] == "running"  # it could not say otherwise
    loaded = load_results_file(out / "results.json")
    assert loaded.state == "interrupted" and "interrupted" in loaded.note()
    report = cli("report", str(out))
    assert f"lh-bench: note: {out / 'results.json'}: interrupted" in report.stderr


@pytest.mark.slow
def test_sigterm_ends_a_run_with_143_and_marks_it_interrupted(tmp_path):
    task = write_task(tmp_path / "task.yaml", smoke=LONG)
    out = tmp_path / "run"
    proc = start_cli("run", str(task), "--agent", LEARNER, *RUN, "--out", str(out))
    _wait(lambda: _training(out) and (out / "results.json").exists(), proc, "training")
    proc.send_signal(signal.SIGTERM)
    assert proc.wait(timeout=120) == 143
    err = proc.stderr.read().strip()
    assert err == f"lh-bench: error: terminated (SIGTERM) (run directory {out} is resumable with --resume)"
    results = json.loads((out / "results.json").read_text())
    assert results["status"] == "interrupted" and results["error"] == {"message": "terminated (SIGTERM)",
                                                                       "exit_code": 143}  # fmt: skip
    assert not list(out.rglob("*.tmp-*")) and lock_holder(out) is None


def test_two_simultaneous_lock_attempts_exactly_one_wins_40_trials(tmp_path):
    for trial in range(40):
        out = tmp_path / f"race{trial}"
        procs = [_racer(out), _racer(out)]
        for p in procs:  # released together: both are past their imports, so the attempts overlap
            p.stdin.write("go\n")
            p.stdin.flush()
        lines = {p: p.stdout.readline().split() for p in procs}
        winners = [p for p in procs if lines[p] == ["won"]]
        assert len(winners) == 1, f"trial {trial}: {list(lines.values())}"
        loser = next(p for p in procs if p is not winners[0])
        assert lines[loser] == ["busy", str(winners[0].pid)] and loser.wait(timeout=60) == 2, f"trial {trial}"
        assert lock_holder(out) == winners[0].pid
        kill9(winners[0])
        assert lock_holder(out) is None


@pytest.mark.slow
def test_two_simultaneous_runs_exactly_one_runs_3_trials(tmp_path):
    """The same race through the CLI: the loser stops with one line before writing anything, the winner runs."""
    task = write_task(tmp_path / "task.yaml", smoke=LONG)
    for trial in range(3):
        out = tmp_path / f"race{trial}"
        argv = ("run", str(task), "--agent", LEARNER, *RUN, "--out", str(out))
        procs = [start_cli(*argv), start_cli(*argv)]
        t0 = time.monotonic()
        while all(p.poll() is None for p in procs):
            assert time.monotonic() - t0 < 300, f"trial {trial}: neither start was refused"
            time.sleep(0.02)
        loser = next(p for p in procs if p.poll() is not None)
        winner = next(p for p in procs if p is not loser)
        err = loser.stderr.read().strip()
        assert loser.returncode == 2, f"trial {trial}: {err}"
        assert err.startswith(f"lh-bench: error: {out} is in use by another lh-bench process (PID {winner.pid},")
        assert len(err.splitlines()) == 1
        assert winner.poll() is None and lock_holder(out) == winner.pid, f"trial {trial}"
        _wait(lambda out=out: (out / "manifest.json").exists(), winner, f"trial {trial}: the winner's run")
        kill9(winner)  # the lock goes with it (SIGTERM has its own test)
        manifest = json.loads((out / "manifest.json").read_text())
        assert manifest["resumes"] == [] and lock_holder(out) is None
