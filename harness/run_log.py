"""A run's metrics as a table: ``metrics.csv`` (always) and TensorBoard scalars (``--log tensorboard``).

Both come from the harness's events (``events.jsonl``; docs/run-directory.md). ``metrics.csv`` is one row per
value, in long form::

    seed,task,partner,epoch,global_epoch,phase,agent,metric,value

- ``phase`` ``train``, one row per training epoch and value: ``train_score`` (mean score of the epoch's training
  games), ``seconds``, and every diagnostic the learner's ``train`` returned (``loss``, ...), ``agent`` the
  task's partner;
- ``phase`` ``zero_shot`` / ``few_shot``, one row per evaluation and evaluation agent (the partners, then
  ``initial_self``): ``metric`` ``score``, the mean score (0..25);
- ``phase`` ``held_out``, at each task's end, one row per held-out agent (both lists): the zero-shot score.

``task`` counts from 1, ``epoch`` within the task, ``global_epoch`` over the run. The file is rewritten from
``events.jsonl`` after every checkpoint and at the end, so after ``--resume`` it never holds work that was
redone. The final metrics (A, F, GIS, SP, ...) are in ``results.json``.
"""

from __future__ import annotations

import csv
import hashlib
import io
import os
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lh_bench.errors import LhBenchError
from lh_bench.files import atomic_write_text

COLUMNS = ("seed", "task", "partner", "epoch", "global_epoch", "phase", "agent", "metric", "value")
LOGGERS = ("tensorboard", "wandb")


def metric_rows(events: Iterable[dict], partners: Sequence[str], epochs: int) -> list[tuple]:
    """The rows of ``metrics.csv`` (:data:`COLUMNS`) for these events (see the module docstring)."""
    rows = []
    for ev in events:
        kind = ev.get("event")
        if kind not in ("epoch", "evaluation"):
            continue
        k, e = int(ev["task"]), int(ev["epoch"])
        head = (ev.get("seed"), k + 1, partners[k] if k < len(partners) else None, e, k * epochs + e)
        if kind == "epoch":
            values = {"train_score": ev.get("train_score"), "seconds": ev.get("seconds"), **ev.get("diagnostics", {})}
            rows += [(*head, "train", head[2], name, v) for name, v in values.items()]
            continue
        for phase in ("zero_shot", "few_shot"):
            for agent, v in zip(ev.get("agents") or [], ev.get(phase) or []):
                rows.append((*head, phase, agent, "score", v))
        rows += [(*head, "held_out", agent, "score", v) for agent, v in (ev.get("held_out") or {}).items()]
    return rows


