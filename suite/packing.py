"""Compact replay form: observations stored as packed HLE bits, the sad layout rebuilt at sample time.

The canonical encoding is binary, so a 658-bit observation (2 players) packs into 83 bytes (NumPy ``packbits``
order: bit i of a row is bit ``7 - i % 8`` of byte ``i // 8``). The 783-float sad layout is a function of those
bits: the hands section gains a zero own-hand slot, the board/discards/last-action sections are identical, and
the V0 belief is recomputed from the plausible bits plus the fireworks and discard sections inside the bits
(``sad_from_hle``; exact, float32 as in :mod:`lh_bench.suite.encode_sad`). The SAD greedy section is binary too
and is stored packed next to the observation (7 bytes); it cannot be derived from the observation bits.
Other-Play observations are stored already permuted: ``sad_from_hle`` of a permuted encoding is the permuted
sad encoding.

Bytes per stored step and seat (:func:`replay_step_bytes`, 2 players): obs 83, SAD greedy section 7, legal
mask (21 actions) 3, action 1 (uid, int8), reward 1 (int8: rewards are integer score differences, -25..1),
AUX trinary target (15 bits) 2: 97 in all (88 without SAD and AUX). Per sequence, not per step: ``seq_len``
(int16) and the priority (float32); terminal and n-step bootstrap flags follow from ``seq_len``.
"""

from __future__ import annotations

import numpy as np
from numba import prange

from .encode_hle import hle_offsets
from .encode_sad import COPIES, sad_offsets
from .jit import batch_kernel, kernel, num_chunks
from .rules import GameConfig

_DISCARD_RANK_OFFSET = (0, 3, 5, 7, 9)


def packed_len(dim: int) -> int:
    """Bytes needed for ``dim`` bits."""
    return (int(dim) + 7) // 8


def pack_hle(obs: np.ndarray) -> np.ndarray:
    """uint8[..., D] of 0/1 -> uint8[..., ceil(D/8)] (83 bytes for 658 bits). Any 0/1 array packs the same way
    (greedy sections, legal masks, trinary targets)."""
    obs = np.asarray(obs)
    if obs.dtype != np.uint8 and obs.dtype != np.bool_:
        raise ValueError(f"pack_hle: expected uint8 or bool bits, got {obs.dtype}")
    return np.packbits(obs, axis=-1)


def unpack_hle(packed: np.ndarray, dim: int | GameConfig, out: np.ndarray | None = None) -> np.ndarray:
    """Inverse of :func:`pack_hle`: uint8[..., ceil(D/8)] -> uint8[..., D]; ``dim`` is D or a GameConfig
    (then ``hle_dim``)."""
    d = dim.hle_dim if isinstance(dim, GameConfig) else int(dim)
    packed = np.asarray(packed)
    if packed.dtype != np.uint8 or packed.shape[-1] != packed_len(d):
        raise ValueError(f"unpack_hle: expected uint8[..., {packed_len(d)}], got {packed.dtype}{packed.shape}")
    bits = np.unpackbits(packed, axis=-1, count=d)
    if out is None:
        return bits
    out[...] = bits
    return out


NUM_CARD_IDS = 25  # colours x ranks


@kernel
def pack_row(src, dst):
    """``src`` uint8[D] of 0/1 -> ``dst`` uint8[ceil(D/8)], as ``np.packbits`` packs it (bit i of the row in bit
    ``7 - i % 8`` of byte ``i // 8``, nonzero = 1, the last byte padded with zeros)."""
    D = src.shape[0]
    full = D // 8
    for k in range(full):  # plain indexing (no sub-view per byte) lets LLVM vectorise this loop
        j = 8 * k
        dst[k] = (
            ((src[j] != 0) << 7)
            | ((src[j + 1] != 0) << 6)
            | ((src[j + 2] != 0) << 5)
            | ((src[j + 3] != 0) << 4)
            | ((src[j + 4] != 0) << 3)
            | ((src[j + 5] != 0) << 2)
            | ((src[j + 6] != 0) << 1)
            | (src[j + 7] != 0)
        )
    if 8 * full < D:
        v = 0
        for i in range(8 * full, D):
            if src[i] != 0:
                v |= 1 << (7 - (i - 8 * full))
        dst[full] = v


