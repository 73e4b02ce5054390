"""Decode one seat's HLE canonical observation (2 players, uint8[658]) into what the rule-based agents need.

The rule-based partners decide from these bits only (plus their own RNG and parameters), so they cannot see
their own cards by construction. :func:`decode_view` turns the bits into a *view*: one int64[VIEW_LEN] array
``w`` whose fields sit at the offsets below (``w[INFO]``, ``w[FW + c]``, ``w[MY_PLAUS + j]``, ...). A flat array
keeps the Numba rules fast (one argument, no per-call reference counting). The query helpers answer the
questions the rules ask ("is my slot j surely playable?", "what would partner know after this hint?").

Conventions (everything relative to the observer, "me"; the other seat is "partner"):

- card id ``c * 5 + r`` (colour c in ``RYGWB``, rank r = 0 for the card "1"); a *card set* is a 25-bit int
  with bit ``id`` set for every id in the set;
- slots 0..4, slot 0 = oldest card;
- move ids: discard ``i``, play ``5 + i``, colour hint ``10 + c``, rank hint ``15 + r``, no-op ``20``.

Bit layout read (docs/rules-and-encodings.md): partner hand 0-124, deck thermometer 127-166, fireworks 167-191,
info 192-199, life 200-202, discards 203-252, last action 253-307, card knowledge 308-657 (me at 308,
partner at 483; per slot 25 plausible bits, 5 colour-hinted, 5 rank-hinted).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..suite.jit import kernel

# small helpers inlined into their callers; like every rule function they run without Numba's reference-counting
# runtime (see lh_bench.suite.jit), so none of them may allocate arrays
tiny = njit(cache=True, inline="always", _nrt=False)

HLE_DIM = 658
NUM_ACTIONS = 21
NOOP = 20
HAND = 5
MAX_INFO = 8
MAX_LIFE = 3

# move id bases (2 players, hand size 5)
DISCARD0 = 0
PLAY0 = 5
COLOR0 = 10
RANK0 = 15

# last-action move types (HLE canonical order)
LA_NONE = -1
LA_PLAY = 0
LA_DISCARD = 1
LA_COLOR = 2
LA_RANK = 3

ALL_IDS = (1 << 25) - 1

# ---- view field offsets. Scalars:
MY_LEN = 0  # cards in my hand
PA_LEN = 1  # cards in partner's hand
DECK = 2  # cards left in the deck
INFO = 3  # information tokens
LIFE = 4  # life tokens
PLAYABLE = 5  # card set playable now
DEAD = 6  # card set that can never score (already played, or a lower rank is all discarded)
CRITICAL = 7  # card set of live, unplayed cards whose last copy is still out
AVAIL = 8  # card set with UNSEEN > 0 (what my cards can be)
PUBLIC_SET = 9  # card set with PUBLIC > 0 (a superset of what partner's cards can be)
LA_TYPE = 10  # last move type LA_* (LA_NONE before the first move)
LA_ACTOR = 11  # 0 me, 1 partner, -1 none
LA_TARGET = 12  # hint target: 0 me, 1 partner, -1 not a hint
LA_VALUE = 13  # hinted colour (LA_COLOR) or rank (LA_RANK), else -1
LA_REVEAL = 14  # bitmask of target slots the hint touched
LA_INDEX = 15  # slot played or discarded, -1 otherwise
LA_CARD = 16  # card id played or discarded, -1 otherwise
LA_SCORED = 17  # 1 if the last play scored
# Arrays (offset of element 0):
FW = 20  # [5] fireworks per colour (cards played)
DISC = 25  # [25] discarded copies per card id
PUBLIC = 50  # [25] copies not yet discarded or played (in some hand or in the deck)
UNSEEN = 75  # [25] copies I cannot see (PUBLIC minus partner's hand)
MY_PLAUS = 100  # [5] card set plausible for my slot j (HLE knowledge bits), 0 if the slot is empty
MY_CH = 105  # [5] colour positively hinted for my slot j, -1 if none
MY_RH = 110  # [5] rank positively hinted for my slot j, -1 if none
PA_CARD = 115  # [5] partner's card id in slot j, -1 if empty
PA_PLAUS = 120  # [5] card set partner's knowledge allows for its slot j
PA_CH = 125  # [5] colour positively hinted for partner's slot j, -1 if none
PA_RH = 130  # [5] rank positively hinted for partner's slot j, -1 if none
VIEW_LEN = 135

# bit offsets of the observation sections
_DECK_BITS = 127
_FIREWORK_BITS = 167
_INFO_BITS = 192
_LIFE_BITS = 200
_DISCARD_BITS = 203
_LAST_BITS = 253
_KNOW_BITS = 308  # me; partner at 308 + 175
_DISCARD_RANK_OFFSET = np.array([0, 3, 5, 7, 9], dtype=np.int64)
COPIES = np.array([3, 2, 2, 2, 1], dtype=np.int64)


@tiny
def color_set(c):
    """Card set of every card of colour ``c``."""
    return 31 << (5 * c)


@tiny
def rank_set(r):
    """Card set of every card of rank ``r``."""
    return 0x108421 << r


@tiny
def popcount(x):
    """Number of set bits of an int in [0, 2**32)."""
    x = x - ((x >> 1) & 0x55555555)
    x = (x & 0x33333333) + ((x >> 2) & 0x33333333)
    x = (x + (x >> 4)) & 0x0F0F0F0F
    return ((x * 0x01010101) & 0xFFFFFFFF) >> 24


@tiny
def _onehot(obs, base, n):
    for i in range(n):
        if obs[base + i]:
            return i
    return -1


@tiny
def _thermo(obs, base, n):
    k = 0
    while k < n and obs[base + k]:
        k += 1
    return k


@kernel
def decode_view(obs, w):
    """Decode ``obs`` (uint8[658], one seat's canonical bits) into the view ``w`` (int64[VIEW_LEN], overwritten)."""
    pa_len = 0
    for j in range(HAND):
        card = _onehot(obs, 25 * j, 25)
        w[PA_CARD + j] = card
        if card >= 0:
            pa_len += 1
    w[PA_LEN] = pa_len
    w[DECK] = _thermo(obs, _DECK_BITS, 40)
    for c in range(5):
        w[FW + c] = _onehot(obs, _FIREWORK_BITS + 5 * c, 5) + 1
    w[INFO] = _thermo(obs, _INFO_BITS, MAX_INFO)
    w[LIFE] = _thermo(obs, _LIFE_BITS, MAX_LIFE)
    for c in range(5):
        for r in range(5):
            w[DISC + c * 5 + r] = _thermo(obs, _DISCARD_BITS + 10 * c + _DISCARD_RANK_OFFSET[r], COPIES[r])

    my_len = 0
    for who in range(2):
        for j in range(HAND):
            base = _KNOW_BITS + 175 * who + 35 * j
            m = 0
            for k in range(25):
                m |= np.int64(obs[base + k]) << k
            ch = _onehot(obs, base + 25, 5)
            rh = _onehot(obs, base + 30, 5)
            if who == 0:
                w[MY_PLAUS + j] = m
                w[MY_CH + j] = ch
                w[MY_RH + j] = rh
                if m != 0:
                    my_len += 1
            else:
                w[PA_PLAUS + j] = m
                w[PA_CH + j] = ch
                w[PA_RH + j] = rh
    w[MY_LEN] = my_len

    playable = 0
    dead = 0
    critical = 0
    for c in range(5):
        f = w[FW + c]
        blocked = False
        for r in range(5):
            k = c * 5 + r
            left = COPIES[r] - w[DISC + k]
            w[PUBLIC + k] = left - (1 if r < f else 0)
            if r >= f and left == 0:
                blocked = True  # no copy left: this card and every higher one of the colour can never score
            if r < f or blocked:
                dead |= 1 << k
            else:
                if r == f:
                    playable |= 1 << k
                if left == 1:
                    critical |= 1 << k
    w[PLAYABLE] = playable
    w[DEAD] = dead
    w[CRITICAL] = critical
    for k in range(25):
        w[UNSEEN + k] = w[PUBLIC + k]
    for j in range(pa_len):
        w[UNSEEN + w[PA_CARD + j]] -= 1
    avail = 0
    public = 0
    for k in range(25):
        if w[UNSEEN + k] > 0:
            avail |= 1 << k
        if w[PUBLIC + k] > 0:
            public |= 1 << k
    w[AVAIL] = avail
    w[PUBLIC_SET] = public

    w[LA_TYPE] = LA_NONE
    w[LA_ACTOR] = -1
    w[LA_TARGET] = -1
    w[LA_VALUE] = -1
    w[LA_REVEAL] = 0
    w[LA_INDEX] = -1
    w[LA_CARD] = -1
    w[LA_SCORED] = 0
    if obs[_LAST_BITS] or obs[_LAST_BITS + 1]:
        w[LA_ACTOR] = 0 if obs[_LAST_BITS] else 1
        t = _onehot(obs, _LAST_BITS + 2, 4)
        w[LA_TYPE] = t
        if t == LA_COLOR or t == LA_RANK:
            w[LA_TARGET] = _onehot(obs, _LAST_BITS + 6, 2)
            w[LA_VALUE] = _onehot(obs, _LAST_BITS + 8, 5) if t == LA_COLOR else _onehot(obs, _LAST_BITS + 13, 5)
            reveal = 0
            for i in range(HAND):
                reveal |= np.int64(obs[_LAST_BITS + 18 + i]) << i
            w[LA_REVEAL] = reveal
        else:
            w[LA_INDEX] = _onehot(obs, _LAST_BITS + 23, 5)
            w[LA_CARD] = _onehot(obs, _LAST_BITS + 28, 25)
            w[LA_SCORED] = obs[_LAST_BITS + 53]


# ---------------------------------------------------------------------------------------------- card sets
@tiny
def is_playable(w, card):
    return (w[PLAYABLE] >> card) & 1 == 1


@tiny
def is_dead(w, card):
    return (w[DEAD] >> card) & 1 == 1


@tiny
def is_critical(w, card):
    return (w[CRITICAL] >> card) & 1 == 1


# ---------------------------------------------------------------------------------------------- my own hand
@tiny
def my_cands(w, j):
    """Card set my slot ``j`` can be: plausible and with an unseen copy (never empty for a real slot)."""
    m = w[MY_PLAUS + j] & w[AVAIL]
    return m if m != 0 else w[MY_PLAUS + j]


@kernel
def prob_in(w, j, sub):
    """Probability that my slot ``j`` is in card set ``sub`` (candidates weighted by their unseen copies)."""
    num = 0
    den = 0
    m = my_cands(w, j)
    for k in range(25):
        if (m >> k) & 1:
            n = w[UNSEEN + k]
            if n < 1:
                n = 1  # only reached when the candidates came from plausibility alone
            den += n
            if (sub >> k) & 1:
                num += n
    return num / den if den > 0 else 0.0


@tiny
def my_surely_in(w, j, sub):
    """My slot ``j`` is certainly in card set ``sub``."""
    return (my_cands(w, j) & ~sub) == 0


@tiny
def my_maybe_in(w, j, sub):
    """My slot ``j`` may be in card set ``sub``."""
    return (my_cands(w, j) & sub) != 0


@tiny
def my_touched(w, j):
    """My slot ``j`` has had a positive hint."""
    return w[MY_CH + j] >= 0 or w[MY_RH + j] >= 0


@kernel
def my_touched_mask(w):
    """Bitmask of my slots that have had a positive hint."""
    m = 0
    for j in range(w[MY_LEN]):
        if my_touched(w, j):
            m |= 1 << j
    return m


# ---------------------------------------------------------------------------------------------- partner's hand
@tiny
def pa_cands(w, plaus):
    """Superset of what partner can believe a card with plausible set ``plaus`` is (public counts only)."""
    m = plaus & w[PUBLIC_SET]
    return m if m != 0 else plaus


@tiny
def pa_surely_in(w, plaus, sub):
    """Partner, holding a card with plausible set ``plaus``, certainly knows it is in ``sub``."""
    return (pa_cands(w, plaus) & ~sub) == 0


@tiny
def pa_touched(w, j):
    """Partner's slot ``j`` has had a positive hint."""
    return w[PA_CH + j] >= 0 or w[PA_RH + j] >= 0


@kernel
def pa_touched_mask(w):
    """Bitmask of partner's slots that have had a positive hint."""
    m = 0
    for j in range(w[PA_LEN]):
        if pa_touched(w, j):
            m |= 1 << j
    return m


@tiny
def pa_knows_color(w, j):
    """Partner's knowledge pins the colour of its slot ``j``."""
    m = w[PA_PLAUS + j]
    for c in range(5):
        if (m & ~color_set(c)) == 0:
            return True
    return False


@tiny
def pa_knows_rank(w, j):
    """Partner's knowledge pins the rank of its slot ``j``."""
    m = w[PA_PLAUS + j]
    for r in range(5):
        if (m & ~rank_set(r)) == 0:
            return True
    return False


@tiny
def hint_reveal(w, is_color, value):
    """Bitmask of partner's slots a colour (``is_color``) or rank hint of ``value`` would touch."""
    mask = 0
    for j in range(w[PA_LEN]):
        card = w[PA_CARD + j]
        if (card // 5 if is_color else card % 5) == value:
            mask |= 1 << j
    return mask


@tiny
def plaus_after_hint(plaus, is_color, value, touched):
    """Plausible set of a card after a colour/rank hint of ``value`` that did (``touched``) or did not touch it."""
    s = color_set(value) if is_color else rank_set(value)
    return plaus & s if touched else plaus & ~s


@kernel
def hint_new_info(w, is_color, value):
    """How many plausible card ids the hint would remove from partner's knowledge, summed over slots."""
    reveal = hint_reveal(w, is_color, value)
    n = 0
    for j in range(w[PA_LEN]):
        old = w[PA_PLAUS + j]
        new = plaus_after_hint(old, is_color, value, (reveal >> j) & 1)
        n += popcount(old) - popcount(new)
    return n
