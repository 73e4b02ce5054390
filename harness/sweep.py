"""Sweeps: a declarative grid of continual-training runs, one cell per (task, agent, seed, budget).

A sweep file (YAML, read by :mod:`lh_bench.yaml_io`: safe and bounded)::

    tasks: [tasks/easy.yaml, tasks/hard.yaml]   # required: task spec files, relative to the sweep file
    agents: [lh_bench.agents.linear_q:LinearQLearner]   # required: MODULE:CLASS or FILE.py:CLASS learners
    seeds: [10, 11]          # optional: training seeds (default: each task's seeds.train[:budget.runs])
    budgets: [smoke]         # optional: budget presets (default [smoke])
    device: cpu              # optional: handed to the learner and learned partners (cuda: Ray jobs ask for a GPU)
    timeout: null            # optional: per-call limit on the learner, in seconds
    learner_args: {hidden: [32, 64], lr: 0.001}   # optional: constructor keywords; a list is an axis of the grid
                             # (a list-valued keyword: a list of lists, [[64, 64]])
    set: {budget.updates_per_epoch: [30, 90]}   # optional: task fields set before the task is checked, as
                             # ``lh-bench run --set`` (budget.KEY: the cell's budget); a list is an axis of the grid

Each cell is keyed by :func:`cell_key`, a content hash of (resolved task spec, agent, seed, budget, code version =
``lh_bench.__version__`` + a hash of the committed source folders that decide the numbers, when available, and the
cell's learner arguments when it has any), and runs in its own run directory ``OUT/cells/<key>/``
(:mod:`lh_bench.harness.run_dir`: spec, manifest, checkpoints, ``results.json``). A cell whose ``results.json`` says
``complete`` is skipped, an unfinished one is resumed from its last checkpoint, so a sweep is idempotent and
resumable, and the same cell is never run twice across sweeps that share ``OUT``: a cell's directory is locked while a
process runs it (:mod:`lh_bench.harness.run_session`). Cells are executor jobs (:mod:`lh_bench.harness.executor`); a
cell's results do not depend on the backend or the worker count.
Learners that are not lh-bench's own code, and code partners of the tasks, run only with ``lh-bench sweep
--allow-code`` (:func:`code_problems`).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import time
import warnings
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

from lh_bench.errors import LhBenchError
from lh_bench.version import __version__
from lh_bench.yaml_io import YamlError, load_yaml_file

SWEEP_KEYS = ("tasks", "agents", "seeds", "budgets", "device", "timeout", "learner_args", "set")
CELL_FILE = "cell.json"


@dataclass(frozen=True)
class Cell:
    """One run: ``task`` (absolute path of the spec), ``agent``, ``seed``, ``budget`` (preset name)."""

    key: str
    task: str
    task_id: str
    agent: str
    seed: int
    budget: str
    device: str
    timeout: float | None
    dir: str  # the cell's run directory
    learner_args: dict = field(default_factory=dict)  # keywords for the learner's constructor
    overrides: dict = field(default_factory=dict)  # the sweep's ``set`` point: task key path -> value

    def task_overrides(self) -> list[tuple[str, Any]]:
        """The (``key.path``, value) pairs set in the task before it is checked (``budget.`` = this budget)."""
        return point_overrides(self.overrides, self.budget)


def point_overrides(point: dict, budget: str) -> list[tuple[str, Any]]:
    """A ``set`` point as (``key.path``, value) overrides for ``budget`` (``budget.KEY`` -> ``budgets.<it>.KEY``)."""
    from .task_spec import budget_key

    return [(budget_key(k, budget), v) for k, v in point.items()]


@dataclass(frozen=True)
class Sweep:
    path: Path
    tasks: tuple[Path, ...]
    agents: tuple[str, ...]
    seeds: tuple[int, ...] | None
    budgets: tuple[str, ...]
    device: str
    timeout: float | None
    learner_args: tuple[dict, ...] = ({},)  # one dict per point of the learner-argument grid
    overrides: tuple[dict, ...] = ({},)  # one dict per point of the ``set`` grid (task key path -> value)


# ------------------------------------------------------------------------------------------ the sweep file
def load_sweep(path: str | Path) -> Sweep:
    """Parse and validate a sweep file; every problem is a one-line :class:`LhBenchError` ``FILE: FIELD: ...``."""
    path = Path(path)
    try:
        data = load_yaml_file(path)
    except YamlError as exc:
        where = f"line {exc.line}, column {exc.column}: " if exc.line is not None else ""
        raise LhBenchError(f"{path}: {where}invalid YAML ({exc.problem})", 2) from None

    def fail(field: str, message: str):
        raise LhBenchError(f"{path}: {field}: {message}", 2)

    if not isinstance(data, dict):
        fail("<root>", "expected a mapping with keys tasks, agents (and optionally seeds, budgets, device, timeout)")
    unknown = sorted(set(map(str, data)) - set(SWEEP_KEYS))
    if unknown:
        fail(unknown[0], f"unknown key (expected one of {', '.join(SWEEP_KEYS)})")

    def str_list(key: str, required: bool) -> tuple[str, ...] | None:
        if key not in data:
            if required:
                fail(key, "required")
            return None
        value = data[key]
        if isinstance(value, str):
            value = [value]
        if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
            fail(key, "expected a non-empty list of strings")
        if len(set(value)) != len(value):
            fail(key, f"duplicate entry {next(v for v in value if value.count(v) > 1)!r}")
        return tuple(value)

    tasks = []
    for t in str_list("tasks", True):
        p = Path(t) if Path(t).is_absolute() else path.parent / t
        if not p.is_file():
            fail("tasks", f"no such task file {t!r}")
        tasks.append(p.resolve())
    agents = tuple(_resolve_agent(a, path.parent) for a in str_list("agents", True))
    for a in agents:
        if ":" not in a:
            fail("agents", f"{a!r}: expected MODULE:CLASS or FILE.py:CLASS")
    seeds = data.get("seeds")
    if seeds is not None:
        if isinstance(seeds, int) and not isinstance(seeds, bool):
            seeds = [seeds]
        ok = isinstance(seeds, list) and seeds and all(isinstance(s, int) and not isinstance(s, bool) for s in seeds)
        if not ok or min(seeds) < 0:
            fail("seeds", "expected a non-empty list of integers >= 0")
        if len(set(seeds)) != len(seeds):
            fail("seeds", "duplicate seed")
        seeds = tuple(seeds)
    budgets = str_list("budgets", False) or ("smoke",)
    device = data.get("device", "cpu")
    if not isinstance(device, str) or not device:
        fail("device", "expected a device string such as cpu or cuda")
    timeout = data.get("timeout")
    if timeout is not None and (isinstance(timeout, bool) or not isinstance(timeout, int | float) or timeout <= 0):
        fail("timeout", "expected a number of seconds > 0 (or null)")

    def grid(key: str, what: str) -> tuple[dict, ...]:
        value = data.get(key, {})
        if not isinstance(value, dict) or not all(isinstance(k, str) and k for k in value):
            fail(key, f"expected a mapping of {what} -> value or list of values")
        axes = [(k, v if isinstance(v, list) else [v]) for k, v in value.items()]
        for k, values in axes:
            if not values:
                fail(f"{key}.{k}", "an empty list of values")
        return tuple(dict(zip([k for k, _ in axes], combo)) for combo in itertools.product(*(v for _, v in axes)))

    points = grid("learner_args", "keyword")
    overrides = grid("set", "task key path")
    timeout = None if timeout is None else float(timeout)
    sweep = Sweep(path, tuple(tasks), agents, seeds, budgets, device, timeout, points, overrides)
    for task in sweep.tasks:  # every set point must give a valid task for every budget
        for point in overrides:
            for name in budgets:
                if point:
                    _checked_spec(task, point_overrides(point, name), fail)
    return sweep


def _checked_spec(task: Path, overrides: list, fail):
    """The spec at ``task`` with ``overrides``; a spec they make invalid fails the sweep file's ``set``."""
    from .task_spec import TaskSpecError

    try:
        return _load_spec(task, overrides)
    except TaskSpecError as exc:
        fail("set", f"{task.name}: {exc.errors[0] if exc.errors else exc}")


