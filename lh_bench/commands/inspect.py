"""``lh-bench inspect AGENT``: an agent's action matrix (PNG) and convention fingerprint (markdown + JSON)."""

from __future__ import annotations

import re

from lh_bench.errors import LhBenchError


def register(sub) -> None:
    p = sub.add_parser(
        "inspect",
        help="convention analysis of an agent: action matrix PNG and fingerprint table",
        description="Play evaluation games of AGENT with a partner (itself by default) and write action_matrix.png "
        "(P(agent's response | partner's last move)), fingerprint.md and fingerprint.json into --out.",
    )
    p.add_argument("agent", help="pool id (e.g. col-new-01), R2D2 weights file (.pt), MODULE:CLASS or FILE.py:CLASS")
    p.add_argument("--partner", help="the partner's spec (default: a second copy of AGENT)")
    p.add_argument("--games", type=int, default=1000, help="games (default 1000)")
    p.add_argument("--seed", type=int, default=0, help="evaluation seed: the deals of 'evaluate' (default 0)")
    p.add_argument("--out", help="output folder (default inspect-AGENT[-with-PARTNER])")
    p.add_argument("--batch", type=int, default=1024, help="games played at once (default 1024)")
    p.add_argument(
        "--compare",
        nargs="+",
        metavar="OTHER",
        help="also play each OTHER with itself and print how differently it responds to its partner's moves "
        "(harness/inspect_agent.py: response_distance), beside AGENT against itself on other deals (the noise)",
    )
    p.set_defaults(func=cmd_inspect)


def _slug(spec: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", spec.rsplit("/", 1)[-1]).strip("_") or "agent"


def cmd_inspect(args) -> int:
    from lh_bench.harness import threads
    from lh_bench.harness.inspect_agent import fingerprint_markdown, inspect_agent, write_report

    if args.games < 1:
        raise LhBenchError(f"--games must be >= 1, got {args.games}")
    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}")
    if args.batch < 1:
        raise LhBenchError(f"--batch must be >= 1, got {args.batch}")
    out = args.out
    if out is None:
        out = f"inspect-{_slug(args.agent)}" + (f"-with-{_slug(args.partner)}" if args.partner else "")
    threads.configure()
    result = inspect_agent(args.agent, args.partner, games=args.games, seed=args.seed, batch=args.batch)
    paths = write_report(result, out)
    print(fingerprint_markdown(result))
    for kind, path in paths.items():
        print(f"wrote {kind}: {path}")
    if args.compare:
        print_comparison(args, result)
    return 0


def print_comparison(args, result) -> None:
    """The response distance of AGENT to each ``--compare`` agent (each with itself, on the same deals), and of
    AGENT to itself on the next seed's deals: two samples of one agent, the scale the others are read against."""
    from lh_bench.harness.inspect_agent import inspect_agent, response_distance

    def run(agent, seed):
        return inspect_agent(agent, None, games=args.games, seed=seed, batch=args.batch)

    rows = [
        (f"{args.agent} (seed {args.seed + 1}: the noise)", response_distance(result, run(args.agent, args.seed + 1)))
    ]
    rows += [(other, response_distance(result, run(other, args.seed))) for other in args.compare]
    print(f"\nresponse distance to {args.agent} (total variation of P(response | partner's move), {args.games} games)")
    for name, dist in rows:
        print(f"  {dist:6.3f}  {name}")