@kernel
def _greedy_tail(out, stotal, greedy_bits):
    """The SAD greedy section ``out[stotal:]`` (if the row has one): ``greedy_bits``, or zeros if it is empty."""
    n = out.shape[0] - stotal
    if n > 0:
        if greedy_bits.shape[0] == n:
            for i in range(n):
                out[stotal + i] = greedy_bits[i]
        else:
            for i in range(n):
                out[stotal + i] = 0


@kernel
def sad_from_hle_row(bits, cfg, greedy_bits, out, counts):
    """One row: ``bits`` uint8[hle_dim] (canonical encoding) -> ``out`` float32[sad_dim] or [sad_dim + la]
    (then the greedy section is copied from ``greedy_bits`` uint8[la]; zeros if ``greedy_bits`` is empty).
    ``counts`` int32[25] is scratch (the copies of each card id not yet seen in public)."""
    own = cfg[1] * 25
    o = out[:own]
    for i in range(own):
        o[i] = 0
    sad_from_hle_row_keep_own(bits, cfg, greedy_bits, out, counts)


@kernel
def sad_from_hle_row_keep_own(bits, cfg, greedy_bits, out, counts):
    """:func:`sad_from_hle_row` except the own-hand slot ``out[:hand_size * 25]``, left as it is: it is always
    zero, so a caller whose rows persist between calls zeroes it once and saves 16% of the writes."""
    P, H, max_info, max_life = cfg[0], cfg[1], cfg[2], cfg[3]
    hboard, _, _, hknow, htotal = hle_offsets(cfg)
    sboard, sknow, stotal, _ = sad_offsets(cfg)
    own = H * 25
    # sub-views indexed from 0 let LLVM vectorise the copies (see suite/encode_hle.py)
    # after the own-hand slot the layout is the bits shifted by `own`, except the V0 beliefs (rewritten below)
    o = out[own : own + htotal]
    b = bits[:htotal]
    for i in range(htotal):
        o[i] = b[i]
    # public counts from the fireworks and discard sections
    fw = hboard + 50 - P * H
    disc = fw + 25 + max_info + max_life
    for c in range(5):
        f = 0
        for r in range(5):
            if bits[fw + c * 5 + r]:
                f = r + 1
        for r in range(5):
            n = COPIES[r]
            base = disc + c * 10 + _DISCARD_RANK_OFFSET[r]
            for i in range(COPIES[r]):
                n -= bits[base + i]
            if r < f:
                n -= 1
            counts[c * 5 + r] = n
    # V0 belief of each card: plausible x count, normalised. The trip count is the scratch's runtime length:
    # a literal 25 is unrolled into 25 scalar divisions, a runtime one is vectorised by LLVM's loop vectoriser
    nid = counts.shape[0]
    for k in range(P * H):
        b = bits[hknow + k * 35 : hknow + k * 35 + nid]
        o = out[sknow + k * 35 : sknow + k * 35 + nid]
        tot = 0
        for i in range(nid):
            tot += np.int32(b[i]) * counts[i]
        if tot > 0:
            ftot = np.float32(tot)
            for i in range(nid):
                o[i] = np.float32(np.int32(b[i]) * counts[i]) / ftot
        else:
            for i in range(nid):
                o[i] = 0
    _greedy_tail(out, stotal, greedy_bits)


