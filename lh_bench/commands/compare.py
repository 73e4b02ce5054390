"""``lh-bench compare NEW BASELINE``: fail (exit 1) when NEW's scores regress beyond a seed-aware tolerance.

NEW and BASELINE are run directories, results.json files or folders of them. For every metric:
``regressed`` if the new mean is worse than the baseline mean by more than ``max(abs_tol, k * sqrt(se_b^2 +
se_n^2))`` (standard errors over seeds); the exact rule is in :mod:`lh_bench.reports.compare` and
docs/reports.md. Exit 0 when nothing regressed, 1 otherwise, 2 on bad input.
"""

from __future__ import annotations

import argparse
import sys

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    from lh_bench.reports.tolerance import DEFAULT_ABS_TOL, DEFAULT_EXACT_TOL, DEFAULT_K

    p = subparsers.add_parser(
        "compare",
        help="score-regression check of new runs against baseline runs",
        description="Compare the final metrics of NEW against BASELINE (run directories, results.json files or "
        "folders of them, grouped by task, budget and method). A metric regresses when NEW's mean over seeds is "
        "worse than BASELINE's by more than max(abs_tol, k * combined standard error over seeds). Exit 1 on any "
        "regression (or, with --two-sided, any change beyond tolerance; with --exact, any per-seed difference).",
    )
    p.add_argument("new", metavar="NEW", help="the runs to check")
    p.add_argument("baseline", metavar="BASELINE", help="the reference runs (or published:NAME, shipped results)")
    p.add_argument("--metrics", nargs="+", default=None, metavar="KEY",
                   help="final metrics to compare (names or fnmatch patterns, e.g. 'zero_shot.*', or 'all'; "
                   "default: A, F, FT, current zero-/few-shot, GIS, learner SP/Intra-CP/Inter-CP after)")  # fmt: skip
    p.add_argument("--tolerance", nargs="+", default=None, metavar="TOL",
                   help=f"absolute tolerance in /25 units: a number for every metric and/or KEY=NUMBER for one "
                   f"metric or pattern (default {DEFAULT_ABS_TOL})")  # fmt: skip
    p.add_argument("--k", type=float, default=DEFAULT_K,
                   help=f"standard errors of the seed variance allowed (default {DEFAULT_K})")  # fmt: skip
    p.add_argument("--two-sided", action="store_true", help="also fail when a metric improves beyond tolerance")
    p.add_argument("--exact", action="store_true", help="also fail on any per-seed score difference (same seeds)")
    p.add_argument("--exact-tol", type=float, default=DEFAULT_EXACT_TOL, help="tolerance of --exact")
    p.add_argument("--failures-only", action="store_true", help="list only the failing metrics")
    p.add_argument("--force", action="store_true", help="compare runs of different tasks or budgets all the same")
    p.set_defaults(func=run)


def parse_tolerance(items: list[str] | None):
    """(abs_tol or None, {pattern: tol}) from ``--tolerance`` items."""
    default, per = None, {}
    for item in items or []:
        key, eq, val = item.partition("=")
        try:
            num = float(val if eq else key)
        except ValueError:
            raise LhBenchError(f"--tolerance: expected NUMBER or KEY=NUMBER, got {item!r}", 2) from None
        if not num >= 0:
            raise LhBenchError(f"--tolerance: must be >= 0, got {item!r}", 2)
        if eq:
            per[key] = num
        else:
            default = num
    return default, per


def run(args: argparse.Namespace) -> int:
    from lh_bench.reports.compare import compare_groups, render_comparison
    from lh_bench.reports.grouping import group_runs
    from lh_bench.reports.results_io import load_sources
    from lh_bench.reports.tolerance import DEFAULT_ABS_TOL, Tolerance

    if not args.k >= 0:
        raise LhBenchError(f"--k must be >= 0, got {args.k}", 2)
    default, per = parse_tolerance(args.tolerance)
    tol = Tolerance(DEFAULT_ABS_TOL if default is None else default, args.k, per)
    new_runs, base_runs = load_sources([args.new]), load_sources([args.baseline])
    for loaded in new_runs + base_runs:
        if loaded.note():
            print(f"lh-bench: note: {loaded.note()}", file=sys.stderr)
    new, base = group_runs(new_runs), group_runs(base_runs)
    cmp = compare_groups(new, base, args.metrics, tol, two_sided=args.two_sided, exact=args.exact,
                         exact_tol=args.exact_tol, force=args.force)  # fmt: skip
    sys.stdout.write(render_comparison(cmp, "failures" if args.failures_only else "all"))
    return 1 if cmp.failed else 0
