"""The paper's few-shot ablation on a finished run: the few-shot round again with other numbers of updates.

For each complete seed of a run directory, the learner's state at its last checkpoint (the end of the last
task) is given the few-shot round of the run (:meth:`~lh_bench.harness.continual.ContinualHarness.few_shot_scores`:
a fresh copy per evaluation agent, ``few_shot_burn_in`` games with it, ``U`` updates, evaluation on the run's
deals) for every ``U`` asked. ``few_shot_A`` is the mean of the partners' scores / 25: the few-shot A_T of the
run had it used ``U`` updates. Two checks that the round is the run's: ``U = 0`` reproduces the run's zero-shot
row at that checkpoint exactly (the copy is the checkpoint's learner), and ``U`` = the run's ``few_shot_updates``
reproduces its recorded few-shot row for learners whose updates draw from generators kept in their own state, as
the R2D2 baselines' do (``tests/harness/test_few_shot_ablation.py``).

The result (``few_shot_ablation.json`` in the run directory, written atomically, never over an existing one
without ``force``)::

    {"format": 1, "run": DIR, "updates": [10, 50], "agents": [partners..., "initial_self"], "commit": "...",
     "per_seed": [
        {"seed": 10, "checkpoint": 10, "recorded_few_shot_A": 0.47, "recorded_zero_shot_A": 0.46,
         "rows": {"10": {"mean": [...], "sem": [...], "perfect_rate": [...], "few_shot_A": 0.45}, "50": {...}}}]}
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lh_bench.errors import LhBenchError
from lh_bench.files import atomic_write_json
from lh_bench.provenance import git_commit

from . import metrics
from .code_policy import known_agents
from .run_dir import RunDir, load_checkpoint
from .task_spec import load_task, pool_info

ABLATION_FILE = "few_shot_ablation.json"
FORMAT = 1


def harness_for(run_dir: str | Path, updates: int = 0, device: str | None = None, learner_args: dict | None = None):
    """A :class:`~lh_bench.harness.continual.ContinualHarness` of a finished run (its spec.yaml, manifest and
    budget, with ``few_shot_updates`` = ``updates``; ``learner_args`` over the manifest's learner arguments);
    reads only."""
    from .continual import ContinualHarness, RunSettings, check_learner_args

    rd = RunDir(run_dir)
    for need in (rd.spec_path, rd.manifest_path, rd.results_path):
        if not need.is_file():
            raise LhBenchError(f"{run_dir}: not a run directory (no {need.name})", 2)
    manifest = rd.read_manifest()
    if learner_args:
        check_learner_args(manifest["agent"], learner_args)
    spec = load_task(rd.spec_path, known_agents(pool_info().ids))
    budget = dataclasses.replace(spec.budget(manifest["budget"]), few_shot_updates=int(updates))
    settings = RunSettings(
        spec=spec, budget=budget, agent=manifest["agent"], seeds=list(manifest["seeds"]),
        device=device or manifest.get("device") or "cpu", timeout=manifest.get("timeout"),
        learner_kwargs={**(manifest.get("learner_args") or {}), **(learner_args or {})},
    )  # fmt: skip
    return ContinualHarness(settings, rd), rd


def few_shot_ablation(
    run_dir: str | Path,
    updates: Sequence[int],
    seeds: Sequence[int] | None = None,
    device: str | None = None,
    learner_args: dict | None = None,
) -> dict:
    """The ablation dict of the module docstring for the run's complete seeds (or ``seeds``). ``learner_args``
    (e.g. ``{"few_shot_lr": 6.25e-5}``) change the learner the checkpoints are restored into, so its few-shot
    round is no longer the run's; they are recorded under ``"learner_args"``."""
    if not updates or any(int(u) < 0 for u in updates):
        raise LhBenchError("few-shot ablation: give one or more numbers of updates >= 0", 2)
    harness, rd = harness_for(run_dir, 0, device, learner_args)
    results = rd.read_results()
    T = len(results["partners"])
    per_seed = {int(s["seed"]): s for s in results["per_seed"] if s.get("complete")}
    chosen = [int(s) for s in seeds] if seeds else sorted(per_seed)
    missing = [s for s in chosen if s not in per_seed]
    if missing or not chosen:
        asked = f" among {missing}" if missing else ""
        raise LhBenchError(f"{run_dir}: no complete seed{asked} to ablate", 2)
    out = {
        "format": FORMAT,
        "run": str(run_dir),
        "updates": [int(u) for u in updates],
        "agents": list(results["eval_agents"]),
        "commit": git_commit(),
        "per_seed": [],
    }
    if learner_args:
        out["learner_args"] = dict(learner_args)
    for seed in chosen:
        sr = per_seed[seed]
        c = max(ck["index"] for ck in sr["checkpoints"] if ck["end_of_task"])
        path = rd.checkpoint_path(seed, c)
        if not path.is_file():
            raise LhBenchError(f"{path}: the last task's checkpoint is gone (run with keep_checkpoints task_ends)", 2)
        sd = load_checkpoint(path)["learner"]
        entry = {
            "seed": seed,
            "checkpoint": c,
            "recorded_zero_shot_A": sr["final"]["zero_shot.A"],
            "recorded_few_shot_A": sr["final"].get("few_shot.A"),
            "rows": {},
        }
        for u in updates:
            row = harness.few_shot_scores(seed, sd, c, int(u))
            row["few_shot_A"] = float(np.mean(row["mean"][:T]) / metrics.MAX_SCORE)
            entry["rows"][str(int(u))] = row
        out["per_seed"].append(entry)
    return out


def ablation_path(run_dir: str | Path, force: bool = False, out: str | Path | None = None) -> Path:
    """``out``, or the run's :data:`ABLATION_FILE`; LhBenchError when its folder is missing or it exists and
    ``force`` is not given (checked before the games are played and again before writing)."""
    path = Path(out) if out is not None else Path(run_dir) / ABLATION_FILE
    if not path.parent.is_dir():
        raise LhBenchError(f"{path}: its folder does not exist", 2)
    if path.exists() and not force:
        raise LhBenchError(f"{path} exists (use --force to replace it)", 2)
    return path


def write_ablation(run_dir: str | Path, ablation: dict, force: bool = False, out: str | Path | None = None) -> Path:
    """Write ``ablation`` to ``out`` or the run's :data:`ABLATION_FILE` atomically (see :func:`ablation_path`);
    returns its path."""
    path = ablation_path(run_dir, force, out)
    atomic_write_json(path, ablation)
    return path
