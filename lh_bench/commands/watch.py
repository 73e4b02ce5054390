"""``lh-bench watch --agents A B --seed S --out game.html``: play one game and save it for viewing.

``--format html`` (default) writes a self-contained page that steps through the game; ``hanablive`` writes
hanab.live's JSON game format (upload it on the site to watch it there); ``json`` writes the raw record.
"""

from __future__ import annotations

import json
from pathlib import Path

from lh_bench.errors import LhBenchError

FORMATS = ("html", "hanablive", "json")


def register(sub) -> None:
    p = sub.add_parser(
        "watch",
        help="play one game and write a step-through HTML page or a hanab.live JSON game",
        description="Play agent A (seat 0, moves first) with agent B (seat 1) on the deal of --seed and record "
        "every state.",
    )
    p.add_argument("--agents", nargs=2, required=True, metavar=("A", "B"), help="two agent specs (pool ids, ...)")
    p.add_argument("--seed", type=int, default=0, help="deal and agent seed (default 0)")
    p.add_argument("--format", choices=FORMATS, default="html", help="html (default), hanablive or json")
    p.add_argument("--out", help="output file (default game.html, or game.json for hanablive/json)")
    p.set_defaults(func=cmd_watch)


def cmd_watch(args) -> int:
    from lh_bench.harness import threads
    from lh_bench.reports.game_viewer import game_page_html, hanablive_json, record_game

    if args.seed < 0:
        raise LhBenchError(f"--seed must be >= 0, got {args.seed}")
    out = Path(args.out or ("game.html" if args.format == "html" else "game.json"))
    if out.is_dir():
        raise LhBenchError(f"--out {out} is a folder; give a file name")
    if not out.parent.exists():
        raise LhBenchError(f"--out: folder {out.parent} does not exist")
    threads.configure()
    record = record_game(args.agents[0], args.agents[1], args.seed)
    if args.format == "html":
        text = game_page_html(record)
    elif args.format == "hanablive":
        text = json.dumps(hanablive_json(record), indent=1) + "\n"
    else:
        text = json.dumps(record, indent=1) + "\n"
    out.write_text(text)
    a, b = record["players"]
    print(
        f"{a} + {b}, seed {args.seed}: score {record['score']} ({record['status'].replace('_', ' ')}), "
        f"{record['moves']} moves; wrote {out}"
    )
    return 0
