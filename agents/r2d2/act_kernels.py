"""Fused Numba kernels of the self-play act loop (:class:`~lh_bench.agents.r2d2.selfplay.SelfPlayActor`).

The work around the network in one act step (encode, legal mask, sad layout, float legal mask, packing, SAD
greedy section, AUX target, engine step, reward bookkeeping) is done in a few kernel calls, with results identical
to the engine's and encoders' separate functions (tests/test_act_kernels.py compares them):

- :func:`observe_packed_serial` / ``_parallel`` (network acting): per game, every seat's canonical bits (in
  its Other-Play colour space when ``use_perm``) are built in a small scratch that stays in L1 cache, turned
  into the network input (sad layout + the SAD greedy section) and packed for the replay; plus the legal masks
  as uint8 and float32;
- :func:`observe_bits_serial` / ``_parallel`` (rule-agent teachers): the full bits and the legal masks;
- :func:`advance_serial` / ``_parallel``: validation, the seat on turn's greedy move and the next SAD greedy
  section from the state before the move, the engine step, rounded rewards with the
  truncation penalty, ``done`` and the count of running games;
- :func:`finish_games`: the final scores of the games that ended, new deals for them (seeds in game order,
  up to ``max_games``) and the ``first`` flags of the next step.

Exploration is :func:`~lh_bench.agents.r2d2.acting.explore_actions` (the epsilon-greedy rule of
:func:`lh_bench.agents.r2d2.epsilon_greedy.epsilon_greedy` on only the uniforms it reads,
:mod:`lh_bench.agents.r2d2.pcg64_stream`); packed storage is
:meth:`~lh_bench.agents.r2d2.sequence_replay.EpisodeBuilder.begin`/``end``.

Shapes (B games, P seats, D = hle_dim, A = num_actions, W = network input width, la = last_action_dim):
``bits`` uint8[B, P, D]; ``packed`` uint8[B*P, ceil(D/8)]; ``scratch`` uint8[P, D] (serial) or
uint8[num_chunks(B), P, D] (parallel: a row per chunk); ``legal`` uint8[B, P, A]; ``true_legal`` uint8[B, P, A]
scratch for the true-colour masks under Other-Play; ``greedy_rows`` uint8[B*P, la] (or [B*P, 0] without SAD);
``x`` float32[B*P, W] (its own-hand slots ``x[:, :hand_size * 25]`` are never written: zeros from the
caller); ``legal_f`` float32[B*P, A]; ``counts`` int32[25] (serial) or int32[num_chunks(B), 25]
scratch of the sad kernel; ``perms`` int8[B, P, 5], read only when ``use_perm``.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from lh_bench.suite.encode_hle import encode_hle_all_seats, encode_hle_range
from lh_bench.suite.encode_sad import encode_greedy_range
from lh_bench.suite.jit import batch_kernel, kernel, num_chunks
from lh_bench.suite.kernels import ERR_NONE, legal_mask_game, reset_games, step_game, validate_actions
from lh_bench.suite.other_play import (
    encode_greedy_perm_range,
    encode_hle_perm_range,
    move_to_true,
    permute_hle_inplace,
    permute_masks_range,
)
from lh_bench.suite.packing import pack_row, sad_from_hle_row_keep_own, sad_from_hle_row_shared_beliefs
from lh_bench.suite.rules import RUNNING, TRUNCATED


@kernel
def _legal_range(s, cfg, perms, use_perm, true_legal, legal, lo, hi):
    """Legal masks of games ``lo..hi-1`` in each seat's colour space."""
    if use_perm:
        for g in range(lo, hi):
            legal_mask_game(s, g, cfg, true_legal[g])
        permute_masks_range(true_legal, perms, cfg, legal, lo, hi)
    else:
        for g in range(lo, hi):
            legal_mask_game(s, g, cfg, legal[g])


