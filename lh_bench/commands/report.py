"""``lh-bench report RUN_DIR...``: the paper's Table 1 and Table 2 (and its figures) from any runs.

Runs of the same task, budget and method (the learner's class name and optimizer) are pooled over their seeds;
a run directory may itself hold several seeds. Tables go to stdout or ``--out`` as Markdown, LaTeX (a complete
booktabs document; ``--fragment`` for the table environments only), CSV (one line per cell, raw numbers) or
HTML; ``--figures DIR`` also writes the figures (PNG and PDF). See docs/reports.md.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from lh_bench.errors import LhBenchError

SUFFIX_FORMATS = {".md": "md", ".markdown": "md", ".tex": "latex", ".csv": "csv", ".html": "html", ".htm": "html"}


def register(subparsers) -> None:
    p = subparsers.add_parser(
        "report",
        help="Table 1 / Table 2 and figures from run directories",
        description="Build the paper's Table 1 (A_T, F_T zero-/few-shot per method) and Table 2 (SP, Intra-CP, "
        "Inter-CP of the learner before/after) from run directories or results.json files, mean +- 95% CI over "
        "seeds; optionally the figures (Figure 3 panels, GIS per task, Figure 2 CP panels).",
    )
    p.add_argument("runs", nargs="+", metavar="RUN",
                   help="run directories, results.json files, folders of them or published:NAME")  # fmt: skip
    p.add_argument("--format", choices=("md", "latex", "csv", "html"), default=None,
                   help="output format (default: from the --out suffix, else md)")  # fmt: skip
    p.add_argument("--out", metavar="FILE", default=None, help="write the tables here (default stdout)")
    p.add_argument("--figures", metavar="DIR", default=None, help="also write the figures (PNG and PDF) into DIR")
    p.add_argument(
        "--tables", default="1,2",
        help="which tables, comma-separated: 1, 2, adapt (adaptation per task) (default 1,2; '' for none)",
    )  # fmt: skip
    p.add_argument("--digits", type=int, default=2, help="decimals in the tables (default 2)")
    p.add_argument("--a-metric", choices=("A", "current"), default="A",
                   help="A_T of Table 1: final average score over all partners (A, default) or the score with "
                   "the last partner (current, what the paper's notebook prints)")  # fmt: skip
    p.add_argument("--forgetting", choices=("F", "F_end_of_task"), default="F",
                   help="F_T reference: running max of earlier tasks (F, the paper's code) or the end-of-task "
                   "score")  # fmt: skip
    p.add_argument("--fragment", action="store_true", help="LaTeX: only the table environments, no document")
    p.add_argument("--smooth", type=int, default=1, metavar="N", help="moving average over N checkpoints in plots")
    p.add_argument("--title", default=None, help="document title (md, html, latex)")
    p.add_argument("--findings", action="store_true",
                   help="also the findings table: each finding of the paper tested on the runs (paper value, "
                   "lh-bench value with its CI over seeds, verdict)")  # fmt: skip
    p.add_argument("--rliable", action="store_true",
                   help="also the rliable aggregates: IQM, mean, median, optimality gap with stratified-bootstrap "
                   "CIs and the probability of improvement between methods (and, with --figures, performance "
                   "profiles); needs pip install -e '.[rliable]'")  # fmt: skip
    p.add_argument("--rliable-scores", default="final",
                   choices=("final", "final_few_shot", "end_of_task", "adaptation"),
                   help="the seeds x partners entries the rliable aggregates take (default final: the zero-shot "
                   "score with each partner after the last task, /25)")  # fmt: skip
    p.add_argument("--rliable-reps", type=int, default=2000, metavar="N", help="bootstrap resamples (default 2000)")
    p.set_defaults(func=run)


TABLES = ("1", "2", "adapt")


def _tables(spec: str) -> list[str]:
    out = []
    for part in (s.strip() for s in spec.split(",")):
        if not part:
            continue
        if part not in TABLES:
            raise LhBenchError(f"--tables: expected some of {', '.join(TABLES)}, got {part!r}", 2)
        out.append(part)
    return out


def run(args: argparse.Namespace) -> int:
    from lh_bench.reports.grouping import group_runs
    from lh_bench.reports.results_io import load_sources
    from lh_bench.reports.table_formats import render
    from lh_bench.reports.tables import adaptation_table, table1, table2

    if not 0 <= args.digits <= 8:
        raise LhBenchError(f"--digits must be in 0..8, got {args.digits}", 2)
    if args.smooth < 1:
        raise LhBenchError(f"--smooth must be >= 1, got {args.smooth}", 2)
    if args.rliable_reps < 100:
        raise LhBenchError(f"--rliable-reps must be >= 100, got {args.rliable_reps}", 2)
    which = _tables(args.tables)
    fmt = args.format or (SUFFIX_FORMATS.get(Path(args.out).suffix.lower(), "md") if args.out else "md")
    runs = load_sources(args.runs)
    for loaded in runs:
        if loaded.note():
            print(f"lh-bench: note: {loaded.note()}", file=sys.stderr)
    groups = group_runs(runs)
    for g in groups:
        if g.incomplete:
            print(
                f"lh-bench: warning: {g.label} on {g.task}: incomplete seeds {g.incomplete} left out", file=sys.stderr
            )
    if not any(g.n for g in groups):
        raise LhBenchError("no complete seed in the runs given; nothing to report", 2)
    groups = [g for g in groups if g.n]
    tables = []
    if "1" in which:
        tables.append(table1(groups, digits=args.digits, a_metric=args.a_metric, forgetting=args.forgetting))
    if "adapt" in which:
        tables.append(adaptation_table(groups, digits=args.digits))
    if "2" in which:
        tables.append(table2(groups, digits=args.digits))
    if args.findings:
        from lh_bench.reports.findings import findings_table

        tables += findings_table(groups, digits=max(args.digits, 3))
    if args.rliable:
        from lh_bench.reports import rliable_tables

        kw = {"scores": args.rliable_scores, "reps": args.rliable_reps}
        tables.append(rliable_tables.aggregate_table(groups, digits=max(args.digits, 3), **kw))
        tables += rliable_tables.improvement_table(groups, digits=args.digits, **kw)
    if tables:
        text = render(tables, fmt, title=args.title, standalone=not args.fragment)
        if args.out:
            out = Path(args.out)
            try:
                out.parent.mkdir(parents=True, exist_ok=True)
                out.write_text(text, encoding="utf-8")
            except OSError as exc:
                raise LhBenchError(f"{out}: cannot write ({exc.strerror or exc})", 2) from None
            print(f"tables: {out}", file=sys.stderr)
        else:
            sys.stdout.write(text)
    if args.figures:
        from lh_bench.reports.figures import write_figures

        files = write_figures(groups, args.figures, smooth_window=args.smooth)
        if args.rliable:
            import numpy as np

            from lh_bench.reports.figures import plot_performance_profiles
            from lh_bench.reports.rliable_tables import describe, performance_profiles

            taus = np.linspace(0.0, 1.0, 101) if args.rliable_scores != "adaptation" else np.linspace(-0.5, 1.5, 101)
            prof = performance_profiles(groups, taus, scores=args.rliable_scores, reps=args.rliable_reps)
            files += plot_performance_profiles(prof, taus, args.figures, f"profile_{args.rliable_scores}",
                                               f"tau: {describe(args.rliable_scores)}")  # fmt: skip
        print(f"figures: {len(files)} file(s) in {args.figures}", file=sys.stderr)
    return 0
