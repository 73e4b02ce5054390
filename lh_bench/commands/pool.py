"""``lh-bench pool``: list and show the partner pool, its cross-play matrix, statistics, heatmap and manifest."""

from __future__ import annotations

import json
import sys

from lh_bench.errors import LhBenchError


def register(sub) -> None:
    p = sub.add_parser("pool", help="the partner pool: list, show, cp, stats, heatmap, manifest, train, noop")
    what = p.add_subparsers(dest="pool_what", metavar="WHAT", required=True)

    q = what.add_parser("list", help="every agent with its family, method and self-play")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=cmd_list)

    q = what.add_parser("show", help="one agent's manifest entry")
    q.add_argument("id")
    q.set_defaults(func=cmd_show)

    q = what.add_parser("cp", help="compute the cross-play matrix (cached by content hash)")
    q.add_argument("--games", type=int, default=500, help="games per pair (default 500)")
    q.add_argument("--seed", type=int, default=0)
    q.add_argument(
        "--agents", nargs="+",
        help="pool ids and your own policies (MODULE:CLASS, FILE.py:CLASS) (default: every pool agent)",
    )  # fmt: skip
    q.add_argument("--out", help="write the mean matrix to this CSV (s.e.m. to *_sem.csv)")
    q.add_argument("--ship", action="store_true", help="write the default pool's shipped matrix (harness/pool/data/)")
    q.add_argument("--no-cache", action="store_true")
    q.add_argument("--quiet", action="store_true")
    q.add_argument(
        "--precision", choices=("fp32", "bf16"), default="fp32",
        help="learned agents' inference precision: fp32 (default, the shipped matrix's) or bf16 (about 2x faster "
        "on CPUs with native bf16, slightly different numbers)",
    )  # fmt: skip
    from lh_bench.harness.executor import add_executor_arguments

    add_executor_arguments(q)  # --backend local|ray, --workers N, --address: rule pairs go out in blocks
    q.set_defaults(func=cmd_cp)

    q = what.add_parser("stats", help="SP, Intra-CP and Inter-CP per agent and per group")
    q.add_argument(
        "--paper",
        action="store_true",
        help="the paper's published 100x100 matrix with its method groups and its 20 held-out agents (shipped)",
    )
    q.add_argument("--cp", help="CP matrix CSV (default: the shipped one)")
    q.add_argument("--groups", default="family", help="family|method, or a CSV agent table like the paper's")
    q.add_argument("--held-out", nargs="+", help="held-out ids for Inter-CP (default: all agents of other groups)")
    q.add_argument("--agents", action="store_true", help="print the per-agent table too")
    q.add_argument(
        "--bands",
        action="store_true",
        help="how graded the matrix is: the CP band histogram of all pairs, within- vs between-group means and "
        "the learner's view (harness/pool/cp_bands.py)",
    )
    q.add_argument("--learner", help="--bands: the learner whose view is shown (default: the pool's default learner)")
    q.add_argument("--vs-paper", action="store_true", help="--bands: the paper's matrix side by side")
    q.add_argument("--json", action="store_true")
    q.set_defaults(func=cmd_stats)

    q = what.add_parser("heatmap", help="PNG heatmap of a CP matrix ordered by group")
    q.add_argument("--cp", help="CP matrix CSV (default: the shipped one)")
    q.add_argument("--groups", default="family", help="family|method, or a CSV agent table like the paper's")
    q.add_argument("--out", default="pool_cp.png")
    q.set_defaults(func=cmd_heatmap)

    q = what.add_parser("manifest", help="regenerate the pool manifest from the registry and the shipped matrix")
    g = q.add_mutually_exclusive_group()
    g.add_argument("--write", action="store_true", help="write harness/pool/pool_manifest.yaml")
    g.add_argument("--check", action="store_true", help="exit 1 if the shipped manifest is out of date")
    q.set_defaults(func=cmd_manifest)

    from lh_bench.commands.pool_noop import register_noop
    from lh_bench.commands.pool_train import register_train

    register_train(what)
    register_noop(what)


def _pool():
    from lh_bench.harness.pool.manifest import load_pool

    return load_pool()


