"""NumPy's PCG64 stream in Numba, with jumps: draw only the uniforms an exploring step reads.

An exploring act step of N rows and A actions consumes ``rng.random(N * (A + 1))`` (see
:func:`lh_bench.agents.r2d2.acting.explore_actions`): N uniforms that decide which rows explore,
then A per row, of which only the exploring rows' (about 1.6 rows in 256 per step with the paper's epsilons) are read.
:func:`explore_actions` produces the same actions and leaves the generator in the same state as that draw
followed by :func:`~lh_bench.agents.r2d2.epsilon_greedy.epsilon_greedy`, but computes only the uniforms it reads
and jumps over the others (PCG64 is a 128-bit LCG: a jump of k steps costs O(log k) multiplications).

The PCG64 here is NumPy's (``numpy/random/src/pcg64``): state ``s <- s * M + inc (mod 2^128)``, output
XSL-RR ``rotr64(hi(s) ^ lo(s), s >> 122)`` of the new state, double ``(out >> 11) * 2^-53``. 128-bit values
are (hi, lo) uint64 pairs. :class:`PCG64Words` gives the kernel the generator's state words (a view of the
bit generator's own memory where it can, so nothing is converted per step).
"""

from __future__ import annotations

import numpy as np

from lh_bench.suite.jit import kernel

_M_HI = np.uint64(2549297995355413924)
_M_LO = np.uint64(4865540595714422341)
_MASK32 = np.uint64(0xFFFFFFFF)
_U32 = np.uint64(32)
_U64_1 = np.uint64(1)
_U64_0 = np.uint64(0)
_DOUBLE_SCALE = 1.0 / 9007199254740992.0
_MASK64 = (1 << 64) - 1


@kernel
def _mulhi64(a, b):
    """High 64 bits of the 128-bit product of uint64 ``a`` and ``b``."""
    a_lo, a_hi = a & _MASK32, a >> _U32
    b_lo, b_hi = b & _MASK32, b >> _U32
    t = a_lo * b_lo
    u = a_hi * b_lo + (t >> _U32)
    v = a_lo * b_hi + (u & _MASK32)
    return a_hi * b_hi + (u >> _U32) + (v >> _U32)


@kernel
def _mul128(a_hi, a_lo, b_hi, b_lo):
    """(a * b) mod 2^128 as (hi, lo)."""
    return _mulhi64(a_lo, b_lo) + a_hi * b_lo + a_lo * b_hi, a_lo * b_lo


@kernel
def _add128(a_hi, a_lo, b_hi, b_lo):
    """(a + b) mod 2^128 as (hi, lo)."""
    lo = a_lo + b_lo
    carry = _U64_1 if lo < a_lo else _U64_0
    return a_hi + b_hi + carry, lo


@kernel
def _step(hi, lo, inc_hi, inc_lo):
    """One PCG64 step: the new state (hi, lo) and its output as a double in [0, 1)."""
    hi, lo = _mul128(hi, lo, _M_HI, _M_LO)
    hi, lo = _add128(hi, lo, inc_hi, inc_lo)
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    out = (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))
    return hi, lo, np.float64(out >> np.uint64(11)) * _DOUBLE_SCALE


@kernel
def _jump(hi, lo, inc_hi, inc_lo, delta):
    """The state (hi, lo) advanced by ``delta`` >= 0 steps (as ``delta`` draws would leave it)."""
    acc_mh, acc_ml = _U64_0, _U64_1  # accumulated multiplier
    acc_ph, acc_pl = _U64_0, _U64_0  # accumulated increment
    cur_mh, cur_ml = _M_HI, _M_LO
    cur_ph, cur_pl = inc_hi, inc_lo
    d = np.uint64(delta)
    while d > _U64_0:
        if d & _U64_1:
            acc_mh, acc_ml = _mul128(acc_mh, acc_ml, cur_mh, cur_ml)
            h, lw = _mul128(acc_ph, acc_pl, cur_mh, cur_ml)
            acc_ph, acc_pl = _add128(h, lw, cur_ph, cur_pl)
        m1h, m1l = _add128(cur_mh, cur_ml, _U64_0, _U64_1)
        cur_ph, cur_pl = _mul128(m1h, m1l, cur_ph, cur_pl)
        cur_mh, cur_ml = _mul128(cur_mh, cur_ml, cur_mh, cur_ml)
        d = d >> _U64_1
    h, lw = _mul128(acc_mh, acc_ml, hi, lo)
    return _add128(h, lw, acc_ph, acc_pl)