def code_problems(sweep: Sweep, allow_code: bool) -> list[str]:
    """``FILE: FIELD: message`` lines for code the sweep (its learners, its tasks' partners) may not run."""
    from . import code_policy, preflight
    from .task_spec import TaskSpecError

    out = code_policy.sweep_code_problems(str(sweep.path), sweep.agents, allow_code)
    for task in sweep.tasks:
        try:
            preflight.load_checked_task(task, allow_code)
        except TaskSpecError as exc:
            out += exc.errors
    return out


def _resolve_agent(agent: str, base: Path) -> str:
    """``FILE.py:CLASS`` with a relative file -> absolute (relative to the sweep file); others unchanged."""
    target, sep, attr = agent.rpartition(":")
    if sep and target.endswith(".py") and not Path(target).is_absolute():
        return f"{(base / target).resolve()}:{attr}"
    return agent


# ------------------------------------------------------------------------------------------ cells
#: The source folders whose code decides a cell's numbers; edits elsewhere (docs, tests, reports, sweep files)
#: leave the cell keys, and so a long sweep's finished cells, valid.
RESULT_CODE = ("suite", "agents", "harness", "lh_bench")
#: Subfolders of :data:`RESULT_CODE` left out of the key: the command-line front ends (a cell runs through
#: ``harness.sweep`` and ``harness.continual``, never through ``lh_bench/commands``), so a new report option or
#: CLI fix does not restart a sweep.
NOT_RESULT_CODE = ("lh_bench/commands",)


