"""``lh-bench pool train``: self-play pre-training of one R2D2 pool agent, saved with its manifest entry.

``register_train(pool_subparsers)`` adds ``train`` to ``lh-bench pool``; ``python -m lh_bench.commands.pool_train
--method ...`` runs the same command standalone. Writes ``<out>/<id>.pt`` (weights only, ``torch.load(...,
weights_only=True)``) and merges the agent's entry into ``<out>/learned.yaml``: id, method, type, config, seed,
git commit, steps, updates, wall time, greedy self-play on fixed deals (bomb 0), sha256 of the weights file
and the command line that reproduces it.
"""

from __future__ import annotations

import argparse
import os
import shlex
import sys
from pathlib import Path

from lh_bench.errors import LhBenchError

DEFAULT_OUT = "runs/pool_weights"
OWN_TD_GAMES = 1000  # greedy self-play games of the TD loss per step recorded in the manifest


def add_train_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--method", required=True, help="iql | vdn | sad, with +op and/or +aux (e.g. iql+op, sad+aux+op)")
    p.add_argument("--type", type=int, default=1, choices=range(1, 6), metavar="1..5", help="architecture Type")
    p.add_argument("--seed", type=int, default=0, help="training seed (default 0)")
    p.add_argument(
        "--budget",
        default="cpu_small",
        help="config preset: smoke | cpu_small | cpu_pool | cpu_value | paper (default cpu_small); cpu_value "
        "trains with the value recipe (lh_bench.agents.r2d2.value_recipe)",
    )
    p.add_argument("--device", default="auto", help="auto | cpu | cuda (default auto: cuda when present)")
    p.add_argument(
        "--init",
        default="none",
        help="none; bc:RULE_AGENT_ID (behaviour-cloning warm start from a rule agent's self-play games); or "
        "r2d2:AGENT_ID (start from an agent already in <out>/learned.yaml, sha256-checked)",
    )
    p.add_argument("--out", default=DEFAULT_OUT, help=f"output folder (default {DEFAULT_OUT})")
    p.add_argument("--id", help="agent id (default r2d2-<method>-t<type>-s<seed>)")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override a config field of the preset (repeatable), e.g. --set total_updates=100",
    )
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument(
        "--td-games",
        type=int,
        default=OWN_TD_GAMES,
        help=f"greedy self-play games of the TD loss per step recorded in the manifest (default {OWN_TD_GAMES})",
    )
    p.add_argument(
        "--save-evals",
        action="store_true",
        help="value recipe: also save the weights at every RL evaluation point as <out>/<id>.u<UPDATES>.pt",
    )


def register_train(pool_subparsers) -> None:
    """Add ``train`` to the ``lh-bench pool`` sub-commands."""
    p = pool_subparsers.add_parser(
        "train",
        help="pre-train one R2D2 agent by self-play (IQL/VDN/SAD/OP/AUX)",
        description="Self-play pre-training of one R2D2 agent on the batched engine, optionally warm-started by "
        "behaviour cloning of a rule agent; saves <out>/<id>.pt and its entry in <out>/learned.yaml.",
    )
    add_train_args(p)
    p.set_defaults(func=run_train)


def _parse_value(text: str):
    from lh_bench.yaml_io import load_yaml_text

    return load_yaml_text(text, "--set value")


def build_config(args):
    from lh_bench.agents.r2d2.config import PRESETS, make_config, parse_method

    if args.budget not in PRESETS:
        raise LhBenchError(f"--budget must be one of {', '.join(PRESETS)}, got {args.budget!r}", 2)
    try:
        kw = parse_method(args.method)
    except ValueError as exc:
        raise LhBenchError(str(exc), 2) from None
    overrides = {}
    for item in args.set:
        if "=" not in item:
            raise LhBenchError(f"--set expects KEY=VALUE, got {item!r}", 2)
        k, v = item.split("=", 1)
        overrides[k.strip()] = _parse_value(v)
    try:
        return make_config(args.budget, type=args.type, **kw, **overrides)
    except (TypeError, ValueError) as exc:
        raise LhBenchError(f"bad configuration: {exc}", 2) from None


def agent_id(cfg, seed: int) -> str:
    return f"r2d2-{cfg.method_name.replace('_', '-')}-t{cfg.type}-s{seed}"


def command_line(args) -> str:
    parts = ["lh-bench", "pool", "train", "--method", args.method, "--type", str(args.type), "--seed", str(args.seed)]
    parts += ["--budget", args.budget, "--init", args.init, "--out", args.out]
    if args.id:
        parts += ["--id", args.id]
    for s in args.set:
        parts += ["--set", s]
    if getattr(args, "td_games", OWN_TD_GAMES) != OWN_TD_GAMES:
        parts += ["--td-games", str(args.td_games)]
    if getattr(args, "save_evals", False):
        parts.append("--save-evals")
    return " ".join(shlex.quote(p) for p in parts)


