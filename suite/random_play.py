"""Uniform-random legal play inside the engine loop (Numba), used by benchmarks and smoke tests.

``random_play_steps`` runs ``iters`` iterations over B games; each iteration every game makes one move (a
finished game is first re-dealt with its next seed) and, when ``encode`` is set, every seat's HLE encoding is
written into ``obs`` uint8[B, P, hle_dim]. So one call makes exactly ``iters * B`` steps.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .encode_hle import encode_hle_all_seats
from .jit import batch_kernel, kernel, num_chunks
from .kernels import apply_move_game, deal_game, legal_move_bits, shuffle_deck, splitmix64
from .rules import RUNNING

__all__ = ["legal_move_bits", "random_legal_move", "random_play_parallel", "random_play_serial"]


@kernel
def _popcount64(x):
    """Number of set bits of uint64 ``x`` (SWAR)."""
    x = x - ((x >> np.uint64(1)) & np.uint64(0x5555555555555555))
    x = (x & np.uint64(0x3333333333333333)) + ((x >> np.uint64(2)) & np.uint64(0x3333333333333333))
    x = (x + (x >> np.uint64(4))) & np.uint64(0x0F0F0F0F0F0F0F0F)
    return np.int64((x * np.uint64(0x0101010101010101)) >> np.uint64(56))


@kernel
def random_legal_move(s, g, cfg, rng):
    """A uniformly random legal move uid for the seat on turn in game ``g``; advances ``rng[g]`` (uint64[B]).

    The ``k``-th legal move in uid order with ``k = splitmix64 output % (number of legal moves)``."""
    m = legal_move_bits(s, g, cfg)
    x, z = splitmix64(rng[g])
    rng[g] = x
    k = np.int64(z % np.uint64(_popcount64(m)))
    one = np.uint64(1)
    for _ in range(k):
        m &= m - one  # drop the lowest legal move
    return _popcount64((m & (~m + one)) - one)  # index of the lowest remaining bit


@kernel
def _play_one(s, g, cfg, rng, next_seed, encode, obs):
    if s.status[g] != RUNNING:
        shuffle_deck(s.deck[g], next_seed[g])
        next_seed[g] += np.uint64(s.deck.shape[0])
        deal_game(s, g, cfg)
    apply_move_game(s, g, random_legal_move(s, g, cfg, rng), cfg)
    if encode:
        encode_hle_all_seats(s, g, cfg, obs[g])


@kernel
def random_play_range(s, cfg, rng, next_seed, iters, encode, obs, lo, hi):
    """``iters`` random-legal steps of games ``lo..hi-1``; returns how many games finished."""
    finished = 0
    for g in range(lo, hi):
        for _ in range(iters):
            _play_one(s, g, cfg, rng, next_seed, encode, obs)
            if s.status[g] != RUNNING:
                finished += 1
    return finished


@kernel
def random_play_serial(s, cfg, rng, next_seed, iters, encode, obs):
    """``iters`` random-legal steps of every game (see module docstring). Returns the number of games finished."""
    return random_play_range(s, cfg, rng, next_seed, iters, encode, obs, 0, s.deck.shape[0])


@batch_kernel
def random_play_parallel(s, cfg, rng, next_seed, iters, encode, obs):
    """``random_play_serial`` with chunks of games spread over threads (each game's sequence is the same)."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    finished = 0
    for c in prange(n):
        finished += random_play_range(s, cfg, rng, next_seed, iters, encode, obs, c * B // n, (c + 1) * B // n)
    return finished
