"""``lh-bench validate TASK.yaml...``: check task specs (see :mod:`lh_bench.harness.task_spec`).

Every error goes to stderr as one ``FILE: FIELD.PATH: message`` line; exit 2 if there is any, else
``ok: N task(s) valid`` on stdout and exit 0. Agent ids are checked against the shipped pool; a partner or held-out
agent given as code (``MODULE:CLASS``, ``FILE.py:CLASS``) is accepted only with ``--allow-code``, and budgets must
stay within the loop bounds: the checks of ``lh-bench run`` (:func:`lh_bench.harness.preflight.load_checked_task`).
"""

from __future__ import annotations

import argparse
import sys

from lh_bench.errors import LhBenchError


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "validate",
        help="validate task spec YAML files",
        description="Validate task specs: schema, agent ids, partner derivation, paths, budgets and the code they "
        "name, exactly as 'lh-bench run' does. Prints every error as 'FILE: FIELD.PATH: message' and exits 2 if "
        "any, else 0.",
    )
    parser.add_argument("tasks", nargs="+", metavar="TASK", help="task spec file(s) or shipped tasks' names")
    parser.add_argument("--allow-code", action="store_true", help="accept partners / held-out agents given as code")
    parser.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from lh_bench.harness.preflight import load_checked_task
    from lh_bench.harness.task_spec import ROOT, TaskSpecError

    debug = bool(getattr(args, "debug", False))
    bad_files = 0
    for path in args.tasks:
        try:
            load_checked_task(path, args.allow_code)
            errors = []
        except TaskSpecError as exc:
            errors = exc.errors
        except LhBenchError as exc:  # e.g. the pool manifest cannot be read
            errors = [f"{path}: {ROOT}: {' '.join(str(exc).split())}"]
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
