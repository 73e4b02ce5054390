"""``lh-bench check agent SPEC``: run the policy conformance checks (see :mod:`lh_bench.harness.conformance`)."""

from __future__ import annotations

import argparse
import json

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    parser = subparsers.add_parser("check", help="conformance checks", description="Conformance checks.")
    sub = parser.add_subparsers(dest="check_what", metavar="WHAT")
    agent = sub.add_parser(
        "agent",
        help="check that a policy follows the protocol",
        description="Drive a policy in 2-player games (self-play and against a random-legal partner, both seats) "
        "and check shapes, dtypes, legality, the no-op, `first` handling, determinism and speed. "
        "Exit 0 when every check passes, 1 otherwise, 2 when the agent cannot be loaded.",
    )
    agent.add_argument("spec", metavar="AGENT", help="MODULE:CLASS, path/to/file.py:CLASS or a pool id")
    agent.add_argument("--games", type=int, default=16, help="games played in parallel per scenario (default 16)")
    agent.add_argument("--seed", type=int, default=0, help="seed of deals and policies (default 0)")
    agent.add_argument("--json", action="store_true", help="print the report as JSON instead of a table")
    agent.set_defaults(func=run_agent)
    parser.set_defaults(func=lambda args: _usage(parser))


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def run_agent(args: argparse.Namespace) -> int:
    from lh_bench.harness.agent_loading import load_policy
    from lh_bench.harness.conformance import check_policy

    if args.games < 1:
        raise LhBenchError(f"--games must be >= 1, got {args.games}", 2)
    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}", 2)
    report = check_policy(lambda: load_policy(args.spec), games=args.games, seed=args.seed, name=args.spec)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.table())
    return 0 if report.passed else 1