def manifest_entry(
    args, cfg, res, aid: str, weights: Path, sha: str, commit: str | None = None, own_td: float | None = None
) -> dict:
    """The ``learned.yaml`` entry; ``commit``: the code version when training started (default: now);
    ``own_td``: the Huber TD loss per valid step on ``args.td_games`` of the agent's own greedy self-play."""
    td_games = int(getattr(args, "td_games", OWN_TD_GAMES))
    from lh_bench.harness.pool.manifest import POOL_DIR
    from lh_bench.provenance import git_commit

    try:
        rel = os.path.relpath(weights.resolve(), POOL_DIR)
    except ValueError:
        rel = str(weights.resolve())
    sp = res.self_play
    return {
        "id": aid,
        "kind": "learned",
        "family": cfg.method_name,
        "method": cfg.method_name.upper().replace("_", "+"),
        "architecture": cfg.arch_label(),
        "encoding": cfg.encoding,
        "description": f"R2D2 {cfg.method_name.upper().replace('_', '+')} {cfg.arch_label()}, seed {args.seed}, "
        f"init {args.init}, budget {args.budget}",
        "weights": rel,
        "sha256": sha,
        "self_play_greedy": round(float(sp["mean"]), 4),
        "self_play_sem": round(float(sp["sem"]), 4),
        "self_play_deals": f"seeds {sp['seed0']}..{sp['seed0'] + sp['games'] - 1}, bomb 0, greedy",
        "type": cfg.type,
        "seed": args.seed,
        "init": args.init,
        "budget": args.budget,
        "config": cfg.to_dict(),
        "git_commit": commit or git_commit(),
        "env_steps": int(res.env_steps),
        "teacher_steps": int(res.teacher_steps),
        "updates": int(res.updates),
        "bc_updates": int(res.bc_updates),
        "wall_time_s": round(float(res.wall_s), 1),
        "torch_threads": cfg.torch_threads,
        **({"own_td_per_step": round(float(own_td), 4), "own_td_games": td_games} if own_td is not None else {}),
        "command": command_line(args),
    }


def merge_manifest(path: Path, entry: dict) -> None:
    """Replace or append ``entry`` (by id) in the YAML file ``{agents: [...]}`` at ``path``."""
    import yaml

    from lh_bench.yaml_io import load_yaml_file

    data = {"agents": []}
    if path.exists():
        data = load_yaml_file(path) or {"agents": []}
    agents = [a for a in data.get("agents", []) if a.get("id") != entry["id"]]
    agents.append(entry)
    agents.sort(key=lambda a: a["id"])
    data["agents"] = agents
    head = "# Learned (R2D2) pool agents written by `lh-bench pool train`; each entry's `command` reproduces it.\n"
    path.write_text(head + yaml.safe_dump(data, sort_keys=False, width=120))


def run_train(args) -> int:
    from lh_bench.provenance import git_commit

    cfg = build_config(args)
    from lh_bench.agents.r2d2.agent import save_weights
    from lh_bench.agents.r2d2.selfplay import parse_init, train_selfplay
    from lh_bench.agents.r2d2.value_recipe import own_td, train_value_learner

    parse_init(args.init)  # fail early on a bad teacher id
    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}", 2)
    aid = args.id or agent_id(cfg, args.seed)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    log = (lambda m: None) if args.quiet else (lambda m: print(m, flush=True))
    log(f"training {aid}: {cfg.method_name} {cfg.arch_label()}, budget {args.budget}, init {args.init}")
    commit = git_commit()  # the code that trains, recorded before a long run (the tree may change meanwhile)
    kw = {}
    if cfg.recipe == "value" and getattr(args, "save_evals", False):
        kw["checkpoint"] = lambda ag, u: save_weights(ag, out / f"{aid}.u{u}.pt")
    train = train_value_learner if cfg.recipe == "value" else train_selfplay
    res = train(cfg, args.seed, init=args.init, device=args.device, log=log, weights_dir=out, **kw)
    weights = out / f"{aid}.pt"
    sha = save_weights(res.agent, weights)
    td_games = int(getattr(args, "td_games", OWN_TD_GAMES))
    if td_games < 1:
        raise LhBenchError(f"--td-games must be >= 1, got {td_games}", 2)
    td = own_td(res.agent, td_games)["td_per_step"]
    log(f"own TD loss per step on {td_games} greedy self-play games: {td:.4f}")
    entry = manifest_entry(args, cfg, res, aid, weights, sha, commit, own_td=td)
    merge_manifest(out / "learned.yaml", entry)
    print(
        f"{aid}: self-play {entry['self_play_greedy']:.3f} +- {entry['self_play_sem']:.3f}, "
        f"{entry['updates']} RL + {entry['bc_updates']} BC updates, {entry['env_steps']} env steps, "
        f"own TD/step {td:.4f}, {entry['wall_time_s']:.0f}s -> {weights} (sha256 {sha[:12]}...)"
    )
    return 0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lh_bench.commands.pool_train", description=__doc__.split("\n")[0])
    add_train_args(parser)
    parser.add_argument("--debug", action="store_true")
    args = parser.parse_args(argv)
    try:
        return run_train(args)
    except LhBenchError as exc:
        if args.debug:
            raise
        print(f"lh-bench: error: {exc}", file=sys.stderr)
        return exc.exit_code


if __name__ == "__main__":
    sys.exit(main())
