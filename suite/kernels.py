"""Numba kernels for the game dynamics: shuffling, dealing, legal moves and applying moves.

All kernels take the :class:`~lh_bench.suite.state.GameState` namedtuple ``s`` and the rules tuple
``cfg = (players, hand_size, max_info, max_life, bomb_zero, max_moves)`` (see ``GameConfig.kernel_args``).
Per-game functions (``*_game``) work on one game index ``g``; the batch drivers loop over games, serially or
with ``prange``. Move ids follow HLE: discard ``i``, play ``H + i``, colour hint ``2H + (off-1)*5 + c``, rank hint
``2H + (P-1)*5 + (off-1)*5 + r``, and the no-op ``2H + 10(P-1)``.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .jit import batch_kernel, kernel, num_chunks
from .rules import (
    COMPLETED_FIREWORKS,
    DECK_SIZE,
    MOVE_DISCARD,
    MOVE_PLAY,
    MOVE_REVEAL_COLOR,
    MOVE_REVEAL_RANK,
    OUT_OF_CARDS,
    OUT_OF_LIFE_TOKENS,
    RUNNING,
    TRUNCATED,
)

# error codes returned by validate_actions
ERR_NONE = 0
ERR_RANGE = 1  # action id outside 0..noop
ERR_ILLEGAL = 2  # the seat on turn chose an illegal move
ERR_NOT_NOOP = 3  # a seat that is not on turn (or a finished game) did not play the no-op

_ALL5 = np.uint8(31)


@kernel
def splitmix64(x):
    """One step of SplitMix64 on a uint64 state; returns (new_state, output)."""
    x = x + np.uint64(0x9E3779B97F4A7C15)
    z = x
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    z = z ^ (z >> np.uint64(31))
    return x, z


@kernel
def shuffle_deck(deck_row, seed):
    """Fill ``deck_row`` (int8[50]) with a uniformly shuffled deck determined by ``seed`` (uint64)."""
    k = 0
    for c in range(5):
        for r in range(5):
            n = 3 if r == 0 else (1 if r == 4 else 2)
            for _ in range(n):
                deck_row[k] = c * 5 + r
                k += 1
    x = np.uint64(seed)
    for i in range(DECK_SIZE - 1, 0, -1):
        x, z = splitmix64(x)
        j = np.int64(z % np.uint64(i + 1))
        t = deck_row[i]
        deck_row[i] = deck_row[j]
        deck_row[j] = t


@kernel
def deal_game(s, g, cfg):
    """Reset game ``g`` to its initial state, dealing from the deck already in ``s.deck[g]``."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    for p in range(s.hand.shape[1]):
        s.hand_len[g, p] = 0
        for i in range(s.hand.shape[2]):
            s.hand[g, p, i] = -1
            s.col_plaus[g, p, i] = 0
            s.rank_plaus[g, p, i] = 0
            s.col_hint[g, p, i] = -1
            s.rank_hint[g, p, i] = -1
    pos = 0
    for p in range(P):
        for i in range(H):
            s.hand[g, p, i] = s.deck[g, pos]
            s.col_plaus[g, p, i] = _ALL5
            s.rank_plaus[g, p, i] = _ALL5
            pos += 1
        s.hand_len[g, p] = H
    s.deck_pos[g] = pos
    for c in range(5):
        s.fireworks[g, c] = 0
    for k in range(25):
        s.discards[g, k] = 0
    s.info[g] = max_info
    s.life[g] = max_life
    s.cur[g] = 0
    s.turns_left[g] = P
    s.status[g] = RUNNING
    s.moves[g] = 0
    s.score[g] = 0
    s.reward[g] = 0.0
    s.la_player[g] = -1
    s.la_type[g] = -1
    s.la_target[g] = 0
    s.la_color[g] = -1
    s.la_rank[g] = -1
    s.la_reveal[g] = 0
    s.la_index[g] = -1
    s.la_card[g] = -1
    s.la_scored[g] = 0
    s.la_info[g] = 0


@kernel
def reset_games(s, seeds, which, cfg):
    """Shuffle and deal every game ``g`` with ``which[g]`` true, using ``seeds[g]`` (uint64[B])."""
    for g in range(s.deck.shape[0]):
        if which[g]:
            shuffle_deck(s.deck[g], seeds[g])
            deal_game(s, g, cfg)


