"""The reliability corpus: hostile and malformed inputs, failing agents, corrupt run directories, code a file names.

Every case asserts the exit code (docs/errors.md), exactly one line on stderr that names the problem, no
traceback, no temp file left, a file tree outside the run directory that did not change (nothing written, no code
run), and what became of the run directory: never created when the failure is found before training, left as it
was when it was the user's or a damaged run, marked ``failed`` / ``interrupted`` when training had started.
Most cases run in-process; those that need a process of their own (the watchdog ends it) run in a subprocess.
"""

from __future__ import annotations

import errno
import json
import os
import shutil
from collections import Counter
from collections.abc import Callable
from contextlib import ExitStack
from dataclasses import dataclass, field
from pathlib import Path

import pytest
from cl_helpers import LEARNER, cli, write_task
from hostile_files import (
    EVIL_MARKER,
    EVIL_MODULE,
    billion_laughs,
    pickle_payload,
    smoke_budget,
    task_text,
    tree,
    weights_task,
    write,
    wrong_shape_weights,
)

from lh_bench.cli import main
from lh_bench.harness.run_lock import RunLock
from lh_bench.reports.results_io import load_results_file

RUN = ["run", "{task}", "--budget", "smoke", "--seed", "3", "--quiet", "--out", "{out}"]
DEEP = "a: " + "[" * 400 + "]" * 400 + "\n"


def run(agent: str = LEARNER, *extra: str, seed: str = "3") -> list[str]:
    argv = [*RUN, "--agent", agent, *extra]
    argv[argv.index("--seed") + 1] = seed
    return argv


@dataclass
class Case:
    """``argv`` with ``{task}``, ``{out}``, ``{area}`` placeholders; ``after``: what ``{out}`` is afterwards
    (``absent``, ``unchanged``: part of the unchanged tree, ``failed`` / ``interrupted``: results.json says so,
    ``stopped``: exists with an error event, ``any``)."""

    id: str
    kind: str
    argv: list[str]
    code: int
    phrase: str
    setup: Callable | None = None
    after: str = "absent"
    subprocess: bool = False
    extra: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------------------ setups
def task(area, ctx):
    write_task(area / "task.yaml")


def task_with(**changes):
    def setup(area, ctx):
        write(area / "task.yaml", task_text(**changes))

    return setup


def task_raw(text: str | bytes):
    def setup(area, ctx):
        write(area / "task.yaml", text)

    return setup


def out_holds(files: dict):
    def setup(area, ctx):
        task(area, ctx)
        for name, text in files.items():
            write(area / "out" / name, text)

    return setup


def out_is_file(area, ctx):
    task(area, ctx)
    write(area / "out", "not a folder\n")


def empty_out(area, ctx):
    task(area, ctx)
    (area / "out").mkdir()


def with_file(name: str, text: str, then=task):
    def setup(area, ctx):
        write(area / name, text)
        then(area, ctx)

    return setup


def weights(payload_fn):
    def setup(area, ctx):
        weights_task(area, payload_fn())

    return setup


def copy_of_reference(corrupt=None):
    def setup(area, ctx):
        shutil.copytree(ctx.reference / "run", area / "out")
        shutil.copy(ctx.reference / "task.yaml", area / "task.yaml")
        if corrupt is not None:
            corrupt(area / "out", ctx)

    return setup


def locked(then):
    def setup(area, ctx):
        then(area, ctx)
        ctx.stack.enter_context(RunLock(area / "out"))

    return setup


def pool_manifest_bomb(area, ctx):
    from lh_bench.harness.pool import manifest

    task(area, ctx)
    bomb = write(area / "pool.yaml", billion_laughs())
    ctx.monkeypatch.setattr(manifest, "MANIFEST_PATH", bomb)


def sweep_file(text: str, then=task):
    def setup(area, ctx):
        then(area, ctx)
        write(area / "sweep.yaml", text)

    return setup


