"""The rule-based partners as Numba functions of one seat's HLE bits (2 players).

Single entry point: :func:`rule_act` ``(code, params float64[K], obs uint8[658], legal uint8[21],
rng uint64[1]) -> int`` picks a legal move id for the seat on turn (the no-op 20 when only the no-op is
legal). ``code`` selects the agent's rule list (``CODE_*``), ``params`` its numbers; ``rng`` is the agent's own
SplitMix64 state and is advanced in place. Nothing else is read, so the agents cannot peek at hidden cards.

Two kinds of agents:

* **Walton-Rivers et al. (2017)** production-rule agents (codes 0-7): each fires the first applicable rule of
  its list (docs/rule_agents.md). Rule names follow the Java originals (PlaySafeCard, OsawaDiscard, ...).
* **Convention agents** (codes 10-17): a hint *means* something. The code fixes the convention, i.e. how a
  colour hint and a rank hint are read (information only, "play the newest touched card", "play the oldest
  touched card", "play the slot whose index is the hinted value") and which unhinted card is the chop (the
  card one discards, and the one a save hint protects); ``params`` set the style (risk, hint priorities,
  saves) without changing how hints are read. See docs/rule_agents.md.
* **Graded convention agents** (code 20, :func:`act_graded`): the convention agent with every convention
  dimension in ``params`` (``G_*``): one reading per hint value (colour R..B, rank 1..5), the chop side, and
  robustness (trust fallback when lives run low, hints safe under other readings). With uniform readings and no
  robustness flags they play exactly like the agents of codes 10-17.

Knowledge inference (both kinds): a card's candidates are its HLE plausible ids that still have an unseen copy
(full deck minus discards, played cards and partner's hand); probabilities weight candidates by unseen copies.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..suite.jit import kernel
from ..suite.kernels import splitmix64
from .rule_view import (
    COLOR0,
    DEAD,
    DECK,
    DISCARD0,
    INFO,
    LA_ACTOR,
    LA_COLOR,
    LA_RANK,
    LA_REVEAL,
    LA_TARGET,
    LA_TYPE,
    LA_VALUE,
    LIFE,
    MY_LEN,
    MY_PLAUS,
    NOOP,
    PA_CARD,
    PA_LEN,
    PA_PLAUS,
    PLAY0,
    PLAYABLE,
    RANK0,
    VIEW_LEN,
    decode_view,
    hint_new_info,
    hint_reveal,
    is_critical,
    is_dead,
    is_playable,
    my_cands,
    my_maybe_in,
    my_surely_in,
    my_touched_mask,
    pa_cands,
    pa_knows_color,
    pa_knows_rank,
    pa_surely_in,
    pa_touched_mask,
    plaus_after_hint,
    prob_in,
    tiny,
)

# ------------------------------------------------------------------------------------------------ agent codes
CODE_LEGAL_RANDOM = 0
CODE_INTERNAL = 1
CODE_OUTER = 2
CODE_IGGI = 3
CODE_PIERS = 4
CODE_VAN_DEN_BERGH = 5
CODE_FLAWED = 6
CODE_VDB_PORT = 7  # Van den Bergh as the HLE port plays it (see act_van_den_bergh_port)
CODE_CONV_FIRST = 10  # convention families: 10 .. 10 + len(CONVENTIONS) - 1

# how a hint of one type is read by a convention agent
READ_INFO = 0  # information only
READ_NEWEST = 1  # play the newest (highest slot) touched card
READ_OLDEST = 2  # play the oldest (lowest slot) touched card
READ_SLOT = 3  # play the slot whose index equals the hinted colour/rank index

CHOP_OLDEST = 0  # chop = oldest unhinted card
CHOP_NEWEST = 1  # chop = newest unhinted card

# (colour-hint reading, rank-hint reading, chop side) per convention code 10, 11, ...
CONVENTIONS = np.array(
    [
        (READ_NEWEST, READ_INFO, CHOP_OLDEST),  # 10 col-new
        (READ_OLDEST, READ_INFO, CHOP_NEWEST),  # 11 col-old
        (READ_INFO, READ_NEWEST, CHOP_OLDEST),  # 12 rank-new
        (READ_INFO, READ_OLDEST, CHOP_NEWEST),  # 13 rank-old
        (READ_NEWEST, READ_OLDEST, CHOP_OLDEST),  # 14 mix-cnro
        (READ_OLDEST, READ_NEWEST, CHOP_NEWEST),  # 15 mix-corn
        (READ_SLOT, READ_INFO, CHOP_OLDEST),  # 16 pos-col
        (READ_INFO, READ_SLOT, CHOP_NEWEST),  # 17 pos-rank
    ],
    dtype=np.int64,
)
CODE_CONV_LAST = CODE_CONV_FIRST + len(CONVENTIONS) - 1
CODE_GRADED = 20  # graded convention agents: every convention dimension is read from params (G_*)
VALID_CODES = (
    frozenset(range(CODE_LEGAL_RANDOM, CODE_VDB_PORT + 1))
    | frozenset(range(CODE_CONV_FIRST, CODE_CONV_LAST + 1))
    | frozenset((CODE_GRADED,))
)

# style parameters of the convention agents (index into params)
P_RISK = 0  # play my most probably playable card if P(playable) >= this (>= 1.0: never)
P_RISK_LIVES = 1  # ... and only while life tokens >= this
P_TARGET = 2  # which playable partner card to point at: 0 lowest rank, 1 oldest slot, 2 newest slot
P_TYPE = 3  # preferred hint type among equivalent hints: 0 colour, 1 rank (graded agents: 2 = the most informative)
P_SAVE = 4  # save partner's critical chop card: 0 never, 1 if no play hint, 2 before play hints
P_TELL_DEAD = 5  # with info >= this, tell partner a useless card instead of discarding (> 8: never)
P_HAIL_MARY = 6  # 1: when the deck is empty and lives > 1, play the most probably playable card
P_PLAY_ORDER = 7  # several surely playable cards: 0 lowest rank first, 1 oldest first
NUM_STYLE_PARAMS = 8  # the convention agents (codes 10-17) have these 8 params

# convention dimensions of the graded agents (CODE_GRADED), after the 8 style params above
G_COL_READ = 8  # [5] how a colour hint of colour c is read (READ_INFO, READ_NEWEST, READ_OLDEST)
G_RANK_READ = 13  # [5] how a rank hint of rank r is read
G_CHOP = 18  # chop side: CHOP_OLDEST / CHOP_NEWEST
G_TRUST_LIVES = 19  # read a hint as "play" only while life tokens >= this; below, only if P(playable) >= G_GUARD
G_GUARD = 20  # plausibility guard used below G_TRUST_LIVES (> 1: never play on a hint alone)
G_FALLBACK = 21  # 1: below G_TRUST_LIVES hint like IGGI (colour, then rank of partner's oldest playable card)
G_ROBUST = 22  # 1: prefer play hints whose newest and oldest touched cards are both playable
G_CAREFUL = 23  # 1: save / dead / stall hints must be harmless under the newest and the oldest reading too
NUM_PARAMS = 24  # width of every params vector the game loops take (shorter specs are padded with zeros)


# ------------------------------------------------------------------------------------------------ RNG
@tiny
def rng_next(rng):
    """Advance the uint64[1] SplitMix64 state; returns a uint64."""
    x, z = splitmix64(rng[0])
    rng[0] = x
    return z


@tiny
def rng_below(rng, n):
    """An int in [0, n) (n >= 1)."""
    return np.int64(rng_next(rng) % np.uint64(n))


@kernel
def agent_rng_seed(game_seed, seat):
    """The RNG state of the agent in ``seat`` for the game dealt with ``game_seed`` (uint64)."""
    x = np.uint64(game_seed) ^ np.uint64(0x5851F42D4C957F2D)
    x, z = splitmix64(x)
    z = z ^ (np.uint64(seat + 1) * np.uint64(0xD1B54A32D192ED03))
    x, z = splitmix64(z)
    return z


@kernel
def _random_in(legal, lo, hi, rng):
    """A uniformly random legal move id in [lo, hi), or -1 if none is legal."""
    n = 0
    for a in range(lo, hi):
        n += legal[a]
    if n == 0:
        return -1
    k = rng_below(rng, n)
    for a in range(lo, hi):
        if legal[a]:
            if k == 0:
                return a
            k -= 1
    return -1


@kernel
def legal_random(legal, rng):
    """LegalRandom: a uniformly random legal move (not the no-op)."""
    return _random_in(legal, 0, NOOP, rng)


@tiny
def _hint_move(is_color, value):
    return COLOR0 + value if is_color else RANK0 + value


# ------------------------------------------------------------------------------------------------ WR rules
@kernel
def play_safe_card(w):
    """PlaySafeCard: play a card that is certainly playable (oldest first)."""
    for j in range(w[MY_LEN]):
        if my_surely_in(w, j, w[PLAYABLE]):
            return PLAY0 + j
    return -1


@kernel
def play_if_certain(w):
    """PlayIfCertain: play a card whose identity is known (one plausible id) and playable."""
    for j in range(w[MY_LEN]):
        m = w[MY_PLAUS + j]
        if m != 0 and (m & (m - 1)) == 0 and (m & w[PLAYABLE]) != 0:
            return PLAY0 + j
    return -1


@kernel
def best_play_prob(w):
    """(slot, probability) of my card most likely to be playable now (oldest on ties)."""
    best = -1
    bp = -1.0
    for j in range(w[MY_LEN]):
        p = prob_in(w, j, w[PLAYABLE])
        if p > bp + 1e-12:
            bp = p
            best = j
    return best, bp


@kernel
def play_probably_safe_card(w, threshold):
    """PlayProbablySafeCard(p): play the card most likely playable if that probability is >= p."""
    j, p = best_play_prob(w)
    if j >= 0 and p >= threshold - 1e-12:
        return PLAY0 + j
    return -1


@kernel
def osawa_discard(w, legal):
    """OsawaDiscard: discard a card that is certainly useless (oldest first)."""
    for j in range(w[MY_LEN]):
        if legal[DISCARD0 + j] and my_surely_in(w, j, w[DEAD]):
            return DISCARD0 + j
    return -1


@kernel
def discard_probably_useless(w, legal, threshold):
    """DiscardProbablyUselessCard(t): discard the card most likely useless if that probability is >= t."""
    if not legal[DISCARD0]:
        return -1
    best = -1
    bp = -1.0
    for j in range(w[MY_LEN]):
        p = 1.0 if my_surely_in(w, j, w[DEAD]) else prob_in(w, j, w[DEAD])
        if p > bp + 1e-12:
            bp = p
            best = j
    if best >= 0 and bp >= threshold - 1e-12:
        return DISCARD0 + best
    return -1


@kernel
def discard_oldest_first(legal):
    """DiscardOldestFirst."""
    return DISCARD0 if legal[DISCARD0] else -1


@kernel
def discard_randomly(legal, rng):
    """DiscardRandomly."""
    return _random_in(legal, DISCARD0, PLAY0, rng)


@kernel
def tell_randomly(legal, rng):
    """TellRandomly: a uniformly random legal hint."""
    return _random_in(legal, COLOR0, NOOP, rng)


@kernel
def tell_playable_card(w, legal, rng):
    """TellPlayableCard (Osawa internal): a random attribute of partner's oldest playable card."""
    if w[INFO] == 0:
        return -1
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if is_playable(w, card):
            if rng_below(rng, 2) == 0:
                return COLOR0 + card // 5
            return RANK0 + card % 5
    return -1


