"""Other-Play colour permutations (Hu et al. 2020), as Lifelong Hanabi's env applies them (``shuffle_color=1``).

Convention (the fork's ``colorPermutes_``/``invColorPermutes_``): ``perm[g, p]`` (int8[5]) maps a true colour
``c`` to the colour ``perm[g, p, c]`` that seat p sees; ``inv[g, p]`` maps it back. Seat p's encoding shows
every colour-bearing quantity relabelled by its own ``perm``: the cards in other hands, the discard counts, the
last (and greedy) action's hinted colour and played/discarded card, the plausible-card bits and the
colour-hinted bit of the card knowledge, and the V0 belief counts. Fireworks block ``k`` shows
``fireworks[inv[k]]`` ("read through the inverse"), which is the same relabelling. Colour-hint move uids are
mapped into the seat's colour space for the legal mask, and a chosen (or greedy) colour-hint uid is mapped
back with ``inv`` before ``step``. Rank hints, plays, discards and the no-op are unchanged, as is the AUX
trinary target. The result equals the plain encoding of a game whose deck colours were relabelled by ``perm``.

Sampling (``sample_perms``): per game one random seat (``fixColorPlayer``) keeps the identity and every other
seat gets an independent uniformly random permutation. The fork uses ``std::mt19937`` + ``std::shuffle``;
here each game's draws come from SplitMix64 seeded by ``seed ^ OP_SALT`` (deterministic under seeds, and not
the same stream as the deck shuffle of the same seed).

Encodings are computed in true colours and then permuted in place, block by block (``permute_blocks_inplace``);
with the identity permutation nothing is touched.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .encode_hle import encode_hle_all_seats, hle_offsets
from .encode_sad import encode_greedy_game, encode_sad_game, sad_offsets
from .jit import batch_kernel, kernel, num_chunks
from .kernels import splitmix64

OP_SALT = np.uint64(0x0C0102A7E5EED5A1)


# ---------------------------------------------------------------------------------------------- permutations
@kernel
def _sample_perms(seeds, which, P, out):
    for g in range(seeds.shape[0]):
        if not which[g]:
            continue
        x = np.uint64(seeds[g]) ^ OP_SALT
        x, z = splitmix64(x)
        fix = np.int64(z % np.uint64(P))
        for p in range(P):
            for c in range(5):
                out[g, p, c] = c
            if p == fix:
                continue
            for i in range(4, 0, -1):
                x, z = splitmix64(x)
                j = np.int64(z % np.uint64(i + 1))
                t = out[g, p, i]
                out[g, p, i] = out[g, p, j]
                out[g, p, j] = t


def sample_perms(seeds, players: int, out: np.ndarray | None = None, which=None) -> np.ndarray:
    """Other-Play permutations int8[B, P, 5] from ``seeds`` (int[B] >= 0): one random seat per game keeps the
    identity, the others get random permutations. With ``which`` (bool[B]) only those games are redrawn in
    ``out`` (for games that were just reset)."""
    seeds = np.ascontiguousarray(seeds, dtype=np.uint64)
    if seeds.ndim != 1:
        raise ValueError(f"seeds must be 1-D, got shape {seeds.shape}")
    B = seeds.shape[0]
    if out is None:
        out = np.empty((B, players, 5), dtype=np.int8)
        if which is not None:
            out[:] = np.arange(5, dtype=np.int8)
    elif out.shape != (B, players, 5) or out.dtype != np.int8:
        raise ValueError(f"out must be int8{(B, players, 5)}, got {out.dtype}{out.shape}")
    w = np.ones(B, dtype=np.bool_) if which is None else np.asarray(which, dtype=np.bool_)
    if w.shape != (B,):
        raise ValueError(f"which must have shape ({B},), got {w.shape}")
    _sample_perms(seeds, w, players, out)
    return out


def identity_perms(batch: int, players: int) -> np.ndarray:
    """int8[B, P, 5] identity permutations."""
    return np.broadcast_to(np.arange(5, dtype=np.int8), (batch, players, 5)).copy()


def invert_perms(perms: np.ndarray) -> np.ndarray:
    """The inverse permutations (same shape, int8): ``inv[..., perm[..., c]] = c``."""
    perms = np.asarray(perms)
    inv = np.empty_like(perms, dtype=np.int8)
    np.put_along_axis(inv, perms.astype(np.intp), np.arange(5, dtype=np.int8) + np.zeros_like(inv), axis=-1)
    return inv


def check_perms(perms: np.ndarray, batch: int, players: int) -> None:
    """Raise ValueError unless ``perms`` is int8[batch, players, 5] and every row is a permutation of 0..4."""
    if not isinstance(perms, np.ndarray) or perms.shape != (batch, players, 5) or perms.dtype != np.int8:
        got = f"{perms.dtype}{perms.shape}" if isinstance(perms, np.ndarray) else type(perms).__name__
        raise ValueError(f"perm must be int8{(batch, players, 5)}, got {got}")
    if not (np.sort(perms, axis=-1) == np.arange(5)).all():
        raise ValueError("perm rows must be permutations of 0..4")


# ------------------------------------------------------------------------------------ in-place relabelling
@kernel
def is_identity(perm):
    for c in range(5):
        if perm[c] != c:
            return False
    return True


@kernel
def permute_blocks_inplace(out, base, block, perm):
    """Five consecutive blocks of ``block`` values start at ``out[base]``; move block c to position
    ``perm[c]`` (new[perm[c]] = old[c]), following the permutation's cycles without scratch memory."""
    done = 0
    for c0 in range(5):
        if (done >> c0) & 1:
            continue
        c = c0
        while True:
            done |= 1 << c
            c = perm[c]
            if c == c0:
                break
        if perm[c0] == c0:
            continue
        for k in range(block):
            carry = out[base + c0 * block + k]
            c = c0
            while True:
                d = perm[c]
                i = base + d * block + k
                t = out[i]
                out[i] = carry
                carry = t
                c = d
                if c == c0:
                    break


