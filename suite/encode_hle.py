"""HLE's canonical observation encoding (``CanonicalObservationEncoder``, kCardKnowledge), bit-exact.

For P players and hand size H the vector has ``GameConfig.hle_dim`` entries (658 for 2 players):
hands ``(P-1)*H*25 + P``, board ``(50 - P*H) + 25 + max_info + max_life``, discards 50, last action
``2P + 4 + 10 + 2H + 27``, card knowledge ``P*H*35``. Seats in the encoding are relative to the observer
(0 = the observer). Output arrays are uint8 with values 0/1.
"""

from __future__ import annotations

import numpy as np
from numba import prange, types
from numba.core import cgutils
from numba.extending import intrinsic

from .jit import batch_kernel, kernel, num_chunks
from .rules import DECK_SIZE, MOVE_DISCARD, MOVE_PLAY, MOVE_REVEAL_COLOR, MOVE_REVEAL_RANK

# offset of rank r's thermometer inside a colour's 10-bit discard block
_DISCARD_RANK_OFFSET = (0, 3, 5, 7, 9)


def _plausible_bits_table() -> np.ndarray:
    """uint8[32, 32, 25]: entry ``[cp, rp, c*5 + r]`` is 1 iff bit ``c`` of colour mask ``cp`` and bit ``r`` of
    rank mask ``rp`` are set (HLE's per-card plausibility bits as the outer product of the two masks)."""
    m = np.arange(32)
    bits = (m[:, None] >> np.arange(5)[None, :]) & 1  # [32, 5]
    t = bits[:, None, :, None] & bits[None, :, None, :]  # [cp, rp, c, r]
    return np.ascontiguousarray(t.reshape(32, 32, 25).astype(np.uint8))


# a global array: Numba freezes it into the compiled kernels as a read-only constant
_PLAUSIBLE_BITS = _plausible_bits_table()


@kernel
def hle_offsets(cfg):
    """Start of each section: (board, discards, last_action, knowledge, total)."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    board = (P - 1) * H * 25 + P
    discards = board + (DECK_SIZE - P * H) + 25 + max_info + max_life
    last_action = discards + DECK_SIZE
    knowledge = last_action + 2 * P + 4 + 10 + 2 * H + 27
    total = knowledge + P * H * 35
    return board, discards, last_action, knowledge, total


@kernel
def encode_last_action(
    out, base, observer, P, H, player, mtype, target_off, color, rank, reveal, index, card, scored, info_token
):
    """Write HLE's 55-bit (2 players) last-action block at ``out[base:]`` for a move by absolute seat
    ``player`` as seen by ``observer``. Bits must already be zero."""
    rel = (player - observer + P) % P
    out[base + rel] = 1
    out[base + P + mtype] = 1
    o = base + P + 4
    if mtype == MOVE_REVEAL_COLOR or mtype == MOVE_REVEAL_RANK:
        out[o + (rel + target_off) % P] = 1
    o += P
    if mtype == MOVE_REVEAL_COLOR:
        out[o + color] = 1
    o += 5
    if mtype == MOVE_REVEAL_RANK:
        out[o + rank] = 1
    o += 5
    if mtype == MOVE_REVEAL_COLOR or mtype == MOVE_REVEAL_RANK:
        for i in range(H):
            if (reveal >> i) & 1:
                out[o + i] = 1
    o += H
    if mtype == MOVE_PLAY or mtype == MOVE_DISCARD:
        out[o + index] = 1
    o += H
    if mtype == MOVE_PLAY or mtype == MOVE_DISCARD:
        out[o + card] = 1
    o += 25
    if mtype == MOVE_PLAY:
        if scored:
            out[o] = 1
        if info_token:
            out[o + 1] = 1


@kernel
def encode_public(s, g, observer, cfg, out, board):
    """Board, discards and last-action sections (shared by the hle and sad layouts), starting at ``board``.
    Returns the offset just past the last-action section."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    o = board
    left = DECK_SIZE - s.deck_pos[g]
    for i in range(left):
        out[o + i] = 1
    o += DECK_SIZE - P * H
    for c in range(5):
        f = s.fireworks[g, c]
        if f > 0:
            out[o + f - 1] = 1
        o += 5
    for i in range(s.info[g]):
        out[o + i] = 1
    o += max_info
    for i in range(s.life[g]):
        out[o + i] = 1
    o += max_life
    for c in range(5):
        for r in range(5):
            base = o + c * 10 + _DISCARD_RANK_OFFSET[r]
            for i in range(s.discards[g, c * 5 + r]):
                out[base + i] = 1
    o += DECK_SIZE
    _write_last_action(s, g, observer, cfg, out, o)
    return o + 2 * P + 4 + 10 + 2 * H + 27


