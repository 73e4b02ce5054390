"""``lh-bench sweep SWEEP.yaml``: a grid of continual-training runs (tasks x agents x seeds x budgets).

Every cell runs in ``OUT/cells/<content hash>/`` through the executor seam (``--backend local|ray``); finished
cells are skipped and unfinished ones resumed, so rerunning a sweep continues it; a cell that another process is
running (``busy``) is left to it. Exit 0 when no cell failed, 1 when some failed (their one-line errors are in the
table), 2 on bad input.
"""

from __future__ import annotations

import sys
from pathlib import Path

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    from lh_bench.harness.executor import add_executor_arguments

    p = subparsers.add_parser(
        "sweep",
        help="run a grid of tasks x agents x seeds x budgets, resumable, locally or on Ray",
        description="Run every cell of a sweep file (see lh_bench.harness.sweep) in OUT/cells/<hash>/, skipping "
        "finished cells, and print a summary table (zero-shot A and F per cell).",
    )
    p.add_argument("sweep", metavar="SWEEP.yaml", help="sweep file")
    p.add_argument("--out", default=None, metavar="DIR", help="sweep directory (default sweeps/<file stem>)")
    add_executor_arguments(p)
    p.add_argument("--dry-run", action="store_true", help="list the cells and their status; run nothing")
    p.add_argument("--allow-code", action="store_true",
                   help="run learners and partners given as code that is not lh-bench's own")  # fmt: skip
    p.add_argument("--quiet", action="store_true", help="no per-cell lines on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    from tabulate import tabulate

    from lh_bench.harness import sweep as sw
    from lh_bench.harness.executor import executor_from_args
    from lh_bench.harness.task_spec import TaskSpecError

    spec = sw.load_sweep(args.sweep)
    problems = sw.code_problems(spec, args.allow_code)
    if problems:
        raise TaskSpecError(problems)
    out = Path(args.out) if args.out else Path("sweeps") / Path(args.sweep).stem
    cells = sw.expand(spec, out)
    if args.dry_run:
        outcomes = [{"status": "done" if sw.cell_results(c.dir) else "todo"} for c in cells]
        print(tabulate(sw.summary_rows(cells, outcomes), headers=sw.SUMMARY_HEADERS, floatfmt=".3f"))
        return 0
    todo = sum(sw.cell_results(c.dir) is None for c in cells)
    if not args.quiet:
        print(f"sweep {args.sweep}: {len(cells)} cells, {todo} to run, backend {args.backend}", file=sys.stderr)
    count = [0]

    def show(cell, outcome) -> None:
        count[0] += 1
        if not args.quiet:
            extra = f" ({outcome['error']})" if outcome.get("error") else ""
            print(f"[{count[0]}/{len(cells)}] {cell.key[:12]} {outcome['status']}{extra}", file=sys.stderr)

    if args.workers is None and args.backend == "local":
        args.workers = max(1, min(todo, _cores()))
    executor = executor_from_args(args, device=spec.device) if todo else None
    from concurrent.futures.process import BrokenProcessPool

    try:
        outcomes = sw.run_sweep(cells, executor, out, on_result=show)
    except BrokenProcessPool as exc:
        raise LhBenchError(f"a worker process died ({exc}); rerun the sweep to resume its unfinished cells", 1) from exc
    finally:
        if executor is not None:
            executor.close()
    print(tabulate(sw.summary_rows(cells, outcomes), headers=sw.SUMMARY_HEADERS, floatfmt=".3f"))
    failed = [o for o in outcomes if o["status"] == "failed"]
    busy = [o for o in outcomes if o["status"] == "busy"]
    complete = sum(o["status"] in ("cached", "done") for o in outcomes)
    print(f"{complete}/{len(cells)} cells complete in {out}")
    if busy:
        print(f"{len(busy)} cell(s) running in another process, not run here; rerun the sweep after they end")
    if failed:
        raise LhBenchError(f"{len(failed)} cell(s) failed; rerun the sweep to resume them", 1)
    return 0


def _cores() -> int:
    import os

    return os.cpu_count() or 1