def disk_full(only_first: bool):
    """fsync of checkpoint 2's temp file fails with ENOSPC (and, unless ``only_first``, every file fsync after it)."""

    def setup(area, ctx):
        import lh_bench.files as files

        task(area, ctx)
        real, full = os.fsync, []

        def fsync(fd):
            name = os.readlink(f"/proc/self/fd/{fd}")
            if "ckpt_000002.pt.tmp-" in name or (full and not only_first and ".tmp-" in name):
                full.append(name)
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            return real(fd)

        ctx.monkeypatch.setattr(files.os, "fsync", fsync)

    return setup


def corrupt_file(name: str, payload: str | bytes):
    return lambda out, ctx: write(out / name, payload)


def torch_file(obj) -> bytes:
    import io

    import torch

    buf = io.BytesIO()
    torch.save(obj, buf)
    return buf.getvalue()


def remove(name: str):
    return lambda out, ctx: (out / name).unlink()


def latest_ckpt(out: Path) -> str:
    return str(sorted((out / "checkpoints" / "seed3").glob("ckpt_*.pt"))[-1].relative_to(out))


def corrupt_latest(payload_fn):
    def corrupt(out, ctx):
        write(out / latest_ckpt(out), payload_fn())

    return corrupt


CODE_TASK = task_with(partners=["evil.py:Evil", "iggi"])
EVIL = with_file("evil.py", EVIL_MODULE, then=CODE_TASK)
EVIL_HELD_OUT = with_file("evil_mod.py", EVIL_MODULE, then=task_with(held_out=["evil_mod:Evil"]))
EVIL_LEARNER = with_file("evil.py", EVIL_MODULE, then=task_with(learner="evil.py:Evil"))
H = "hostile_agents"
BIG = 10**9