# The helpers below index sub-views from 0 (``v = out[base:]``, ``v[i]`` with ``i`` from ``range``): with an
# index that is provably non-negative Numba drops its negative-index wraparound test and LLVM turns the loops
# into vector stores / memset / memcpy (indexing ``out[base + i]`` directly was ~5x slower).


@kernel
def _write_hands(s, g, observer, cfg, out):
    """Overwrite the hands section (the other seats' cards, one-hot) and the P missing-card bits."""
    P, H = cfg[0], cfg[1]
    n = (P - 1) * H * 25
    for i in range(n):
        out[i] = 0
    for rel in range(1, P):
        p = (observer + rel) % P
        v = out[(rel - 1) * H * 25 :]
        for j in range(s.hand_len[g, p]):
            v[j * 25 + s.hand[g, p, j]] = 1
    miss = out[n:]
    for rel in range(P):
        miss[rel] = s.hand_len[g, (observer + rel) % P] < H


@kernel
def _write_board_discards(s, g, cfg, out, board):
    """Overwrite the board and discard sections at ``out[board:]`` (the same for every observer): zero the
    range, then set the thermometer and one-hot bits (faster than branch-free stores of every bit)."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    v = out[board:]
    n = DECK_SIZE - P * H
    for i in range(n + 25 + max_info + max_life + DECK_SIZE):
        v[i] = 0
    for i in range(DECK_SIZE - s.deck_pos[g]):
        v[i] = 1
    v = v[n:]
    for c in range(5):
        f = s.fireworks[g, c]
        if f > 0:
            v[c * 5 + f - 1] = 1
    v = v[25:]
    for i in range(s.info[g]):
        v[i] = 1
    v = v[max_info:]
    for i in range(s.life[g]):
        v[i] = 1
    v = v[max_life:]
    for c in range(5):
        for r in range(5):
            w = v[c * 10 + _DISCARD_RANK_OFFSET[r] :]
            for i in range(s.discards[g, c * 5 + r]):
                w[i] = 1


@kernel
def _write_last_action(s, g, observer, cfg, out, base):
    """Overwrite the last-action section at ``out[base:]`` for ``observer``."""
    P, H = cfg[0], cfg[1]
    v = out[base:]
    for i in range(2 * P + 4 + 10 + 2 * H + 27):
        v[i] = 0
    if s.la_player[g] >= 0:
        encode_last_action(
            v,
            0,
            observer,
            P,
            H,
            s.la_player[g],
            s.la_type[g],
            s.la_target[g],
            s.la_color[g],
            s.la_rank[g],
            s.la_reveal[g],
            s.la_index[g],
            s.la_card[g],
            s.la_scored[g],
            s.la_info[g],
        )


@kernel
def _write_seat_knowledge(s, g, p, H, out, base):
    """Overwrite the ``H * 35`` knowledge bits of absolute seat ``p``'s hand at ``out[base:]``: per slot the 25
    plausible (colour, rank) bits (copied from ``_PLAUSIBLE_BITS``), then the hinted colour and rank."""
    n = s.hand_len[g, p]
    for j in range(H):
        v = out[base + j * 35 :]
        if j < n:
            t = _PLAUSIBLE_BITS[s.col_plaus[g, p, j], s.rank_plaus[g, p, j]]
            for i in range(25):
                v[i] = t[i]
            ch = s.col_hint[g, p, j]
            rh = s.rank_hint[g, p, j]
            for i in range(5):
                v[25 + i] = ch == i
            for i in range(5):
                v[30 + i] = rh == i
        else:
            for i in range(35):
                v[i] = 0


@kernel
def encode_hle_game(s, g, observer, cfg, out):
    """Canonical encoding of game ``g`` for seat ``observer`` into ``out`` (uint8[hle_dim], overwritten)."""
    P, H = cfg[0], cfg[1]
    board, _, last_action, knowledge, _ = hle_offsets(cfg)
    _write_hands(s, g, observer, cfg, out)
    _write_board_discards(s, g, cfg, out, board)
    _write_last_action(s, g, observer, cfg, out, last_action)
    for rel in range(P):
        _write_seat_knowledge(s, g, (observer + rel) % P, H, out, knowledge + rel * H * 35)


@intrinsic
def _copy_bytes(typingctx, dst, dst_start, src, src_start, n):
    """``dst[dst_start : dst_start + n] = src[src_start : src_start + n]`` for C-contiguous uint8 arrays whose
    ranges do not overlap, as one ``llvm.memcpy`` (no bounds check: the caller keeps the ranges inside).

    A plain copy loop with a run-time length this short (127 or 175 bytes) runs mostly in its scalar
    remainder; memcpy was 3x faster."""
    sig = types.void(dst, dst_start, src, src_start, n)

    def codegen(context, builder, signature, args):
        d, d0, s_, s0, count = args
        d_ptr = builder.gep(context.make_array(signature.args[0])(context, builder, d).data, [d0])
        s_ptr = builder.gep(context.make_array(signature.args[2])(context, builder, s_).data, [s0])
        cgutils.raw_memcpy(builder, d_ptr, s_ptr, count, 1)
        return context.get_dummy_value()

    return sig, codegen


@kernel
def encode_hle_all_seats(s, g, cfg, out):
    """Canonical encoding of game ``g`` for every seat into ``out`` (uint8[P, hle_dim], C-contiguous,
    overwritten; row = seat).

    Seat 0 is encoded in full; the other rows copy its observer-independent board and discard sections and its
    per-seat knowledge blocks (in their relative seat order), and only write their own hands, missing-card bits
    and last-action section."""
    P, H = cfg[0], cfg[1]
    board, _, last_action, knowledge, _ = hle_offsets(cfg)
    src = out[0]
    encode_hle_game(s, g, 0, cfg, src)
    blk = H * 35
    for o in range(1, P):
        dst = out[o]
        _write_hands(s, g, o, cfg, dst)
        _copy_bytes(dst, board, src, board, last_action - board)
        _write_last_action(s, g, o, cfg, dst, last_action)
        for rel in range(P):
            _copy_bytes(dst, knowledge + rel * blk, src, knowledge + ((o + rel) % P) * blk, blk)


@kernel
def encode_hle_range(s, cfg, out, lo, hi):
    """Encode every seat of games ``lo..hi-1`` into ``out`` uint8[B, P, hle_dim]."""
    for g in range(lo, hi):
        encode_hle_all_seats(s, g, cfg, out[g])


@kernel
def encode_hle_serial(s, cfg, out):
    """Encode every seat of every game: ``out`` uint8[B, P, hle_dim]."""
    encode_hle_range(s, cfg, out, 0, s.deck.shape[0])


@batch_kernel
def encode_hle_parallel(s, cfg, out):
    """``encode_hle_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_hle_range(s, cfg, out, c * B // n, (c + 1) * B // n)


@kernel
def encode_hle_current_range(s, cfg, out, lo, hi):
    """Encode games ``lo..hi-1`` for their seat on turn into ``out`` uint8[B, hle_dim]."""
    for g in range(lo, hi):
        encode_hle_game(s, g, s.cur[g], cfg, out[g])


@kernel
def encode_hle_current_serial(s, cfg, out):
    """Every game's encoding for the seat on turn (``s.cur``; in a finished game the seat that would move
    next): ``out`` uint8[B, hle_dim]."""
    encode_hle_current_range(s, cfg, out, 0, s.deck.shape[0])


@batch_kernel
def encode_hle_current_parallel(s, cfg, out):
    """``encode_hle_current_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_hle_current_range(s, cfg, out, c * B // n, (c + 1) * B // n)
