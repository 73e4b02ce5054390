"""Random-legal play kernels (suite/random_play.py) and the all-seats encoder they use.

The move choice is checked against a pure-Python reference (legal set from ``legal_mask_game``, k-th legal uid
with k = SplitMix64 output % count); the all-seats encoder against the single-seat encoder, seat by seat.
"""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.encode_hle import encode_hle_all_seats, encode_hle_game
from lh_bench.suite.kernels import legal_mask_game
from lh_bench.suite.random_play import legal_move_bits, random_legal_move, random_play_serial
from lh_bench.suite.rules import RUNNING

M64 = (1 << 64) - 1


def splitmix64_py(x: int) -> tuple[int, int]:
    """Reference SplitMix64 step (Vigna's constants) on Python ints."""
    x = (x + 0x9E3779B97F4A7C15) & M64
    z = x
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
    return x, z ^ (z >> 31)


def _played(players: int, batch: int, seed: int):
    eng = HanabiEngine(GameConfig(players=players), batch=batch)
    eng.reset(seed)
    obs = np.zeros((batch, players, eng.config.hle_dim), dtype=np.uint8)
    rng = np.arange(1, batch + 1, dtype=np.uint64) * np.uint64(0x9E3779B1)
    next_seed = np.arange(batch, 2 * batch, dtype=np.uint64) + np.uint64(seed)
    return eng, obs, rng, next_seed


@pytest.mark.parametrize("players", [2, 3, 4, 5])
def test_move_choice_matches_reference_and_obs_match_single_seat(players):
    batch = 16
    eng, obs, rng, next_seed = _played(players, batch, seed=players)
    cfg = eng.cfg
    mask = np.zeros((players, eng.config.num_actions), dtype=np.uint8)
    single = np.zeros(eng.config.hle_dim, dtype=np.uint8)
    checked = 0
    for _ in range(40):
        random_play_serial(eng.state, cfg, rng, next_seed, 3, True, obs)
        for g in range(batch):
            for p in range(players):
                encode_hle_game(eng.state, g, p, cfg, single)
                assert np.array_equal(obs[g, p], single), (g, p)
            if eng.state.status[g] != RUNNING:
                continue
            legal_mask_game(eng.state, g, cfg, mask)
            legal = np.flatnonzero(mask[eng.state.cur[g], : eng.config.noop])
            bits = int(legal_move_bits(eng.state, g, cfg))
            assert [u for u in range(64) if (bits >> u) & 1] == legal.tolist()
            before = int(rng[g])
            x, z = splitmix64_py(before)
            expected = int(legal[z % len(legal)])
            assert random_legal_move(eng.state, g, cfg, rng) == expected
            assert int(rng[g]) == x
            rng[g] = np.uint64(before)  # leave the play sequence as it was
            checked += 1
    assert checked > 200


def test_every_legal_move_is_drawn():
    eng, obs, rng, next_seed = _played(2, 1, seed=7)
    cfg = eng.cfg
    random_play_serial(eng.state, cfg, rng, next_seed, 5, False, obs)
    mask = np.zeros((2, eng.config.num_actions), dtype=np.uint8)
    legal_mask_game(eng.state, 0, cfg, mask)
    legal = set(np.flatnonzero(mask[eng.state.cur[0], : eng.config.noop]).tolist())
    seen = {}
    r = np.array([12345], dtype=np.uint64)
    n = 200 * len(legal)
    for _ in range(n):
        m = int(random_legal_move(eng.state, 0, cfg, r))
        seen[m] = seen.get(m, 0) + 1
    assert set(seen) == legal
    # uniform: each count ~ Binomial(n, 1/len) with mean 200, sd < 15; 6 sd bounds
    assert all(110 < c < 290 for c in seen.values()), seen


def test_all_seats_overwrites_every_byte():
    eng, obs, rng, next_seed = _played(3, 4, seed=3)
    cfg = eng.cfg
    random_play_serial(eng.state, cfg, rng, next_seed, 9, False, obs)
    a = np.full((3, eng.config.hle_dim), 0, dtype=np.uint8)
    b = np.full((3, eng.config.hle_dim), 255, dtype=np.uint8)
    for g in range(4):
        encode_hle_all_seats(eng.state, g, cfg, a)
        encode_hle_all_seats(eng.state, g, cfg, b)
        assert np.array_equal(a, b)
        assert a.max() == 1