# ------------------------------------------------------------------------------------------ the corpus
# fmt: off
CASES = [
    # --- data loss: --out on a folder that is not a run is never written to
    Case("out-user-results", "data-loss", run(), 2, "is not empty and holds no lh-bench run",
         out_holds({"results.json": '{"mine": 1}\n', "events.jsonl": "my log\n"}), "unchanged"),
    Case("out-user-notes", "data-loss", run(), 2, "holds no lh-bench run", out_holds({"notes.txt": "x\n"}),
         "unchanged"),
    Case("out-foreign-manifest", "data-loss", run(), 2, "manifest.json is not an lh-bench run manifest",
         out_holds({"manifest.json": '{"name": "mine"}\n'}), "unchanged"),
    Case("out-user-spec", "data-loss", run(), 2, "holds no lh-bench run", out_holds({"spec.yaml": "mine: 1\n"}),
         "unchanged"),
    Case("out-dotfile", "data-loss", run(), 2, "holds no lh-bench run", out_holds({".keep": ""}), "unchanged"),
    Case("out-nested-data", "data-loss", run(), 2, "holds no lh-bench run", out_holds({"sub/data.csv": "1,2\n"}),
         "unchanged"),
    Case("out-is-a-file", "data-loss", run(), 2, "exists and is not a directory", out_is_file, "unchanged"),
    Case("resume-foreign", "data-loss", run(LEARNER, "--resume"), 2, "holds no lh-bench run",
         out_holds({"results.json": "{}\n"}), "unchanged"),
    Case("resume-empty-dir", "data-loss", run(LEARNER, "--resume"), 2, "holds no run to resume", empty_out,
         "unchanged"),
    Case("resume-no-dir", "data-loss", run(LEARNER, "--resume"), 2, "holds no run to resume", task),
    Case("run-again-on-a-run", "data-loss", run(), 2, "already holds a run; add --resume", copy_of_reference(),
         "unchanged"),
    Case("resume-other-seed", "data-loss", run(LEARNER, "--resume", seed="4"), 2,
         "--resume with a different seeds", copy_of_reference(), "unchanged"),
    # --- lock: a directory in use is refused, naming the holder
    Case("resume-beside-live-run", "lock", run(LEARNER, "--resume"), 2, "is in use by another lh-bench process (PID",
         locked(copy_of_reference()), "any"),
    Case("run-beside-live-start", "lock", run(), 2, "is in use by another lh-bench process (PID",
         locked(empty_out), "any"),
    # --- half-written: failures found before training leave nothing behind
    Case("agent-unknown-module", "half-written", run("nomodule_xyz:X"), 2, "module 'nomodule_xyz' not found", task),
    Case("agent-unknown-class", "half-written", run("cl_helpers:Nope"), 2, "has no attribute 'Nope'", task),
    Case("agent-missing-file", "half-written", run("nofile.py:X"), 2, "file nofile.py not found", task),
    Case("agent-import-raises", "half-written", run("boom.py:X"), 2, "importing boom.py failed: RuntimeError",
         with_file("boom.py", "raise RuntimeError('at import')\n")),
    Case("agent-syntax-error", "half-written", run("syn.py:X"), 2, "syntax error", with_file("syn.py", "def (:\n")),
    Case("agent-import-exits", "half-written", run("quit.py:X"), 1, "called sys.exit(5)",
         with_file("quit.py", "import sys\nsys.exit(5)\n")),
    Case("agent-ctor-raises", "half-written", run("bad_agents:CtorRaisesAgent"), 2,
         "raised OSError: weights file missing", task),
    Case("agent-ctor-exits", "half-written", run(f"{H}:ExitInInitLearner"), 1, "called sys.exit(3)", task),
    Case("agent-ctor-hangs", "half-written", run(f"{H}:SlowInitLearner", "--timeout", "3"), 1,
         "constructing the learner did not return within 3 s (timeout)", task),
    Case("agent-not-a-learner", "half-written", run("bad_agents:RaisesAgent"), 2, "is not a Learner", task),
    Case("agent-not-callable", "half-written", run("bad_agents:not_a_class"), 2, "not a class or factory", task),
    Case("agent-empty-spec", "half-written", run(""), 2, "agent spec must be MODULE:CLASS", task),
    Case("agent-no-colon", "half-written", run("LinearQLearner"), 2, "expected MODULE:CLASS", task),
    Case("state-unpicklable", "half-written", run(f"{H}:UnpicklableLearner"), 1, "cannot be checkpointed", task),
    Case("state-not-a-dict", "half-written", run(f"{H}:NotADictLearner"), 1, "state_dict returned list", task),
    Case("device-banana", "half-written", run(LEARNER, "--device", "banana"), 2, "'banana' is not a device", task),
    Case("device-meta", "half-written", run(LEARNER, "--device", "meta"), 2, "is not supported", task),
    Case("device-cuda-absent", "half-written", run(LEARNER, "--device", "cuda:7"), 3, "CUDA device", task),
    Case("weights-truncated", "half-written", run("lh_bench.agents.baselines:Naive"), 2, "cannot be read",
         weights(lambda: wrong_shape_weights()[:300])),
    Case("weights-empty", "half-written", run("lh_bench.agents.baselines:Naive"), 2, "cannot be read",
         weights(lambda: b"")),
    Case("weights-text", "half-written", run("lh_bench.agents.baselines:Naive"), 2, "cannot be read",
         weights(lambda: b"these are not weights\n")),
    Case("weights-wrong-shape", "half-written", run("lh_bench.agents.baselines:Naive"), 2, "size mismatch",
         weights(wrong_shape_weights)),
    Case("weights-pickle-payload", "half-written", run("lh_bench.agents.baselines:Naive"), 2, "cannot be read",
         weights(pickle_payload)),
    Case("weights-sha-mismatch", "half-written", run(), 2, "learner.sha256: does not match the weights file",
         task_with(learner={"weights": "w.pt", "sha256": "0" * 64, "id": "r2d2-iql-t1-s1"}), extra={"w.pt": b"x"}),
    Case("partner-unknown-id", "half-written", run(), 2, "partners[0]: unknown agent 'nosuch'",
         task_with(partners=["nosuch", "iggi"])),
    Case("partner-code-ctor-raises", "half-written", run(LEARNER, "--allow-code"), 2, "weights file missing",
         task_with(partners=["bad_agents:CtorRaisesAgent", "iggi"])),
    Case("held-out-code-broken", "half-written", run(LEARNER, "--allow-code"), 2, "missing act",
         task_with(held_out=["bad_agents:NoActAgent"])),
    # --- hangs: bombs and endless loops are refused at once; a stuck agent is stopped for sure
    Case("yaml-bomb-run", "hang", run(), 2, "expands to more than", task_raw(billion_laughs())),
    Case("yaml-bomb-validate", "hang", ["validate", "{task}"], 2, "expands to more than", task_raw(billion_laughs())),
    Case("yaml-bomb-sweep", "hang", ["sweep", "{area}/sweep.yaml", "--out", "{out}"], 2, "expands to more than",
         sweep_file(billion_laughs())),
    Case("yaml-bomb-pool-manifest", "hang", ["validate", "{task}"], 2, "expands to more than", pool_manifest_bomb),
    Case("epochs-2^62-run", "hang", run(), 2, "epochs_per_task: 4611686018427387904 is more than 2147483647",
         task_with(budgets=smoke_budget(epochs_per_task=2**62))),
    Case("epochs-2^62-validate", "hang", ["validate", "{task}"], 2, "budgets.smoke.epochs_per_task",
         task_with(budgets=smoke_budget(epochs_per_task=2**62))),
    Case("epochs-1e9", "hang", run(), 2, "more than the 1e+09 a run may play",
         task_with(budgets=smoke_budget(epochs_per_task=BIG))),
    Case("num-envs-1e12", "hang", run(), 2, "budgets.smoke.num_envs", task_with(budgets=smoke_budget(num_envs=10**12))),
    Case("updates-1e9", "hang", run(), 2, "updates", task_with(budgets=smoke_budget(updates_per_epoch=BIG))),
    Case("eval-games-1e9", "hang", run(), 2, "evaluation games", task_with(budgets=smoke_budget(eval_games=BIG))),
    Case("burn-in-1e9", "hang", run(), 2, "warm-up games",
         task_with(budgets=smoke_budget(burn_in=BIG, replay_buffer_size=BIG))),
    Case("buffers-7-tib", "hang", run(), 3, "of memory", task_with(budgets=smoke_budget(replay_buffer_size=BIG))),
    Case("timeout-inf", "hang", run(LEARNER, "--timeout", "inf"), 2, "--timeout must be a finite number", task),
    Case("timeout-nan", "hang", run(LEARNER, "--timeout", "nan"), 2, "--timeout must be", task),
    Case("timeout-negative", "hang", run(LEARNER, "--timeout", "-1"), 2, "--timeout must be", task),
    Case("timeout-zero", "hang", run(LEARNER, "--timeout", "0"), 2, "--timeout must be", task),
    Case("timeout-1e9", "hang", run(LEARNER, "--timeout", "1e9"), 2, "--timeout must be", task),
    Case("act-sleeps", "hang", run("cl_helpers:HangingLearner", "--timeout", "3"), 1, "act did not return within 3 s",
         task, "failed"),
    Case("act-swallows-timeout", "hang", run(f"{H}:SwallowingLearner", "--timeout", "2"), 1,
         "went on after the timeout signal", task, "failed", subprocess=True),
    Case("act-ignores-sigalrm", "hang", run(f"{H}:SignalEaterLearner", "--timeout", "2"), 1,
         "went on after the timeout signal", task, "failed", subprocess=True),
    Case("ctor-swallows-timeout", "hang", run(f"{H}:SwallowInitLearner", "--timeout", "2"), 1,
         "constructing the learner did not return within 2 s", task, subprocess=True),
    Case("act-holds-the-gil", "hang", run(f"{H}:GilLearner", "--timeout", "2"), -9,
         "stuck in compiled code and was killed", task, "failed", subprocess=True),
    # --- tracebacks: every one is now a line
    Case("seed-2^70-in-task", "traceback", run(), 2, "seeds.train[0]: 1180591620717411303424 is too large",
         task_with(seeds={"train": [2**70, 4, 5, 6, 7], "eval": 1})),
    Case("seed-2^70-validate", "traceback", ["validate", "{task}"], 2, "seeds.train[0]",
         task_with(seeds={"train": [2**70, 4, 5, 6, 7], "eval": 1})),
    Case("eval-seed-2^64", "traceback", run(), 2, "seeds.eval",
         task_with(seeds={"train": [3, 4, 5, 6, 7], "eval": 2**64})),
    Case("cli-seed-2^70", "traceback", run(seed=str(2**70)), 2, "--seed must be in",
         task),
    Case("cli-seed-negative", "traceback", run(seed="-1"), 2, "--seed must be", task),
    Case("yaml-deep-run", "traceback", run(), 2, "nested deeper than", task_raw(DEEP)),
    Case("yaml-deep-validate", "traceback", ["validate", "{task}"], 2, "nested deeper than", task_raw(DEEP)),
    Case("yaml-deep-sweep", "traceback", ["sweep", "{area}/sweep.yaml"], 2, "nested deeper than", sweep_file(DEEP)),
    Case("yaml-python-tag", "traceback", run(), 2, "could not determine a constructor",
         task_raw("id: !!python/object/apply:os.system [touch PWNED]\n")),
    Case("yaml-recursive-alias", "traceback", run(), 2, "a cycle", task_raw("a: &x [1, *x]\n")),
    Case("yaml-huge-integer", "traceback", run(), 2, "cannot be read", task_raw("version: " + "9" * 5000 + "\n")),
    Case("yaml-not-utf8", "traceback", run(), 2, "not a UTF-8 text file", task_raw(b"id: \xff\xfe\n")),
    Case("yaml-too-big", "traceback", run(), 2, "bytes", task_raw("# " + "x" * (5 << 20) + "\n")),
    Case("yaml-two-documents", "traceback", run(), 2, "YAML syntax error", task_raw("id: a\n---\nid: b\n")),
    Case("task-is-a-directory", "traceback", run(), 2, "is a directory", lambda a, c: (a / "task.yaml").mkdir()),
    Case("task-missing", "traceback", run(), 2, "file not found", None),
    Case("resume-corrupt-manifest", "traceback", run(LEARNER, "--resume"), 2, "manifest.json",
         copy_of_reference(corrupt_file("manifest.json", '{"lh_bench_run": 1, "tr')), "unchanged"),
    Case("resume-manifest-deep-json", "traceback", run(LEARNER, "--resume"), 2, "manifest.json",
         copy_of_reference(corrupt_file("manifest.json", "[" * 100000 + "]" * 100000)), "unchanged"),
    Case("resume-manifest-not-object", "traceback", run(LEARNER, "--resume"), 2, "manifest.json: not a JSON object",
         copy_of_reference(corrupt_file("manifest.json", "[1, 2]\n")), "unchanged"),
    Case("resume-corrupt-spec", "traceback", run(LEARNER, "--resume"), 2, "spec.yaml: corrupt",
         copy_of_reference(corrupt_file("spec.yaml", "id: [unclosed\n")), "unchanged"),
    Case("resume-spec-bomb", "traceback", run(LEARNER, "--resume"), 2, "spec.yaml: corrupt (refusing YAML",
         copy_of_reference(corrupt_file("spec.yaml", billion_laughs())), "unchanged"),
    Case("resume-spec-missing", "traceback", run(LEARNER, "--resume"), 2, "spec.yaml",
         copy_of_reference(remove("spec.yaml")), "unchanged"),
    Case("resume-checkpoint-garbage", "traceback", run(LEARNER, "--resume"), 2, "cannot read the checkpoint",
         copy_of_reference(corrupt_latest(lambda: b"\x00" * 64)), "any"),
    Case("resume-checkpoint-wrong-payload", "traceback", run(LEARNER, "--resume"), 2, "it lacks",
         copy_of_reference(corrupt_latest(lambda: torch_file({"format": 1, "learner": {}}))), "any"),
    Case("resume-checkpoint-other-format", "traceback", run(LEARNER, "--resume"), 2, "not an lh-bench checkpoint",
         copy_of_reference(corrupt_latest(lambda: torch_file([1, 2, 3]))), "any"),
    Case("resume-checkpoint-bad-state", "traceback", run(LEARNER, "--resume"), 2, "harness state cannot be read",
         copy_of_reference(corrupt_latest(lambda: torch_file({"format": 1, "seed": 3, "index": 9, "kind": "eval",
                                                              "learner": {}, "harness": {"nonsense": 1},
                                                              "rng": {"python": 0, "numpy": 0, "torch": 0},
                                                              "events_offset": 0}))), "any"),
    Case("disk-full-checkpoint", "traceback", run(), 3, "No space left on device; free some space",
         disk_full(only_first=True), "failed"),
    Case("disk-full-everything", "traceback", run(), 3, "No space left on device", disk_full(only_first=False),
         "interrupted-by-reader"),
    Case("state-unpicklable-later", "traceback", run(f"{H}:LaterUnpicklableLearner"), 1, "cannot be checkpointed",
         task, "failed"),
    Case("report-corrupt-results", "traceback", ["report", "{out}"], 2, "not valid JSON",
         out_holds({"results.json": '{"per_seed": ['}), "unchanged"),
    Case("report-deep-results", "traceback", ["report", "{out}"], 2, "results.json",
         out_holds({"results.json": "[" * 100000 + "]" * 100000}), "unchanged"),
    # --- exit codes: what user code does cannot end lh-bench with its own code
    Case("train-sys-exit-0", "exit-code", run(f"{H}:ExitInTrainLearner"), 1, "train called sys.exit(0)", task,
         "failed"),
    Case("partner-act-sys-exit", "exit-code", run(LEARNER, "--allow-code"), 1, "act called sys.exit(0)",
         task_with(partners=[f"{H}:ExitPartner", "iggi"]), "stopped"),
    Case("train-memory-error", "exit-code", run(f"{H}:MemoryLearner"), 3, "(out of memory)", task, "failed"),
    Case("train-keyboard-interrupt", "exit-code", run(f"{H}:InterruptLearner"), 130, "interrupted", task,
         "interrupted"),
    Case("usage-bad-float", "exit-code", run(LEARNER, "--timeout", "abc"), 2, "invalid float value: 'abc'", task),
    Case("usage-missing-agent", "exit-code", RUN, 2, "the following arguments are required: --agent", task),
    Case("usage-bad-budget", "exit-code", [*run(), "--budget", "huge"], 2, "invalid choice: 'huge'", task),
    # --- code named by a file runs only with --allow-code; validate and run agree
    Case("partner-file-run", "code", run(), 2, "partners[0]: 'evil.py:Evil' is code; pass --allow-code", EVIL),
    Case("partner-file-validate", "code", ["validate", "{task}"], 2, "partners[0]: 'evil.py:Evil' is code", EVIL),
    Case("held-out-module-run", "code", run(), 2, "held_out[0]: 'evil_mod:Evil' is code", EVIL_HELD_OUT),
    Case("held-out-module-validate", "code", ["validate", "{task}"], 2, "held_out[0]: 'evil_mod:Evil' is code",
         EVIL_HELD_OUT),
    Case("learner-code-run", "code", run(LEARNER, "--allow-code"), 2, "learner: 'evil.py:Evil' is code, not a pool id",
         EVIL_LEARNER),
    Case("learner-code-validate", "code", ["validate", "{task}", "--allow-code"], 2, "learner: 'evil.py:Evil' is code",
         EVIL_LEARNER),
    Case("sweep-file-agent", "code", ["sweep", "{area}/sweep.yaml", "--out", "{out}"], 2,
         "agents[0]: '", sweep_file("tasks: [task.yaml]\nagents: [evil.py:Evil]\n",
                                     then=with_file("evil.py", EVIL_MODULE))),
    Case("sweep-task-code-partner", "code", ["sweep", "{area}/sweep.yaml", "--out", "{out}"], 2,
         "partners[0]: 'evil.py:Evil' is code", sweep_file(f"tasks: [task.yaml]\nagents: [{LEARNER}]\n", then=EVIL)),
]
# fmt: on