@kernel
def permute_last_action_inplace(out, base, P, H, perm):
    """Relabel a last-action block at ``out[base:]``: hinted colour and played/discarded card."""
    o = base + 2 * P + 4
    permute_blocks_inplace(out, o, 1, perm)
    permute_blocks_inplace(out, o + 10 + 2 * H, 5, perm)


@kernel
def permute_public_inplace(out, board, cfg, perm):
    """Relabel the board/discards/last-action sections starting at ``out[board]`` (hle and sad layouts)."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    fw = board + 50 - P * H
    permute_blocks_inplace(out, fw, 5, perm)
    disc = fw + 25 + max_info + max_life
    permute_blocks_inplace(out, disc, 10, perm)
    permute_last_action_inplace(out, disc + 50, P, H, perm)


@kernel
def _permute_knowledge_inplace(out, knowledge, P, H, perm):
    for k in range(P * H):
        base = knowledge + k * 35
        permute_blocks_inplace(out, base, 5, perm)
        permute_blocks_inplace(out, base + 25, 1, perm)


@kernel
def permute_hle_inplace(out, cfg, perm):
    """Relabel one canonical encoding (uint8[hle_dim]) by ``perm`` (int8[5], true -> seen)."""
    if is_identity(perm):
        return
    P, H = cfg[0], cfg[1]
    board, _, _, knowledge, _ = hle_offsets(cfg)
    for k in range((P - 1) * H):
        permute_blocks_inplace(out, k * 25, 5, perm)
    permute_public_inplace(out, board, cfg, perm)
    _permute_knowledge_inplace(out, knowledge, P, H, perm)


@kernel
def permute_sad_inplace(out, cfg, perm):
    """Relabel one sad encoding (float32[sad_dim] or [sad_dim + la], greedy section included)."""
    if is_identity(perm):
        return
    P, H = cfg[0], cfg[1]
    board, knowledge, total, _ = sad_offsets(cfg)
    for k in range(P * H):
        permute_blocks_inplace(out, k * 25, 5, perm)
    permute_public_inplace(out, board, cfg, perm)
    _permute_knowledge_inplace(out, knowledge, P, H, perm)
    if out.shape[0] > total:
        permute_last_action_inplace(out, total, P, H, perm)


# ------------------------------------------------------------------------------------ permuted encoders
@kernel
def encode_hle_perm_range(s, cfg, perms, out, lo, hi):
    """Games ``lo..hi-1`` of ``encode_hle_perm_serial``."""
    for g in range(lo, hi):
        encode_hle_all_seats(s, g, cfg, out[g])
        for p in range(cfg[0]):
            permute_hle_inplace(out[g, p], cfg, perms[g, p])


@kernel
def encode_hle_perm_serial(s, cfg, perms, out):
    """Canonical encoding of every seat, in the seat's colour space: ``out`` uint8[B, P, hle_dim],
    ``perms`` int8[B, P, 5]."""
    encode_hle_perm_range(s, cfg, perms, out, 0, s.deck.shape[0])


@batch_kernel
def encode_hle_perm_parallel(s, cfg, perms, out):
    """``encode_hle_perm_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_hle_perm_range(s, cfg, perms, out, c * B // n, (c + 1) * B // n)


@kernel
def encode_sad_perm_range(s, cfg, perms, greedy, out, lo, hi):
    """Games ``lo..hi-1`` of ``encode_sad_perm_serial``."""
    for g in range(lo, hi):
        for p in range(cfg[0]):
            encode_sad_game(s, g, p, cfg, greedy[g], out[g, p])
            permute_sad_inplace(out[g, p], cfg, perms[g, p])


@kernel
def encode_sad_perm_serial(s, cfg, perms, greedy, out):
    """Sad encoding of every seat in its colour space: ``out`` float32[B, P, sad_dim (+ la)], ``greedy``
    int[B] true-colour move uids of the seat on turn (-1 = none)."""
    encode_sad_perm_range(s, cfg, perms, greedy, out, 0, s.deck.shape[0])


@batch_kernel
def encode_sad_perm_parallel(s, cfg, perms, greedy, out):
    """``encode_sad_perm_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_sad_perm_range(s, cfg, perms, greedy, out, c * B // n, (c + 1) * B // n)


@kernel
def encode_greedy_perm_range(s, cfg, perms, greedy, out, lo, hi):
    """Games ``lo..hi-1`` of ``encode_greedy_perm_serial``."""
    P, H = cfg[0], cfg[1]
    for g in range(lo, hi):
        for p in range(P):
            encode_greedy_game(s, g, p, greedy[g], cfg, out[g, p], 0)
            if not is_identity(perms[g, p]):
                permute_last_action_inplace(out[g, p], 0, P, H, perms[g, p])


@kernel
def encode_greedy_perm_serial(s, cfg, perms, greedy, out):
    """Greedy section only, in each seat's colour space: ``out`` float32[B, P, la]."""
    encode_greedy_perm_range(s, cfg, perms, greedy, out, 0, s.deck.shape[0])


@batch_kernel
def encode_greedy_perm_parallel(s, cfg, perms, greedy, out):
    """``encode_greedy_perm_serial`` with chunks of games spread over threads."""
    B = s.deck.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        encode_greedy_perm_range(s, cfg, perms, greedy, out, c * B // n, (c + 1) * B // n)


# ------------------------------------------------------------------------------------ moves and masks
@kernel
def move_to_perm(move, perm, P, H):
    """True-colour move uid -> the uid seat with ``perm`` sees (only colour hints change)."""
    u = move - 2 * H
    if 0 <= u < (P - 1) * 5:
        return 2 * H + (u // 5) * 5 + perm[u % 5]
    return move


@kernel
def move_to_true(move, perm, P, H):
    """Uid in the colour space of a seat with ``perm`` -> true-colour uid (colour hints mapped by the inverse)."""
    u = move - 2 * H
    if 0 <= u < (P - 1) * 5:
        v = u % 5
        for c in range(5):
            if perm[c] == v:
                return 2 * H + (u // 5) * 5 + c
    return move


@kernel
def permute_masks_range(masks, perms, cfg, out, lo, hi):
    """Legal masks of games ``lo..hi-1`` into each seat's colour space: ``out[g, p, move_to_perm(a)] =
    masks[g, p, a]``."""
    P, H = cfg[0], cfg[1]
    for g in range(lo, hi):
        for p in range(P):
            for a in range(masks.shape[2]):
                out[g, p, move_to_perm(a, perms[g, p], P, H)] = masks[g, p, a]


@kernel
def permute_masks_serial(masks, perms, cfg, out):
    """``masks`` uint8[B, P, A] (true colours) -> ``out`` uint8[B, P, A] (seat colour spaces)."""
    permute_masks_range(masks, perms, cfg, out, 0, masks.shape[0])


@batch_kernel
def permute_masks_parallel(masks, perms, cfg, out):
    """``permute_masks_serial`` with chunks of games spread over threads."""
    B = masks.shape[0]
    n = num_chunks(B)
    for c in prange(n):
        permute_masks_range(masks, perms, cfg, out, c * B // n, (c + 1) * B // n)


@kernel
def actions_to_true(actions, perms, cfg, out):
    """``actions`` int[B, P] chosen in each seat's colour space -> true-colour uids in ``out`` (int[B, P]);
    negative values (e.g. -1 = "no greedy action") pass through unchanged."""
    P, H = cfg[0], cfg[1]
    for g in range(actions.shape[0]):
        for p in range(P):
            out[g, p] = move_to_true(actions[g, p], perms[g, p], P, H)


@kernel
def moves_to_true(moves, seats, perms, cfg, out):
    """``moves`` int[B], each chosen by seat ``seats[g]`` (usually ``state.cur``) in its colour space ->
    true-colour uids in ``out`` (int[B]). Use it for ``step_current`` and for greedy moves."""
    P, H = cfg[0], cfg[1]
    for g in range(moves.shape[0]):
        out[g] = move_to_true(moves[g], perms[g, seats[g]], P, H)


@kernel
def moves_to_perm(moves, seats, perms, cfg, out):
    """Inverse of ``moves_to_true``: true-colour uids -> uids in seat ``seats[g]``'s colour space."""
    P, H = cfg[0], cfg[1]
    for g in range(moves.shape[0]):
        out[g] = move_to_perm(moves[g], perms[g, seats[g]], P, H)


def relabel_deck(deck: np.ndarray, perm: np.ndarray) -> np.ndarray:
    """Deck(s) int8[..., 50] with every card's colour c replaced by ``perm[c]`` (``perm`` int[..., 5] broadcast
    over the leading axes); -1 stays -1. Builds the "relabelled game" Other-Play encodings must equal."""
    deck = np.asarray(deck)
    perm = np.asarray(perm).astype(np.int16)
    c = deck.astype(np.int16) // 5
    r = deck.astype(np.int16) % 5
    newc = np.take_along_axis(perm, np.clip(c, 0, 4), axis=-1)
    return np.where(deck < 0, -1, newc * 5 + r).astype(np.int8)


__all__ = [
    "actions_to_true",
    "check_perms",
    "encode_greedy_perm_parallel",
    "encode_greedy_perm_serial",
    "encode_hle_perm_parallel",
    "encode_hle_perm_serial",
    "encode_sad_perm_parallel",
    "encode_sad_perm_serial",
    "identity_perms",
    "invert_perms",
    "move_to_perm",
    "move_to_true",
    "moves_to_perm",
    "moves_to_true",
    "permute_blocks_inplace",
    "permute_hle_inplace",
    "permute_masks_parallel",
    "permute_masks_serial",
    "permute_sad_inplace",
    "relabel_deck",
    "sample_perms",
]
