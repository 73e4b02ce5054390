"""``lh-bench run TASK --agent MODULE:CLASS``: continual training of a learner on a task spec.

The run itself is :func:`lh_bench.harness.run_task.run_task` (which ``lh_bench.run`` calls too). It writes a run
directory (:mod:`lh_bench.harness.run_dir`): resolved spec, manifest, events, metrics, checkpoints and
``results.json``. Before anything is written, everything that can be checked is (the task, the code it names,
the budget's loops and memory, the device, every agent built once: :mod:`lh_bench.harness.preflight`); a
non-empty folder that is not a run is never written to; a run directory is locked while a process works in it
(:mod:`lh_bench.harness.run_session`). ``--resume`` continues a run that was stopped at any moment (even
``kill -9``) from its last checkpoint and ends with the same results as an uninterrupted run. Every failure is
one line with an exit code of :mod:`lh_bench.exit_codes`; after the directory exists it says the run is
resumable, and ``results.json`` says ``failed`` or ``interrupted``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "run",
        help="continual training of a learner on a task",
        description="Train a learner continually with the task's partners (one task each, in order), evaluating "
        "zero-shot and few-shot against every partner and the learner's initial self, and the held-out agents at "
        "the end of each task. Exit 0 on success, 1 when an agent misbehaves, 2 on bad input, 3 when the machine "
        "cannot (disk, memory, device); see docs/errors.md.",
    )
    p.add_argument("task", metavar="TASK", help="task spec file, or a shipped task's name (lh-bench tasks list)")
    p.add_argument("--agent", required=True, metavar="MODULE:CLASS", help="the learner (MODULE:CLASS or FILE.py:CLASS)")
    p.add_argument(
        "--budget", default="smoke", choices=("smoke", "small", "lite", "paper"), help="compute preset (smoke)"
    )
    seeds = p.add_mutually_exclusive_group()
    seeds.add_argument("--seed", type=int, default=None, help="run this training seed only (default: budget's runs)")
    seeds.add_argument(
        "--seeds", nargs="+", default=None, metavar="S",
        help="run these training seeds in one run directory: numbers or ranges A-B (e.g. --seeds 1 2 3, --seeds 1-5)",
    )  # fmt: skip
    p.add_argument(
        "--set", dest="overrides", action="append", default=[], metavar="KEY.PATH=VALUE",
        help="set a task field before the task is checked, the value read as YAML (--set evaluation.games=100, "
        "--set budgets.smoke.num_envs=8); budget.KEY sets KEY of the chosen --budget. Repeatable",
    )  # fmt: skip
    p.add_argument(
        "--learner-arg", dest="learner_args", action="append", default=[], metavar="KEY=VALUE",
        help="a keyword for the learner's constructor, the value read as YAML (--learner-arg hidden=128). Repeatable",
    )  # fmt: skip
    p.add_argument(
        "--log", default="", metavar="LOGGERS",
        help="extra loggers, comma-separated: tensorboard, wandb (each needs its package; W&B reads WANDB_PROJECT "
        "and WANDB_MODE); metrics.csv is always written",
    )  # fmt: skip
    p.add_argument("--out", default=None, metavar="DIR", help="run directory (default runs/TASK-BUDGET-SEEDS)")
    p.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    p.add_argument("--device", default="cpu", help="device handed to the learner and learned partners (cpu)")
    p.add_argument(
        "--timeout",
        type=float,
        default=None,
        metavar="S",
        help="fail any single call into user code (the learner, its constructor, code partners) that takes over "
        "S seconds; a call that ignores the limit is ended by a watchdog",
    )
    p.add_argument(
        "--allow-code", action="store_true",
        help="run code (MODULE:CLASS or FILE.py:CLASS partners, held-out agents) that the task file names",
    )  # fmt: skip
    p.add_argument(
        "--keep-checkpoints", default="task_ends", choices=("all", "task_ends", "last"),
        help="numbered checkpoints to keep: all, those at task ends plus the latest (default), or the latest",
    )  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no progress display on stderr")
    add_threads_argument(p)
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lh_bench.harness.run_task import RunRequest, run_task
    from lh_bench.harness.task_spec import parse_assignments

    request = RunRequest(
        task=args.task, agent=args.agent, budget=args.budget, out=args.out, resume=args.resume, device=args.device,
        seeds=parse_seeds(args.seeds) if args.seeds is not None else None if args.seed is None else [args.seed],
        timeout=args.timeout, allow_code=args.allow_code, keep_checkpoints=args.keep_checkpoints,
        overrides=parse_assignments(args.overrides, "--set"),
        learner_args=dict(parse_assignments(args.learner_args, "--learner-arg")),
        loggers=[n.strip() for n in args.log.split(",") if n.strip()], threads=args.threads,
    )  # fmt: skip
    results, path = run_task(request, progress=None if args.quiet else Progress)
    print(summary(results, path))
    return 0


def add_threads_argument(p: argparse.ArgumentParser) -> None:
    """``--threads N``: torch's intra-op threads for the learner and learned agents (lh_bench.harness.threads)."""
    p.add_argument(
        "--threads", type=int, default=None, metavar="N",
        help="torch threads for learners and learned agents (default LH_BENCH_TORCH_THREADS or 1; Numba keeps its "
        "own); see docs/performance.md",
    )  # fmt: skip


def parse_seeds(items: list[str]) -> list[int]:
    """``--seeds`` items (``N`` or an inclusive range ``A-B``) as a list of distinct seeds, in order."""
    out: list[int] = []
    for item in items:
        lo, dash, hi = item.partition("-")
        try:
            values = range(int(lo), int(hi) + 1) if dash else [int(item)]
        except ValueError:
            raise LhBenchError(f"--seeds {item!r}: expected a number or a range A-B", 2) from None
        if dash and not values:
            raise LhBenchError(f"--seeds {item!r}: an empty range (A must be <= B)", 2)
        for v in values:
            if v in out:
                raise LhBenchError(f"--seeds: seed {v} is given twice", 2)
            out.append(v)
    return out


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
    lines += partner_lines(results)
    return "\n".join(lines)


def partner_lines(results: dict) -> list[str]:
    """The learner's zero-shot score (points, mean over complete seeds) with each partner: before training, at the
    end of that partner's task and after the last task, beside the partner's own self-play."""
    seeds = [r for r in results.get("per_seed", []) if r.get("complete") and r.get("adaptation")]
    if not seeds:
        return []
    partners = list(results["partners"])

    def mean(values: list) -> str:
        vals = [v for v in values if v is not None]
        return f"{sum(vals) / len(vals):6.2f}" if vals else "     -"

    width = max(len("partner"), *(len(p) for p in partners))
    out = [f"{'partner':<{width}}  before  end of task  after all  partner SP"]
    for k, pid in enumerate(partners):
        before = [r["adaptation"]["before"][k] for r in seeds]
        end = [r["adaptation"]["end_of_task"][k] for r in seeds]
        after = [r["zero_shot"]["mean"][-1][k] if r["zero_shot"]["mean"] else None for r in seeds]
        sp = [r["adaptation"]["partner_sp"][k] for r in seeds]
        out.append(f"{pid:<{width}}  {mean(before)}  {mean(end)}       {mean(after)}     {mean(sp)}")
    return out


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