@kernel
def tell_playable_card_outer(w, legal, rng):
    """TellPlayableCardOuter: an attribute partner does not know yet of its oldest such playable card."""
    if w[INFO] == 0:
        return -1
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_playable(w, card):
            continue
        kc = pa_knows_color(w, j)
        kr = pa_knows_rank(w, j)
        if kc and kr:
            continue
        if not kc and not kr:
            if rng_below(rng, 2) == 0:
                return COLOR0 + card // 5
            return RANK0 + card % 5
        return RANK0 + card % 5 if kc else COLOR0 + card // 5
    return -1


@kernel
def tell_unknown(w, legal, rng):
    """TellUnknown: an unknown attribute of a random partner card that has one."""
    if w[INFO] == 0:
        return -1
    n = 0
    for j in range(w[PA_LEN]):
        if not (pa_knows_color(w, j) and pa_knows_rank(w, j)):
            n += 1
    if n == 0:
        return -1
    k = rng_below(rng, n)
    for j in range(w[PA_LEN]):
        kc = pa_knows_color(w, j)
        kr = pa_knows_rank(w, j)
        if kc and kr:
            continue
        if k > 0:
            k -= 1
            continue
        card = w[PA_CARD + j]
        if not kc and not kr:
            if rng_below(rng, 2) == 0:
                return COLOR0 + card // 5
            return RANK0 + card % 5
        return RANK0 + card % 5 if kc else COLOR0 + card // 5
    return -1


