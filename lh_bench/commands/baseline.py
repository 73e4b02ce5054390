"""``lh-bench baseline update|check``: the committed smoke-suite results (``lh_bench/baselines/``).

``update`` re-runs the suite (``lh_bench/baselines/suite.yaml``) and overwrites the committed results: do it on
purpose, after a change that is meant to alter scores, and commit the result. ``check`` re-runs the suite into
a temporary folder and compares it with the committed results; exit 1 when scores changed (exactly, on the
machine the baseline was made on, else beyond the statistical tolerance). See docs/reports.md.
"""

from __future__ import annotations

import argparse
import sys


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "baseline",
        help="regenerate or check the committed smoke-suite baselines",
        description="The smoke suite's committed results in lh_bench/baselines/: 'update' regenerates them, "
        "'check' re-runs the suite and fails (exit 1) when the scores differ from them.",
    )
    sub = p.add_subparsers(dest="baseline_command", metavar="ACTION", required=True)
    up = sub.add_parser("update", help="re-run the suite and overwrite the committed results")
    up.add_argument("--dir", default=None, help="baseline folder (default: the package's lh_bench/baselines)")
    up.add_argument("--agents", nargs="+", default=None, metavar="MODULE:CLASS", help="only these learners")
    up.set_defaults(func=run_update)
    ck = sub.add_parser("check", help="re-run the suite and compare it with the committed results")
    ck.add_argument("--dir", default=None, help="baseline folder (default: the package's lh_bench/baselines)")
    ck.add_argument("--mode", choices=("auto", "exact", "stat"), default="auto",
                    help="exact: per-seed scores must match; stat: two-sided statistical tolerance only; auto "
                    "(default): exact on the machine fingerprint the baseline was made with, else stat")  # fmt: skip
    ck.add_argument("--keep", default=None, metavar="DIR", help="keep the new runs in DIR (default: a temp dir)")
    ck.add_argument("--failures-only", action="store_true", help="list only the failing metrics")
    ck.set_defaults(func=run_check)


def run_update(args: argparse.Namespace) -> int:
    from lh_bench.regression import update

    stored = update(args.dir, args.agents)
    for path in stored:
        print(f"updated: {path}")
    print("commit lh_bench/baselines/ to make these the new baseline")
    return 0


def run_check(args: argparse.Namespace) -> int:
    from lh_bench.regression import check
    from lh_bench.reports.compare import render_comparison

    res = check(args.dir, args.mode, args.keep)
    print(f"baseline check: mode {res.mode} ({res.reason})")
    sys.stdout.write(render_comparison(res.comparison, "failures" if args.failures_only else "all"))
    if res.comparison.failed:
        print("scores differ from the committed baseline: fix the change, or regenerate on purpose with "
              "'lh-bench baseline update' and commit lh_bench/baselines/", file=sys.stderr)  # fmt: skip
    return 1 if res.comparison.failed else 0
