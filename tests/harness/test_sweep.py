"""The executor seam, CP blocks through it, and ``lh-bench sweep``: same numbers whatever the backend or the
worker count, idempotent reruns, one-line errors, and (Ray) retries of a job whose worker died."""

from __future__ import annotations

import dataclasses
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest
from sweep_helpers import CRASH_ENV, CRASH_LEARNER, comparable, write_sweep

from lh_bench.errors import LhBenchError
from lh_bench.harness import sweep as sw
from lh_bench.harness.executor import InlineExecutor, ProcessExecutor, get_executor

CP_IDS = ["gr-nnnnn-ooooo-co-s1", "outer", "iggi", "piers", "van-den-bergh", "gr-onnnn-noooo-cn-s1"]


def _cp(executor=None, games=24, seed=5):
    from lh_bench.harness.pool.crossplay import compute_cp
    from lh_bench.harness.pool.manifest import load_pool

    return compute_cp(load_pool(), CP_IDS, games, seed, use_cache=False, quiet=True, executor=executor)


def _run_sweep(path: Path, out: Path, executor) -> tuple[list, list]:
    cells = sw.expand(sw.load_sweep(path), out)
    with executor:
        outcomes = sw.run_sweep(cells, executor, out)
    return cells, outcomes


def _results(cells) -> dict:
    return {c.key: comparable(json.loads((Path(c.dir) / "results.json").read_text())) for c in cells}


# ------------------------------------------------------------------------------------------ executor
def test_executor_map_keeps_item_order_and_reports_every_result():
    items = [17, 4, 30, 1, 9]
    for ex in (get_executor("local", 1), get_executor("local", 2)):
        seen = []
        with ex:
            out = ex.map(math.factorial, items, on_result=lambda k, r, seen=seen: seen.append((k, r)))
        assert out == [math.factorial(i) for i in items]
        assert sorted(seen) == sorted(enumerate(out))
    assert isinstance(get_executor("local", 1), InlineExecutor)
    assert isinstance(get_executor("local", 2), ProcessExecutor)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"backend": "dask"}, "unknown backend"),
        ({"workers": 0}, "workers must be"),
        ({"address": "127.0.0.1:6379"}, "only for the ray backend"),
    ],
)
def test_get_executor_rejects_bad_input(kwargs, message):
    with pytest.raises(LhBenchError, match=message):
        get_executor(**kwargs)


# ------------------------------------------------------------------------------------------ CP blocks
def test_cp_blocks_give_the_same_numbers_inline_and_on_two_workers():
    from lh_bench.agents.rule_games import play_rule_pair
    from lh_bench.agents.rule_pool import get_rule_agent
    from lh_bench.harness.pool.crossplay import deal_plan

    inline = _cp()
    with get_executor("local", 2) as ex:
        two = _cp(ex)
    assert np.array_equal(inline.mean, two.mean) and np.array_equal(inline.sem, two.sem)
    # independent check of two entries: the pair played alone on the deal plan
    seeds, seat = deal_plan(24, 5)
    for i, j in ((2, 3), (1, 4)):
        direct = play_rule_pair(get_rule_agent(CP_IDS[i]), get_rule_agent(CP_IDS[j]), seeds, seat).mean()
        assert inline.mean[i, j] == inline.mean[j, i] == pytest.approx(direct, abs=1e-12)
    assert inline.mean[3, 3] > 5  # piers scores
    assert inline.mean[0, 0] > inline.mean[0, 5]  # a graded agent plays better with itself than with another family