@kernel
def tell_anyone_about_useful_card(w, legal):
    """TellAnyoneAboutUsefulCard: for partner's oldest playable card not fully known, its colour if unknown,
    else its rank."""
    if w[INFO] == 0:
        return -1
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_playable(w, card):
            continue
        if not pa_knows_color(w, j):
            return COLOR0 + card // 5
        if not pa_knows_rank(w, j):
            return RANK0 + card % 5
    return -1


@kernel
def tell_dispensable(w, legal):
    """TellDispensable: a hint after which partner knows one of its useless cards is useless (rank first)."""
    if w[INFO] == 0:
        return -1
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_dead(w, card) or pa_surely_in(w, w[PA_PLAUS + j], w[DEAD]):
            continue
        for t in range(2):
            is_color = t == 1
            value = card // 5 if is_color else card % 5
            post = plaus_after_hint(w[PA_PLAUS + j], is_color, value, True)
            if pa_surely_in(w, post, w[DEAD]):
                return _hint_move(is_color, value)
    return -1


@kernel
def tell_most_information(w, legal):
    """TellMostInformation: the legal hint that removes the most plausible ids from partner's knowledge."""
    if w[INFO] == 0:
        return -1
    best = -1
    bn = 0
    for a in range(COLOR0, NOOP):
        if not legal[a]:
            continue
        is_color = a < RANK0
        n = hint_new_info(w, is_color, a - COLOR0 if is_color else a - RANK0)
        if n > bn:
            bn = n
            best = a
    return best


