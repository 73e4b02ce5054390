"""One continual-training run from a task and a learner spec to ``results.json``: what ``lh-bench run`` and
``lh_bench.run`` both do.

:func:`run_task` checks everything before it writes (the arguments, the task with its ``--set`` overrides and the
code it names, ``--learner-arg`` keywords, the loggers, ``--out``, the device, the budget's memory, every agent
built once: :mod:`~lh_bench.harness.preflight`), then takes the run directory's lock, creates or resumes it,
installs the ``timeout`` watchdog and runs :class:`~lh_bench.harness.continual.ContinualHarness`. A failure after
the directory exists is one :class:`~lh_bench.errors.LhBenchError` line saying that the run is resumable.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lh_bench.errors import LhBenchError


@dataclass
class RunRequest:
    """What to run. ``task``: a task file or a shipped task's name; ``agent``: the learner's ``MODULE:CLASS`` /
    ``FILE.py:CLASS``; ``seeds``: None for the budget's ``runs`` seeds; ``overrides``: (``key.path``, value) pairs
    (``budget.KEY`` is the chosen budget's); ``learner_args``: keywords for the learner's constructor;
    ``loggers``: extra loggers (``tensorboard``, ``wandb``); ``out``: None for ``runs/ID-BUDGET-SEEDS``;
    ``threads``: torch's threads (None: :func:`~lh_bench.harness.threads.default_threads`)."""

    task: str | Path
    agent: str
    budget: str = "smoke"
    seeds: Sequence[int] | None = None
    out: str | Path | None = None
    resume: bool = False
    device: str = "cpu"
    timeout: float | None = None
    allow_code: bool = False
    keep_checkpoints: str = "task_ends"
    overrides: Sequence[tuple[str, Any]] = ()
    learner_args: Mapping[str, Any] = field(default_factory=dict)
    loggers: Sequence[str] = ()
    threads: int | None = None


def run_task(req: RunRequest, progress: Callable[[int, int, int], Any] | None = None) -> tuple[dict, Path]:
    """Run (or resume) ``req``; returns (the results dict, the path of results.json).

    ``progress(seeds, tasks, epochs)``, when given, makes a listener that sees every event (``close()`` is called
    at the end)."""
    from lh_bench.exit_codes import Terminated, classify

    from . import preflight, threads, watchdog
    from .continual import ContinualHarness, RunSettings, check_learner_args
    from .run_dir import build_manifest
    from .run_log import TensorBoardLog, WandbLog, check_loggers
    from .run_session import RESUMABLE, RunSession
    from .task_spec import budget_key

    for seed in list(req.seeds or []) or [None]:
        preflight.check_arguments(seed, req.timeout)
    split = threads.configure(req.threads)
    overrides = [(budget_key(k, req.budget), v) for k, v in req.overrides]
    learner_args = dict(req.learner_args)
    check_loggers(req.loggers)
    spec = preflight.load_checked_task(req.task, req.allow_code, req.agent, overrides)
    budget = spec.budget(req.budget)
    seeds = [int(s) for s in req.seeds] if req.seeds else list(spec.seeds.train[: budget.runs])
    if learner_args:
        check_learner_args(req.agent, learner_args)
    out = Path(req.out) if req.out else Path("runs") / f"{spec.id}-{budget.name}-{'-'.join(map(str, seeds))}"
    identity: dict[str, Any] = {"task": spec.id, "agent": req.agent, "budget": budget.name, "seeds": seeds}
    if learner_args:
        identity["learner_args"] = learner_args
    extra = {"overrides": [f"{k}={v!r}" for k, v in overrides]} if overrides else {}

    def manifest() -> dict:
        return build_manifest(
            **identity, task_file=str(spec.path), task_sha256=spec.source_sha256, eval_seed=spec.seeds.eval,
            device=req.device, timeout=req.timeout, created=time.time(), threads=split, **extra,
        )  # fmt: skip

    session = RunSession(out, req.resume, identity, spec.resolved(), manifest)
    session.precheck()
    with watchdog.installed(req.timeout, session.watchdog_expired) as dog:
        preflight.check_device(req.device)
        preflight.check_memory(spec, budget)
        preflight.check_agents(spec, budget, req.agent, seeds[0], req.device, req.timeout, learner_args)
        settings = RunSettings(
            spec=spec, budget=budget, agent=req.agent, seeds=seeds, device=req.device, timeout=req.timeout,
            keep_checkpoints=req.keep_checkpoints, learner_kwargs=learner_args,
        )  # fmt: skip
        listeners: list = []
        try:
            with session as run_dir:
                if dog is not None:
                    dog.set_run_dir(out)
                if progress is not None:
                    listeners.append(progress(len(seeds), len(spec.partners), budget.epochs_per_task))
                if "tensorboard" in req.loggers:
                    listeners.append(TensorBoardLog(out, spec.partners, budget.epochs_per_task))
                if "wandb" in req.loggers:
                    config = {"task": spec.id, "task_version": spec.version, "agent": req.agent, **identity,
                              "budget": budget.resolved(), "budget_name": budget.name}  # fmt: skip
                    listeners.append(WandbLog(out, spec.partners, budget.epochs_per_task, config))
                harness = ContinualHarness(settings, run_dir, on_event=_fan_out(listeners))
                results = harness.run(resume=session.resume)
        except (Exception, KeyboardInterrupt, Terminated) as exc:
            if not session.opened:
                raise
            code, line = classify(exc)
            raise LhBenchError(f"{line} {RESUMABLE.format(out)}", code) from exc
        finally:
            for listener in listeners:
                listener.close()
    return results, run_dir.results_path


def _fan_out(listeners: list) -> Callable[[dict], None] | None:
    """One ``on_event`` that calls each listener in turn (None when there is none)."""
    if not listeners:
        return None

    def on_event(event: dict) -> None:
        for listener in listeners:
            listener(event)

    return on_event
