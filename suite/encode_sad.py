"""The Lifelong-Hanabi / SAD observation layout and the AUX own-hand trinary target.

Layout (``GameConfig.sad_dim`` floats, 783 for 2 players; seats relative to the observer, 0 = the observer):

* hands, ``P*H*25 + P`` (252): seat ``rel``'s slot ``j`` at ``rel*H*25 + 25*j``, one-hot card ``c*5 + r``;
  ``rel = 0`` (the observer's own hand) is always zero (the fork's ``show_own_cards=false``); then P
  "hand has fewer than H cards" bits.
* board ``(50 - P*H) + 25 + max_info + max_life`` (76), discards 50, last action ``2P + 4 + 10 + 2H + 27``
  (55): exactly HLE's (written by ``encode_hle.encode_public``).
* V0 belief, ``P*H*35`` (350): seat ``rel``'s slot ``j`` at ``+ (rel*H + j)*35``: 25 values
  ``plausible[c, r] * count[c, r] / total``, then HLE's 5 colour-hinted and 5 rank-hinted one-hot bits.
* optional SAD greedy-action section, last-action length (55): 838 in all for 2 players (see below).

``count[c, r]`` is the public remaining count: full-deck copies (3/2/2/2/1) minus copies discarded (failed
plays included) minus one if the card is on the fireworks (``r < fireworks[c]``). Cards in other hands are
*not* subtracted (the fork's ``publ=true`` branch of ``ComputeCardCount``). ``plausible`` is HLE's outer
product of the colour and rank plausibility masks. ``total = sum(plausible * count)`` is an exact integer;
each value is the float32 quotient ``float32(count) / float32(total)`` (the fork multiplies and divides in C++
``float``, which gives the same correctly rounded results). ``total >= 1`` for every occupied slot, because
the true card is always plausible and is neither discarded nor played. Empty slots are all zero.

Greedy-action section (SAD): the fork (``HanabiEnv::step``) clones the state *before* the real move, applies
the acting seat's greedy move to the clone and appends ``EncodeLastAction(clone)`` (with each observer's colour
permutation) to the observation that follows the real move. So the section in the observation at t+1 is the
greedy move chosen at t, and it is zero in the first observation of a game. The kernels here compute the
section directly from a state for the seat on turn in that state (the card in the slot, play success, the
5-completes-a-stack info-token flag, the reveal bitmask); no cloning. To reproduce the fork's timing, compute
it from the state *before* ``step`` (``encode_greedy_*``) and put it next to the encoding of the state after
``step``. The section is all zero when the move is -1 or the game has finished. As in the fork, the acting
seat's own view of its greedy play/discard includes the card's identity.

The AUX target (``EncodeOwnHandTrinary``): for each slot of the seat's own hand, one-hot over
``(playable: rank == fireworks[colour], dead: rank < fireworks[colour], later: rank > fireworks[colour])``,
in that order (the fork's offsets 0, 1, 2); empty slots zero. It does not depend on colour labels, so
Other-Play permutations leave it unchanged.

Not implemented: the fork's partner-hand slot shuffling (``order``; it asserts 2 players) and ``hide_action``.
Semantics were read from the fork's ``canonical_encoders.cc`` (``EncodeHands``, ``EncodeV0Belief_``,
``ComputeCardCount``, ``EncodeOwnHandTrinary``) and ``hanabi_env.cc`` (``step``); no code was copied.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .encode_hle import encode_last_action, encode_public
from .jit import batch_kernel, kernel, num_chunks
from .rules import COPIES_PER_RANK, DECK_SIZE, MOVE_DISCARD, MOVE_PLAY, MOVE_REVEAL_COLOR, MOVE_REVEAL_RANK, RUNNING

COPIES = COPIES_PER_RANK  # 3, 2, 2, 2, 1

TRINARY_PLAYABLE = 0
TRINARY_DEAD = 1
TRINARY_LATER = 2


@kernel
def last_action_len(P, H):
    """Length of HLE's last-action block (55 for 2 players, hand 5)."""
    return 2 * P + 4 + 10 + 2 * H + 27


