"""``lh-bench fewshot RUN --updates 10 50``: the paper's few-shot ablation on a finished run.

The learner's state at the end of the last task gets the run's few-shot round again with each number of updates
(:mod:`lh_bench.harness.few_shot_ablation`); the per-partner scores and the few-shot A_T per seed are printed and
written to ``RUN/few_shot_ablation.json``, which ``lh-bench report --findings`` reads ("50 few-shot updates help
much more than 10").
"""

from __future__ import annotations

import argparse
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "fewshot",
        help="the few-shot round of a finished run again with other numbers of updates",
        description="For each complete seed of RUN, give the learner's state at the end of the last task the "
        "run's few-shot round (fresh copy, burn-in games, U updates, evaluation on the run's deals) for each U of "
        "--updates; print the scores and the few-shot A_T per U and write RUN/few_shot_ablation.json.",
    )
    p.add_argument("run", metavar="RUN", help="a finished run directory (its checkpoints kept at task ends)")
    p.add_argument("--updates", nargs="+", type=int, default=[10, 50], metavar="U",
                   help="numbers of few-shot updates (default 10 50; 0 reproduces the zero-shot row)")  # fmt: skip
    p.add_argument("--seeds", nargs="+", type=int, default=None, metavar="S", help="only these seeds")
    p.add_argument("--device", default=None, help="device of the learner (default: the run's)")
    p.add_argument("--learner-arg", dest="learner_args", action="append", default=[], metavar="KEY=VALUE",
                   help="a learner argument over the run's (e.g. few_shot_lr=6.25e-5); needs --out, since the "
                   "round is then no longer the run's own")  # fmt: skip
    p.add_argument("--out", default=None, metavar="FILE",
                   help="write the ablation here instead of RUN/few_shot_ablation.json")  # fmt: skip
    p.add_argument("--force", action="store_true", help="replace an existing output file")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="torch threads (default LH_BENCH_TORCH_THREADS or 1; see docs/performance.md)")  # fmt: skip
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tabulate import tabulate

    from lh_bench.errors import LhBenchError
    from lh_bench.harness import threads
    from lh_bench.harness.few_shot_ablation import ablation_path, few_shot_ablation, write_ablation
    from lh_bench.harness.task_spec import parse_assignments

    learner_args = dict(parse_assignments(args.learner_args, "--learner-arg"))
    if learner_args and args.out is None:
        raise LhBenchError("--learner-arg changes the run's few-shot round: give --out FILE for its ablation", 2)
    ablation_path(args.run, args.force, args.out)  # refuse before playing the games, not after
    threads.configure(args.threads)
    ablation = few_shot_ablation(args.run, args.updates, args.seeds, args.device, learner_args)
    agents = ablation["agents"]
    rows = []
    for entry in ablation["per_seed"]:
        for u, row in entry["rows"].items():
            rows.append([entry["seed"], u, *row["mean"], row["few_shot_A"]])
        blank = [None] * len(agents)
        rows.append([entry["seed"], "run's own", *blank, entry["recorded_few_shot_A"]])
    print(tabulate(rows, headers=["seed", "updates", *agents, "few-shot A"], floatfmt=".3f", missingval=""))
    path = write_ablation(args.run, ablation, force=args.force, out=args.out)
    print(f"wrote {path}", file=sys.stderr)
    return 0
