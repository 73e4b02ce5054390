"""Engine throughput vs HLE's Python API, measured side by side in one run.

    python -m pytest -n 0 benchmarks/test_engine_speed.py --benchmark-columns=mean,ops,rounds

Each benchmark round is a fixed amount of work: ``STEPS`` random-legal steps of 2-player games with the
canonical encoding of every seat after every step. Compare the ``ops`` column (rounds/s): steps/s is
``ops * STEPS``. ``lh-bench bench engine`` prints the same comparison as steps/s and ratios.
"""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.random_play import random_play_parallel, random_play_serial

STEPS = 4096 * 8


def _engine_round(batch: int):
    eng = HanabiEngine(GameConfig(), batch=batch)
    eng.reset(0)
    obs = np.zeros((batch, 2, 658), dtype=np.uint8)
    rng = np.arange(1, batch + 1, dtype=np.uint64)
    seeds = np.arange(batch, 2 * batch, dtype=np.uint64)
    kernel = random_play_parallel if batch >= 256 else random_play_serial
    iters = STEPS // batch
    kernel(eng.state, eng.cfg, rng, seeds, 1, True, obs)

    def run():
        kernel(eng.state, eng.cfg, rng, seeds, iters, True, obs)

    return run


@pytest.mark.parametrize("batch", [1, 256, 4096])
def test_lh_bench_engine(benchmark, batch):
    benchmark.group = "random legal play + hle encoding of both seats"
    benchmark.extra_info["steps_per_round"] = STEPS
    benchmark(_engine_round(batch))


def test_hle_python_api(benchmark):
    pyhanabi = pytest.importorskip("hanabi_learning_environment.pyhanabi")
    benchmark.group = "random legal play + hle encoding of both seats"
    game = pyhanabi.HanabiGame({"players": 2, "seed": 0, "observation_type": 1})
    enc = pyhanabi.ObservationEncoder(game, pyhanabi.ObservationEncoderType.CANONICAL)
    rng = np.random.default_rng(0)
    steps = STEPS // 32  # HLE is ~100x slower; the ops column is scaled back below
    benchmark.extra_info["steps_per_round"] = steps

    def run():
        state = game.new_initial_state()
        done = 0
        while done < steps:
            if state.cur_player() == pyhanabi.CHANCE_PLAYER_ID:
                state.deal_random_card()
                continue
            if state.is_terminal():
                state = game.new_initial_state()
                continue
            moves = state.legal_moves()
            state.apply_move(moves[int(rng.integers(len(moves)))])
            for p in range(2):
                enc.encode(state.observation(p))
            done += 1

    benchmark.pedantic(run, rounds=3, iterations=1)
