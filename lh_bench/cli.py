"""The ``lh-bench`` command line.

Each sub-command lives in ``lh_bench.commands.<name>`` and exposes ``register(subparsers)``, which adds its
parser and sets ``func`` (called with the parsed namespace, returning an exit code). Command modules import only
``argparse`` and the ground layer at module level, so that ``lh-bench --help`` loads no engine, torch or Numba;
``main`` imports and registers only the module of the command named on the command line (the top-level help
comes from :data:`COMMAND_TABLE` alone).

Every failure is one line on stderr, ``lh-bench: error: ...``, with an exit code of
:mod:`lh_bench.exit_codes` (usage errors included); ``--debug`` adds the traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
import traceback

from .errors import LhBenchError
from .exit_codes import BAD_INPUT, Terminated, classify
from .version import __version__

#: every sub-command: its module (``lh_bench.commands.<module>``, whose ``register(subparsers)`` adds its parser;
#: imported by :func:`command_module`) and its one-line help, listed here so that ``lh-bench --help`` needs none
#: of the modules
#: (``tests/test_cli_help.py`` checks that each module registers this name with this help)
COMMAND_TABLE = {
    "check": ("check", "conformance checks"),
    "bench": ("bench", "measure speed (engine vs HLE; R2D2 training)"),
    "verify": ("verify", "differential checks (the engine against HLE)"),
    "validate": ("validate", "validate task spec YAML files"),
    "tasks": ("tasks", "make and list task specs"),
    "pool": ("pool", "the partner pool: list, show, cp, stats, heatmap, manifest, train, noop"),
    "rule-agents": ("rule_agents", "the rule-based partners: list, selfplay, crossplay, bench"),
    "run": ("run", "continual training of a learner on a task"),
    "report": ("report", "Table 1 / Table 2 and figures from run directories"),
    "compare": ("compare", "score-regression check of new runs against baseline runs"),
    "baseline": ("baseline", "regenerate or check the committed smoke-suite baselines"),
    "inspect": ("inspect", "convention analysis of an agent: action matrix PNG and fingerprint table"),
    "watch": ("watch", "play one game and write a step-through HTML page or a hanab.live JSON game"),
    "sweep": ("sweep", "run a grid of tasks x agents x seeds x budgets, resumable, locally or on Ray"),
    "eval": ("evaluate", "an agent's cross-play row against the pool or given partners"),
    "fewshot": ("fewshot", "the few-shot round of a finished run again with other numbers of updates"),
}


class OneLineParser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line (``lh-bench run: error: ...``), exit code 2."""

    def error(self, message: str):
        self.exit(BAD_INPUT, f"{self.prog}: error: {' '.join(message.split())} (see {self.prog} --help)\n")


def command_module(name: str):  # noqa: C901 - one explicit import per command (import-linter sees them)
    """The module of sub-command ``name`` (imported on demand)."""
    if name == "check":
        from .commands import check as m
    elif name == "bench":
        from .commands import bench as m
    elif name == "verify":
        from .commands import verify as m
    elif name == "validate":
        from .commands import validate as m
    elif name == "tasks":
        from .commands import tasks as m
    elif name == "pool":
        from .commands import pool as m
    elif name == "rule-agents":
        from .commands import rule_agents as m
    elif name == "run":
        from .commands import run as m
    elif name == "report":
        from .commands import report as m
    elif name == "compare":
        from .commands import compare as m
    elif name == "baseline":
        from .commands import baseline as m
    elif name == "inspect":
        from .commands import inspect as m
    elif name == "watch":
        from .commands import watch as m
    elif name == "sweep":
        from .commands import sweep as m
    elif name == "eval":
        from .commands import evaluate as m
    elif name == "fewshot":
        from .commands import fewshot as m
    else:
        raise KeyError(name)
    return m


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The full parser, or with ``only`` the parser in which just that sub-command is registered in full (the
    others appear with their help line, so the top-level help and the choices stay the same)."""
    parser = OneLineParser(
        prog="lh-bench",
        description="Lifelong Hanabi benchmark: engine, partner pool, continual-training harness and reports.",
    )
    parser.add_argument("--version", action="version", version=f"lh-bench {__version__}")
    parser.add_argument("--debug", action="store_true", help="show full tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_, text) in COMMAND_TABLE.items():
        if only is None or name == only:
            command_module(name).register(sub)
        else:
            sub.add_parser(name, help=text, add_help=False)
    return parser


def _command_in(argv: list[str]) -> str:
    """The sub-command named in ``argv`` ('' when none is: top-level help, version or an unknown name)."""
    for a in argv:
        if a == "--debug":
            continue
        return a if a in COMMAND_TABLE else ""
    return ""


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(only=_command_in(argv))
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