# ------------------------------------------------------------------------------------------ sweep file
@pytest.mark.parametrize(
    "text, message",
    [
        ("agents: [a:B]\n", "tasks: required"),
        ("tasks: [tiny.yaml]\nagents: [a:B]\ncolour: red\n", "colour: unknown key"),
        ("tasks: [missing.yaml]\nagents: [a:B]\n", "no such task file"),
        ("tasks: [tiny.yaml]\nagents: [nocolon]\n", "expected MODULE:CLASS"),
        ("tasks: [tiny.yaml]\nagents: [a:B]\nseeds: [1, x]\n", "seeds: expected"),
        ("tasks: [tiny.yaml]\nagents: [a:B]\nseeds: [1, 1]\n", "duplicate seed"),
        ("tasks: [tiny.yaml]\nagents: [a:B]\ntimeout: -1\n", "timeout: expected"),
        ("tasks: [tiny.yaml\n", "invalid YAML"),
        ("- 1\n", "expected a mapping"),
        ("tasks: [tiny.yaml]\nagents: [a:B]\nlearner_args: [1]\n", "learner_args: expected a mapping"),
        ("tasks: [tiny.yaml]\nagents: [a:B]\nlearner_args: {lr: []}\n", "learner_args.lr: an empty list"),
    ],
)
def test_bad_sweep_files_give_one_line_errors(tmp_path, text, message):
    write_sweep(tmp_path)
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    with pytest.raises(LhBenchError, match=message) as info:
        sw.load_sweep(bad)
    assert "\n" not in str(info.value) and str(bad) in str(info.value) and info.value.exit_code == 2


def test_cell_keys_change_with_every_ingredient(tmp_path):
    path = write_sweep(tmp_path, seeds=(3, 4))
    cells = sw.expand(sw.load_sweep(path), tmp_path / "out")
    assert len(cells) == 2 and len({c.key for c in cells}) == 2
    spec = sw._load_spec(cells[0].task).resolved()
    base = (spec, cells[0].agent, 3, {"name": "smoke"}, {"lh_bench": "0.1.0", "git": None})
    key = sw.cell_key(*base)
    assert key == sw.cell_key(*base)
    variants = [
        ({**spec, "partners": spec["partners"][::-1]},) + base[1:],
        (spec, "x:Y") + base[2:],
        base[:2] + (4,) + base[3:],
        base[:3] + ({"name": "small"},) + base[4:],
        base[:4] + ({"lh_bench": "0.1.0", "git": "abc"},),
    ]
    assert len({sw.cell_key(*v) for v in variants} | {key}) == 6
    assert sw.cell_key(*base, {}) == key  # no learner arguments: the key of a sweep without them
    assert sw.cell_key(*base, {"lr": 0.1}) not in {key, sw.cell_key(*base, {"lr": 0.2})}


def test_the_code_hash_follows_the_run_code_but_not_the_command_line_front_ends(monkeypatch):
    import lh_bench.provenance as provenance

    trees = {
        "suite/": "100644 blob s1\tsuite/engine.py",
        "agents/": "100644 blob a1\tagents/baselines.py",
        "harness/": "100644 blob h1\tharness/continual.py",
        "lh_bench/": "040000 tree c1\tlh_bench/commands\n100644 blob f1\tlh_bench/files.py",
    }
    monkeypatch.setattr(provenance, "git", lambda *args: trees[args[-1]])
    first = sw.code_version()["git"]
    trees["lh_bench/"] = trees["lh_bench/"].replace("tree c1", "tree c2")  # a report option, a CLI fix
    assert sw.code_version()["git"] == first
    trees["harness/"] = trees["harness/"].replace("h1", "h2")  # the loop that makes the numbers
    second = sw.code_version()["git"]
    assert second != first
    trees["lh_bench/"] = trees["lh_bench/"].replace("f1", "f2")  # lh_bench's own modules count
    assert sw.code_version()["git"] not in {first, second}
    monkeypatch.setattr(provenance, "git", lambda *args: None)  # outside a checkout
    assert sw.code_version()["git"] is None


