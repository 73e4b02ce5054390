"""``lh-bench rule-agents``: list the rule-based partners, measure their self-play, cross-play structure and speed."""

from __future__ import annotations

import json
import time

from lh_bench.errors import LhBenchError

POOL_CHOICES = ("shipped", "v1", "graded", "proposed")
POOL_HELP = (
    "shipped: the rule agents of the default pool, the graded ring + 5 Walton-Rivers agents (default; 'proposed' "
    "is the same); v1: the 64 agents of pool version 1 (8 convention families + the Walton-Rivers family); "
    "graded: the graded ring agents"
)


def register(sub) -> None:
    p = sub.add_parser("rule-agents", help="the rule-based partners: list, selfplay, crossplay, bench")
    what = p.add_subparsers(dest="rule_what", metavar="WHAT", required=True)

    q = what.add_parser("list", help="every registered rule agent with its family and description")
    q.add_argument("--pool", choices=POOL_CHOICES, default="shipped", help=POOL_HELP)
    q.set_defaults(func=cmd_list)

    q = what.add_parser("selfplay", help="mean self-play score (± s.e.m.) and bomb-out rate of each agent")
    _selection(q)
    q.add_argument("--games", type=int, default=1000, help="games per agent (default 1000)")
    q.add_argument("--seed", type=int, default=0, help="first deck seed (games use seed, seed+1, ...)")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=cmd_selfplay)

    q = what.add_parser("crossplay", help="family-block cross-play table and SP / intra / inter summary")
    _selection(q)
    q.add_argument("--games", type=int, default=50, help="games per pair (default 50)")
    q.add_argument("--seed", type=int, default=0)
    q.add_argument("--out", help="write the full mean matrix to this CSV")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=cmd_crossplay)

    q = what.add_parser("bench", help="games/s and steps/s of play_rule_matrix over all agent pairs")
    q.add_argument("--games", type=int, default=20, help="games per pair (default 20)")
    q.add_argument("--repeats", type=int, default=3, help="timed repeats; the best is reported (default 3)")
    q.set_defaults(func=cmd_bench)


def _selection(q) -> None:
    q.add_argument("--family", nargs="+", help="only these families")
    q.add_argument("--ids", nargs="+", help="only these agent ids")
    q.add_argument("--pool", choices=POOL_CHOICES, default="shipped", help=POOL_HELP)


def _specs(args):
    from lh_bench.agents.rule_pool import GRADED_AGENTS, PROPOSED_POOL, RULE_AGENTS, get_rule_agent

    pool = getattr(args, "pool", "shipped")
    ids = {
        "shipped": list(PROPOSED_POOL),
        "proposed": list(PROPOSED_POOL),
        "v1": list(RULE_AGENTS),
        "graded": list(GRADED_AGENTS),
    }[pool]
    agents = {i: get_rule_agent(i) for i in ids}
    if args.family:
        families = list(dict.fromkeys(a.family for a in agents.values()))
        unknown = [f for f in args.family if f not in families]
        if unknown:
            raise LhBenchError(f"unknown family {', '.join(unknown)}; known: {', '.join(families)}")
        ids = [i for i in ids if agents[i].family in args.family]
    if args.ids:
        unknown = [i for i in args.ids if i not in agents]
        if unknown:
            raise LhBenchError(f"unknown rule agent {', '.join(unknown)} (see 'lh-bench rule-agents list')")
        ids = [i for i in ids if i in args.ids]
    if not ids:
        raise LhBenchError("no agent selected")
    return [agents[i] for i in ids]


def _positive(n: int, what: str) -> int:
    if n < 1:
        raise LhBenchError(f"{what} must be >= 1, got {n}")
    return n


def cmd_list(args) -> int:
    from tabulate import tabulate

    args.family = args.ids = None
    rows = [[s.id, s.family, s.code, s.description] for s in _specs(args)]
    print(tabulate(rows, headers=["id", "family", "code", "description"]))
    return 0