def code_version() -> dict:
    """``{"lh_bench": __version__, "git": hash or None}``: part of every cell key. ``git`` is a hash of the
    committed trees of :data:`RESULT_CODE` without :data:`NOT_RESULT_CODE` (None outside a checkout); the run's
    manifest records the commit."""
    from lh_bench.provenance import git

    parts = []
    for folder in RESULT_CODE:
        listing = git("ls-tree", "HEAD", f"{folder}/")
        if listing is None:
            return {"lh_bench": __version__, "git": None}
        kept = [line for line in listing.splitlines() if line.split("\t", 1)[-1] not in NOT_RESULT_CODE]
        parts.append("\n".join(kept))
    digest = hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16] if any(parts) else None
    return {"lh_bench": __version__, "git": digest}


def cell_key(
    resolved_spec: dict, agent: str, seed: int, budget: dict, code: dict, learner_args: dict | None = None
) -> str:
    """The content hash (24 hex digits) that names a cell (learner arguments count only when there are any)."""
    extra = {"learner_args": learner_args} if learner_args else {}
    blob = json.dumps(
        {"spec": resolved_spec, "agent": agent, "seed": int(seed), "budget": budget, "code": code, **extra},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def _load_spec(task: str | Path, overrides=()):
    from .task_spec import load_task

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_task(task, overrides=overrides)


def expand(sweep: Sweep, out: str | Path) -> list[Cell]:
    """Every cell of the grid, in order tasks x set points x (agents x learner arguments) x budgets x seeds.
    A ``set`` point changes the resolved spec, and so the cell key; cells without one keep their keys."""
    code = code_version()
    cells, seen = [], set()
    for task in sweep.tasks:
        for point in sweep.overrides:
            plain = _load_spec(task) if not point else None  # no set point: one spec serves every budget
            specs = {name: plain or _load_spec(task, point_overrides(point, name)) for name in sweep.budgets}
            resolved = {name: spec.resolved() for name, spec in specs.items()}
            for agent, args in itertools.product(sweep.agents, sweep.learner_args):
                for name in sweep.budgets:
                    spec = specs[name]
                    budget = spec.budget(name)
                    seeds = sweep.seeds if sweep.seeds is not None else spec.seeds.train[: budget.runs]
                    for seed in seeds:
                        budget_id = {"name": name, **budget.as_dict()}
                        key = cell_key(resolved[name], agent, seed, budget_id, code, args)
                        if key in seen:
                            continue
                        seen.add(key)
                        d = Path(out).resolve() / "cells" / key
                        cells.append(Cell(key, str(task), spec.id, agent, int(seed), name, sweep.device,
                                          sweep.timeout, str(d), dict(args), dict(point)))  # fmt: skip
    return cells


def cell_results(cell_dir: str | Path) -> dict | None:
    """The cell's results when its run finished (``results.json`` with status ``complete``), else None."""
    p = Path(cell_dir) / "results.json"
    try:
        results = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return None
    return results if isinstance(results, dict) and results.get("status") == "complete" else None


def final_metrics(results: dict) -> dict[str, float | None]:
    """Zero-shot (and few-shot) A and F of a finished run (means over its seeds, / 25)."""
    fin = results.get("aggregate", {}).get("final", {})
    return {k: fin.get(k, {}).get("mean") for k in ("zero_shot.A", "zero_shot.F", "few_shot.A", "few_shot.F")}


def run_cell(cell: Cell) -> dict:
    """The executor job of one cell: run (or resume, or skip) it; returns ``{key, status, seconds, metrics}``.

    ``status``: ``cached`` (finished before), ``done``, ``busy`` (another process holds the cell's run lock,
    e.g. a second sweep over the same ``--out``: left to it; ``error`` names the process), or ``failed``
    (``error`` holds the one-line message; the run directory stays resumable).
    """
    from .run_lock import RunBusy

    t0 = time.perf_counter()
    done = cell_results(cell.dir)
    if done is not None:
        return {"key": cell.key, "status": "cached", "seconds": 0.0, "metrics": final_metrics(done)}
    try:
        results = _run(cell)
    except RunBusy as exc:
        busy = f"running in another process ({exc.holder})"
        return {"key": cell.key, "status": "busy", "error": busy, "seconds": 0.0}
    except Exception as exc:  # one cell's failure must not take the sweep down
        msg = " ".join(str(exc).split()) or type(exc).__name__
        return {"key": cell.key, "status": "failed", "error": f"{type(exc).__name__}: {msg}", "seconds": 0.0}
    return {
        "key": cell.key,
        "status": "done",
        "seconds": round(time.perf_counter() - t0, 3),
        "metrics": final_metrics(results),
    }


def _run(cell: Cell) -> dict:
    """Run or resume one cell in its locked directory (a folder without a run, e.g. one whose creation was
    killed, is started again); a failure marks the cell's results.json failed (:class:`RunSession`)."""
    from lh_bench.files import atomic_write_json

    from .continual import ContinualHarness, RunSettings, check_learner_args
    from .run_dir import build_manifest
    from .run_session import RunSession

    overrides = cell.task_overrides()
    spec = _load_spec(cell.task, overrides)
    budget = spec.budget(cell.budget)
    identity = {"task": spec.id, "agent": cell.agent, "budget": budget.name, "seeds": [cell.seed]}
    if cell.learner_args:
        check_learner_args(cell.agent, cell.learner_args)
        identity["learner_args"] = dict(cell.learner_args)
    extra = {"overrides": [f"{k}={v!r}" for k, v in overrides], "sweep_set": dict(cell.overrides)} if overrides else {}

    def manifest() -> dict:
        return build_manifest(
            **identity, task_file=cell.task, task_sha256=spec.source_sha256, eval_seed=spec.seeds.eval,
            device=cell.device, timeout=cell.timeout, created=time.time(), sweep_cell=cell.key, **extra,
        )  # fmt: skip

    session = RunSession(cell.dir, False, identity, spec.resolved(), manifest, start_over=True)
    with session as run_dir:
        if not session.resume:
            atomic_write_json(Path(cell.dir) / CELL_FILE, asdict(cell))
        settings = RunSettings(
            spec=spec, budget=budget, agent=cell.agent, seeds=[cell.seed], device=cell.device, timeout=cell.timeout,
            learner_kwargs=dict(cell.learner_args),
        )  # fmt: skip
        return ContinualHarness(settings, run_dir).run(resume=session.resume)


# ------------------------------------------------------------------------------------------ running
def run_sweep(cells: list[Cell], executor, out: str | Path, on_result=None) -> list[dict]:
    """Run the unfinished ``cells`` through ``executor``; returns one outcome per cell (in cell order) and writes
    ``OUT/sweep.json`` (cells and outcomes)."""
    outcomes: list[dict | None] = [None] * len(cells)
    todo = []
    for k, c in enumerate(cells):
        done = cell_results(c.dir)
        if done is None:
            todo.append(k)
        else:
            outcomes[k] = {"key": c.key, "status": "cached", "seconds": 0.0, "metrics": final_metrics(done)}
            if on_result:
                on_result(c, outcomes[k])

    def got(i: int, res: dict) -> None:
        outcomes[todo[i]] = res
        if on_result:
            on_result(cells[todo[i]], res)

    if todo:
        executor.map(run_cell, [cells[k] for k in todo], on_result=got)
    from lh_bench.files import atomic_write_json

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    atomic_write_json(
        out / "sweep.json",
        {"code": code_version(), "cells": [{**asdict(c), "outcome": o} for c, o in zip(cells, outcomes)]},
    )
    return outcomes  # type: ignore[return-value]


def summary_rows(cells: list[Cell], outcomes: list[dict]) -> list[list[Any]]:
    rows = []
    for c, o in zip(cells, outcomes):
        m = o.get("metrics") or {}
        rows.append(
            [c.key[:12], c.task_id, agent_label(c.agent, {**c.learner_args, **c.overrides}), c.budget, c.seed,
             o["status"],
             m.get("zero_shot.A"), m.get("zero_shot.F"), o.get("error", "")]
        )  # fmt: skip
    return rows


def agent_label(agent: str, learner_args: dict | None = None) -> str:
    """The class name of ``agent``, with its learner arguments: ``MLPLearner[hidden=32]``."""
    name = agent.rpartition(":")[2]
    args = ",".join(f"{k}={v}" for k, v in sorted((learner_args or {}).items()))
    return f"{name}[{args}]" if args else name


SUMMARY_HEADERS = ["cell", "task", "agent", "budget", "seed", "status", "A", "F", "error"]
