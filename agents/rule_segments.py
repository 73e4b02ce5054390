"""Many rule-agent policies acting in one Numba call: the cross-play matrix's batched pairs with learned agents.

The rows of one call are cut into *segments* of ``G`` rows; segment ``j`` is one
:class:`~lh_bench.agents.rule_policy.RuleBasedPolicy` of agent ``seg_agent[j]`` reset with
``reset(G, seg_seed[j])`` and playing one seat of G games. :func:`act_segments` makes exactly the moves (and
consumes exactly the randomness) of each segment's own policy object: row b of a segment seeds its generator
with ``agent_rng_seed(seed + b + G * n, seat)`` for its n-th game, as the policy does.
"""

from __future__ import annotations

import numpy as np

from ..suite.jit import kernel
from .rule_policies import agent_rng_seed, legal_random, rule_decide
from .rule_view import NOOP


@kernel
def act_segments(codes, params, seg_agent, seg_seed, G, obs, legal, first, games, rng, w, out):
    """One move per row i (segment ``i // G``, row ``i % G`` of it): ``codes`` int64[N] / ``params``
    float64[N, K] of the agents (:func:`~lh_bench.agents.rule_pool.spec_arrays`), ``seg_agent`` int64[S],
    ``seg_seed`` int64[S]; ``obs`` uint8[S*G, 658], ``legal`` uint8[S*G, 21], ``first`` bool[S*G]; ``games``
    int64[S*G] and ``rng`` uint64[S*G] per-row game counters and generator states (updated); ``w``
    int64[VIEW_LEN] scratch; writes ``out`` int64[S*G]. Returns the first row whose rule choice was illegal, or
    -1 (that row gets the no-op)."""
    bad = -1
    for i in range(obs.shape[0]):
        j = i // G
        b = i % G
        ag = seg_agent[j]
        has_move = False
        for a in range(NOOP):
            if legal[i, a]:
                has_move = True
                break
        if first[i]:
            seat = 0 if has_move else 1
            rng[i] = agent_rng_seed(np.uint64(seg_seed[j] + b + G * games[i]), seat)
            games[i] += 1
        if not has_move:
            out[i] = NOOP
            continue
        r = rng[i : i + 1]
        m = rule_decide(codes[ag], params[ag], obs[i], legal[i], r, w)
        if m < 0:
            m = legal_random(legal[i], r)
        if m < 0 or m >= NOOP or legal[i, m] == 0:
            if bad < 0:
                bad = i
            m = NOOP
        out[i] = m
    return bad
