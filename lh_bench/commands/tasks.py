"""``lh-bench tasks make``: write a task spec whose partners are derived from a cross-play matrix;
``lh-bench tasks list``: the shipped task specs, which ``run`` and ``validate`` take by name.

The partners (and optional held-out agents) are chosen by the rules of :mod:`lh_bench.harness.task_derive` and
written out explicitly; the derivation is recorded in a header comment and in ``derived_from``. The output is
validated before it is written.
"""

from __future__ import annotations

import argparse
import shlex
import sys
from pathlib import Path

from lh_bench.errors import LhBenchError

PAPER_LEARNER = "iql_2p_210"


def register(subparsers) -> None:
    parser = subparsers.add_parser(
        "tasks", help="make and list task specs", description="Make task specs; list the shipped ones."
    )
    sub = parser.add_subparsers(dest="tasks_what", metavar="WHAT")
    listing = sub.add_parser(
        "list",
        help="the shipped task specs (run them by name: lh-bench run hard ...)",
        description="List the task specs shipped with lh-bench: name, partners, held-out agents, learner, "
        "encoding and file. 'lh-bench run NAME' and 'lh-bench validate NAME' take them by name from any directory.",
    )
    listing.add_argument("--json", action="store_true", help="print the list as JSON")
    listing.set_defaults(func=run_list)
    make = sub.add_parser(
        "make",
        help="derive easy/hard partners from a CP matrix and write a task YAML",
        description="Derive partners from a cross-play matrix by the paper's definitions: every partner starts "
        "the learner at a moderate CP (--band, default 3-12); 'easy' partners are compatible with each other, "
        "'hard' ones are not (highest / lowest mean CP between partners, the learner's mean CP with them held "
        "near the candidates' median). Held-out agents come from groups that are neither the learner's nor a "
        "partner's; --held-out-seen picks agents of those groups apart (the learner's Intra-CP). Rules: "
        "lh_bench.harness.task_derive. Writes a valid task spec to stdout or --out.",
    )
    make.add_argument("--difficulty", required=True, choices=("easy", "hard"))
    make.add_argument("--partners", required=True, type=int, metavar="K", help="number of partners (tasks)")
    make.add_argument(
        "--learner", default=None, metavar="ID",
        help=f"learner id (default: the pool's default learner; {PAPER_LEARNER} with the paper's matrix)",
    )  # fmt: skip
    make.add_argument("--cp", metavar="FILE", help="CP matrix CSV, ids in header and first column (default: pool's)")
    make.add_argument("--groups", metavar="FILE", help="agent table CSV (like paper_pool_agents.csv) for group names")
    make.add_argument(
        "--exclude",
        nargs="+",
        action="extend",
        default=[],
        metavar="ID_OR_GROUP",
        help="agent ids, exact group names (e.g. VDN+OP) or has:TOKEN entries to leave out of the partners",
    )
    make.add_argument(
        "--exclude-method-with",
        default="",
        metavar="TOKENS",
        help="comma-separated method parts, e.g. 'sad,aux': leave out every agent whose method has one (= has:TOKEN)",
    )
    make.add_argument(
        "--held-out", type=int, default=0, metavar="K2", help="also choose K2 held-out agents of unseen groups"
    )
    make.add_argument(
        "--held-out-seen",
        type=int,
        default=0,
        metavar="K3",
        help="also choose K3 agents of the learner's and the partners' groups (reported apart; Intra-CP)",
    )
    make.add_argument(
        "--not-held-out", nargs="+", default=[], metavar="ID", help="agent ids never to pick as held-out agents"
    )
    make.add_argument(
        "--band", type=float, nargs=2, default=None, metavar=("LO", "HI"), help="partners' CP with the learner (3 12)"
    )
    make.add_argument(
        "--partner-cp", type=float, default=None, metavar="X", help="aim the mean CP between partners at X instead"
    )
    make.add_argument("--id", dest="task_id", metavar="ID", help="task id (default DIFFICULTY-K)")
    make.add_argument(
        "--version", dest="task_version", type=int, default=1, metavar="N",
        help="task version (default 1; bump it when a task of the same id changes)",
    )  # fmt: skip
    make.add_argument("--encoding", default="sad", choices=("hle", "sad", "sad_greedy"), help="learner encoding")
    make.add_argument("--out", metavar="FILE", help="write here instead of stdout")
    make.add_argument("--force", action="store_true", help="overwrite --out if it exists")
    make.add_argument("--debug", action="store_true", default=argparse.SUPPRESS, help="show tracebacks")
    make.set_defaults(func=run_make)
    parser.set_defaults(func=lambda args: _usage(parser))


def _usage(parser: argparse.ArgumentParser) -> int:
    parser.print_help()
    return 2