# ------------------------------------------------------------------------------------ network acting
@kernel
def observe_packed_range(
    s, cfg, perms, use_perm, true_legal, scratch, packed, legal, greedy_rows, x, legal_f, counts, lo, hi
):
    """Games ``lo..hi-1`` of :func:`observe_packed_serial`."""
    P = cfg[0]
    for g in range(lo, hi):
        encode_hle_all_seats(s, g, cfg, scratch)
        if use_perm:
            for p in range(P):
                permute_hle_inplace(scratch[p], cfg, perms[g, p])
        for p in range(P):
            r = g * P + p
            if p == 0 or use_perm:  # own-hand slot: zeros from the caller
                sad_from_hle_row_keep_own(scratch[p], cfg, greedy_rows[r], x[r], counts)
            else:  # the beliefs are seat 0's (public knowledge, same colours)
                sad_from_hle_row_shared_beliefs(scratch[p], cfg, greedy_rows[r], x[r], x[g * P], p)
            pack_row(scratch[p], packed[r])
    _legal_range(s, cfg, perms, use_perm, true_legal, legal, lo, hi)
    A = legal.shape[2]
    for g in range(lo, hi):
        for p in range(P):
            m = legal[g, p]
            f = legal_f[g * P + p]
            for a in range(A):
                f[a] = m[a]


@kernel
def observe_packed_serial(s, cfg, perms, use_perm, true_legal, scratch, packed, legal, greedy_rows, x, legal_f, counts):
    """The network's view of every game (see the module docstring), without a full bits buffer."""
    B = legal.shape[0]
    observe_packed_range(
        s, cfg, perms, use_perm, true_legal, scratch, packed, legal, greedy_rows, x, legal_f, counts, 0, B
    )


@batch_kernel
def observe_packed_parallel(
    s, cfg, perms, use_perm, true_legal, scratch, packed, legal, greedy_rows, x, legal_f, counts
):
    """``observe_packed_serial`` with chunks of games spread over threads."""
    B = legal.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        lo, hi = c * B // n, (c + 1) * B // n
        observe_packed_range(
            s,
            cfg,
            perms,
            use_perm,
            true_legal,
            scratch[c],
            packed,
            legal,
            greedy_rows,
            x,
            legal_f,
            counts[c],
            lo,
            hi,
        )


# ------------------------------------------------------------------------------------ rule-agent teachers
@kernel
def observe_bits_range(s, cfg, perms, use_perm, true_legal, bits, legal, lo, hi):
    """Games ``lo..hi-1`` of :func:`observe_bits_serial`."""
    if use_perm:
        encode_hle_perm_range(s, cfg, perms, bits, lo, hi)
    else:
        encode_hle_range(s, cfg, bits, lo, hi)
    _legal_range(s, cfg, perms, use_perm, true_legal, legal, lo, hi)


@kernel
def observe_bits_serial(s, cfg, perms, use_perm, true_legal, bits, legal):
    """Every seat's canonical bits ``bits`` and legal mask ``legal`` (each seat's colour space)."""
    observe_bits_range(s, cfg, perms, use_perm, true_legal, bits, legal, 0, bits.shape[0])


