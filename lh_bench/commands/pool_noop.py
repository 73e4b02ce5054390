"""``lh-bench pool noop LEARNER``: the no-op task (:mod:`lh_bench.harness.noop_task`) for one learned agent.

LEARNER is a pool id (its weights and sha256 from the pool manifest) or a weights file (``.pt``, optionally
``--sha256``). For every ``--lr`` (and ``--regime``) the learner is trained ``--updates`` updates with a frozen
copy of itself as its only partner; one JSON line per run goes to ``--out`` and a summary line to stdout.
``--updates 0`` only measures: self-play and the TD loss per step on the agent's own greedy games.
Exit code 0 when every run passed (self-play within 1.0 point, own TD loss per step flat or falling), else 1.
"""

from __future__ import annotations

import json
from pathlib import Path

from lh_bench.errors import LhBenchError


def register_noop(pool_subparsers) -> None:
    """Add ``noop`` to the ``lh-bench pool`` sub-commands."""
    from lh_bench.harness.noop_settings import NoopSettings

    d = NoopSettings()
    p = pool_subparsers.add_parser(
        "noop",
        help="the no-op task: train a learned agent with a frozen copy of itself, check it keeps its play",
        description=__doc__.split("\n\n")[1].replace("\n", " "),
    )
    p.add_argument("learner", help="pool id or weights file (.pt) of a learned agent")
    p.add_argument("--sha256", help="expected sha256 of a weights file (default: a pool id's, none for a file)")
    p.add_argument("--lr", type=float, nargs="+", default=[d.lr], help=f"learning rate(s) (default {d.lr:g})")
    p.add_argument("--regime", nargs="+", default=[d.regime], choices=["a", "b"],
                   help="a: the learner's seat only into its replay (the harness); b: both seats")  # fmt: skip
    p.add_argument("--updates", type=int, default=d.updates, help=f"updates (default {d.updates}; 0: measure only)")
    p.add_argument("--batch", type=int, default=d.batch)
    p.add_argument("--target-sync", type=int, default=d.target_sync)
    p.add_argument("--replay", type=int, default=d.replay)
    p.add_argument("--burn-in", type=int, default=d.burn_in)
    p.add_argument("--games", type=int, default=d.games, help="games played in parallel")
    p.add_argument("--act-steps", type=int, default=d.act_steps, help="engine steps before each update")
    p.add_argument("--partner-explore", action="store_true", help="the frozen copy explores too")
    p.add_argument("--eval-games", type=int, default=d.eval_games, help="self-play deals before and after")
    p.add_argument("--td-games", type=int, default=d.td_games, help="own greedy games of the TD measurement")
    p.add_argument("--curve-every", type=int, default=d.curve_every, help="self-play curve every N updates (0: none)")
    p.add_argument("--curve-games", type=int, default=d.curve_games)
    p.add_argument("--seed", type=int, default=d.seed)
    p.add_argument(
        "--precision", choices=("fp32", "bf16"), default=d.precision,
        help="the learner's precision in training (updates and its own moves; default fp32, as every run); "
        "bf16: a feasibility check for a bf16 tier; before and after are measured in fp32",
    )  # fmt: skip
    p.add_argument("--out", help="append one JSON line per run to this file")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.set_defaults(func=run_noop_command)


def resolve_learner(spec: str, sha256: str | None) -> tuple[Path, str | None]:
    """(weights file, expected sha256) of a pool id or a weights path. A weights path is checked against
    ``--sha256`` when given, else against the ``learned.yaml`` beside it when that lists the file."""
    path = Path(spec)
    if spec.endswith(".pt") or path.is_file():
        from lh_bench.harness.pool.manifest import recorded_sha256

        if not path.is_file():
            raise LhBenchError(f"learner {spec!r}: weights file not found", 2)
        return path, sha256 or recorded_sha256(path)
    from lh_bench.harness.pool.manifest import POOL_DIR, load_pool

    pool = load_pool()
    if spec not in pool:
        raise LhBenchError(f"learner {spec!r}: neither a weights file nor a pool id (see 'lh-bench pool list')", 2)
    a = pool.get(spec)
    if a.kind != "learned":
        raise LhBenchError(f"learner {spec!r}: a {a.kind} agent; the no-op task needs a learned (R2D2) agent", 2)
    return POOL_DIR / a.weights, sha256 or a.sha256


def run_noop_command(args) -> int:
    from lh_bench.harness.noop_settings import NoopSettings
    from lh_bench.harness.noop_task import measure_before, run_noop

    if args.updates < 0 or args.eval_games < 1 or args.td_games < 1 or args.batch < 1:
        raise LhBenchError("need --updates >= 0 and --eval-games, --td-games, --batch >= 1", 2)
    weights, sha = resolve_learner(args.learner, args.sha256)
    log = (lambda m: None) if args.quiet else (lambda m: print(m, flush=True))
    base = dict(
        updates=args.updates, batch=args.batch, target_sync=args.target_sync, replay=args.replay,
        burn_in=args.burn_in, games=args.games, act_steps=args.act_steps, partner_explore=args.partner_explore,
        eval_games=args.eval_games, td_games=args.td_games, curve_every=args.curve_every,
        curve_games=args.curve_games, seed=args.seed, precision=args.precision,
    )  # fmt: skip
    before = measure_before(weights, sha, NoopSettings(**base))
    print(
        f"{args.learner}: self-play {before['sp']:.2f} +- {before['sp_sem']:.2f} ({args.eval_games} deals), own TD "
        f"loss per step {before['td_per_step']:.4f} ({args.td_games} greedy self-play games)",
        flush=True,
    )
    if args.updates == 0:
        if args.out:
            _append(args.out, {"learner": str(weights), "updates": 0, "before": before})
        return 0
    ok = True
    for regime in args.regime:
        for lr in args.lr:
            row = run_noop(weights, sha, NoopSettings(lr=lr, regime=regime, **base), before=before, log=log)
            if args.out:
                _append(args.out, row)
            a = row["after"]
            print(
                f"lr {lr:g} regime {regime}, {args.updates} updates: SP {before['sp']:.2f} -> {a['sp']:.2f} "
                f"({row['sp_change']:+.2f}), with the frozen copy {a['xp']:.2f}, own TD/step "
                f"{before['td_per_step']:.4f} -> {a['td_per_step']:.4f} (x{row['own_td_ratio']:.2f}), batch TD/step "
                f"first 200 {row['train_td_first200']:.4f} last 200 {row['train_td_last200']:.4f}, "
                f"{row['wall_s']:.0f}s: {'PASS' if row['passed'] else 'FAIL'}",
                flush=True,
            )
            ok = ok and row["passed"]
    return 0 if ok else 1


def _append(path: str, row: dict) -> None:
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    with p.open("a") as f:
        f.write(json.dumps(row) + "\n")