def run_list(args: argparse.Namespace) -> int:
    """``tasks list``: one row per shipped task (each loaded and validated as ``run`` would)."""
    import json

    from lh_bench.harness.task_spec import load_task, shipped_tasks

    rows = []
    for name, path in shipped_tasks().items():
        spec = load_task(path)
        rows.append({"name": name, "id": spec.id, "partners": len(spec.partners), "held_out": len(spec.held_out),
                     "learner": spec.learner.id or spec.learner.weights_rel, "encoding": spec.encoding,
                     "file": str(path), "description": spec.description})  # fmt: skip
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    from tabulate import tabulate

    keys = ("name", "partners", "held_out", "learner", "encoding", "file")
    print(tabulate([[r[k] for k in keys] for r in rows], headers=keys))
    return 0


def _command_line(args: argparse.Namespace) -> str:
    parts = ["lh-bench", "tasks", "make", "--difficulty", args.difficulty, "--partners", str(args.partners)]
    parts += ["--learner", args.learner]
    for flag, value in (("--cp", args.cp), ("--groups", args.groups)):
        if value:
            parts += [flag, value]
    if args.exclude:
        parts += ["--exclude", *args.exclude]
    if args.exclude_method_with:
        parts += ["--exclude-method-with", args.exclude_method_with]
    if args.held_out:
        parts += ["--held-out", str(args.held_out)]
    if args.held_out_seen:
        parts += ["--held-out-seen", str(args.held_out_seen)]
    if args.not_held_out:
        parts += ["--not-held-out", *args.not_held_out]
    if args.band is not None:
        parts += ["--band", *(f"{b:g}" for b in args.band)]
    if args.partner_cp is not None:
        parts += ["--partner-cp", f"{args.partner_cp:g}"]
    if args.task_id:
        parts += ["--id", args.task_id]
    if args.task_version != 1:
        parts += ["--version", str(args.task_version)]
    return shlex.join(parts)


def _matrix_and_groups(args: argparse.Namespace, pool) -> tuple:
    from lh_bench.files import sha256_file
    from lh_bench.harness import task_spec
    from lh_bench.harness.pool.cp_io import read_cp_csv, read_method_groups

    if args.cp:
        M, ids = read_cp_csv(args.cp)
        cp_sha = sha256_file(args.cp)
    else:
        M, ids = task_spec.default_cp_matrix()
        cp_sha = None
    if args.groups:
        groups = read_method_groups(args.groups)
    else:
        groups = pool.groups if not args.cp else None
    return M, ids, groups, cp_sha


def default_learner(ids: list[str]) -> str:
    """The learner when none is named: the paper's for a matrix that holds it, else the pool's default learner."""
    from lh_bench.harness.pool.manifest import load_pool

    if PAPER_LEARNER in ids:
        return PAPER_LEARNER
    learner = load_pool().default_learner
    if learner is None or learner not in ids:
        raise LhBenchError("--learner: the matrix holds neither the paper's learner nor the pool's; name one", 2)
    return learner