def cmd_list(args) -> int:
    from tabulate import tabulate

    pool = _pool()
    rows = [a.to_dict() for a in pool.agents.values()]
    if args.json:
        print(json.dumps({"pool": pool.name, "version": pool.version, "agents": rows}, indent=2))
        return 0
    table = [
        [a.id, a.kind, a.family, a.method, a.encoding, "" if a.self_play is None else f"{a.self_play:.2f}"]
        for a in pool.agents.values()
    ]
    print(f"{pool.name} v{pool.version}: {len(table)} agents")
    print(tabulate(table, headers=["id", "kind", "family", "method", "encoding", "self-play"]))
    return 0


def cmd_show(args) -> int:
    import yaml

    a = _pool().get(args.id)
    print(yaml.safe_dump(a.to_dict(), sort_keys=False, width=120), end="")
    return 0


def cmd_cp(args) -> int:
    from tabulate import tabulate

    from lh_bench.harness.pool.crossplay import DEFAULT_CP_PATH, DEFAULT_SEM_PATH, compute_cp

    pool = _pool()
    if args.ship and args.agents:
        raise LhBenchError("--ship computes the matrix of every pool agent; drop --agents")
    reuse = None
    if args.ship and DEFAULT_CP_PATH.exists():
        from lh_bench.harness.pool.crossplay import load_default_cp

        reuse = load_default_cp()
    from lh_bench.harness.executor import executor_from_args

    if args.ship and any(":" in a for a in args.agents or []):
        raise LhBenchError("--ship writes the pool's own matrix; it takes no code agents")
    if args.precision != "fp32" and (args.ship or any(":" in a for a in args.agents or [])):
        raise LhBenchError("--precision bf16 is for the pool's own agents, not for --ship or code agents")
    with executor_from_args(args) as executor:

        def pool_matrix(ids):
            return compute_cp(
                pool, ids, args.games, args.seed, use_cache=not args.no_cache, quiet=args.quiet, reuse=reuse,
                executor=executor, precision=args.precision,
            )  # fmt: skip

        if any(":" in a for a in args.agents or []):
            from lh_bench.harness.agent_eval import cp_with_code

            m = cp_with_code(args.agents, args.games, args.seed, pool_matrix)
        else:
            m = pool_matrix(args.agents)
    if args.ship:
        DEFAULT_CP_PATH.parent.mkdir(parents=True, exist_ok=True)
        m.to_csv(DEFAULT_CP_PATH, DEFAULT_SEM_PATH)
        print(f"wrote {DEFAULT_CP_PATH} and {DEFAULT_SEM_PATH} ({len(m.ids)} agents, {m.games} games, key {m.key})")
    if args.out:
        out = args.out
        m.to_csv(out, out[:-4] + "_sem.csv" if out.endswith(".csv") else out + ".sem.csv")
        print(f"wrote {out}")
    if not (args.ship or args.out):
        n = len(m.ids)
        print(f"cross-play of {n} agents, {m.games} games per pair, seed {m.seed}, key {m.key or '-'}")
        if n <= 12:
            print(tabulate(m.mean, headers=m.ids, showindex=m.ids, floatfmt=".2f"))
        else:
            print("(use --out FILE to write the matrix)")
    return 0


def _matrix_and_groups(cp_path, groups_arg):
    from lh_bench.harness.pool.cp_io import read_method_groups
    from lh_bench.harness.pool.crossplay import load_cp_csv, load_default_cp

    m = load_cp_csv(cp_path) if cp_path else load_default_cp()
    if groups_arg in ("family", "method"):
        pool = _pool()
        known = pool.groups(groups_arg)
        missing = [i for i in m.ids if i not in known]
        if missing:
            raise LhBenchError(
                f"{cp_path or 'the shipped matrix'}: agent(s) not in the pool: {', '.join(missing[:5])}; "
                "give --groups AGENT_TABLE.csv for a foreign matrix"
            )
        groups = {i: known[i] for i in m.ids}
    else:
        groups = read_method_groups(groups_arg)
        missing = [i for i in m.ids if i not in groups]
        if missing:
            raise LhBenchError(f"{groups_arg}: no entry for agent(s) {', '.join(missing[:5])}")
    return m, groups


