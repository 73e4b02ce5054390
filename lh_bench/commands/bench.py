"""``lh-bench bench engine``: engine throughput side by side with HLE's Python API; ``lh-bench bench train``:
R2D2 training throughput (:mod:`lh_bench.commands.bench_train`)."""

from __future__ import annotations

import json


def register(sub) -> None:
    p = sub.add_parser("bench", help="measure speed (engine vs HLE; R2D2 training)")
    what = p.add_subparsers(dest="bench_what", metavar="WHAT", required=True)
    e = what.add_parser("engine", help="random legal play + HLE encoding of every seat, vs HLE's Python API")
    e.add_argument("--batches", type=int, nargs="+", default=[1, 256, 4096], help="batch sizes B (default 1 256 4096)")
    e.add_argument("--seconds", type=float, default=2.0, help="seconds per measurement (default 2)")
    e.add_argument("--no-hle", action="store_true", help="skip the HLE reference")
    e.add_argument("--json", action="store_true", help="print the raw results as JSON")
    e.set_defaults(func=run_engine)
    from lh_bench.commands.bench_train import register_bench_train

    register_bench_train(what)


def run_engine(args) -> int:
    from tabulate import tabulate

    from lh_bench.suite.bench import run_engine_benchmark

    res = run_engine_benchmark(tuple(args.batches), args.seconds, with_hle=not args.no_hle)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(res["work"])
    print(f"cores {res['cpu_count']}, numba threads {res['numba_threads']}, jit/cache load {res['jit_seconds']:.2f}s")
    if res.get("hle_missing"):
        print("HLE not installed, no reference: CMAKE_POLICY_VERSION_MINIMUM=3.5 pip install '.[test]'")
    rows = [
        [
            r["impl"],
            r["batch"],
            r["threads"],
            f"{r['steps_per_s']:,.0f}",
            f"{r['ratio_vs_hle_python']:.0f}x" if "ratio_vs_hle_python" in r else "",
            f"{(r.get('state_bytes', 0) + r.get('obs_bytes', 0)) / 2**20:.2f}" if "state_bytes" in r else "",
        ]
        for r in res["rows"]
    ]
    print(tabulate(rows, headers=["implementation", "B", "threads", "steps/s", "vs HLE python", "state+obs MiB"]))
    return 0
