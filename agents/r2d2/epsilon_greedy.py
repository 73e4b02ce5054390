"""Epsilon-greedy action selection for many rows in one Numba call, and the fresh recurrent state of new rows.

:func:`epsilon_greedy` is the rule as plain code: the caller draws the uniforms from its NumPy generator
(``u = rng.random(N)``, ``noise = rng.random((N, A))``), so the actions are those of the NumPy expression
``np.where(u < eps, (noise * legal).argmax(1), greedy)``. The act loop computes the same rule without drawing
the uniforms no row reads (:func:`lh_bench.agents.r2d2.acting.explore_actions`,
:mod:`lh_bench.agents.r2d2.pcg64_stream`); the tests hold it to this function.
"""

from __future__ import annotations

from lh_bench.suite.jit import kernel


@kernel
def epsilon_greedy(greedy, u, noise, legal, eps, out):
    """``out[n]`` = ``argmax_a(noise[n, a] * legal[n, a])`` (first maximum) where ``u[n] < eps[n]``, else
    ``greedy[n]``. ``greedy`` int64[N], ``u`` float64[N], ``noise`` float64[N, A], ``legal`` [N, A] of 0/1
    (uint8 or float32), ``eps`` float64[N], ``out`` int64[N]."""
    A = noise.shape[1]
    for n in range(greedy.shape[0]):
        if u[n] < eps[n]:
            best = 0
            bv = noise[n, 0] * legal[n, 0]
            for a in range(1, A):
                v = noise[n, a] * legal[n, a]
                if v > bv:
                    best = a
                    bv = v
            out[n] = best
        else:
            out[n] = greedy[n]


@kernel
def zero_rows(hid, first):
    """``hid[:, :, n, :] = 0`` for every row n with ``first[n]`` (``hid`` float32[S, L, N, H], ``first`` bool[N]):
    the fresh recurrent state of rows whose game was just dealt."""
    for s in range(hid.shape[0]):
        for layer in range(hid.shape[1]):
            for n in range(hid.shape[2]):
                if first[n]:
                    row = hid[s, layer, n]
                    for h in range(row.shape[0]):
                        row[h] = 0