# ------------------------------------------------------------------------------------------------ WR agents
@kernel
def act_internal(w, legal, rng):
    m = play_safe_card(w)
    if m < 0:
        m = osawa_discard(w, legal)
    if m < 0:
        m = tell_playable_card(w, legal, rng)
    if m < 0:
        m = tell_randomly(legal, rng)
    if m < 0:
        m = discard_randomly(legal, rng)
    return m


@kernel
def act_outer(w, legal, rng):
    m = play_safe_card(w)
    if m < 0:
        m = osawa_discard(w, legal)
    if m < 0:
        m = tell_playable_card_outer(w, legal, rng)
    if m < 0:
        m = tell_unknown(w, legal, rng)
    if m < 0:
        m = discard_randomly(legal, rng)
    return m


@kernel
def act_iggi(w, legal, rng):
    m = play_if_certain(w)
    if m < 0:
        m = play_safe_card(w)
    if m < 0:
        m = tell_anyone_about_useful_card(w, legal)
    if m < 0:
        m = osawa_discard(w, legal)
    if m < 0:
        m = discard_oldest_first(legal)
    if m < 0:
        m = tell_randomly(legal, rng)
    return m


@kernel
def act_piers(w, legal, rng):
    m = -1
    if w[LIFE] > 1 and w[DECK] == 0:
        m = play_probably_safe_card(w, 0.0)
    if m < 0:
        m = play_safe_card(w)
    if m < 0 and w[LIFE] > 1:
        m = play_probably_safe_card(w, 0.6)
    if m < 0:
        m = tell_anyone_about_useful_card(w, legal)
    if m < 0 and w[INFO] < 4:
        m = tell_dispensable(w, legal)
    if m < 0:
        m = osawa_discard(w, legal)
    if m < 0:
        m = discard_oldest_first(legal)
    if m < 0:
        m = tell_randomly(legal, rng)
    if m < 0:
        m = discard_randomly(legal, rng)
    return m


@kernel
def act_van_den_bergh(w, legal, rng):
    if w[LIFE] > 1:
        m = play_probably_safe_card(w, 0.6)
    else:
        m = play_safe_card(w)
    if m < 0:
        m = discard_probably_useless(w, legal, 1.0)
    if m < 0:
        m = tell_anyone_about_useful_card(w, legal)
    if m < 0:
        m = tell_most_information(w, legal)
    if m < 0:
        m = discard_probably_useless(w, legal, 0.0)
    return m


@kernel
def act_flawed(w, legal, rng):
    m = play_safe_card(w)
    if m < 0:
        m = play_probably_safe_card(w, 0.25)
    if m < 0:
        m = tell_randomly(legal, rng)
    if m < 0:
        m = osawa_discard(w, legal)
    if m < 0:
        m = discard_oldest_first(legal)
    if m < 0:
        m = discard_randomly(legal, rng)
    return m


@kernel
def act_van_den_bergh_port(w, legal, rng):
    """Van den Bergh as the HLE port (rocanaan) plays it: its TellMostInformation never fires, it adds
    TellAnyoneAboutUselessCard and discards at 0.99."""
    if w[LIFE] > 1:
        m = play_probably_safe_card(w, 0.6)
    else:
        m = play_safe_card(w)
    if m < 0:
        m = discard_probably_useless(w, legal, 0.99)
    if m < 0:
        m = tell_anyone_about_useful_card(w, legal)
    if m < 0:
        m = tell_dispensable(w, legal)
    if m < 0:
        m = discard_probably_useless(w, legal, 0.0)
    return m


# ------------------------------------------------------------------------------------------------ conventions
@tiny
def focus_slot(read, reveal, value, hand_len):
    """The slot a hint read with ``read`` (READ_*) asks to play, or -1 (information only / no such slot)."""
    if read == READ_NEWEST:
        for j in range(hand_len - 1, -1, -1):
            if (reveal >> j) & 1:
                return j
        return -1
    if read == READ_OLDEST:
        for j in range(hand_len):
            if (reveal >> j) & 1:
                return j
        return -1
    if read == READ_SLOT:
        return value if value < hand_len else -1
    return -1