def test_the_corpus_is_large_and_covers_every_kind():
    kinds = Counter(c.kind for c in CASES)
    assert len(CASES) >= 60 and len({c.id for c in CASES}) == len(CASES)
    assert set(kinds) == {"data-loss", "lock", "half-written", "hang", "traceback", "exit-code", "code"}, kinds


@dataclass
class Ctx:
    reference: Path
    monkeypatch: pytest.MonkeyPatch
    stack: ExitStack


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """A complete run of the tiny task (seed 3, every checkpoint kept) and its task file."""
    tmp = tmp_path_factory.mktemp("reference")
    write_task(tmp / "task.yaml")
    argv = [a.format(task=tmp / "task.yaml", out=tmp / "run") for a in run(LEARNER, "--keep-checkpoints", "all")]
    assert main(argv) == 0
    return tmp


def _temp_files(root: Path) -> list[Path]:
    return [p for p in root.rglob("*.tmp-*")]


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_input(case, reference, tmp_path, capsys, monkeypatch):
    area = tmp_path / "area"
    area.mkdir()
    monkeypatch.chdir(area)
    out = area / "out"
    with ExitStack() as stack:
        if case.setup is not None:
            case.setup(area, Ctx(reference, monkeypatch, stack))
        for name, payload in case.extra.items():
            write(area / name, payload)
        keep_out = case.after in ("unchanged",)
        before = tree(area, exclude=None if keep_out else out)
        argv = [a.format(task=area / "task.yaml", out=out, area=area) for a in case.argv]
        capsys.readouterr()
        if case.subprocess:
            proc = cli(*argv, cwd=area, timeout=240)
            code, err = proc.returncode, proc.stderr
        else:
            try:
                code = main(argv)
            except SystemExit as exc:  # a usage error (argparse)
                code = exc.code
            err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.strip()]
    if argv[0] == "validate":
        assert lines[-1].startswith("lh-bench: 1 of 1 task file(s) invalid"), err
        lines = lines[:-1]
    assert code == case.code, err
    assert "Traceback" not in err, err
    assert len(lines) == 1, err
    assert case.phrase in lines[0], lines[0]
    assert lines[0].startswith(("lh-bench", str(area / "task.yaml"))), lines[0]
    assert tree(area, exclude=None if keep_out else out) == before, "files outside the run directory changed"
    assert not (area / EVIL_MARKER).exists() and not (area / "PWNED").exists()
    assert not _temp_files(area), _temp_files(area)
    _check_run_dir(case, out, code)


def _check_run_dir(case: Case, out: Path, code: int) -> None:
    if case.after == "absent":
        assert not out.exists(), sorted(p.name for p in out.iterdir())
    elif case.after in ("failed", "interrupted"):
        results = json.loads((out / "results.json").read_text())
        assert results["status"] == case.after and results["error"]["exit_code"] == max(code, 1)  # -9: killed
        events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
        assert events[-1]["event"] in ("error", "interrupted")
    elif case.after == "stopped":
        events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
        assert events[-1]["event"] == "error" and events[-1]["exit_code"] == code
    elif case.after == "interrupted-by-reader":  # nothing could be written: readers see an interrupted run
        assert load_results_file(out / "results.json").state == "interrupted"
