"""Rule-agent games inside the engine: reset, encode the seat on turn, decide, step, all in one Numba loop.

* :func:`play_rule_pair` — one pair of agents over G seeded games.
* :func:`play_rule_matrix` — K pairs over the same G games (seeds and seats), work spread over threads; the
  cross-play matrix runner builds on it.
* :func:`self_play_means`, :func:`cross_play_means`, :func:`cp_structure` — measurement helpers (used by the
  tests, the docs and ``lh-bench rule-agents``).

Determinism: game ``g`` is dealt with ``seeds[g]``; the agent in seat p draws its randomness from
``agent_rng_seed(seeds[g], p)``. Results depend only on (agents, seed, seat), never on threads or batching.
"""

from __future__ import annotations

import numba
import numpy as np
from numba import prange

from ..suite.encode_hle import encode_hle_game
from ..suite.jit import MAX_CHUNKS, batch_kernel, kernel
from ..suite.kernels import apply_move_game, deal_game, legal_mask_game, shuffle_deck
from ..suite.rules import RUNNING, GameConfig
from ..suite.state import allocate_state
from ..suite.thread_choice import ThreadChoice
from .rule_policies import agent_rng_seed, legal_random, rule_decide
from .rule_pool import RuleAgentSpec, spec_arrays
from .rule_view import HLE_DIM, NOOP, NUM_ACTIONS, VIEW_LEN

ILLEGAL = -1  # score written for a game in which an agent chose an illegal move


def check_config(cfg: GameConfig) -> None:
    """The rule agents read the 2-player, 5-card, 8-info, 3-life layout; bomb_score and max_moves are free."""
    if (cfg.players, cfg.hand_size, cfg.max_info_tokens, cfg.max_life_tokens) != (2, 5, 8, 3):
        raise ValueError(
            "rule-based agents support 2 players, hand size 5, 8 information and 3 life tokens only; "
            f"got {cfg.players} players, hand {cfg.hand_size}, {cfg.max_info_tokens} info, {cfg.max_life_tokens} lives"
        )


@kernel
def play_one_game(s, slot, seed, codes, params, ag0, ag1, cfg, obs, legal2, w, rngs):
    """Play game ``slot`` of state ``s`` to the end with agent ``ag0`` in seat 0 and ``ag1`` in seat 1.

    ``obs`` uint8[658], ``legal2`` uint8[2, 21], ``w`` int64[VIEW_LEN], ``rngs`` uint64[2] are scratch.
    Returns the final score, or ILLEGAL if an agent chose an illegal move (the game stops there).
    """
    shuffle_deck(s.deck[slot], seed)
    deal_game(s, slot, cfg)
    rngs[0] = agent_rng_seed(seed, 0)
    rngs[1] = agent_rng_seed(seed, 1)
    while s.status[slot] == RUNNING:
        cur = s.cur[slot]
        ag = ag0 if cur == 0 else ag1
        encode_hle_game(s, slot, cur, cfg, obs)
        legal_mask_game(s, slot, cfg, legal2)
        legal = legal2[cur]
        rng = rngs[cur : cur + 1]
        m = rule_decide(codes[ag], params[ag], obs, legal, rng, w)
        if m < 0:
            m = legal_random(legal, rng)
        if m < 0 or m >= NOOP or legal[m] == 0:
            return ILLEGAL
        apply_move_game(s, slot, m, cfg)
    return s.score[slot]


@kernel
def play_items_range(
    codes, params, pairs, seeds, seat_a, cfg, s, obs, legal2, w, rngs, scores, moves, status, c, lo, hi
):
    """Items ``lo..hi-1`` of the flattened (pair k, game g) list, i = k * G + g, on state slot and scratch row
    ``c``: agent ``pairs[k, 0]`` sits in seat ``seat_a[g]``, ``pairs[k, 1]`` in the other. Writes
    ``scores[k, g]``, ``moves[k, g]`` and the final ``status[k, g]``."""
    G = seeds.shape[0]
    for i in range(lo, hi):
        k = i // G
        g = i % G
        a = pairs[k, 0]
        b = pairs[k, 1]
        ag0 = a if seat_a[g] == 0 else b
        ag1 = b if seat_a[g] == 0 else a
        scores[k, g] = play_one_game(s, c, seeds[g], codes, params, ag0, ag1, cfg, obs[c], legal2[c], w[c], rngs[c])
        moves[k, g] = s.moves[c]
        status[k, g] = s.status[c]