def make_spec_text(args: argparse.Namespace) -> str:
    """The YAML text of the derived task (validated); raises LhBenchError on bad input."""
    import yaml

    from lh_bench.harness import task_derive, task_spec

    if args.task_version < 1:
        raise LhBenchError(f"--version must be >= 1, got {args.task_version}", 2)
    if args.partners < 1:
        raise LhBenchError(f"--partners must be >= 1, got {args.partners}", 2)
    if args.held_out < 0 or args.held_out_seen < 0:
        raise LhBenchError("--held-out and --held-out-seen must be >= 0", 2)
    band = tuple(args.band) if args.band is not None else task_derive.DEFAULT_BAND
    if not 0 <= band[0] < band[1]:
        raise LhBenchError(f"--band needs 0 <= LO < HI, got {band[0]:g} {band[1]:g}", 2)
    pool = task_spec.pool_info() if not (args.cp and args.groups) else task_spec.PoolInfo()
    M, ids, groups, cp_sha = _matrix_and_groups(args, pool)
    if args.learner is None:
        args.learner = default_learner(ids)
    tokens = [t.strip() for t in args.exclude_method_with.split(",") if t.strip()]
    exclude = list(args.exclude) + [f"has:{t.upper()}" for t in tokens]
    try:
        partners = task_derive.derive_partners(
            M, ids, args.learner, args.difficulty, args.partners, exclude, groups, band=band,
            partner_cp=args.partner_cp,
        )  # fmt: skip
        held_out, held_out_seen = (
            task_derive.derive_held_out(
                M, ids, args.learner, k, partners=partners, taken=args.not_held_out, groups=groups, seen=seen
            )
            if k
            else []
            for k, seen in ((args.held_out, False), (args.held_out_seen, True))
        )
    except task_derive.DeriveError as exc:
        raise LhBenchError(str(exc), 2) from None
    S = task_derive.symmetrise(M)
    li = ids.index(args.learner)
    cp_of = {a: float(S[li, ids.index(a)]) for a in partners + held_out + held_out_seen}
    mean = task_derive.mean_cp(M, ids, args.learner, partners)
    pair = task_derive.pair_cp(M, ids, partners)

    derived = {
        "tool": "lh-bench tasks make",
        "difficulty": args.difficulty,
        "count": args.partners,
        "learner": args.learner,
        "exclude": exclude,
        "cp": args.cp or "default",
        "band": [float(b) for b in band],
        "rule": task_spec.RULES[args.difficulty],
        "mean_cp": round(mean, 4),
        "partner_pair_cp": round(pair, 4),
    }
    if args.partner_cp is not None:
        derived["partner_cp"] = args.partner_cp
    if cp_sha:
        derived["cp_sha256"] = cp_sha
    if args.groups:
        derived["groups"] = args.groups
    if args.held_out or args.held_out_seen:
        derived["held_out_count"] = args.held_out
        derived["held_out_seen_count"] = args.held_out_seen
        derived["held_out_rule"] = (
            "held_out: groups of neither the learner nor a partner; held_out_seen: their groups, the learner's "
            "first; per group, alternately lowest/highest CP with the learner; groups round-robin"
        )
    doc = {
        "id": args.task_id or f"{args.difficulty}-{args.partners}",
        "version": args.task_version,
        "description": f"{args.difficulty} task: {args.partners} partners for {args.learner}, derived from CP",
        "players": 2,
        "scoring": dict(task_spec.DEFAULT_SCORING),
        "encoding": args.encoding,
        "learner": args.learner,
        "partners": partners,
        "held_out": held_out,
        "held_out_seen": held_out_seen,
        "evaluation": task_spec.DEFAULT_EVALUATION,
        "protocol": task_spec.DEFAULT_PROTOCOL,
        "seeds": task_spec.DEFAULT_SEEDS,
        "budgets": None,  # filled below with the resolved presets
        "derived_from": derived,
    }
    ev = task_spec.DEFAULT_EVALUATION
    linked = {"eval_every": ev["eval_every"], "eval_games": ev["games"], "few_shot_updates": ev["few_shot"]["updates"]}
    doc["budgets"] = {
        name: {
            **{key: {**linked, **preset}[key] for key in task_spec.BUDGET_KEYS},
            **({"protocol": dict(preset["protocol"])} if preset.get("protocol") else {}),
        }
        for name, preset in task_spec.DEFAULT_BUDGETS.items()
    }

    lines = [f"# Generated by: {_command_line(args)}", f"# {task_spec.RULES[args.difficulty]}"]
    lines.append(f"# band {band[0]:g}-{band[1]:g}")
    lines.append("# task  partner                 CP with learner (symmetrised)")
    lines += [f"#  {i + 1:>3}  {p:<24}{cp_of[p]:8.3f}" for i, p in enumerate(partners)]
    lines.append(f"# mean {'':<24}{mean:8.3f}")
    lines.append(f"# mean CP between partners: {pair:.3f}")
    if held_out:
        lines.append("# held out: " + ", ".join(f"{a} ({cp_of[a]:.2f})" for a in held_out))
    if held_out_seen:
        lines.append("# held out, seen groups: " + ", ".join(f"{a} ({cp_of[a]:.2f})" for a in held_out_seen))
    text = "\n".join(lines) + "\n" + yaml.safe_dump(doc, sort_keys=False, default_flow_style=False, width=110)

    from lh_bench.harness import code_policy

    # pool ids, plus your own policies (MODULE:CLASS, FILE.py:CLASS) that a --cp matrix from `pool cp --agents` holds
    known = code_policy.known_agents(pool.ids if pool.ids is not None else ids)
    label = args.out or "<stdout>"
    base = Path(args.out).parent if args.out else Path(".")
    errors = task_spec.validate_task_text(text, label=label, base_dir=base, known_agents=known)
    if errors:
        raise LhBenchError("generated spec is invalid: " + "; ".join(errors), 1)
    return text


def run_make(args: argparse.Namespace) -> int:
    text = make_spec_text(args)
    if not args.out:
        sys.stdout.write(text)
        return 0
    out = Path(args.out)
    if out.exists() and not args.force:
        raise LhBenchError(f"{args.out} exists (use --force to overwrite)", 2)
    try:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(text, encoding="utf-8")
    except OSError as exc:
        raise LhBenchError(f"cannot write {args.out}: {exc.strerror or exc}", 2) from None
    print(f"wrote {args.out}: {len(text.splitlines())} lines", file=sys.stderr)
    return 0
