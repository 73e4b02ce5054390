"""R2D2 training throughput on this machine (``lh-bench bench train``).

Measures, for one architecture Type and method:

- the act loop (:class:`~lh_bench.agents.r2d2.selfplay.SelfPlayActor`: encode every seat, batched network inference
  over all B*P rows, epsilon-greedy, engine step, packed storage into the episode builder): env steps/s;
- pure network inference on the same batch (the same rows and recurrent state, tensors already built), the
  same number of calls, alternating with the loop in slices of 8 steps: the loop's *overhead* is the median
  over slices of ``t_loop / t_net - 1`` (a slice and the network slice beside it see the same machine noise),
  printed with its quartiles;
- learner updates/s (prioritized sample, decode of the packed observations, double-Q loss, backward, Adam) next
  to the bare forward + backward + Adam of the same network on one batch (:mod:`.update_bench`);
- replay memory for the paper's buffer sizes.
"""

from __future__ import annotations

import time

import numpy as np
import torch

from lh_bench.suite.packing import sad_from_hle

from .agent import R2D2Agent
from .config import make_config, parse_method
from .selfplay import SelfPlayActor
from .sequence_replay import replay_bytes
from .update_bench import update_vs_bare

SLICE = 8  # act-loop steps per timed slice


def bench_learner(
    type_: int = 1,
    method: str = "iql",
    games: int = 128,
    batch: int = 32,
    device: str = "auto",
    threads: int | None = None,
    hidden: int = 0,
    filled: bool = False,
    weights: str | None = None,
) -> tuple[R2D2Agent, SelfPlayActor]:
    """The benchmark's learner (seed 0, ``cpu_small`` settings, replay of max(4 x batch, 1024) sequences) and a
    self-play actor of ``games`` games feeding its replay: not yet run, or with ``filled`` run until the replay
    is ready for updates. ``weights``: a trained learner's ``.pt`` instead (its own architecture and method;
    ``type_``, ``method`` and ``hidden`` are ignored), whose self-play games, and so its replay's sequences, run
    as long as a trained learner's do (an untrained network's games end in a few moves)."""
    sizes = dict(num_games=games, batch_size=batch, replay_capacity=max(4 * batch, 1024), burn_in=max(2 * batch, 64))
    if weights is not None:
        from .pair_actor import load_trainable

        agent = load_trainable(
            weights, None, seed=0, device=device, **sizes, **({} if threads is None else {"torch_threads": threads})
        )
    else:
        cfg = make_config(
            "cpu_small",
            type=type_,
            **parse_method(method),
            **sizes,
            **({} if threads is None else {"torch_threads": threads}),
            **({"hidden": hidden} if hidden else {}),
        )
        agent = R2D2Agent(cfg, device=device, seed=0)
    actor = SelfPlayActor(agent, games, seed_base=1 << 40)
    agent.ensure_replay(seats=actor.seats_per_item, rows=actor.B * (1 if actor.vdn else actor.P))
    while filled and not agent.ready():
        actor.run(8)
    return agent, actor


def measure(
    type_: int = 1,
    method: str = "iql",
    games: int = 128,
    steps: int = 320,
    updates: int = 20,
    batch: int = 32,
    device: str = "auto",
    threads: int | None = None,
    hidden: int = 0,
    weights: str | None = None,
) -> dict:
    """The figures of the module docstring as a dict (see ``lh-bench bench train --json``); ``weights``: time a
    trained learner (:func:`bench_learner`)."""
    agent, actor = bench_learner(type_, method, games, batch, device, threads, hidden, weights=weights)
    cfg = agent.config
    actor.run(8)  # compile / warm up
    sync = torch.cuda.synchronize if agent.device.type == "cuda" else (lambda: None)
    game = actor.game

    def net_inputs():
        """Pure network inference on the same rows: real observations of the current state, its hidden state."""
        bits = actor.engine.encode_hle().reshape(games * game.players, -1)
        gb = np.zeros((bits.shape[0], game.last_action_dim), np.uint8) if cfg.sad else None
        x = torch.from_numpy(sad_from_hle(bits, game, gb)).to(agent.device)
        legal = torch.from_numpy(actor.engine.legal_mask().reshape(bits.shape[0], -1)).to(agent.device).float()
        return x, legal, actor.ctx.hid.clone()

    # loop and network alone alternate in slices of `SLICE` steps, so a burst of machine noise hits a loop slice
    # and the network slice beside it alike; the overhead is the median over slices of their ratio
    rounds = max(1, steps // SLICE)
    per = [steps // rounds + (1 if r < steps % rounds else 0) for r in range(rounds)]
    loop_t, net_t, env_steps = [], [], 0
    for k in per:
        s0 = actor.stats.env_steps
        sync()
        t0 = time.perf_counter()
        actor.run(k)
        sync()
        loop_t.append((time.perf_counter() - t0) / k)
        env_steps += actor.stats.env_steps - s0
        x, legal, hid = net_inputs()
        with torch.no_grad():
            agent.online.act(x, legal, hid)
            sync()
            t0 = time.perf_counter()
            for _ in range(k):
                _, hid = agent.online.act(x, legal, hid)
            sync()
        net_t.append((time.perf_counter() - t0) / k)
    t_loop = sum(t * k for t, k in zip(loop_t, per))
    loop_step, net_step = float(np.median(loop_t)), float(np.median(net_t))
    ratio = np.asarray(loop_t) / np.asarray(net_t)
    q1, q3 = (float(v) - 1.0 for v in np.percentile(ratio, [25, 75]))

    while not agent.ready():
        actor.run(8)
    upd = update_vs_bare(agent, updates, sync=sync)
    item_seats = actor.seats_per_item
    return {
        "type": type_,
        "method": cfg.method_name,
        "architecture": cfg.arch_label(),
        "device": str(agent.device),
        "torch_threads": torch.get_num_threads(),
        "games": games,
        "rows": games * game.players,
        "act_steps": steps,
        "env_steps_per_s": env_steps / t_loop,
        "loop_s_per_step": loop_step,
        "net_s_per_step": net_step,
        "overhead_vs_net": float(np.median(ratio)) - 1.0,
        "overhead_quartiles": [q1, q3],
        "rounds": rounds,
        "updates": updates,
        "batch_items": cfg.effective(game.players)["batch_size"] if item_seats > 1 else batch,
        "weights": weights,
        "updates_per_s": upd["updates_per_s"],
        "batch_steps_mean": upd["batch_steps_mean"],
        "bare_steps_per_s": upd["bare_steps_per_s"],
        "update_harness_share": upd["harness_share"],
        "update_harness_quartiles": upd["harness_share_quartiles"],
        "replay": {
            "iql_32768_sad_aux": replay_bytes(32768, 80, 1, True, True),
            "iql_32768_plain": replay_bytes(32768, 80, 1, False, False),
            "iql_65536_plain": replay_bytes(65536, 80, 1, False, False),
            "vdn_65536_sad_aux": replay_bytes(65536, 80, 2, True, True),
        },
    }