@batch_kernel
def play_items_parallel(
    codes, params, pairs, seeds, seat_a, cfg, s, obs, legal2, w, rngs, scores, moves, status, lo, hi
):
    """Items ``lo..hi-1`` of the (pair, game) list, cut into ``s.deck.shape[0]`` contiguous chunks spread over
    threads; chunk c uses state slot c and scratch row c (whole arrays are handed to the range kernel: no slicing
    here, see :mod:`lh_bench.suite.jit`)."""
    total = hi - lo
    n = s.deck.shape[0]
    for c in prange(n):
        play_items_range(
            codes,
            params,
            pairs,
            seeds,
            seat_a,
            cfg,
            s,
            obs,
            legal2,
            w,
            rngs,
            scores,
            moves,
            status,
            c,
            lo + c * total // n,
            lo + (c + 1) * total // n,
        )


ITEMS_PER_CALL = 4096  # games per kernel call when threads may help (about 0.1 s of work)
_THREADS = ThreadChoice()  # serial or parallel (see lh_bench.suite.thread_choice), shared by every call


def _serial_items(codes, params, pairs, seeds, seat_a, cfg, s, obs, legal2, w, rngs, scores, moves, status, lo, hi):
    """:func:`play_items_parallel`'s items on one thread (state slot and scratch row 0)."""
    play_items_range(codes, params, pairs, seeds, seat_a, cfg, s, obs, legal2, w, rngs, scores, moves, status, 0,
                     lo, hi)  # fmt: skip


def _as_seeds(seeds) -> np.ndarray:
    arr = np.asarray(seeds)
    if arr.ndim != 1 or arr.dtype.kind not in "iu" or (arr.dtype.kind == "i" and (arr < 0).any()):
        raise ValueError("seeds must be a 1-d array of non-negative integers")
    return arr.astype(np.uint64)


def _as_seats(seat_a, n: int) -> np.ndarray:
    arr = np.asarray(seat_a)
    if arr.shape != (n,) or arr.dtype.kind not in "iub" or not np.isin(arr, (0, 1)).all():
        raise ValueError(f"seat_a must be {n} seats, each 0 or 1")
    return arr.astype(np.int8)


def play_rule_matrix(
    specs,
    pairs,
    seeds,
    seat_a,
    cfg: GameConfig | None = None,
    return_moves: bool = False,
    return_status: bool = False,
):
    """Final scores of K agent pairs over the same G games.

    Args:
        specs: sequence of N :class:`RuleAgentSpec`.
        pairs: int[K, 2] indices into ``specs``: (agent a, agent b).
        seeds: uint64[G] deck seeds.
        seat_a: int8[G], the seat (0/1) agent a takes in game g; b takes the other.
        cfg: rules (2 players, defaults otherwise; bomb_score and max_moves may vary).
        return_moves: also return the number of moves of each game.
        return_status: also return each game's final status (``rules.OUT_OF_LIFE_TOKENS`` etc.).

    Returns:
        int8[K, G] scores, or a tuple (scores, then int16[K, G] moves if ``return_moves``, then int8[K, G]
        status if ``return_status``).
    """
    cfg = cfg or GameConfig()
    check_config(cfg)
    specs = list(specs)
    codes, params = spec_arrays(specs)
    pairs = np.asarray(pairs, dtype=np.int64)
    if pairs.ndim != 2 or pairs.shape[1] != 2:
        raise ValueError(f"pairs must have shape (K, 2), got {pairs.shape}")
    if pairs.size and (pairs.min() < 0 or pairs.max() >= len(specs)):
        raise ValueError(f"pair indices must lie in 0..{len(specs) - 1}")
    seeds = _as_seeds(seeds)
    seat = _as_seats(seat_a, seeds.shape[0])
    K, G = pairs.shape[0], seeds.shape[0]
    scores = np.zeros((K, G), dtype=np.int8)
    moves = np.zeros((K, G), dtype=np.int16)
    status = np.zeros((K, G), dtype=np.int8)
    if K * G:
        n = max(1, min(K * G, MAX_CHUNKS))
        state = allocate_state(n)
        obs = np.zeros((n, HLE_DIM), dtype=np.uint8)
        legal2 = np.zeros((n, 2, NUM_ACTIONS), dtype=np.uint8)
        w = np.zeros((n, VIEW_LEN), dtype=np.int64)
        rngs = np.zeros((n, 2), dtype=np.uint64)
        out = (scores, moves, status)
        args = (codes, params, pairs, seeds, seat, cfg.kernel_args(), state, obs, legal2, w, rngs) + out
        if n > 1 and numba.get_num_threads() > 1:
            # calls of ITEMS_PER_CALL items, each run serially or in parallel as _THREADS finds faster
            for lo in range(0, K * G, ITEMS_PER_CALL):
                hi = min(K * G, lo + ITEMS_PER_CALL)
                _THREADS.run(_serial_items, play_items_parallel, *args, lo, hi, work=hi - lo)
        else:
            play_items_range(*args, 0, 0, K * G)
    bad = np.argwhere(scores == ILLEGAL)
    if len(bad):
        k, g = (int(x) for x in bad[0])
        a, b = specs[pairs[k, 0]].id, specs[pairs[k, 1]].id
        raise RuntimeError(f"rule agent chose an illegal move: pair ({a}, {b}), seed {int(seeds[g])}")
    if not (return_moves or return_status):
        return scores
    return (scores,) + ((moves,) if return_moves else ()) + ((status,) if return_status else ())