@kernel
def chop_slot(touched_mask, hand_len, side):
    """Oldest (side 0) or newest (side 1) slot not in ``touched_mask``, or -1 if every card is touched."""
    if side == CHOP_OLDEST:
        for j in range(hand_len):
            if not (touched_mask >> j) & 1:
                return j
    else:
        for j in range(hand_len - 1, -1, -1):
            if not (touched_mask >> j) & 1:
                return j
    return -1


@kernel
def hint_is_harmless(w, is_color, value, read):
    """A hint that, read with ``read``, makes partner play nothing, or a card that really is playable."""
    if read == READ_INFO:
        return True
    reveal = hint_reveal(w, is_color, value)
    f = focus_slot(read, reveal, value, w[PA_LEN])
    if f < 0 or is_playable(w, w[PA_CARD + f]):
        return True
    post = plaus_after_hint(w[PA_PLAUS + f], is_color, value, (reveal >> f) & 1)
    return (pa_cands(w, post) & w[PLAYABLE]) == 0


@kernel
def conv_play_hint(w, legal, col_read, rank_read, target_pri, type_pref):
    """The hint whose focus (under this convention) is a playable partner card partner does not already know
    to be playable; ``target_pri`` / ``type_pref`` choose among several (see P_TARGET, P_TYPE)."""
    best = -1
    best_key = 1e18
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_playable(w, card) or pa_surely_in(w, w[PA_PLAUS + j], w[PLAYABLE]):
            continue
        for t in range(2):
            is_color = t == 0
            read = col_read if is_color else rank_read
            if read == READ_INFO:
                continue
            if read == READ_SLOT:
                value = j
            else:
                value = card // 5 if is_color else card % 5
            move = _hint_move(is_color, value)
            if not legal[move]:
                continue
            reveal = hint_reveal(w, is_color, value)
            if focus_slot(read, reveal, value, w[PA_LEN]) != j:
                continue
            if target_pri == 0:
                primary = (card % 5) * 10 + j
            elif target_pri == 1:
                primary = j
            else:
                primary = 10 - j
            type_penalty = 0 if t == type_pref else 1
            key = primary * 1000.0 + type_penalty * 100.0 - hint_new_info(w, is_color, value)
            if key < best_key:
                best_key = key
                best = move
    return best


@kernel
def conv_save_hint(w, legal, col_read, rank_read, chop_side, type_pref):
    """A harmless hint touching partner's chop card when that card is critical (last copy)."""
    chop = chop_slot(pa_touched_mask(w), w[PA_LEN], chop_side)
    if chop < 0:
        return -1
    card = w[PA_CARD + chop]
    if not is_critical(w, card):
        return -1
    for k in range(2):
        t = type_pref if k == 0 else 1 - type_pref
        is_color = t == 0
        value = card // 5 if is_color else card % 5
        move = _hint_move(is_color, value)
        if legal[move] and hint_is_harmless(w, is_color, value, col_read if is_color else rank_read):
            return move
    return -1


@kernel
def conv_tell_dead(w, legal, col_read, rank_read):
    """A harmless hint after which partner knows one of its useless cards is useless."""
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_dead(w, card) or pa_surely_in(w, w[PA_PLAUS + j], w[DEAD]):
            continue
        for t in range(2):
            is_color = t == 1
            value = card // 5 if is_color else card % 5
            move = _hint_move(is_color, value)
            if not legal[move]:
                continue
            post = plaus_after_hint(w[PA_PLAUS + j], is_color, value, True)
            if pa_surely_in(w, post, w[DEAD]) and hint_is_harmless(
                w, is_color, value, col_read if is_color else rank_read
            ):
                return move
    return -1


@kernel
def conv_stall_hint(w, legal, col_read, rank_read, type_pref):
    """The harmless legal hint that tells partner the most (used when discarding is illegal)."""
    best = -1
    best_key = -1e18
    for a in range(COLOR0, NOOP):
        if not legal[a]:
            continue
        is_color = a < RANK0
        value = a - COLOR0 if is_color else a - RANK0
        if not hint_is_harmless(w, is_color, value, col_read if is_color else rank_read):
            continue
        key = hint_new_info(w, is_color, value) * 10.0 + (1.0 if (0 if is_color else 1) == type_pref else 0.0)
        if key > best_key:
            best_key = key
            best = a
    return best


@kernel
def conv_discard(w, legal, chop_side):
    """Discard a surely useless card, else the chop, else the card most likely useless (oldest on ties)."""
    if not legal[DISCARD0]:
        return -1
    m = osawa_discard(w, legal)
    if m >= 0:
        return m
    chop = chop_slot(my_touched_mask(w), w[MY_LEN], chop_side)
    if chop >= 0:
        return DISCARD0 + chop
    return discard_probably_useless(w, legal, 0.0)