def cmd_stats(args) -> int:
    from tabulate import tabulate

    from lh_bench.harness.pool import cp_io, cp_stats

    if args.paper:
        if args.cp:
            raise LhBenchError("--paper and --cp exclude each other", 2)
        args.cp = str(cp_io.PAPER_CP)
        args.groups = str(cp_io.PAPER_AGENTS)
        if not args.held_out:
            args.held_out = cp_io.agents_with_role(cp_io.read_agent_table(cp_io.PAPER_AGENTS))
    m, groups = _matrix_and_groups(args.cp, args.groups)
    if args.bands:
        return _print_bands(args, m, groups)
    held = args.held_out
    if held:
        unknown = [h for h in held if h not in m.ids]
        if unknown:
            raise LhBenchError(f"--held-out: unknown agent(s) {', '.join(unknown)}")
    per_group = cp_stats.group_cp(m.mean, m.ids, groups, held)
    per_agent = cp_stats.agent_cp(m.mean, m.ids, groups, held)
    if args.json:
        print(
            json.dumps(
                {
                    "groups": [g.__dict__ for g in per_group],
                    "agents": [per_agent.row(i) for i in m.ids],
                    "inter_cp_over": held or "agents of other groups",
                },
                indent=2,
            )
        )
        return 0
    over = f"the {len(held)} held-out agents" if held else "every agent of the other groups"
    print(f"{len(m.ids)} agents in {len(per_group)} groups; Inter-CP over {over}")
    print(
        tabulate(
            [[g.group, g.n, g.sp, g.intra, g.inter] for g in per_group],
            headers=["group", "n", "SP", "Intra-CP", "Inter-CP"],
            floatfmt=".2f",
        )
    )
    sp = float(per_agent.sp.mean())
    inter = float(sum(g.inter * g.n for g in per_group) / len(m.ids))
    print(f"mean SP {sp:.2f}, mean Inter-CP {inter:.2f} ({100 * inter / sp:.0f}% of SP)")
    if args.agents:
        rows = [list(per_agent.row(i).values()) for i in m.ids]
        print(tabulate(rows, headers=["id", "group", "SP", "Intra-CP", "Inter-CP"], floatfmt=".2f"))
    return 0


def _band_report(M, ids, groups, learner, learned=None) -> dict:
    from lh_bench.harness.pool import cp_bands

    view = cp_bands.learner_view(M, ids, learner, groups) if learner else None
    out = {
        "histogram": cp_bands.band_histogram(M).to_dict(),
        "groups": cp_bands.group_means(M, groups, ids).to_dict(),
        "learner": view.to_dict() if view else None,
    }
    if learned is not None:
        out["learned_clusters"] = cp_bands.convention_clusters(M, ids, learned)
    return out


def _learned_ids(ids) -> list[str] | None:
    """The pool's learned agents among ``ids`` (None when the matrix holds none: e.g. the paper's)."""
    pool = _pool()
    known = set(pool.ids)
    learned = [a for a in ids if a in known and pool.get(a).kind == "learned"]
    return learned or None