@kernel
def hand_has_color(s, g, p, c):
    for i in range(s.hand_len[g, p]):
        if s.hand[g, p, i] // 5 == c:
            return True
    return False


@kernel
def hand_has_rank(s, g, p, r):
    for i in range(s.hand_len[g, p]):
        if s.hand[g, p, i] % 5 == r:
            return True
    return False


@kernel
def is_legal(s, g, move, cfg):
    """Whether move uid ``move`` is legal for the seat on turn in game ``g`` (which must be running)."""
    P, H, max_info = cfg[0], cfg[1], cfg[2]
    cur = s.cur[g]
    if move < 0:
        return False
    if move < H:
        return s.info[g] < max_info and move < s.hand_len[g, cur]
    if move < 2 * H:
        return move - H < s.hand_len[g, cur]
    u = move - 2 * H
    if s.info[g] <= 0:
        return False
    if u < (P - 1) * 5:
        target = (cur + 1 + u // 5) % P
        return hand_has_color(s, g, target, u % 5)
    u -= (P - 1) * 5
    if u < (P - 1) * 5:
        target = (cur + 1 + u // 5) % P
        return hand_has_rank(s, g, target, u % 5)
    return False


@kernel
def legal_move_bits(s, g, cfg):
    """uint64 bitmask of the legal move uids (bit ``uid``; at most 50 moves) of the seat on turn in running game
    ``g``: the same set as ``kernels.is_legal``, built from the hand lengths, the tokens and each target hand's
    colour and rank bitmasks."""
    P, H, max_info = cfg[0], cfg[1], cfg[2]
    cur = s.cur[g]
    one = np.uint64(1)
    slots = (one << np.uint64(s.hand_len[g, cur])) - one
    m = slots << np.uint64(H)
    if s.info[g] < max_info:
        m |= slots
    if s.info[g] > 0:
        for off in range(1, P):
            t = (cur + off) % P
            cm = 0
            rm = 0
            for i in range(s.hand_len[g, t]):
                card = s.hand[g, t, i]
                cm |= 1 << (card // 5)
                rm |= 1 << (card % 5)
            m |= np.uint64(cm) << np.uint64(2 * H + (off - 1) * 5)
            m |= np.uint64(rm) << np.uint64(2 * H + (P - 1) * 5 + (off - 1) * 5)
    return m


@kernel
def legal_mask_game(s, g, cfg, mask):
    """Write the legal-action mask of game ``g`` into ``mask`` (uint8[P, A+1]): the seat on turn gets its legal
    moves (:func:`legal_move_bits`, the set of :func:`is_legal`), every other seat (and every seat of a finished
    game) only the no-op."""
    P, H = cfg[0], cfg[1]
    noop = 2 * H + 10 * (P - 1)
    for p in range(P):
        m = mask[p]
        for a in range(noop + 1):
            m[a] = 0
        m[noop] = 1
    if s.status[g] != RUNNING:
        return
    m = mask[s.cur[g]]
    m[noop] = 0
    bits = legal_move_bits(s, g, cfg)
    for a in range(noop):
        m[a] = (bits >> np.uint64(a)) & np.uint64(1)


@kernel
def legal_masks(s, cfg, masks):
    """Legal masks of every game: ``masks`` uint8[B, P, A+1]."""
    for g in range(s.deck.shape[0]):
        legal_mask_game(s, g, cfg, masks[g])


@kernel
def validate_actions(s, actions, cfg):
    """Check ``actions`` (int[B, P]) without changing anything.

    Returns (error_code, game, seat); error_code is ERR_NONE when every action is acceptable.
    """
    P, H = cfg[0], cfg[1]
    noop = 2 * H + 10 * (P - 1)
    for g in range(s.deck.shape[0]):
        running = s.status[g] == RUNNING
        for p in range(P):
            a = actions[g, p]
            if a < 0 or a > noop:
                return ERR_RANGE, g, p
            if running and p == s.cur[g]:
                if a == noop or not is_legal(s, g, a, cfg):
                    return ERR_ILLEGAL, g, p
            elif a != noop:
                return ERR_NOT_NOOP, g, p
    return ERR_NONE, -1, -1


@kernel
def remove_card(s, g, p, idx):
    """Erase slot ``idx`` of seat ``p``; later cards and their knowledge shift left."""
    n = s.hand_len[g, p]
    for i in range(idx, n - 1):
        s.hand[g, p, i] = s.hand[g, p, i + 1]
        s.col_plaus[g, p, i] = s.col_plaus[g, p, i + 1]
        s.rank_plaus[g, p, i] = s.rank_plaus[g, p, i + 1]
        s.col_hint[g, p, i] = s.col_hint[g, p, i + 1]
        s.rank_hint[g, p, i] = s.rank_hint[g, p, i + 1]
    s.hand[g, p, n - 1] = -1
    s.col_plaus[g, p, n - 1] = 0
    s.rank_plaus[g, p, n - 1] = 0
    s.col_hint[g, p, n - 1] = -1
    s.rank_hint[g, p, n - 1] = -1
    s.hand_len[g, p] = n - 1


@kernel
def draw_card(s, g, p):
    """Deal the next deck card to the end of seat ``p``'s hand if the deck is not empty."""
    if s.deck_pos[g] < DECK_SIZE:
        n = s.hand_len[g, p]
        s.hand[g, p, n] = s.deck[g, s.deck_pos[g]]
        s.col_plaus[g, p, n] = _ALL5
        s.rank_plaus[g, p, n] = _ALL5
        s.col_hint[g, p, n] = -1
        s.rank_hint[g, p, n] = -1
        s.hand_len[g, p] = n + 1
        s.deck_pos[g] += 1


@kernel
def apply_move_game(s, g, move, cfg):
    """Apply legal move uid ``move`` of the seat on turn in running game ``g``, then deal, advance the turn and
    update status, score and reward, exactly as HLE's ``HanabiState::ApplyMove``."""
    P, H, max_info, bomb_zero, max_moves = cfg[0], cfg[1], cfg[2], cfg[4], cfg[5]
    cur = s.cur[g]
    prev_score = s.score[g]
    if s.deck_pos[g] >= DECK_SIZE:
        s.turns_left[g] -= 1
    s.la_player[g] = cur
    s.la_target[g] = 0
    s.la_color[g] = -1
    s.la_rank[g] = -1
    s.la_reveal[g] = 0
    s.la_index[g] = -1
    s.la_card[g] = -1
    s.la_scored[g] = 0
    s.la_info[g] = 0
    if move < 2 * H:
        play = move >= H
        idx = move - H if play else move
        card = s.hand[g, cur, idx]
        c = card // 5
        s.la_index[g] = idx
        s.la_card[g] = card
        if play:
            s.la_type[g] = MOVE_PLAY
            if s.fireworks[g, c] == card % 5:
                s.fireworks[g, c] += 1
                s.la_scored[g] = 1
                if s.fireworks[g, c] == 5 and s.info[g] < max_info:
                    s.info[g] += 1
                    s.la_info[g] = 1
            else:
                s.life[g] -= 1
                s.discards[g, card] += 1
        else:
            s.la_type[g] = MOVE_DISCARD
            s.info[g] += 1
            s.discards[g, card] += 1
        remove_card(s, g, cur, idx)
        draw_card(s, g, cur)
    else:
        u = move - 2 * H
        s.info[g] -= 1
        is_color = u < (P - 1) * 5
        if not is_color:
            u -= (P - 1) * 5
        off = u // 5 + 1
        v = u % 5
        target = (cur + off) % P
        s.la_target[g] = off
        mask = 0
        if is_color:
            s.la_type[g] = MOVE_REVEAL_COLOR
            s.la_color[g] = v
            for i in range(s.hand_len[g, target]):
                if s.hand[g, target, i] // 5 == v:
                    mask |= 1 << i
                    s.col_plaus[g, target, i] = np.uint8(1 << v)
                    s.col_hint[g, target, i] = v
                else:
                    s.col_plaus[g, target, i] &= np.uint8(~(1 << v) & 31)
        else:
            s.la_type[g] = MOVE_REVEAL_RANK
            s.la_rank[g] = v
            for i in range(s.hand_len[g, target]):
                if s.hand[g, target, i] % 5 == v:
                    mask |= 1 << i
                    s.rank_plaus[g, target, i] = np.uint8(1 << v)
                    s.rank_hint[g, target, i] = v
                else:
                    s.rank_plaus[g, target, i] &= np.uint8(~(1 << v) & 31)
        s.la_reveal[g] = mask
    s.moves[g] += 1
    s.cur[g] = (cur + 1) % P
    total = 0
    for c in range(5):
        total += s.fireworks[g, c]
    if s.life[g] < 1:
        s.status[g] = OUT_OF_LIFE_TOKENS
    elif total >= 25:
        s.status[g] = COMPLETED_FIREWORKS
    elif s.turns_left[g] <= 0:
        s.status[g] = OUT_OF_CARDS
    elif max_moves > 0 and s.moves[g] >= max_moves:
        s.status[g] = TRUNCATED
    if s.life[g] < 1 and bomb_zero:
        s.score[g] = 0
    else:
        s.score[g] = total
    s.reward[g] = np.float32(s.score[g] - prev_score)


@kernel
def step_game(s, g, actions_row, cfg):
    """One step of game ``g`` given every seat's action (int[P]); finished games only zero their reward."""
    if s.status[g] != RUNNING:
        s.reward[g] = 0.0
        return
    apply_move_game(s, g, actions_row[s.cur[g]], cfg)


@kernel
def step_range(s, actions, cfg, lo, hi):
    """Step games ``lo..hi-1`` with ``actions`` int[B, P] (already validated)."""
    for g in range(lo, hi):
        step_game(s, g, actions[g], cfg)


@kernel
def step_serial(s, actions, cfg):
    """Step every game with ``actions`` int[B, P] (already validated)."""
    step_range(s, actions, cfg, 0, s.deck.shape[0])


@batch_kernel
def step_parallel(s, actions, cfg):
    """``step_serial`` with chunks of games spread over threads (see ``jit.num_chunks``)."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        step_range(s, actions, cfg, c * B // n, (c + 1) * B // n)


@kernel
def validate_current(s, moves, cfg):
    """Check ``moves`` int64[B], one per game for the seat on turn (finished games ignore theirs), without
    changing anything. Returns (error_code, game): ERR_RANGE for an id outside 0..noop, ERR_ILLEGAL for the
    no-op or an illegal move; (ERR_NONE, -1) when every move is acceptable."""
    P, H = cfg[0], cfg[1]
    noop = 2 * H + 10 * (P - 1)
    for g in range(s.deck.shape[0]):
        if s.status[g] == RUNNING:
            m = moves[g]
            if m < 0 or m > noop:
                return ERR_RANGE, g
            if m == noop or not is_legal(s, g, m, cfg):
                return ERR_ILLEGAL, g
    return ERR_NONE, -1


@kernel
def step_current_range(s, moves, cfg, lo, hi):
    """Step games ``lo..hi-1`` with the move ``moves[g]`` of the seat on turn (already validated)."""
    for g in range(lo, hi):
        if s.status[g] != RUNNING:
            s.reward[g] = 0.0
        else:
            apply_move_game(s, g, moves[g], cfg)


@kernel
def step_current_serial(s, moves, cfg):
    """Validate ``moves`` int64[B] (:func:`validate_current`) and, if they are all acceptable, step every game.
    Returns the validation result (error_code, game); nothing changes on an error."""
    code, g = validate_current(s, moves, cfg)
    if code == ERR_NONE:
        step_current_range(s, moves, cfg, 0, s.deck.shape[0])
    return code, g


@batch_kernel
def step_current_parallel(s, moves, cfg):
    """``step_current_serial`` with the steps in chunks of games spread over threads."""
    code, g = validate_current(s, moves, cfg)
    if code == ERR_NONE:
        B = s.deck.shape[0]
        n = num_chunks(B)
        for c in prange(n):
            step_current_range(s, moves, cfg, c * B // n, (c + 1) * B // n)
    return code, g


@kernel
def validate_and_step_serial(s, actions, cfg):
    """:func:`validate_actions` and, if every action is acceptable, :func:`step_serial`, in one call.
    Returns (error_code, game, seat)."""
    code, g, p = validate_actions(s, actions, cfg)
    if code == ERR_NONE:
        step_range(s, actions, cfg, 0, s.deck.shape[0])
    return code, g, p
