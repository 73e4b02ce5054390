"""The ``lh-bench`` command line.

Each sub-command lives in ``lh_bench.commands.<name>`` and exposes ``register(subparsers)``, which adds its
parser and sets ``func`` (called with the parsed namespace, returning an exit code). Command modules import only
``argparse`` and the ground layer at module level, so that ``lh-bench --help`` loads no engine, torch or Numba.

Every failure is one line on stderr, ``lh-bench: error: ...``, with an exit code of
:mod:`lh_bench.exit_codes` (usage errors included); ``--debug`` adds the traceback.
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
from .exit_codes import BAD_INPUT, Terminated, classify

COMMANDS = (check, bench, verify, validate, tasks, pool, rule_agents, run, report, compare, baseline, inspect, watch,
            sweep)  # fmt: skip


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (``lh-bench run: error: ...``), exit code 2."""

    def error(self, message: str):
        self.exit(BAD_INPUT, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(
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
    except BrokenPipeError:  # e.g. `lh-bench pool list | head`
        sys.stdout = open(os.devnull, "w")  # noqa: SIM115 - silence the flush at exit
        return 0
    except (Exception, KeyboardInterrupt, Terminated) as exc:  # every failure: one line and its exit code
        if args.debug:
            if not isinstance(exc, LhBenchError):
                raise  # --debug: an unexpected exception goes on, with its traceback
            traceback.print_exc()
        code, line = classify(exc)
        print(f"lh-bench: {line}" if isinstance(exc, KeyboardInterrupt) else f"lh-bench: error: {line}",
              file=sys.stderr)  # fmt: skip
        return code
    return int(code or 0)


if __name__ == "__main__":
    sys.exit(main())