def test_learner_args_are_an_axis_of_the_grid_and_reach_the_learner(tmp_path):
    import yaml

    path = write_sweep(tmp_path, seeds=(3,))
    data = yaml.safe_load(path.read_text())
    path.write_text(yaml.safe_dump({**data, "learner_args": {"epsilon": [0.0, 0.5], "gamma": 0.9}}))
    sweep = sw.load_sweep(path)
    assert sweep.learner_args == ({"epsilon": 0.0, "gamma": 0.9}, {"epsilon": 0.5, "gamma": 0.9})
    cells = sw.expand(sweep, tmp_path / "out")
    assert [c.learner_args for c in cells] == list(sweep.learner_args) and len({c.key for c in cells}) == 2
    outcomes = sw.run_sweep(cells, get_executor("local", 1), tmp_path / "out")
    assert [o["status"] for o in outcomes] == ["done", "done"], outcomes
    manifests = [json.loads((Path(c.dir) / "manifest.json").read_text()) for c in cells]
    assert [m["learner_args"] for m in manifests] == list(sweep.learner_args)
    results = [json.loads((Path(c.dir) / "results.json").read_text()) for c in cells]
    assert results[0]["per_seed"][0]["zero_shot"] != results[1]["per_seed"][0]["zero_shot"]  # other exploration
    rows = sw.summary_rows(cells, outcomes)
    assert [r[2] for r in rows] == ["LinearQLearner[epsilon=0.0,gamma=0.9]", "LinearQLearner[epsilon=0.5,gamma=0.9]"]


def test_set_is_an_axis_of_the_grid_that_reaches_the_task_and_the_report_label(tmp_path):
    import yaml

    from lh_bench.reports.grouping import method_of

    path = write_sweep(tmp_path, seeds=(3,))
    data = yaml.safe_load(path.read_text())
    path.write_text(yaml.safe_dump({**data, "set": {"budget.updates_per_epoch": [1, 2]}}))
    sweep = sw.load_sweep(path)
    assert sweep.overrides == ({"budget.updates_per_epoch": 1}, {"budget.updates_per_epoch": 2})
    cells = sw.expand(sweep, tmp_path / "out")
    assert len({c.key for c in cells}) == 2 and [c.overrides for c in cells] == list(sweep.overrides)
    plain = sw.expand(dataclasses.replace(sweep, overrides=({},)), tmp_path / "out")
    assert plain[0].key not in {c.key for c in cells}  # a set point is part of the cell's identity
    outcomes = sw.run_sweep(cells, get_executor("local", 1), tmp_path / "out")
    assert [o["status"] for o in outcomes] == ["done", "done"], outcomes
    for c, n in zip(cells, (1, 2)):
        spec = yaml.safe_load((Path(c.dir) / "spec.yaml").read_text())
        assert spec["budgets"]["smoke"]["updates_per_epoch"] == n
        manifest = json.loads((Path(c.dir) / "manifest.json").read_text())
        assert manifest["overrides"] == [f"budgets.smoke.updates_per_epoch={n}"]
        assert method_of(manifest["agent"], manifest)[0] == f"LinearQLearner[updates_per_epoch={n}]"
    rows = sw.summary_rows(cells, outcomes)
    assert [r[2] for r in rows] == [
        "LinearQLearner[budget.updates_per_epoch=1]",
        "LinearQLearner[budget.updates_per_epoch=2]",
    ]


def test_every_shipped_sweep_file_reads_and_expands(tmp_path):
    from paths import REPO

    files = sorted((REPO / "sweeps").glob("*.yaml"))
    assert files
    for path in files:
        cells = sw.expand(sw.load_sweep(path), tmp_path)
        assert cells and len({c.key for c in cells}) == len(cells), path.name


def test_a_set_point_that_makes_the_task_invalid_is_refused_when_the_sweep_is_read(tmp_path):
    import yaml

    path = write_sweep(tmp_path, seeds=(3,))
    data = yaml.safe_load(path.read_text())
    path.write_text(yaml.safe_dump({**data, "set": {"budget.updates_per_epoch": [1, "many"]}}))
    with pytest.raises(LhBenchError, match=r"sweep.yaml: set: tiny.yaml: .*updates_per_epoch"):
        sw.load_sweep(path)


# ------------------------------------------------------------------------------------------ sweeps
@pytest.fixture(scope="module")
def inline_sweep(tmp_path_factory):
    """The tiny 2-cell sweep run in-process (local, workers=1): (sweep file, out dir, cells, outcomes)."""
    tmp = tmp_path_factory.mktemp("sweep1")
    path = write_sweep(tmp)
    cells, outcomes = _run_sweep(path, tmp / "out", get_executor("local", 1))
    return path, tmp / "out", cells, outcomes


