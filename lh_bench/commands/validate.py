"""``lh-bench validate TASK.yaml...``: check task specs (see :mod:`lh_bench.harness.task_spec`).

Every error goes to stderr as one ``FILE: FIELD.PATH: message`` line; exit 2 if there is any, else
``ok: N task(s) valid`` on stdout and exit 0. Agent ids are checked against the shipped pool.
"""

from __future__ import annotations

import argparse
import sys


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "validate",
        help="validate task spec YAML files",
        description="Validate task specs: schema, agent ids, partner derivation, paths and budgets. "
        "Prints every error as 'FILE: FIELD.PATH: message' and exits 2 if any, else 0.",
    )
    parser.add_argument("tasks", nargs="+", metavar="TASK.yaml", help="task spec file(s)")
    parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lh_bench.harness.task_spec import ROOT, resolve_known_agents, validate_task_file

    debug = bool(getattr(args, "debug", False))
    known = resolve_known_agents(None)
    bad_files = 0
    for path in args.tasks:
        try:
            errors = validate_task_file(path, known_agents=known)
        except Exception as exc:  # never a traceback for a user's file, unless --debug
            if debug:
                raise
            errors = [f"{path}: {ROOT}: internal error while validating ({type(exc).__name__}: {exc})"]
        for line in errors:
            print(line, file=sys.stderr)
        bad_files += bool(errors)
    if bad_files:
        print(f"lh-bench: {bad_files} of {len(args.tasks)} task file(s) invalid", file=sys.stderr)
        return 2
    print(f"ok: {len(args.tasks)} task(s) valid")
    return 0
