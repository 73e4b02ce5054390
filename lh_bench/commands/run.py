"""``lh-bench run TASK.yaml --agent MODULE:CLASS``: continual training of a learner on a task spec.

Writes a run directory (:mod:`lh_bench.harness.run_dir`): resolved spec, manifest, events, checkpoints and
``results.json``. ``--resume`` continues a run that was stopped at any moment (even ``kill -9``) from its last
checkpoint and ends with the same results as an uninterrupted run. A learner that misbehaves stops the run with
one line naming the agent, the task and the step (exit code 1); the directory stays resumable.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="continual training of a learner on a task",
        description="Train a learner continually with the task's partners (one task each, in order), evaluating "
        "zero-shot and few-shot against every partner and the learner's initial self, and the held-out agents at "
        "the end of each task. Exit 0 on success, 1 when an agent misbehaves, 2 on bad input.",
    )
    p.add_argument("task", metavar="TASK.yaml", help="task spec file")
    p.add_argument("--agent", required=True, metavar="MODULE:CLASS", help="the learner (MODULE:CLASS or FILE.py:CLASS)")
    p.add_argument("--budget", default="smoke", choices=("smoke", "small", "paper"), help="compute preset (smoke)")
    p.add_argument("--seed", type=int, default=None, help="run this training seed only (default: the budget's runs)")
    p.add_argument("--out", default=None, metavar="DIR", help="run directory (default runs/TASK-BUDGET-SEEDS)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--device", default="cpu", help="device handed to the learner and learned partners (cpu)")
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="S",
        help="fail any single call into the learner that takes over S seconds",
    )
    p.add_argument(
        "--keep-checkpoints", default="task_ends", choices=("all", "task_ends", "last"),
        help="numbered checkpoints to keep: all, those at task ends plus the latest (default), or the latest",
    )  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress display on stderr")
    p.set_defaults(func=run)


def _known_agents():
    """Accept MODULE:CLASS / FILE.py:CLASS agents and the pool's ids."""
    from lh_bench.harness.pool import load_pool

    ids = frozenset(load_pool().ids)
    return lambda agent: ":" in agent or agent in ids


def run(args: argparse.Namespace) -> int:
    from lh_bench.harness.continual import ContinualHarness, RunSettings
    from lh_bench.harness.play import AgentError
    from lh_bench.harness.run_dir import RunDir, build_manifest
    from lh_bench.harness.task_spec import load_task

    if args.seed is not None and args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}", 2)
    if args.timeout is not None and not args.timeout > 0:
        raise LhBenchError(f"--timeout must be > 0 seconds, got {args.timeout}", 2)
    spec = load_task(args.task, known_agents=_known_agents())
    budget = spec.budget(args.budget)
    seeds = [args.seed] if args.seed is not None else list(spec.seeds.train[: budget.runs])
    out = Path(args.out) if args.out else Path("runs") / f"{spec.id}-{budget.name}-{'-'.join(map(str, seeds))}"
    run_dir = RunDir(out)
    resolved = spec.resolved()
    identity = {"task": spec.id, "agent": args.agent, "budget": budget.name, "seeds": seeds}
    if args.resume:
        manifest = run_dir.open()
        stored = {k: manifest.get(k) for k in identity}
        if stored != identity or run_dir.read_spec() != resolved:
            diff = [k for k in identity if stored[k] != identity[k]] or ["the resolved task spec"]
            raise LhBenchError(f"{out}: --resume with a different {', '.join(diff)} than the run it holds", 2)
        manifest["resumes"].append({"time": time.time(), "command_line": list(sys.argv)})
        run_dir.write_manifest(manifest)
    else:
        if run_dir.exists():
            raise LhBenchError(f"{out} already holds a run; add --resume to continue it or choose another --out", 2)
        manifest = build_manifest(
            **identity,
            task_file=str(Path(args.task).resolve()),
            task_sha256=spec.source_sha256,
            eval_seed=spec.seeds.eval,
            device=args.device,
            timeout=args.timeout,
            created=time.time(),
        )
        run_dir.create(resolved, manifest)
    settings = RunSettings(
        spec=spec, budget=budget, agent=args.agent, seeds=seeds, device=args.device, timeout=args.timeout,
        keep_checkpoints=args.keep_checkpoints,
    )  # fmt: skip
    progress = None if args.quiet else Progress(len(seeds), len(spec.partners), budget.epochs_per_task)
    harness = ContinualHarness(settings, run_dir, on_event=progress)
    try:
        results = harness.run(resume=args.resume)
    except AgentError as exc:
        run_dir.events.append({"event": "error", "message": str(exc), "time": round(time.time(), 3)})
        raise LhBenchError(f"{exc} (run directory {out} is resumable with --resume)", exc.exit_code) from exc
    finally:
        if progress:
            progress.close()
    print(summary(results, run_dir.results_path))
    return 0


