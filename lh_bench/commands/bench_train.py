"""``lh-bench bench train``: R2D2 training throughput on this machine (:mod:`lh_bench.agents.r2d2.bench`).

Measures, for one architecture Type and method:

- the act loop (:class:`~lh_bench.agents.r2d2.selfplay.SelfPlayActor`: encode every seat, batched network inference
  over all B*P rows, epsilon-greedy, engine step, packed storage into the episode builder): env steps/s;
- pure network inference on the same batch (the same rows and recurrent state, tensors already built), the
  same number of calls, alternating with the loop in slices of 8 steps: the loop's *overhead* is the median
  over slices of ``t_loop / t_net - 1`` (a slice and the network slice beside it see the same machine noise),
  printed with its quartiles;
- learner updates/s (prioritized sample, decode of the packed observations, double-Q loss, backward, Adam);
- replay memory for the paper's buffer sizes.

``register_bench_train(bench_subparsers)`` adds ``train`` to ``lh-bench bench``.
"""

from __future__ import annotations

import json


def register_bench_train(bench_subparsers) -> None:
    p = bench_subparsers.add_parser("train", help="R2D2 act-loop steps/s, updates/s, harness overhead, replay bytes")
    p.add_argument("--type", type=int, default=1, choices=range(1, 6), metavar="1..5", help="architecture Type")
    p.add_argument("--method", default="iql", help="iql | vdn | sad (+op, +aux), default iql")
    p.add_argument("--games", type=int, default=128, help="games in the act loop (default 128)")
    p.add_argument("--steps", type=int, default=320, help="timed act-loop steps (default 320)")
    p.add_argument("--updates", type=int, default=20, help="timed updates (default 20)")
    p.add_argument("--batch", type=int, default=32, help="sequences per update (default 32)")
    p.add_argument("--device", default="auto", help="auto | cpu | cuda")
    p.add_argument(
        "--hidden", type=int, default=0, help="hidden size instead of the Type's (128: the lite tier's fresh learner)"
    )
    p.add_argument(
        "--threads",
        type=int,
        default=None,
        help="torch threads (default: the CPU presets' value, 1, as pool training runs; 0: torch's choice)",
    )
    p.add_argument(
        "--weights",
        metavar="FILE.pt",
        help="time this trained learner (its architecture; --type/--method/--hidden ignored): its self-play games, "
        "and so the sequences an update sees, are as long as a trained learner's (an untrained network's bomb out "
        "in a few moves, and short sequences update faster)",
    )
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=run_bench_train)


def run_bench_train(args) -> int:
    from lh_bench.errors import LhBenchError

    if args.games < 1 or args.steps < 1 or args.updates < 1 or args.batch < 1:
        raise LhBenchError("--games, --steps, --updates and --batch must be >= 1", 2)
    from lh_bench.agents.r2d2.bench import measure

    try:
        res = measure(
            args.type, args.method, args.games, args.steps, args.updates, args.batch, args.device, args.threads,
            args.hidden, args.weights,
        )  # fmt: skip
    except ValueError as exc:
        raise LhBenchError(str(exc), 2) from None
    if args.json:
        print(json.dumps(res, indent=2))
        return 0
    print(f"{res['method']} {res['architecture']} on {res['device']} ({res['torch_threads']} torch threads)")
    print(
        f"act loop: {res['games']} games ({res['rows']} rows): {res['env_steps_per_s']:,.0f} env steps/s, "
        f"{res['loop_s_per_step'] * 1e3:.1f} ms/step vs network alone {res['net_s_per_step'] * 1e3:.1f} ms "
        f"-> overhead {100 * res['overhead_vs_net']:.1f}% (quartiles over {res['rounds']} slices "
        f"{100 * res['overhead_quartiles'][0]:.1f}..{100 * res['overhead_quartiles'][1]:.1f}%)"
    )
    print(
        f"learner: {res['updates_per_s']:.2f} updates/s at {res['batch_items']} sequences per update "
        f"(batches {res['batch_steps_mean']:.0f} steps long on average); the bare "
        f"forward + backward + Adam of the same batch: {res['bare_steps_per_s']:.2f}/s -> harness "
        f"{100 * res['update_harness_share']:.1f}% (quartiles {100 * res['update_harness_quartiles'][0]:.1f}.."
        f"{100 * res['update_harness_quartiles'][1]:.1f}%)"
    )
    for name, r in res["replay"].items():
        print(
            f"replay {name}: {r['bytes_per_item']:,} B/sequence ({r['bytes_per_step_seat']:.1f} B per step and seat), "
            f"{r['total_mib']:,.1f} MiB for {r['capacity']:,} sequences"
        )
    return 0