@kernel
def sad_offsets(cfg):
    """Start of each section of the sad layout: (board, knowledge, sad_dim, sad_dim + greedy length)."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    la = last_action_len(P, H)
    board = P * H * 25 + P
    knowledge = board + (DECK_SIZE - P * H) + 25 + max_info + max_life + DECK_SIZE + la
    total = knowledge + P * H * 35
    return board, knowledge, total, total + la


@kernel
def public_counts_word(s, g):
    """The 25 public remaining counts of game ``g`` (copies not discarded and not on the fireworks, 0..3),
    packed two bits per card id into one int64: count of card k = ``(word >> 2k) & 3`` (no array allocation)."""
    word = 0
    for c in range(5):
        f = s.fireworks[g, c]
        for r in range(5):
            n = COPIES[r] - s.discards[g, c * 5 + r]
            if r < f:
                n -= 1
            word |= np.int64(n) << (2 * (c * 5 + r))
    return word


@kernel
def encode_greedy_game(s, g, observer, move, cfg, out, base):
    """Write the last-action block of move uid ``move`` by the seat on turn in game ``g``, as ``observer``
    would see it once applied, at ``out[base:base + last_action_len]`` (float32 or uint8; overwritten).
    All zero when ``move < 0`` or the game is over. ``move`` must be legal (not checked here)."""
    P, H, max_info = cfg[0], cfg[1], cfg[2]
    for i in range(last_action_len(P, H)):
        out[base + i] = 0
    if move < 0 or s.status[g] != RUNNING:
        return
    cur = s.cur[g]
    if move < 2 * H:
        play = move >= H
        idx = move - H if play else move
        card = s.hand[g, cur, idx]
        c = card // 5
        r = card % 5
        scored = 0
        info_token = 0
        mtype = MOVE_DISCARD
        if play:
            mtype = MOVE_PLAY
            if s.fireworks[g, c] == r:
                scored = 1
                if r == 4 and s.info[g] < max_info:
                    info_token = 1
        encode_last_action(out, base, observer, P, H, cur, mtype, 0, -1, -1, 0, idx, card, scored, info_token)
    else:
        u = move - 2 * H
        is_color = u < (P - 1) * 5
        if not is_color:
            u -= (P - 1) * 5
        off = u // 5 + 1
        v = u % 5
        target = (cur + off) % P
        mask = 0
        for i in range(s.hand_len[g, target]):
            card = s.hand[g, target, i]
            if (is_color and card // 5 == v) or (not is_color and card % 5 == v):
                mask |= 1 << i
        if is_color:
            encode_last_action(out, base, observer, P, H, cur, MOVE_REVEAL_COLOR, off, v, -1, mask, -1, -1, 0, 0)
        else:
            encode_last_action(out, base, observer, P, H, cur, MOVE_REVEAL_RANK, off, -1, v, mask, -1, -1, 0, 0)


@kernel
def encode_sad_game(s, g, observer, cfg, greedy_move, out):
    """Sad encoding of game ``g`` for seat ``observer`` into ``out`` (float32[sad_dim] or
    float32[sad_dim + last_action_len]; overwritten). With the longer ``out`` the greedy section holds
    ``greedy_move`` (a move uid of the seat on turn, or -1 for zeros), computed from this same state."""
    P, H = cfg[0], cfg[1]
    board, knowledge, total, _ = sad_offsets(cfg)
    for i in range(total):
        out[i] = 0
    for rel in range(1, P):
        p = (observer + rel) % P
        base = rel * H * 25
        for j in range(s.hand_len[g, p]):
            out[base + j * 25 + s.hand[g, p, j]] = 1
    miss = P * H * 25
    for rel in range(P):
        if s.hand_len[g, (observer + rel) % P] < H:
            out[miss + rel] = 1
    encode_public(s, g, observer, cfg, out, board)
    counts = public_counts_word(s, g)
    for rel in range(P):
        p = (observer + rel) % P
        for j in range(s.hand_len[g, p]):
            base = knowledge + (rel * H + j) * 35
            cp = s.col_plaus[g, p, j]
            rp = s.rank_plaus[g, p, j]
            tot = 0
            for c in range(5):
                if (cp >> c) & 1:
                    for r in range(5):
                        if (rp >> r) & 1:
                            tot += (counts >> (2 * (c * 5 + r))) & 3
            ftot = np.float32(tot)
            for c in range(5):
                if (cp >> c) & 1:
                    for r in range(5):
                        if (rp >> r) & 1:
                            out[base + c * 5 + r] = np.float32((counts >> (2 * (c * 5 + r))) & 3) / ftot
            ch = s.col_hint[g, p, j]
            if ch >= 0:
                out[base + 25 + ch] = 1
            rh = s.rank_hint[g, p, j]
            if rh >= 0:
                out[base + 30 + rh] = 1
    if out.shape[0] > total:
        encode_greedy_game(s, g, observer, greedy_move, cfg, out, total)


@kernel
def encode_sad_range(s, cfg, greedy, out, lo, hi):
    """Games ``lo..hi-1`` of ``encode_sad_serial``."""
    for g in range(lo, hi):
        for p in range(cfg[0]):
            encode_sad_game(s, g, p, cfg, greedy[g], out[g, p])


@kernel
def encode_sad_serial(s, cfg, greedy, out):
    """Every seat of every game: ``out`` float32[B, P, sad_dim] or [B, P, sad_dim + la]; ``greedy`` int[B]
    (move uid of the seat on turn per game, -1 = none; only read when ``out`` has the greedy section)."""
    encode_sad_range(s, cfg, greedy, out, 0, s.deck.shape[0])


@batch_kernel
def encode_sad_parallel(s, cfg, greedy, out):
    """``encode_sad_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_sad_range(s, cfg, greedy, out, c * B // n, (c + 1) * B // n)


@kernel
def encode_greedy_range(s, cfg, greedy, out, lo, hi):
    """Games ``lo..hi-1`` of ``encode_greedy_serial``."""
    for g in range(lo, hi):
        for p in range(cfg[0]):
            encode_greedy_game(s, g, p, greedy[g], cfg, out[g, p], 0)


@kernel
def encode_greedy_serial(s, cfg, greedy, out):
    """Only the greedy section: ``out`` float32[B, P, la] (or uint8), ``greedy`` int[B] (-1 = zeros)."""
    encode_greedy_range(s, cfg, greedy, out, 0, s.deck.shape[0])


@batch_kernel
def encode_greedy_parallel(s, cfg, greedy, out):
    """``encode_greedy_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_greedy_range(s, cfg, greedy, out, c * B // n, (c + 1) * B // n)


@kernel
def own_hand_trinary_game(s, g, cfg, out):
    """AUX target of game ``g``: ``out`` [B, P, H*3] (uint8 or float32), rows ``out[g, p]`` = seat p's own
    hand (overwritten), slot j one-hot at ``3j + (0 playable, 1 dead, 2 later)``; empty slots zero."""
    P, H = cfg[0], cfg[1]
    for p in range(P):
        for i in range(H * 3):
            out[g, p, i] = 0
        for j in range(s.hand_len[g, p]):
            card = s.hand[g, p, j]
            r = card % 5
            f = s.fireworks[g, card // 5]
            if r == f:
                out[g, p, 3 * j + TRINARY_PLAYABLE] = 1
            elif r < f:
                out[g, p, 3 * j + TRINARY_DEAD] = 1
            else:
                out[g, p, 3 * j + TRINARY_LATER] = 1


@kernel
def own_hand_trinary_range(s, cfg, out, lo, hi):
    for g in range(lo, hi):
        own_hand_trinary_game(s, g, cfg, out)


@kernel
def own_hand_trinary_serial(s, cfg, out):
    """Every game: ``out`` [B, P, H*3]."""
    own_hand_trinary_range(s, cfg, out, 0, s.deck.shape[0])


@batch_kernel
def own_hand_trinary_parallel(s, cfg, out):
    """``own_hand_trinary_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        own_hand_trinary_range(s, cfg, out, c * B // n, (c + 1) * B // n)