def cmd_selfplay(args) -> int:
    import numpy as np
    from tabulate import tabulate

    from lh_bench.agents.rule_games import play_rule_matrix, standard_games
    from lh_bench.suite.rules import OUT_OF_LIFE_TOKENS, GameConfig

    specs = _specs(args)
    n = _positive(args.games, "--games")
    seeds, seat = standard_games(n, args.seed)
    pairs = np.stack([np.arange(len(specs))] * 2, axis=1)
    zero, status = play_rule_matrix(specs, pairs, seeds, seat, return_status=True)
    keep = play_rule_matrix(specs, pairs, seeds, seat, GameConfig(bomb_score="keep")).astype(np.float64)
    zero = zero.astype(np.float64)
    res = []
    for s, z, k, st in zip(specs, zero, keep, status):
        sem = float(z.std(ddof=1) / np.sqrt(n)) if n > 1 else 0.0
        res.append(
            {
                "id": s.id,
                "family": s.family,
                "mean": float(z.mean()),
                "sem": sem,
                "bomb_rate": float((st == OUT_OF_LIFE_TOKENS).mean()),
                "mean_if_bombs_kept": float(k.mean()),
            }
        )
    if args.json:
        print(json.dumps({"games": n, "seed": args.seed, "agents": res}, indent=2))
        return 0
    print(f"2-player self-play, {n} games (seeds {args.seed}..{args.seed + n - 1}), bomb score 0")
    rows = [
        [r["id"], r["family"], f"{r['mean']:.2f} ± {r['sem']:.2f}", f"{100 * r['bomb_rate']:.1f}%"]
        + [f"{r['mean_if_bombs_kept']:.2f}"]
        for r in res
    ]
    print(tabulate(rows, headers=["agent", "family", "mean ± s.e.m.", "bombed out", "if bombs kept"]))
    return 0


def cmd_crossplay(args) -> int:
    import numpy as np
    from tabulate import tabulate

    from lh_bench.agents.rule_games import cp_structure, cross_play_means

    specs = _specs(args)
    n = _positive(args.games, "--games")
    m = cross_play_means(specs, n, args.seed)
    fams = [s.family for s in specs]
    summary = cp_structure(m, fams)
    order = list(dict.fromkeys(fams))
    fi = np.array([order.index(f) for f in fams])
    block = np.full((len(order), len(order)), np.nan)
    for a in range(len(order)):
        for b in range(len(order)):
            sub = m[np.ix_(fi == a, fi == b)]
            if a != b:
                block[a, b] = sub.mean()
            elif sub.shape[0] > 1:
                block[a, b] = (sub.sum() - np.trace(sub)) / (sub.size - sub.shape[0])
    sp_f = [float(np.diag(m)[fi == a].mean()) for a in range(len(order))]
    if args.out:
        import pandas as pd

        ids = [s.id for s in specs]
        pd.DataFrame(m, index=ids, columns=ids).to_csv(args.out, float_format="%.4f")
    if args.json:
        out = {"games": n, "seed": args.seed, "families": order, "self_play": sp_f, "block": block.tolist()}
        print(json.dumps(out | summary, indent=2))
        return 0
    print(f"{len(specs)} agents, {len(order)} families, {n} games per pair (seats alternate), bomb score 0")
    print("rows/cols: family; diagonal = mean intra-family CP (off-diagonal pairs); SP = mean self-play")
    rows = [[f, f"{sp:.1f}"] + [f"{x:.1f}" for x in block[a]] for a, (f, sp) in enumerate(zip(order, sp_f))]
    print(tabulate(rows, headers=["family", "SP"] + [f[:8] for f in order]))
    print(
        f"mean SP {summary['self_play']:.2f}  intra-family CP {summary['intra_cp']:.2f}  "
        f"inter-family CP {summary['inter_cp']:.2f}  inter/SP {summary['ratio']:.2f}"
    )
    return 0


def cmd_bench(args) -> int:
    import numba
    import numpy as np

    from lh_bench.agents.rule_games import play_rule_matrix, standard_games
    from lh_bench.agents.rule_pool import RULE_AGENTS

    specs = list(RULE_AGENTS.values())
    n = _positive(args.games, "--games")
    iu, ju = np.triu_indices(len(specs))
    pairs = np.stack([iu, ju], axis=1)
    seeds, seat = standard_games(n)
    t = time.perf_counter()
    play_rule_matrix(specs, pairs[:2], seeds[:2], seat[:2])  # compile or load the cache
    warm = time.perf_counter() - t
    best = float("inf")
    for _ in range(_positive(args.repeats, "--repeats")):
        t = time.perf_counter()
        _, moves = play_rule_matrix(specs, pairs, seeds, seat, return_moves=True)
        best = min(best, time.perf_counter() - t)
    games = pairs.shape[0] * n
    steps = int(moves.astype(np.int64).sum())
    print(
        f"play_rule_matrix: {pairs.shape[0]} pairs x {n} games = {games} games, {steps} steps "
        f"({steps / games:.1f} per game), {numba.get_num_threads()} threads, jit/cache load {warm:.1f}s"
    )
    print(f"best of {args.repeats}: {best:.2f}s  {games / best:,.0f} games/s  {steps / best:,.0f} steps/s")
    return 0
