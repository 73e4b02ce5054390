"""HLE's canonical observation encoding (``CanonicalObservationEncoder``, kCardKnowledge), bit-exact.

For P players and hand size H the vector has ``GameConfig.hle_dim`` entries (658 for 2 players):
hands ``(P-1)*H*25 + P``, board ``(50 - P*H) + 25 + max_info + max_life``, discards 50, last action
``2P + 4 + 10 + 2H + 27``, card knowledge ``P*H*35``. Seats in the encoding are relative to the observer
(0 = the observer). Output arrays are uint8 with values 0/1.
"""

from __future__ import annotations

from numba import prange

from .jit import batch_kernel, kernel, num_chunks
from .rules import DECK_SIZE, MOVE_DISCARD, MOVE_PLAY, MOVE_REVEAL_COLOR, MOVE_REVEAL_RANK

# offset of rank r's thermometer inside a colour's 10-bit discard block
_DISCARD_RANK_OFFSET = (0, 3, 5, 7, 9)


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
    if s.la_player[g] >= 0:
        encode_last_action(
            out,
            o,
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
    return o + 2 * P + 4 + 10 + 2 * H + 27


@kernel
def encode_hle_game(s, g, observer, cfg, out):
    """Canonical encoding of game ``g`` for seat ``observer`` into ``out`` (uint8[hle_dim], overwritten)."""
    P, H = cfg[0], cfg[1]
    board, _, _, knowledge, total = hle_offsets(cfg)
    for i in range(total):
        out[i] = 0
    for rel in range(1, P):
        p = (observer + rel) % P
        base = (rel - 1) * H * 25
        for j in range(s.hand_len[g, p]):
            out[base + j * 25 + s.hand[g, p, j]] = 1
    miss = (P - 1) * H * 25
    for rel in range(P):
        if s.hand_len[g, (observer + rel) % P] < H:
            out[miss + rel] = 1
    encode_public(s, g, observer, cfg, out, board)
    for rel in range(P):
        p = (observer + rel) % P
        for j in range(s.hand_len[g, p]):
            base = knowledge + (rel * H + j) * 35
            cp = s.col_plaus[g, p, j]
            rp = s.rank_plaus[g, p, j]
            for c in range(5):
                if (cp >> c) & 1:
                    for r in range(5):
                        if (rp >> r) & 1:
                            out[base + c * 5 + r] = 1
            ch = s.col_hint[g, p, j]
            if ch >= 0:
                out[base + 25 + ch] = 1
            rh = s.rank_hint[g, p, j]
            if rh >= 0:
                out[base + 30 + rh] = 1


@kernel
def encode_hle_range(s, cfg, out, lo, hi):
    """Encode every seat of games ``lo..hi-1`` into ``out`` uint8[B, P, hle_dim]."""
    for g in range(lo, hi):
        for p in range(cfg[0]):
            encode_hle_game(s, g, p, cfg, out[g, p])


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