@kernel
def conv_play_safe(w, order):
    """Play a surely playable card: lowest rank first (order 0) or oldest first (order 1)."""
    best = -1
    best_rank = 99
    for j in range(w[MY_LEN]):
        if my_surely_in(w, j, w[PLAYABLE]):
            if order == 1:
                return PLAY0 + j
            c = my_cands(w, j)
            r = 99
            for k in range(25):
                if (c >> k) & 1 and k % 5 < r:
                    r = k % 5
            if r < best_rank:
                best_rank = r
                best = j
    return PLAY0 + best if best >= 0 else -1


@kernel
def act_convention(code, params, w, legal, rng):
    """One move of the convention agent ``code`` (10..17) with style ``params`` (P_*)."""
    row = code - CODE_CONV_FIRST
    col_read = CONVENTIONS[row, 0]
    rank_read = CONVENTIONS[row, 1]
    chop_side = CONVENTIONS[row, 2]
    type_pref = 1 if params[P_TYPE] >= 0.5 else 0
    # 1. a hint partner just gave me that this convention reads as "play slot f"
    if w[LA_ACTOR] == 1 and w[LA_TARGET] == 0 and (w[LA_TYPE] == LA_COLOR or w[LA_TYPE] == LA_RANK):
        is_color = w[LA_TYPE] == LA_COLOR
        read = col_read if is_color else rank_read
        value = w[LA_VALUE]
        f = focus_slot(read, w[LA_REVEAL], value, w[MY_LEN])
        if f >= 0 and my_maybe_in(w, f, w[PLAYABLE]):
            return PLAY0 + f
    # 2. cards known to be playable
    m = conv_play_safe(w, 1 if params[P_PLAY_ORDER] >= 0.5 else 0)
    if m >= 0:
        return m
    # 3. last-round gamble, then ordinary risky plays
    if params[P_HAIL_MARY] >= 0.5 and w[DECK] == 0 and w[LIFE] > 1:
        j, p = best_play_prob(w)
        if j >= 0 and p > 0.0:
            return PLAY0 + j
    if params[P_RISK] <= 1.0 and w[LIFE] >= params[P_RISK_LIVES]:
        m = play_probably_safe_card(w, params[P_RISK])
        if m >= 0:
            return m
    # 4. hints
    if w[INFO] > 0:
        save = params[P_SAVE]
        if save >= 1.5:
            m = conv_save_hint(w, legal, col_read, rank_read, chop_side, type_pref)
            if m >= 0:
                return m
        m = conv_play_hint(w, legal, col_read, rank_read, np.int64(params[P_TARGET]), type_pref)
        if m >= 0:
            return m
        if 0.5 <= save < 1.5:
            m = conv_save_hint(w, legal, col_read, rank_read, chop_side, type_pref)
            if m >= 0:
                return m
        if w[INFO] >= params[P_TELL_DEAD]:
            m = conv_tell_dead(w, legal, col_read, rank_read)
            if m >= 0:
                return m
    # 5. discard
    m = conv_discard(w, legal, chop_side)
    if m >= 0:
        return m
    # 6. discarding is illegal (8 tokens): a harmless hint, else the likeliest play (a harmful hint would make
    # partner misplay a card known to be unplayable, which is worse)
    m = conv_stall_hint(w, legal, col_read, rank_read, type_pref)
    if m >= 0:
        return m
    j, p = best_play_prob(w)
    return PLAY0 + j if j >= 0 else -1


# ------------------------------------------------------------------------------------------------ graded
# The graded convention agent (CODE_GRADED) is the convention agent above with every convention dimension a
# parameter: the reading of each hint value on its own (10 dimensions: colour R..B, rank 1..5), the chop side,
# and how much it trusts hints when lives run low. Two agents that disagree on a few of these read most hints
# alike, so their cross-play falls gradually with the number of dimensions they disagree on.
@tiny
def g_read(params, is_color, value):
    """How the graded agent with ``params`` reads a colour (``is_color``) or rank hint of ``value`` (READ_*)."""
    return np.int64(params[(G_COL_READ if is_color else G_RANK_READ) + value])


@kernel
def g_harmless(w, params, is_color, value):
    """The hint is harmless under my reading of it (and, if G_CAREFUL, under the newest and oldest readings)."""
    if not hint_is_harmless(w, is_color, value, g_read(params, is_color, value)):
        return False
    if params[G_CAREFUL] >= 0.5:
        return hint_is_harmless(w, is_color, value, READ_NEWEST) and hint_is_harmless(w, is_color, value, READ_OLDEST)
    return True