@pytest.mark.slow
def test_sweep_runs_every_cell_and_a_rerun_skips_them(inline_sweep):
    path, out, cells, outcomes = inline_sweep
    assert [o["status"] for o in outcomes] == ["done", "done"]
    for c, o in zip(cells, outcomes):
        res = json.loads((Path(c.dir) / "results.json").read_text())
        assert res["status"] == "complete" and res["seeds"] == [c.seed] and res["partners"] == ["piers", "iggi"]
        assert o["metrics"]["zero_shot.A"] == res["aggregate"]["final"]["zero_shot.A"]["mean"]
        assert json.loads((Path(c.dir) / sw.CELL_FILE).read_text())["key"] == c.key
    assert _results(cells)[cells[0].key] != _results(cells)[cells[1].key]  # the seed matters
    stamps = [os.stat(Path(c.dir) / "results.json").st_mtime_ns for c in cells]
    again = sw.run_sweep(cells, get_executor("local", 1), out)
    assert [o["status"] for o in again] == ["cached", "cached"]
    assert [os.stat(Path(c.dir) / "results.json").st_mtime_ns for c in cells] == stamps
    table = json.loads((out / "sweep.json").read_text())
    assert [c["key"] for c in table["cells"]] == [c.key for c in cells]


@pytest.mark.slow
def test_sweep_results_are_the_same_on_two_workers(inline_sweep, tmp_path):
    path, _, cells1, _ = inline_sweep
    cells2, outcomes = _run_sweep(path, tmp_path / "out", get_executor("local", 2))
    assert [o["status"] for o in outcomes] == ["done", "done"]
    assert [c.key for c in cells2] == [c.key for c in cells1]
    assert _results(cells2) == _results(cells1)


@pytest.mark.slow
def test_sweep_cli_prints_the_table_and_resumes_a_half_made_cell(inline_sweep, tmp_path):
    from lh_bench.cli import main

    path, out, cells, _ = inline_sweep
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--quiet"]) == 0
    # a cell killed while its directory was being created is started again
    import shutil

    fresh = tmp_path / "out"
    shutil.copytree(out, fresh)
    half = fresh / "cells" / cells[1].key
    shutil.rmtree(half)
    half.mkdir(parents=True)
    (half / "events.jsonl").write_text("garbage\n")
    cells_f = sw.expand(sw.load_sweep(path), fresh)
    outcomes = sw.run_sweep(cells_f, get_executor("local", 1), fresh)
    assert [o["status"] for o in outcomes] == ["cached", "done"]
    assert _results(cells_f) == _results(cells)


def test_a_cell_running_in_another_sweep_process_is_busy_not_failed(tmp_path, monkeypatch, capsys):
    """Two sweep processes over one --out: a cell whose run lock the other holds is left to it."""
    from lh_bench.cli import main
    from lh_bench.harness.run_lock import RunLock

    path = write_sweep(tmp_path)
    cell = sw.expand(sw.load_sweep(path), tmp_path / "out")[0]
    Path(cell.dir).mkdir(parents=True)
    monkeypatch.setattr(sw, "expand", lambda sweep, out: [cell])  # the CLI sees only the busy cell
    with RunLock(cell.dir, wait=0.0):  # as the other process's run holds it
        outcome = sw.run_cell(cell)
        assert outcome["status"] == "busy"
        assert outcome["error"].startswith(f"running in another process (PID {os.getpid()}")
        assert main(["sweep", str(path), "--out", str(tmp_path / "out"), "--workers", "1", "--quiet"]) == 0
    assert not (Path(cell.dir) / "results.json").exists()  # nothing written for the busy cell
    out = capsys.readouterr().out
    assert "0/1 cells complete" in out and "1 cell(s) running in another process, not run here" in out


