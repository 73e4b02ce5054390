"""``lh-bench eval AGENT``: an agent's cross-play row against the pool (or given partners), and its place there.

The games are those of the pool's cross-play matrix (:mod:`lh_bench.harness.agent_eval`): with the defaults
(500 games, seed 0) the row compares pair for pair with the shipped matrix, and the agent's mean is ranked among
the pool agents' means over the same partners.
"""

from __future__ import annotations

import argparse
import json
import sys

from lh_bench.errors import LhBenchError


def register(sub) -> None:
    p = sub.add_parser(
        "eval",
        help="an agent's cross-play row against the pool or given partners",
        description="Play AGENT greedily with every partner on the pool cross-play matrix's deals and print its "
        "row (mean score, s.e.m., perfect games), its self-play, and its place among the pool's agents by mean "
        "cross-play over the same partners (shipped matrix; with its 500 games and seed 0).",
    )
    p.add_argument("agent", metavar="AGENT", help="a pool id, R2D2 weights (.pt), MODULE:CLASS or FILE.py:CLASS")
    p.add_argument(
        "--against", nargs="+", default=["pool"], metavar="ID",
        help="partners: 'pool' (every pool agent, the default) and / or pool ids and code specs",
    )  # fmt: skip
    p.add_argument("--games", type=int, default=500, help="games per partner (default 500, the shipped matrix's)")
    p.add_argument("--seed", type=int, default=0, help="deal plan seed (default 0, the shipped matrix's)")
    p.add_argument("--out", metavar="FILE", help="also write the row and the summary to FILE (.json or .csv)")
    p.add_argument("--heatmap", metavar="PNG", help="the shipped matrix with AGENT's row added, ordered by family")
    p.add_argument("--device", default="cpu", help="device of learned agents (cpu)")
    p.add_argument("--threads", type=int, default=None, metavar="N",
                   help="torch threads (default LH_BENCH_TORCH_THREADS or 1; see docs/performance.md)")  # fmt: skip
    p.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from tabulate import tabulate

    from lh_bench.harness.agent_eval import cp_row, partner_ids, place_in_matrix
    from lh_bench.harness.pool.crossplay import load_default_cp

    if args.games < 2:
        raise LhBenchError(f"--games must be >= 2, got {args.games}", 2)
    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}", 2)
    from lh_bench.harness import threads

    threads.configure(args.threads)
    partners = [p for p in partner_ids(args.against) if p != args.agent]
    if not partners:
        raise LhBenchError(f"--against: no partner besides {args.agent} itself (its self-play is always played)", 2)
    shipped = load_default_cp()
    if args.heatmap and not set(shipped.ids) <= set(partners) | {args.agent}:
        missing = sorted(set(shipped.ids) - set(partners) - {args.agent})
        raise LhBenchError(f"--heatmap needs --against pool (no score with {', '.join(missing[:3])}, ...)", 2)
    rows = cp_row(args.agent, partners + [args.agent], games=args.games, seed=args.seed, device=args.device)
    sp = rows.pop()["mean"]
    comparable = (args.games, args.seed) == (shipped.games, shipped.seed)
    place = place_in_matrix(rows, shipped, exclude=args.agent) if comparable else None
    table = [[r["partner"], r["mean"], r["sem"], r["perfect_rate"]] for r in rows]
    print(f"{args.agent}: {len(rows)} partners, {args.games} games each (deal plan seed {args.seed})")
    print(tabulate(table, headers=["partner", "mean", "sem", "perfect"], floatfmt=".2f"))
    mean = sum(r["mean"] for r in rows) / len(rows) if rows else float("nan")
    print(f"self-play (two instances): {sp:.2f}; mean cross-play: {mean:.2f}")
    if place is not None:
        near = [f"{w} {t[0]} ({t[1]:.2f})" for w, t in (("below", place["above"]), ("above", place["below"])) if t]
        print(f"place among the pool by mean cross-play over the same {place['partners']} partners (shipped matrix): "
              f"{place['rank']} of {place['of']}" + (f", {' and '.join(near)}" if near else ""))  # fmt: skip
    elif not comparable:
        print(f"(no place in the shipped matrix: it was played with {shipped.games} games, seed {shipped.seed})")
    summary = {"agent": args.agent, "games": args.games, "seed": args.seed, "self_play": sp, "mean_cp": mean,
               "place": place, "rows": rows}  # fmt: skip
    if args.out:
        _write(args.out, summary)
    if args.heatmap:
        _heatmap(args.heatmap, args.agent, rows, sp, shipped)
    return 0


def _write(path: str, summary: dict) -> None:
    from lh_bench.files import atomic_write_text

    if path.endswith(".csv"):
        lines = ["partner,mean,sem,perfect_rate,games"]
        lines += [f"{r['partner']},{r['mean']:.4f},{r['sem']:.4f},{r['perfect_rate']:.4f},{r['games']}"
                  for r in summary["rows"]]  # fmt: skip
        lines.append(f"{summary['agent']},{summary['self_play']:.4f},,,{summary['games']}")
        text = "\n".join(lines) + "\n"
    else:
        text = json.dumps(summary, indent=2) + "\n"
    try:
        atomic_write_text(path, text)
    except OSError as exc:
        raise LhBenchError(f"{path}: cannot write ({exc.strerror or exc})", 2) from None
    print(f"wrote {path}", file=sys.stderr)


def _heatmap(path: str, agent: str, rows: list, sp: float, shipped) -> None:
    """The shipped matrix plus the agent (its row and column from ``rows``, the diagonal its self-play)."""
    import numpy as np

    from lh_bench.harness.pool import load_pool
    from lh_bench.reports.heatmap import plot_cp_heatmap

    scores = {r["partner"]: r["mean"] for r in rows}
    scores[agent] = sp  # a pool agent evaluated against the pool: its own row's diagonal
    n = len(shipped.ids)
    M = np.zeros((n + 1, n + 1))
    M[:n, :n] = shipped.mean
    M[n, :n] = M[:n, n] = [scores[i] for i in shipped.ids]
    M[n, n] = sp
    groups = {**load_pool().groups("family"), agent: "yours"}
    out = plot_cp_heatmap(M, [*shipped.ids, agent], groups, path, title=f"cross-play with {agent}")
    print(f"wrote {out}", file=sys.stderr)
