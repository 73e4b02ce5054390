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
    e.add_argument(
        "--load",
        type=int,
        default=0,
        metavar="N",
        help="instead: serial vs parallel vs the engine's choice at B = 4096 with N CPU-bound background processes",
    )
    e.add_argument("--json", action="store_true", help="print the raw results as JSON")
    e.set_defaults(func=run_engine)
    from lh_bench.commands.bench_train import register_bench_train

    register_bench_train(what)


def _env_rows(seconds: float, with_hle: bool) -> list[dict]:
    """The PettingZoo AEC env next to HLE's rl_env (none without PettingZoo)."""
    try:
        from lh_bench.harness.envs.bench import aec_moves_per_second, hle_env_moves_per_second
    except ImportError:
        return []
    rows = [aec_moves_per_second(seconds)]
    if with_hle:
        try:
            ref = hle_env_moves_per_second(seconds)
        except ImportError:
            return rows
        rows[0]["ratio"] = rows[0]["moves_per_s"] / ref["moves_per_s"]
        rows.append(ref)
    return rows


def run_engine(args) -> int:
    from tabulate import tabulate

    if args.load:
        from lh_bench.suite.bench_load import threads_under_load

        res = threads_under_load(batch=max(args.batches), load=args.load, seconds=min(args.seconds, 1.0))
        if args.json:
            print(json.dumps(res, indent=2))
            return 0
        print(
            f"B = {res['batch']}, {res['background_processes']} background processes, load average "
            f"{res['load_average_1min_at_start']:.2f}, {res['numba_threads']} numba threads, median of "
            f"{res['rounds']} interleaved slices of {res['slice_seconds']} s"
        )
        for mode, v in res["steps_per_s"].items():
            print(f"  {mode:8s} {v:12,.0f} steps/s  {v / res['steps_per_s']['serial']:.2f}x serial")
        print(f"  auto ran the parallel driver in {100 * res['auto_parallel_share']:.0f}% of its calls")
        return 0
    from lh_bench.suite.bench import run_engine_benchmark

    res = run_engine_benchmark(tuple(args.batches), args.seconds, with_hle=not args.no_hle)
    res["envs"] = _env_rows(args.seconds, not args.no_hle)
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(res["work"])
    print(f"cores {res['cpu_count']}, numba threads {res['numba_threads']}, jit/cache load {res['jit_seconds']:.2f}s")
    if res.get("hle_missing"):
        print("HLE not installed, no reference: CMAKE_POLICY_VERSION_MINIMUM=3.5 pip install '.[test]'")
    rows = [
        [
            r["impl"] + (f" ({r['mode']})" if "mode" in r else ""),
            r["batch"],
            r["threads"],
            f"{r['steps_per_s']:,.0f}",
            f"{r['ratio_vs_hle_python']:.0f}x" if "ratio_vs_hle_python" in r else "",
            f"{(r.get('state_bytes', 0) + r.get('obs_bytes', 0)) / 2**20:.2f}" if "state_bytes" in r else "",
        ]
        for r in res["rows"]
    ]
    print(tabulate(rows, headers=["implementation", "B", "threads", "steps/s", "vs HLE python", "state+obs MiB"]))
    if res["per_step"]:
        print("\none game at a time, the observation of the seat on turn each step:")
        rows = [
            [r["impl"], f"{r['steps_per_s']:,.0f}", f"{r['us_per_step']:.2f}",
             f"{r['ratio_vs_hle_python']:.1f}x" if "ratio_vs_hle_python" in r else ""]
            for r in res["per_step"]
        ]  # fmt: skip
        env = res.get("envs", [])
        rows += [[r["impl"], f"{r['moves_per_s']:,.0f}", f"{1e6 / r['moves_per_s']:.2f}",
                  f"{r['ratio']:.1f}x" if "ratio" in r else ""] for r in env]  # fmt: skip
        print(tabulate(rows, headers=["implementation", "steps/s", "us/step", "vs HLE"]))
    return 0