def summary(results: dict, path: Path) -> str:
    """A few lines: where the results are and the final metrics (mean over seeds, / 25)."""
    fin = results["aggregate"]["final"]

    def show(key: str) -> str:
        v = fin.get(key, {}).get("mean")
        return "-" if v is None else f"{v:.3f}"

    lines = [
        f"results: {path}",
        f"task {results['task']['id']}, budget {results['budget']['name']}, seeds {results['seeds']}",
        "zero-shot  A {}  F {}  FT {}  current {}".format(
            *(show(f"zero_shot.{k}") for k in ("A", "F", "FT", "current"))
        ),
    ]
    if "few_shot.A" in fin:
        lines.append(
            "few-shot   A {}  F {}  FT {}  current {}".format(
                *(show(f"few_shot.{k}") for k in ("A", "F", "FT", "current"))
            )
        )
    lines.append(
        f"GIS {show('gis.intended')}  SP {show('learner_cp.before.sp')} -> {show('learner_cp.after.sp')}  "
        f"Inter-CP {show('learner_cp.before.inter_cp')} -> {show('learner_cp.after.inter_cp')}"
    )
    return "\n".join(lines)


class Progress:
    """Progress on stderr from harness events: a ``tqdm`` bar over every epoch of the run (on a terminal), a line
    per task start and resume, and a line per evaluation with the zero-shot scores."""

    def __init__(self, seeds: int, tasks: int, epochs: int, stream=None):
        from tqdm import tqdm

        self.stream = stream or sys.stderr
        self.seeds, self.tasks, self.epochs = seeds, tasks, epochs
        self.seed_index = 0
        self.bar = tqdm(total=seeds * tasks * epochs, unit="epoch", file=self.stream, dynamic_ncols=True,
                        disable=None, leave=False)  # fmt: skip
        self.write = tqdm.write

    def __call__(self, event: dict) -> None:
        kind = event.get("event")
        if kind == "seed_start":
            self.seed_index = int(event.get("index", 0))
        elif kind == "resume":
            self._line(f"resumed from {event.get('checkpoint')}")
        elif kind == "task_start":
            self._line(f"seed {event.get('seed')}: task {event['task'] + 1}/{self.tasks} with {event['partner']}")
        elif kind == "epoch":
            k, e = int(event["task"]), int(event["epoch"])
            self.bar.n = (self.seed_index * self.tasks + k) * self.epochs + e
            self.bar.set_description(f"seed {self.seed_index + 1}/{self.seeds} task {k + 1}/{self.tasks}", False)
            self.bar.refresh()
        elif kind == "evaluation":
            zs = ", ".join(f"{v:.2f}" for v in event.get("zero_shot") or [])
            self._line(f"  task {event['task'] + 1} epoch {event['epoch']}: zero-shot [{zs}]")

    def _line(self, text: str) -> None:
        self.write(text, file=self.stream)

    def close(self) -> None:
        self.bar.close()