@kernel
def explore_actions(st, native, greedy, eps, legal, u, out):
    """Epsilon-greedy moves of N rows from the PCG64 state words ``st`` uint64[4] (advanced in place by exactly
    ``N * (A + 1)`` draws; layout (state lo, state hi, inc lo, inc hi) when ``native``, the memory of a
    ``__uint128_t`` state, else (state hi, state lo, inc hi, inc lo)): ``out[n]`` int64 = the first argmax of
    ``noise[n] * legal[n]`` when ``u[n] < eps[n]``, else ``greedy[n]``, where ``u`` and ``noise`` are the first N
    and the next N x A uniforms of the stream (``u`` float64[N] is written; a noise row is computed only for an
    exploring row). ``greedy`` int64[N], ``eps`` float64[N], ``legal`` [N, A] of 0/1 (float32 or uint8)."""
    if native:
        lo, hi, inc_lo, inc_hi = st[0], st[1], st[2], st[3]
    else:
        hi, lo, inc_hi, inc_lo = st[0], st[1], st[2], st[3]
    N, A = greedy.shape[0], legal.shape[1]
    for n in range(N):
        hi, lo, u[n] = _step(hi, lo, inc_hi, inc_lo)
    pos = N  # draws consumed so far
    for n in range(N):
        if u[n] < eps[n]:
            start = N + n * A
            hi, lo = _jump(hi, lo, inc_hi, inc_lo, start - pos)
            best = 0
            hi, lo, v = _step(hi, lo, inc_hi, inc_lo)
            bv = v * legal[n, 0]
            for a in range(1, A):
                hi, lo, v = _step(hi, lo, inc_hi, inc_lo)
                v = v * legal[n, a]
                if v > bv:
                    best = a
                    bv = v
            out[n] = best
            pos = start + A
        else:
            out[n] = greedy[n]
    hi, lo = _jump(hi, lo, inc_hi, inc_lo, N * (A + 1) - pos)
    if native:
        st[0], st[1] = lo, hi
    else:
        st[0], st[1] = hi, lo


class PCG64Words:
    """The state of a PCG64 ``Generator`` as uint64[4] words for :func:`explore_actions`.

    Where the bit generator keeps its state as a native ``__uint128_t`` (checked against its ``state`` dict),
    ``words`` is a view of that memory: the kernel advances the generator in place and nothing is copied.
    Otherwise the words are copied from and back to the ``state`` dict around each call."""

    def __init__(self, rng: np.random.Generator):
        import ctypes

        self.rng = rng  # keeps the memory behind the view alive
        bg = rng.bit_generator
        state = bg.state
        if state.get("bit_generator") != "PCG64":
            raise TypeError(f"explore_actions needs a PCG64 generator, got {state.get('bit_generator')}")
        want = (state["state"]["state"], state["state"]["inc"])
        self.native = False
        try:
            ptr = ctypes.c_void_p.from_address(bg.ctypes.state_address).value  # pcg64_state.pcg_state
            view = np.ctypeslib.as_array((ctypes.c_uint64 * 4).from_address(ptr))
            if ((int(view[1]) << 64) | int(view[0]), (int(view[3]) << 64) | int(view[2])) == want:
                self.words, self.native = view, True
        except (AttributeError, TypeError, ValueError):
            pass
        if not self.native:
            self.words = np.zeros(4, dtype=np.uint64)

    def __deepcopy__(self, memo):  # a copied view would not be the copied generator's memory
        import copy

        return PCG64Words(copy.deepcopy(self.rng, memo))

    def __reduce__(self):
        return PCG64Words, (self.rng,)

    def draw(self, greedy, eps, legal, u, out) -> None:
        """:func:`explore_actions` on the generator (it ends where ``rng.random(N * (A + 1))`` leaves it)."""
        if self.native:
            explore_actions(self.words, True, greedy, eps, legal, u, out)
            return
        state = self.rng.bit_generator.state
        s, inc = state["state"]["state"], state["state"]["inc"]
        w = self.words
        w[0], w[1], w[2], w[3] = s >> 64, s & _MASK64, inc >> 64, inc & _MASK64
        explore_actions(w, False, greedy, eps, legal, u, out)
        state["state"]["state"] = (int(w[0]) << 64) | int(w[1])
        self.rng.bit_generator.state = state