@kernel
def sad_from_hle_row_shared_beliefs(bits, cfg, greedy_bits, out, seat0_out, seat):
    """:func:`sad_from_hle_row_keep_own` of seat ``seat`` of a game whose seat 0 row ``seat0_out`` is done:
    the V0 beliefs are copied from it instead of recomputed. Card knowledge and the public counts are the
    same for every observer (the encoder copies seat 0's blocks in each seat's relative order), so the belief
    of relative hand ``i`` here is seat 0's belief of hand ``(seat + i) % P``, the same float32 values. Not
    for Other-Play rows (each seat's colour space differs)."""
    P, H = cfg[0], cfg[1]
    _, _, _, hknow, htotal = hle_offsets(cfg)
    _, sknow, stotal, _ = sad_offsets(cfg)
    own = H * 25
    o = out[own : own + htotal]
    b = bits[:htotal]
    for i in range(htotal):  # one vectorised copy; the plausibility bits are overwritten by the beliefs below
        o[i] = b[i]
    for k in range(P * H):
        src = (((seat + k // H) % P) * H + k % H) * 35
        d = out[sknow + k * 35 : sknow + k * 35 + 25]
        f = seat0_out[sknow + src : sknow + src + 25]
        for i in range(25):
            d[i] = f[i]
    _greedy_tail(out, stotal, greedy_bits)


@kernel
def sad_from_hle_range(bits, cfg, greedy_bits, out, counts, lo, hi):
    """Rows ``lo..hi-1`` of ``sad_from_hle_serial`` (``counts`` int32[25] scratch)."""
    for n in range(lo, hi):
        sad_from_hle_row(bits[n], cfg, greedy_bits[n], out[n], counts)


@kernel
def sad_from_hle_serial(bits, cfg, greedy_bits, out, counts):
    """``bits`` uint8[N, hle_dim] -> ``out`` float32[N, sad_dim (+ la)]; ``greedy_bits`` uint8[N, la] or
    uint8[N, 0] (no greedy section / zeros); ``counts`` int32[25] scratch."""
    sad_from_hle_range(bits, cfg, greedy_bits, out, counts, 0, bits.shape[0])


@batch_kernel
def sad_from_hle_parallel(bits, cfg, greedy_bits, out, counts):
    """``sad_from_hle_serial`` with chunks of rows spread over threads; ``counts`` int32[num_chunks(N), 25]
    (one scratch row per chunk)."""
    N = bits.shape[0]
    n = num_chunks(N)
    for c in prange(n):
        sad_from_hle_range(bits, cfg, greedy_bits, out, counts[c], c * N // n, (c + 1) * N // n)


PARALLEL_MIN_ROWS = 512


def sad_from_hle(
    hle_bits: np.ndarray,
    cfg: GameConfig,
    greedy_bits: np.ndarray | None = None,
    out: np.ndarray | None = None,
    parallel: bool | None = None,
) -> np.ndarray:
    """float32[N, sad_dim] (783 for 2 players) from canonical encodings ``hle_bits`` uint8[N, hle_dim]; with
    ``greedy_bits`` uint8[N, last_action_dim] the SAD section is appended (838). Equals ``encode_sad`` of the
    same states exactly."""
    bits = np.asarray(hle_bits)
    if bits.ndim != 2 or bits.shape[1] != cfg.hle_dim or bits.dtype != np.uint8:
        raise ValueError(f"sad_from_hle: hle_bits must be uint8[N, {cfg.hle_dim}], got {bits.dtype}{bits.shape}")
    N = bits.shape[0]
    la = cfg.last_action_dim
    if greedy_bits is None:
        gb = np.zeros((N, 0), dtype=np.uint8)
        width = cfg.sad_dim
    else:
        gb = np.asarray(greedy_bits)
        if gb.shape != (N, la) or gb.dtype != np.uint8:
            raise ValueError(f"sad_from_hle: greedy_bits must be uint8[{N}, {la}], got {gb.dtype}{gb.shape}")
        width = cfg.sad_dim + la
    if out is None:
        out = np.empty((N, width), dtype=np.float32)
    elif out.shape != (N, width) or out.dtype != np.float32:
        raise ValueError(f"sad_from_hle: out must be float32[{N}, {width}], got {out.dtype}{out.shape}")
    par = N >= PARALLEL_MIN_ROWS if parallel is None else parallel
    if par:
        sad_from_hle_parallel(bits, cfg.kernel_args(), gb, out, np.zeros((num_chunks(N), NUM_CARD_IDS), np.int32))
    else:
        sad_from_hle_serial(bits, cfg.kernel_args(), gb, out, np.zeros(NUM_CARD_IDS, np.int32))
    return out


def replay_step_bytes(cfg: GameConfig, sad: bool = True, aux: bool = True) -> dict[str, int]:
    """Bytes per stored step and seat in the compact replay form, by field, plus ``"total"``."""
    fields = {
        "obs": packed_len(cfg.hle_dim),
        "legal_mask": packed_len(cfg.num_actions),
        "action": 1,
        "reward": 1,
    }
    if sad:
        fields["greedy_section"] = packed_len(cfg.last_action_dim)
    if aux:
        fields["aux_target"] = packed_len(cfg.hand_size * 3)
    fields["total"] = sum(fields.values())
    return fields