def write_metrics_csv(run_dir: Any, partners: Sequence[str], epochs: int) -> Path:
    """Rewrite ``metrics.csv`` in ``run_dir`` (a :class:`~lh_bench.harness.run_dir.RunDir`) from its events."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(COLUMNS)
    for row in metric_rows(run_dir.events.read(), partners, epochs):
        writer.writerow(["" if v is None else v for v in row])
    path = run_dir.path / "metrics.csv"
    atomic_write_text(path, buf.getvalue())
    return path


def check_loggers(names: Sequence[str]) -> None:
    """One line (exit 2) for an unknown logger; one (exit 2) naming the package to install for a missing one."""
    for name in names:
        if name not in LOGGERS:
            raise LhBenchError(f"--log {name!r}: unknown logger (expected one of {', '.join(LOGGERS)})", 2)
        if name == "tensorboard":
            try:
                import tensorboard  # noqa: F401
            except ImportError:
                raise LhBenchError(
                    "--log tensorboard needs the tensorboard package: pip install 'lh-bench[tensorboard]'", 2
                ) from None
        if name == "wandb":
            try:
                import wandb  # noqa: F401
            except ImportError:
                raise LhBenchError("--log wandb needs the wandb package: pip install 'lh-bench[wandb]'", 2) from None


def scalar_tag(phase: str, agent: str, metric: str) -> str:
    """The logger key of a ``metrics.csv`` row: ``train/<metric>``, else ``<phase>/<agent>`` (``zero_shot``,
    ``few_shot``, ``held_out``)."""
    return f"train/{metric}" if phase == "train" else f"{phase}/{agent}"


class TensorBoardLog:
    """Writes the events' values as TensorBoard scalars under ``DIR/tensorboard/seed<S>``, step = the global epoch:
    ``train/<metric>`` and ``zero_shot/<agent>``, ``few_shot/<agent>`` (the rows of ``metrics.csv``).

    Each seed's writer opens at the first step this process logs and purges what an earlier process wrote from
    that step on (``SummaryWriter(purge_step=...)``): after ``--resume`` the epochs redone since the last
    checkpoint are shown once, not twice."""

    def __init__(self, path: Path, partners: Sequence[str], epochs: int):
        self.path, self.partners, self.epochs = Path(path), list(partners), int(epochs)
        self.writers: dict = {}

    def __call__(self, event: dict) -> None:
        for seed, _, _, _, step, phase, agent, metric, value in metric_rows([event], self.partners, self.epochs):
            if value is None:
                continue
            self._writer(seed, step).add_scalar(scalar_tag(phase, agent, metric), float(value), step)

    def _writer(self, seed: Any, step: int):
        if seed not in self.writers:
            from torch.utils.tensorboard import SummaryWriter

            self.writers[seed] = SummaryWriter(str(self.path / "tensorboard" / f"seed{seed}"), purge_step=int(step))
        return self.writers[seed]

    def close(self) -> None:
        for w in self.writers.values():
            w.close()


class WandbLog:
    """Logs the values of ``metrics.csv`` to Weights & Biases: one W&B run per seed (id ``<run dir>-seed<S>``,
    group = the run directory's name, ``config`` = task, agent, budget and seed), the same keys as
    :class:`TensorBoardLog` (``train/<metric>``, ``zero_shot/<agent>``, ...) at step = the global epoch. The W&B
    run's files go under ``DIR/wandb``; project and mode come from W&B's own settings (``WANDB_PROJECT``, default
    ``lh-bench``; ``WANDB_MODE=offline`` to log without an account). After ``--resume`` the W&B run with the same
    id is continued; W&B ignores the steps it has already seen, so the epochs redone since the last checkpoint
    keep their first values there (metrics.csv holds the redone ones). The id also holds a hash of the run
    directory's absolute path."""

    def __init__(self, path: Path, partners: Sequence[str], epochs: int, config: Mapping[str, Any] | None = None):
        self.path, self.partners, self.epochs = Path(path), list(partners), int(epochs)
        self.config = dict(config or {})
        self.runs: dict = {}
        self.active: Any = None

    def __call__(self, event: dict) -> None:
        by_step: dict[tuple, dict[str, float]] = {}
        for seed, _, _, _, step, phase, agent, metric, value in metric_rows([event], self.partners, self.epochs):
            if value is not None:
                by_step.setdefault((seed, int(step)), {})[scalar_tag(phase, agent, metric)] = float(value)
        for (seed, step), values in by_step.items():
            self._run(seed).log(values, step=step)

    def _run(self, seed: Any):
        if seed not in self.runs:
            import wandb

            if self.active is not None:  # seeds run one after the other: one W&B run at a time
                self.active.finish()
            (self.path / "wandb").mkdir(parents=True, exist_ok=True)
            name = f"{self.path.name}-seed{seed}"
            self.runs[seed] = wandb.init(
                project=os.environ.get("WANDB_PROJECT") or "lh-bench", id=_wandb_id(self.path, seed), name=name,
                group=self.path.name, dir=str(self.path), config={**self.config, "seed": seed}, resume="allow",
                reinit=True,
            )  # fmt: skip
            self.active = self.runs[seed]
        return self.runs[seed]

    def close(self) -> None:
        if self.active is not None:
            self.active.finish()
            self.active = None


def _wandb_id(path: Path, seed: Any) -> str:
    """The W&B run id of one seed of a run directory: its name, the seed and a hash of its absolute path (two
    runs called ``run`` in different folders stay apart); letters, digits, ``-`` and ``_`` only, as W&B wants."""
    digest = hashlib.sha256(str(Path(path).resolve()).encode()).hexdigest()[:10]
    return re.sub(r"[^A-Za-z0-9_-]+", "-", f"{Path(path).name[:80]}-seed{seed}-{digest}")