# ------------------------------------------------------------------------------------------ Ray
@pytest.fixture(scope="module")
def ray_executor(tmp_path_factory):
    """A private Ray on 127.0.0.1 (2 CPUs), started and stopped here. The crash marker directory is set before
    Ray starts so that its workers inherit it."""
    from lh_bench.harness.executor import RAY_ENV

    for k, v in RAY_ENV.items():  # before ray is imported: Ray reads them at import time
        os.environ.setdefault(k, v)
    pytest.importorskip("ray")
    os.environ[CRASH_ENV] = str(tmp_path_factory.mktemp("crash"))
    ex = get_executor("ray", 2, max_retries=2, ray_temp_dir=str(tmp_path_factory.mktemp("ray")))
    yield ex
    ex.close()
    import ray

    assert not ray.is_initialized()
    os.environ.pop(CRASH_ENV, None)


@pytest.mark.slow
def test_ray_gives_the_same_cp_block_and_sweep(ray_executor, inline_sweep, tmp_path):
    assert ray_executor.backend == "ray" and ray_executor.workers == 2
    assert os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] == "0"
    import ray

    assert {n["NodeManagerAddress"] for n in ray.nodes()} == {"127.0.0.1"}
    inline = _cp()
    on_ray = _cp(ray_executor)
    assert np.array_equal(inline.mean, on_ray.mean) and np.array_equal(inline.sem, on_ray.sem)
    path, _, cells1, _ = inline_sweep
    cells = sw.expand(sw.load_sweep(path), tmp_path / "out")
    outcomes = sw.run_sweep(cells, ray_executor, tmp_path / "out")
    assert [o["status"] for o in outcomes] == ["done", "done"]
    assert _results(cells) == _results(cells1)


@pytest.mark.slow
def test_ray_retries_a_job_whose_worker_died(ray_executor, inline_sweep, tmp_path):
    crash_dir = Path(os.environ[CRASH_ENV])
    path = write_sweep(tmp_path, agent=CRASH_LEARNER)
    cells = sw.expand(sw.load_sweep(path), tmp_path / "out")
    outcomes = sw.run_sweep(cells, ray_executor, tmp_path / "out")
    assert [o["status"] for o in outcomes] == ["done", "done"], outcomes
    assert sorted(p.name for p in crash_dir.iterdir()) == ["seed-3", "seed-4"]  # each cell's first worker died
    for c in cells:  # the retry resumed from checkpoint 0 and ended where an uninterrupted run ends
        assert (Path(c.dir) / "checkpoints").exists()
    _, _, cells1, _ = inline_sweep
    assert list(_results(cells).values()) == list(_results(cells1).values())


def test_workers_end_when_the_process_that_started_them_is_killed(tmp_path):
    """A sweep killed with SIGKILL (or SIGTERM) leaves no worker running its cell on."""
    import os
    import signal
    import subprocess
    import sys
    import time

    pids = tmp_path / "pids.txt"
    script = f"""
import os, time
from lh_bench.harness.executor import ProcessExecutor

def job(path):
    with open(path, "a") as f:
        f.write(f"{{os.getpid()}}\\n")
    time.sleep(120)

if __name__ == "__main__":
    ProcessExecutor(2).map(job, [{str(pids)!r}, {str(pids)!r}])
"""
    main_py = tmp_path / "main.py"
    main_py.write_text(script)
    parent = subprocess.Popen([sys.executable, str(main_py)], cwd=tmp_path)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not pids.exists() or len(pids.read_text().split()) < 2):
        time.sleep(0.2)
    workers = [int(p) for p in pids.read_text().split()]
    assert len(workers) == 2
    parent.send_signal(signal.SIGKILL)
    parent.wait()

    def alive(pid: int) -> bool:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        with open(f"/proc/{pid}/stat") as f:  # a zombie has ended (it waits for init to reap it)
            return f.read().split(") ")[-1].split()[0] != "Z"

    deadline = time.monotonic() + 30
    while time.monotonic() < deadline and any(alive(p) for p in workers):
        time.sleep(0.2)
    assert not any(alive(p) for p in workers)