@kernel
def g_play_hint(w, legal, params, target_pri, type_pref):
    """The hint whose focus under my per-value readings is a playable partner card partner does not know to be
    playable; G_ROBUST prefers hints that are also safe under the newest and the oldest reading."""
    best = -1
    best_key = 1e18
    robust_pref = params[G_ROBUST] >= 0.5
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_playable(w, card) or pa_surely_in(w, w[PA_PLAUS + j], w[PLAYABLE]):
            continue
        for t in range(2):
            is_color = t == 0
            attr = card // 5 if is_color else card % 5
            for k in range(2):
                value = attr if k == 0 else j
                if k == 1 and value == attr:
                    continue
                read = g_read(params, is_color, value)
                if read == READ_INFO:
                    continue
                move = _hint_move(is_color, value)
                if not legal[move]:
                    continue
                reveal = hint_reveal(w, is_color, value)
                if focus_slot(read, reveal, value, w[PA_LEN]) != j:
                    continue
                if target_pri == 0:
                    primary = (card % 5) * 10 + j
                elif target_pri == 1:
                    primary = j
                else:
                    primary = 10 - j
                fragile = 0
                if robust_pref and not (
                    hint_is_harmless(w, is_color, value, READ_NEWEST)
                    and hint_is_harmless(w, is_color, value, READ_OLDEST)
                ):
                    fragile = 1
                type_penalty = 0 if t == type_pref or type_pref == 2 else 1
                key = fragile * 1e6 + primary * 1000.0 + type_penalty * 100.0 - hint_new_info(w, is_color, value)
                if key < best_key:
                    best_key = key
                    best = move
    return best


@kernel
def g_save_hint(w, legal, params, chop_side, type_pref):
    """A harmless hint touching partner's chop card when that card is critical (last copy)."""
    chop = chop_slot(pa_touched_mask(w), w[PA_LEN], chop_side)
    if chop < 0:
        return -1
    card = w[PA_CARD + chop]
    if not is_critical(w, card):
        return -1
    for k in range(2):
        t = type_pref if k == 0 else 1 - type_pref
        is_color = t == 0
        value = card // 5 if is_color else card % 5
        move = _hint_move(is_color, value)
        if legal[move] and g_harmless(w, params, is_color, value):
            return move
    return -1


@kernel
def g_tell_dead(w, legal, params):
    """A harmless hint after which partner knows one of its useless cards is useless."""
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_dead(w, card) or pa_surely_in(w, w[PA_PLAUS + j], w[DEAD]):
            continue
        for t in range(2):
            is_color = t == 1
            value = card // 5 if is_color else card % 5
            move = _hint_move(is_color, value)
            if not legal[move]:
                continue
            post = plaus_after_hint(w[PA_PLAUS + j], is_color, value, True)
            if pa_surely_in(w, post, w[DEAD]) and g_harmless(w, params, is_color, value):
                return move
    return -1


@kernel
def g_stall_hint(w, legal, params, type_pref):
    """The harmless legal hint that tells partner the most (used when discarding is illegal)."""
    best = -1
    best_key = -1e18
    for a in range(COLOR0, NOOP):
        if not legal[a]:
            continue
        is_color = a < RANK0
        value = a - COLOR0 if is_color else a - RANK0
        if not g_harmless(w, params, is_color, value):
            continue
        key = hint_new_info(w, is_color, value) * 10.0 + (1.0 if (0 if is_color else 1) == type_pref else 0.0)
        if key > best_key:
            best_key = key
            best = a
    return best


@kernel
def g_fallback_hint(w, legal, params):
    """IGGI-like: the colour of partner's oldest playable card not known to be playable if partner does not know
    its colour, else its rank; only hints harmless under my readings."""
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if not is_playable(w, card) or pa_surely_in(w, w[PA_PLAUS + j], w[PLAYABLE]):
            continue
        for t in range(2):
            is_color = t == 0
            if is_color and pa_knows_color(w, j):
                continue
            value = card // 5 if is_color else card % 5
            move = _hint_move(is_color, value)
            if legal[move] and g_harmless(w, params, is_color, value):
                return move
    return -1


