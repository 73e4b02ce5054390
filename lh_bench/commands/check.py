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
    agent.add_argument("--games", type=int, default=None, help="games played in parallel per scenario (default 16)")
    agent.add_argument("--seed", type=int, default=0, help="seed of deals and policies (default 0)")
    agent.add_argument("--json", action="store_true", help="print the report as JSON instead of a table")
    agent.add_argument(
        "--learner",
        action="store_true",
        help="check a continual learner instead (lh_bench.harness.learner): observe/train/begin_task/end_task, "
        "state_dict round trip (identical actions and next update) and determinism; --games is then per phase "
        "(default 8)",
    )
    agent.add_argument("--updates", type=int, default=2, help="--learner: updates per train call (default 2)")
    agent.add_argument("--threads", type=int, default=None, metavar="N",
                       help="torch threads (default LH_BENCH_TORCH_THREADS or 1; see docs/performance.md)")  # fmt: skip
    agent.set_defaults(func=run_agent)
    parser.set_defaults(func=lambda args: _usage(parser))


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def run_agent(args: argparse.Namespace) -> int:
    from lh_bench.harness.conformance import check_policy
    from lh_bench.harness.pool import load_agent

    if args.games is None:
        args.games = 8 if getattr(args, "learner", False) else 16
    if args.games < 1:
        raise LhBenchError(f"--games must be >= 1, got {args.games}", 2)
    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}", 2)
    from lh_bench.harness import threads

    threads.configure(args.threads)
    if getattr(args, "learner", False):
        return run_learner(args)
    report = check_policy(lambda: load_agent(args.spec), games=args.games, seed=args.seed, name=args.spec)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.table())
    return 0 if report.passed else 1


# ------------------------------------------------------------------------------------------ --learner
def learner_check_budget(games: int) -> dict:
    """The ``smoke`` budget, with burn-ins of ``games`` sequences so that one phase of the check can train."""
    from lh_bench.harness.task_spec import DEFAULT_BUDGETS

    b = dict(DEFAULT_BUDGETS["smoke"])
    b.update(burn_in=games, few_shot_burn_in=games, batch_size=min(int(b["batch_size"]), games))
    b["replay_buffer_size"] = max(int(b["replay_buffer_size"]), 4 * games)
    b["few_shot_buffer_size"] = max(int(b["few_shot_buffer_size"]), games)
    b["episodic_memory_size"] = min(int(b["episodic_memory_size"]), int(b["replay_buffer_size"]))
    return b


def run_learner(args: argparse.Namespace) -> int:
    """``check agent SPEC --learner``: the learner is built with the keywords the harness offers (seed, the
    smoke budget with small burn-ins, the 2-player GameConfig, encoding sad, device cpu, no initial learner)."""
    from lh_bench.harness.agent_loading import load_policy
    from lh_bench.harness.conformance import check_learner
    from lh_bench.harness.continual import accepted_keywords
    from lh_bench.harness.pool import load_agent
    from lh_bench.suite import GameConfig

    if args.updates < 0:
        raise LhBenchError(f"--updates must be >= 0, got {args.updates}", 2)
    offered = {
        "budget": learner_check_budget(args.games),
        "budget_name": "smoke",
        "config": GameConfig(players=2),
        "encoding": "sad",
        "device": "cpu",
        "initial": {"id": None, "weights": None, "sha256": None},
    }

    def factory(seed: int):
        if ":" not in args.spec:  # a pool id: built by the pool (a policy, which the checks then reject)
            return load_agent(args.spec)
        return load_policy(args.spec, **accepted_keywords(args.spec, {"seed": int(seed), **offered}))

    report = check_learner(factory, games=args.games, seed=args.seed, updates=args.updates, name=args.spec)
    if args.json:
        print(json.dumps(report.to_dict(), indent=2))
    else:
        print(report.table())
    return 0 if report.passed else 1