def _print_bands(args, m, groups) -> int:
    from tabulate import tabulate

    from lh_bench.harness.pool import cp_io
    from lh_bench.harness.pool.cp_bands import BANDS, CLUSTER_SHARE

    learner = args.learner
    if learner is None and not args.paper and not args.cp:
        learner = _pool().default_learner
    if learner is None and args.paper:
        learner = cp_io.agents_with_role(cp_io.read_agent_table(cp_io.PAPER_AGENTS), "learner")[0]
    if learner is not None and learner not in m.ids:
        raise LhBenchError(f"--learner {learner!r} is not in the matrix", 2)
    reports = {"this": _band_report(m.mean, m.ids, groups, learner, None if args.paper else _learned_ids(m.ids))}
    if args.vs_paper:
        pm, pids = cp_io.read_cp_csv(cp_io.PAPER_CP)
        table = cp_io.read_agent_table(cp_io.PAPER_AGENTS)
        plearner = cp_io.agents_with_role(table, "learner")[0]
        reports["paper"] = _band_report(pm, pids, cp_io.method_groups(table, cp_io.PAPER_AGENTS), plearner)
    if args.json:
        print(json.dumps(reports, indent=2))
        return 0
    names = list(reports)
    rows = []

    def pct(x):
        return f"{100 * x:.1f}%"

    h = {k: r["histogram"] for k, r in reports.items()}
    rows.append(["agents / pairs"] + [f"{h[k]['agents']} / {h[k]['pairs']}" for k in names])
    for b, (lo, hi) in enumerate(BANDS):
        rows.append([f"pairs at CP {lo:g}-{hi:g}"] + [pct(h[k]["shares"][b]) for k in names])
    rows.append(["pairs at CP 5-15"] + [pct(h[k]["share_5_15"]) for k in names])
    rows.append(["pairs at CP 15-25"] + [pct(h[k]["share_15_25"]) for k in names])
    rows.append(["mean / median CP"] + [f"{h[k]['mean']:.2f} / {h[k]['median']:.2f}" for k in names])
    g = {k: r["groups"] for k, r in reports.items()}
    rows.append(["within-group mean CP"] + [f"{g[k]['within']:.2f}" for k in names])
    rows.append(["between-group mean CP"] + [f"{g[k]['between']:.2f}" for k in names])
    rows.append(["between / within"] + [f"{g[k]['ratio']:.2f}" for k in names])
    lv = {k: r["learner"] for k, r in reports.items()}
    if any(lv.values()):
        rows.append(["learner"] + [v["learner"] if v else "-" for v in lv.values()])
        counts = "/".join(f"{lo:g}-{hi:g}" for lo, hi in BANDS)
        views = list(lv.values())

        def each(fn):
            return [fn(v) if v else "-" for v in views]

        rows.append([f"learner's pool per band ({counts})"] + each(lambda v: "/".join(map(str, v["counts"]))))
        rows.append(
            ["learner's pool at CP 3-12"] + each(lambda v: f"{pct(v['share_3_12'])} from {v['groups_3_12']} groups")
        )
        rows.append(["learner's pool at CP 5-15"] + each(lambda v: pct(v["share_5_15"])))
    cl = {k: r.get("learned_clusters") for k, r in reports.items()}
    if any(cl.values()):
        share = f"{100 * CLUSTER_SHARE:g}%"
        rows.append([f"learned convention clusters (CP > {share} of SP links two)"] + [
            f"{len(c)}: " + " | ".join(", ".join(x) for x in c) if c else "-" for c in cl.values()
        ])  # fmt: skip
    headers = [""] + ["this matrix" if k == "this" else "the paper's" for k in names]
    print(tabulate(rows, headers=headers))
    return 0


def cmd_heatmap(args) -> int:
    from lh_bench.reports.heatmap import plot_cp_heatmap

    m, groups = _matrix_and_groups(args.cp, args.groups)
    path = plot_cp_heatmap(m.mean, m.ids, groups, args.out, title=f"cross-play, {len(m.ids)} agents")
    print(f"wrote {path}")
    return 0


def cmd_manifest(args) -> int:
    from lh_bench.harness.pool.crossplay import DEFAULT_CP_PATH, load_default_cp
    from lh_bench.harness.pool.manifest import MANIFEST_PATH, build_manifest, manifest_text

    sp = None
    if DEFAULT_CP_PATH.exists():
        m = load_default_cp()
        sp = {i: m.mean[k, k] for k, i in enumerate(m.ids)}
    text = manifest_text(build_manifest(sp))
    if args.write:
        tmp = MANIFEST_PATH.with_name(MANIFEST_PATH.name + ".tmp")
        tmp.write_text(text)
        tmp.replace(MANIFEST_PATH)
        print(f"wrote {MANIFEST_PATH}")
        return 0
    if args.check:
        current = MANIFEST_PATH.read_text() if MANIFEST_PATH.exists() else ""
        if current != text:
            print(f"{MANIFEST_PATH} is out of date: run 'lh-bench pool manifest --write'", file=sys.stderr)
            return 1
        print(f"{MANIFEST_PATH} is up to date")
        return 0
    print(text, end="")
    return 0