def play_rule_pair(spec_a: RuleAgentSpec, spec_b: RuleAgentSpec, seeds, seat_a, cfg: GameConfig | None = None):
    """int8[G]: final scores of ``spec_a`` (in seat ``seat_a[g]``) with ``spec_b`` over games dealt by ``seeds``."""
    return play_rule_matrix([spec_a, spec_b], [[0, 1]], seeds, seat_a, cfg)[0]


# ---------------------------------------------------------------------------------------------- measurement
def standard_games(n_games: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """(seeds uint64[n] = seed, seed+1, ..., seat_a int8[n] alternating 0, 1, ...): balanced seats."""
    seeds = np.arange(seed, seed + n_games, dtype=np.uint64)
    return seeds, (np.arange(n_games) % 2).astype(np.int8)


def self_play_means(specs, n_games: int, seed: int = 0, cfg: GameConfig | None = None) -> np.ndarray:
    """float64[N]: mean self-play score of each spec over the standard games."""
    specs = list(specs)
    seeds, seat = standard_games(n_games, seed)
    pairs = np.stack([np.arange(len(specs))] * 2, axis=1)
    return play_rule_matrix(specs, pairs, seeds, seat, cfg).mean(axis=1)


def cross_play_means(specs, n_games: int, seed: int = 0, cfg: GameConfig | None = None) -> np.ndarray:
    """float64[N, N]: mean score of every pair (diagonal = self-play) over the standard games.

    Seats alternate, so the matrix is symmetric up to noise; each unordered pair is played once and mirrored.
    """
    specs = list(specs)
    n = len(specs)
    iu, ju = np.triu_indices(n)
    seeds, seat = standard_games(n_games, seed)
    means = play_rule_matrix(specs, np.stack([iu, ju], axis=1), seeds, seat, cfg).mean(axis=1)
    out = np.zeros((n, n))
    out[iu, ju] = means
    out[ju, iu] = means
    return out


def cp_structure(matrix: np.ndarray, families) -> dict[str, float]:
    """Mean self-play, intra-family and inter-family cross-play of a square score matrix.

    ``families``: the family of each row. Intra = off-diagonal pairs of one family; inter = pairs of two
    different families. ``ratio`` = inter / self-play.
    """
    m = np.asarray(matrix, dtype=np.float64)
    fam = np.asarray(list(families))
    same = fam[:, None] == fam[None, :]
    off = ~np.eye(len(fam), dtype=bool)
    sp = float(np.mean(np.diag(m)))
    intra = float(m[same & off].mean()) if (same & off).any() else float("nan")
    inter = float(m[~same].mean()) if (~same).any() else float("nan")
    return {"self_play": sp, "intra_cp": intra, "inter_cp": inter, "ratio": inter / sp if sp else float("nan")}