@kernel
def act_graded(params, w, legal, rng):
    """One move of a graded convention agent (CODE_GRADED); the rule order of :func:`act_convention`."""
    chop_side = CHOP_NEWEST if params[G_CHOP] >= 0.5 else CHOP_OLDEST
    hint_pref = np.int64(params[P_TYPE] + 0.5)  # 0 colour, 1 rank, 2 no preference (most information)
    type_pref = 1 if hint_pref == 1 else 0
    trusting = w[LIFE] >= params[G_TRUST_LIVES]
    # 1. a hint partner just gave me that I read as "play slot f"
    if w[LA_ACTOR] == 1 and w[LA_TARGET] == 0 and (w[LA_TYPE] == LA_COLOR or w[LA_TYPE] == LA_RANK):
        is_color = w[LA_TYPE] == LA_COLOR
        value = w[LA_VALUE]
        f = focus_slot(g_read(params, is_color, value), w[LA_REVEAL], value, w[MY_LEN])
        if f >= 0 and my_maybe_in(w, f, w[PLAYABLE]):
            if trusting or prob_in(w, f, w[PLAYABLE]) >= params[G_GUARD] - 1e-12:
                return PLAY0 + f
    # 2. cards known to be playable
    m = conv_play_safe(w, 1 if params[P_PLAY_ORDER] >= 0.5 else 0)
    if m >= 0:
        return m
    # 3. last-round gamble, then ordinary risky plays
    if params[P_HAIL_MARY] >= 0.5 and w[DECK] == 0 and w[LIFE] > 1:
        j, p = best_play_prob(w)
        if j >= 0 and p > 0.0:
            return PLAY0 + j
    if params[P_RISK] <= 1.0 and w[LIFE] >= params[P_RISK_LIVES]:
        m = play_probably_safe_card(w, params[P_RISK])
        if m >= 0:
            return m
    # 4. hints
    if w[INFO] > 0:
        save = params[P_SAVE]
        if save >= 1.5:
            m = g_save_hint(w, legal, params, chop_side, type_pref)
            if m >= 0:
                return m
        if not trusting and params[G_FALLBACK] >= 0.5:
            m = g_fallback_hint(w, legal, params)
        else:
            m = g_play_hint(w, legal, params, np.int64(params[P_TARGET]), hint_pref)
        if m >= 0:
            return m
        if 0.5 <= save < 1.5:
            m = g_save_hint(w, legal, params, chop_side, type_pref)
            if m >= 0:
                return m
        if w[INFO] >= params[P_TELL_DEAD]:
            m = g_tell_dead(w, legal, params)
            if m >= 0:
                return m
    # 5. discard
    m = conv_discard(w, legal, chop_side)
    if m >= 0:
        return m
    # 6. 8 tokens: a harmless hint, else the likeliest play
    m = g_stall_hint(w, legal, params, type_pref)
    if m >= 0:
        return m
    j, p = best_play_prob(w)
    return PLAY0 + j if j >= 0 else -1


# ------------------------------------------------------------------------------------------------ dispatch
@kernel
def rule_decide(code, params, obs, legal, rng, w):
    """The agent's move, or -1 if none of its rules fired (then :func:`rule_act` plays LegalRandom).

    ``w``: int64[VIEW_LEN] scratch for the decoded view. Does not check the move's legality.
    """
    decode_view(obs, w)
    if code == CODE_LEGAL_RANDOM:
        return -1
    if code == CODE_INTERNAL:
        return act_internal(w, legal, rng)
    if code == CODE_OUTER:
        return act_outer(w, legal, rng)
    if code == CODE_IGGI:
        return act_iggi(w, legal, rng)
    if code == CODE_PIERS:
        return act_piers(w, legal, rng)
    if code == CODE_VAN_DEN_BERGH:
        return act_van_den_bergh(w, legal, rng)
    if code == CODE_FLAWED:
        return act_flawed(w, legal, rng)
    if code == CODE_VDB_PORT:
        return act_van_den_bergh_port(w, legal, rng)
    if CODE_CONV_FIRST <= code <= CODE_CONV_LAST:
        return act_convention(code, params, w, legal, rng)
    if code == CODE_GRADED:
        return act_graded(params, w, legal, rng)
    return -1


@kernel
def rule_act_ws(code, params, obs, legal, rng, w):
    """:func:`rule_act` with caller-provided scratch ``w`` (int64[VIEW_LEN])."""
    any_move = False
    for a in range(NOOP):
        if legal[a]:
            any_move = True
            break
    if not any_move:
        return NOOP
    m = rule_decide(code, params, obs, legal, rng, w)
    if m < 0:
        m = legal_random(legal, rng)
    return m


@njit(cache=True)
def rule_act(code, params, obs, legal, rng):
    """Move id chosen by rule agent ``code`` with ``params`` (float64[K]) from one seat's HLE bits ``obs``
    (uint8[658]) and legal mask ``legal`` (uint8[21]); ``rng`` (uint64[1]) is advanced in place.

    Returns the no-op (20) if only the no-op is legal. The move is the agent's rule choice; the game loops
    check it against ``legal`` and report an illegal choice as an error.
    """
    w = np.empty(VIEW_LEN, dtype=np.int64)
    return rule_act_ws(code, params, obs, legal, rng, w)
