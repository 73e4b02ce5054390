"""The R2D2 self-play act loop vs pure network inference on the same batch, side by side in one run.

    python -m pytest -n 0 benchmarks/test_act_loop_speed.py --benchmark-columns=median,mean,rounds

Both benchmarks of a group use one Type-1 IQL agent on one torch thread: ``act_loop`` is one step of
:class:`~lh_bench.agents.r2d2.selfplay.SelfPlayActor` (observe every seat, the batched network call, epsilon-greedy,
engine step, packed storage); ``network_alone`` is the network call alone on the same rows, input and recurrent
state. The harness overhead is median(act_loop) / median(network_alone) - 1; ``lh-bench bench train`` prints it
from interleaved slices, which is steadier on a noisy machine (docs/performance.md).
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lh_bench.agents.r2d2.agent import R2D2Agent
from lh_bench.agents.r2d2.config import make_config
from lh_bench.agents.r2d2.selfplay import SelfPlayActor
from lh_bench.suite.packing import sad_from_hle


def _actor(games: int) -> SelfPlayActor:
    cfg = make_config("cpu_small", type=1, method="iql", num_games=games, replay_capacity=1024, torch_threads=1)
    agent = R2D2Agent(cfg, device="cpu", seed=0)
    actor = SelfPlayActor(agent, games, seed_base=1 << 40)
    agent.ensure_replay(seats=1, rows=games * actor.P)
    actor.run(100)  # compile and warm up (episodes end and are stored from about step 40)
    return actor


@pytest.mark.parametrize("games", [128, 512])
def test_act_loop(benchmark, games):
    benchmark.group = f"act loop vs network, {games} games"
    actor = _actor(games)
    benchmark.pedantic(actor.run, args=(1,), rounds=60, warmup_rounds=4)


@pytest.mark.parametrize("games", [128, 512])
def test_network_alone(benchmark, games):
    benchmark.group = f"act loop vs network, {games} games"
    actor = _actor(games)
    agent, game = actor.agent, actor.game
    bits = actor.engine.encode_hle().reshape(games * game.players, -1)
    x = torch.from_numpy(sad_from_hle(bits, game))
    legal = torch.from_numpy(actor.engine.legal_mask().reshape(bits.shape[0], -1)).float()
    hid = actor.ctx.hid.clone()

    def call():
        with torch.no_grad():
            agent.online.act(x, legal, hid)

    benchmark.pedantic(call, rounds=60, warmup_rounds=4)
    assert np.isfinite(x.numpy()).all()
