"""``lh-bench verify engine``: lock-step differential check of the Numba engine against HLE.

Prints one summary line and exits 0 when every compared state matches; otherwise prints the summary and the first
differing step (our text render before and after the move, the move, the differing fields/bits) and exits 1. Exits 2
with a one-line error (and the install command) when HLE is not installed, or on bad arguments.
"""

from __future__ import annotations

import argparse

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    parser = subparsers.add_parser("verify", help="differential checks (the engine against HLE)")
    sub = parser.add_subparsers(dest="verify_target", metavar="TARGET")
    eng = sub.add_parser(
        "engine",
        help="play games in lock-step in our engine and in HLE 0.0.4 and compare every state",
        description="Compare encodings of every observer, legal moves, score, status and seat on turn at every "
        "state of games played in lock-step by the Numba engine and by HLE 0.0.4 (same deck, same moves).",
    )
    eng.add_argument("--games", type=int, default=200, help="number of games, split over player counts (default 200)")
    eng.add_argument("--players", type=int, default=None, help="only this player count (2-5; default: all of 2-5)")
    eng.add_argument("--seed", type=int, default=0, help="seed for decks and policies (default 0)")
    eng.set_defaults(func=run_engine)
    parser.set_defaults(func=lambda args: _usage(parser))


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def run_engine(args: argparse.Namespace) -> int:
    if args.games < 1:
        raise LhBenchError(f"--games must be >= 1, got {args.games}", 2)
    if args.players is not None and not 2 <= args.players <= 5:
        raise LhBenchError(f"--players must be in 2..5, got {args.players}", 2)
    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}", 2)
    from lh_bench.suite.hle_oracle import HleUnavailableError, load_pyhanabi
    from lh_bench.suite.verify import verify_engine

    try:
        load_pyhanabi()
        result = verify_engine(args.games, players=args.players, seed=args.seed)
    except HleUnavailableError as exc:
        raise LhBenchError(str(exc), 2) from exc
    print(result.summary_line())
    if result.ok:
        return 0
    print(result.first_mismatch.report())
    return 1