@batch_kernel
def observe_bits_parallel(s, cfg, perms, use_perm, true_legal, bits, legal):
    """``observe_bits_serial`` with chunks of games spread over threads."""
    B = bits.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        observe_bits_range(s, cfg, perms, use_perm, true_legal, bits, legal, c * B // n, (c + 1) * B // n)


# ------------------------------------------------------------------------------------ the move
@kernel
def advance_range(s, cfg, perms, use_perm, actions, greedy, want_sad, g_true, g_next, penalty, reward, lo, hi):
    """Games ``lo..hi-1`` of :func:`advance_serial` (``actions`` already validated)."""
    P = cfg[0]
    for g in range(lo, hi):
        if s.status[g] == RUNNING:
            m = greedy[g * P + s.cur[g]]
            g_true[g] = move_to_true(m, perms[g, s.cur[g]], P, cfg[1]) if use_perm else m
        else:
            g_true[g] = -1
    if want_sad:
        if use_perm:
            encode_greedy_perm_range(s, cfg, perms, g_true, g_next, lo, hi)
        else:
            encode_greedy_range(s, cfg, g_true, g_next, lo, hi)
    for g in range(lo, hi):
        before = s.score[g]
        step_game(s, g, actions[g], cfg)
        r = np.int16(np.rint(s.reward[g]))
        if penalty and s.status[g] == TRUNCATED:
            r = -np.int16(before)
        reward[g] = r


@kernel
def _validate(s, actions, cfg, running):
    """``validate_actions``; when every action is acceptable also ``running[g]`` = game g is running."""
    code, bg, bp = validate_actions(s, actions, cfg)
    if code == ERR_NONE:
        for g in range(s.status.shape[0]):
            running[g] = s.status[g] == RUNNING
    return code, bg, bp


@kernel
def _finish(s, live, running, done):
    """``done[g]`` = game over and ``live[g]``; returns the number of games that were running and live."""
    n_run = 0
    for g in range(s.status.shape[0]):
        done[g] = s.status[g] != RUNNING and live[g]
        if running[g] and live[g]:
            n_run += 1
    return n_run


@kernel
def advance_serial(
    s, cfg, perms, use_perm, actions, greedy, want_sad, g_true, g_next, penalty, live, running, reward, done
):
    """One engine step of every game, with what the act loop needs from the state before the move.

    ``actions`` int64[B, P] true-colour moves (validated here first: on a bad action nothing changes and
    ``(code, game, seat)`` of :func:`lh_bench.suite.kernels.validate_actions` comes back with ``n_run`` -1);
    ``greedy`` int64[B*P] each row's greedy move (in the seat's colour space when ``use_perm``), of which
    the seat on turn's becomes ``g_true`` int64[B] (true colours, -1 for finished games) and, with
    ``want_sad``, the SAD greedy section ``g_next`` uint8[B, P, la] of the next observation (computed
    from the state before the move, as the original's SAD does). ``running`` bool[B] is
    written (status before the move); after it ``reward`` int16[B] (rounded; ``-score before`` for truncated
    games when ``penalty``) and ``done`` bool[B] (game over and ``live``). Returns ``(code, game, seat, n_run)``,
    ``n_run`` the number of running live games."""
    code, bg, bp = _validate(s, actions, cfg, running)
    if code != ERR_NONE:
        return code, bg, bp, -1
    B = s.status.shape[0]
    advance_range(s, cfg, perms, use_perm, actions, greedy, want_sad, g_true, g_next, penalty, reward, 0, B)
    return ERR_NONE, -1, -1, _finish(s, live, running, done)


@batch_kernel
def advance_parallel(
    s, cfg, perms, use_perm, actions, greedy, want_sad, g_true, g_next, penalty, live, running, reward, done
):
    """``advance_serial`` with chunks of games spread over threads (validation and counting stay serial)."""
    code, bg, bp = _validate(s, actions, cfg, running)
    if code != ERR_NONE:
        return code, bg, bp, -1
    B = s.status.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        lo, hi = c * B // n, (c + 1) * B // n
        advance_range(s, cfg, perms, use_perm, actions, greedy, want_sad, g_true, g_next, penalty, reward, lo, hi)
    return ERR_NONE, -1, -1, _finish(s, live, running, done)


# ------------------------------------------------------------------------------------ games that ended
@kernel
def finish_games(s, cfg, done, live, first, again, seeds, final, greedy, next_seed, started, max_games):
    """Bookkeeping after a step: for every game ``g`` with ``done[g]`` (in game order) its final score goes to
    ``final`` float64[B] (0 for truncated games; the first ``n_done`` entries are written) and, while fewer than
    ``max_games`` games have been started (``max_games < 0``: no limit), it is dealt again from seed
    ``next_seed``, ``next_seed + 1``, ... (``seeds`` uint64[B] holds them, ``again`` bool[B] marks them, the
    SAD greedy section ``greedy`` uint8[B, P, la] of those games is zeroed); past the limit the game leaves
    ``live``. ``first`` bool[B] becomes ``again``. Returns ``(n_done, n_again, score_sum, next_seed,
    started)``."""
    B = s.status.shape[0]
    n_done, n_again, total = 0, 0, 0
    for g in range(B):
        again[g] = False
        first[g] = False
        if not done[g]:
            continue
        sc = 0 if s.status[g] == TRUNCATED else np.int32(s.score[g])
        final[n_done] = sc
        total += sc
        n_done += 1
        if max_games < 0 or started < max_games:
            seeds[g] = next_seed
            next_seed += 1
            started += 1
            again[g] = True
            first[g] = True
            n_again += 1
            for p in range(greedy.shape[1]):
                row = greedy[g, p]
                for i in range(row.shape[0]):
                    row[i] = 0
        else:
            live[g] = False
    if n_again > 0:
        reset_games(s, seeds, again, cfg)
    return n_done, n_again, total, next_seed, started
