"""The ``lh-bench`` command line.

Each sub-command lives in ``lh_bench.commands.<name>`` and exposes ``register(subparsers)``, which adds its
parser and sets ``func`` (called with the parsed namespace, returning an exit code). Command modules import only
``argparse`` and the ground layer at module level, so that ``lh-bench --help`` loads no engine, torch or Numba.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from . import __version__
from .commands import (
    baseline,
    bench,
    check,
    compare,
    inspect,
    pool,
    report,
    rule_agents,
    run,
    sweep,
    tasks,
    validate,
    verify,
    watch,
)
from .errors import LhBenchError

COMMANDS = (check, bench, verify, validate, tasks, pool, rule_agents, run, report, compare, baseline, inspect, watch,
            sweep)  # fmt: skip


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lh-bench",
        description="Lifelong Hanabi benchmark: engine, partner pool, continual-training harness and reports.",
    )
    parser.add_argument("--version", action="version", version=f"lh-bench {__version__}")
    parser.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for command in COMMANDS:
        command.register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 0
    try:
        code = args.func(args)
    except LhBenchError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"lh-bench: error: {exc}", file=sys.stderr)
        return exc.exit_code
    except KeyboardInterrupt:
        print("lh-bench: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `lh-bench pool list | head`
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
        return 0
    return int(code or 0)


if __name__ == "__main__":
    sys.exit(main())
