"""The rule-based agents behind the policy protocol (:mod:`lh_bench.harness.protocol`), batched in one Numba call.

``RuleBasedPolicy(spec)`` plays one seat in B games: ``encoding = "hle"``; ``act(obs uint8[B, 658],
legal uint8[B, 21], first bool[B]) -> int64[B]`` returns the no-op (20) in rows where only the no-op is legal.

Randomness: on a row's first step the policy learns its seat (seat 0 moves first, so it is the seat whose mask
has a real move) and seeds its RNG with ``agent_rng_seed(row_seed, seat)`` where ``row_seed = seed + b +
B * n`` for the n-th game (n = 0, 1, ...) started in row b, ``seed`` being the one given to ``reset``. With one
game per row and an engine reset with the same int seed (``HanabiEngine.reset(seed)`` deals row b with
``seed + b``), the games are move for move those of :func:`~lh_bench.agents.rule_games.play_rule_pair`.
"""

from __future__ import annotations

import numpy as np

from ..suite.jit import kernel
from .rule_policies import agent_rng_seed, legal_random, rule_decide
from .rule_pool import RuleAgentSpec, get_rule_agent
from .rule_view import HLE_DIM, NOOP, NUM_ACTIONS, VIEW_LEN


@kernel
def act_rows(code, params, obs, legal, first, seed, games, rng, w, out):
    """One move per row b: ``obs`` uint8[B, 658], ``legal`` uint8[B, 21], ``first`` bool[B]; ``games`` int64[B]
    and ``rng`` uint64[B] are the per-row game counters and RNG states (updated); ``w`` int64[VIEW_LEN] is
    scratch; writes ``out`` int64[B].

    Returns the first row whose rule choice was illegal, or -1.
    """
    B = obs.shape[0]
    bad = -1
    for b in range(B):
        has_move = False
        for a in range(NOOP):
            if legal[b, a]:
                has_move = True
                break
        if first[b]:
            seat = 0 if has_move else 1
            rng[b] = agent_rng_seed(np.uint64(seed + b + B * games[b]), seat)
            games[b] += 1
        if not has_move:
            out[b] = NOOP
            continue
        r = rng[b : b + 1]
        m = rule_decide(code, params, obs[b], legal[b], r, w)
        if m < 0:
            m = legal_random(legal[b], r)
        if m < 0 or m >= NOOP or legal[b, m] == 0:
            if bad < 0:
                bad = b
            m = NOOP
        out[b] = m
    return bad


class RuleBasedPolicy:
    """A rule-based partner as a protocol policy (``encoding = "hle"``; 2 players, default rules).

    Args:
        spec: a :class:`RuleAgentSpec` or a registered id (see :data:`~lh_bench.agents.rule_pool.RULE_AGENTS`).
    """

    encoding = "hle"

    def __init__(self, spec: RuleAgentSpec | str):
        self.spec = get_rule_agent(spec) if isinstance(spec, str) else spec
        self._params = self.spec.params_array()
        self._w = np.zeros(VIEW_LEN, dtype=np.int64)
        self.reset(1, 0)

    def __repr__(self) -> str:
        return f"RuleBasedPolicy({self.spec.id!r})"

    def reset(self, batch_size: int, seed: int) -> None:
        """Start ``batch_size`` rows; ``seed`` (int >= 0) fixes every row's randomness (see the module doc)."""
        if int(batch_size) < 1 or int(seed) < 0:
            raise ValueError(f"batch_size must be >= 1 and seed >= 0, got {batch_size}, {seed}")
        self.batch_size = int(batch_size)
        self.seed = int(seed)
        self._games = np.zeros(self.batch_size, dtype=np.int64)
        self._rng = np.zeros(self.batch_size, dtype=np.uint64)
        self._started = np.zeros(self.batch_size, dtype=np.bool_)
        self._last = np.full(self.batch_size, NOOP, dtype=np.int64)

    def act(self, obs: np.ndarray, legal: np.ndarray, first: np.ndarray) -> np.ndarray:
        """int64[B] move ids for ``obs`` uint8[B, 658], ``legal`` uint8[B, 21], ``first`` bool[B]."""
        B = self.batch_size
        obs = np.ascontiguousarray(obs, dtype=np.uint8)
        legal = np.ascontiguousarray(legal, dtype=np.uint8)
        first = np.ascontiguousarray(first, dtype=np.bool_)
        if obs.shape != (B, HLE_DIM) or legal.shape != (B, NUM_ACTIONS) or first.shape != (B,):
            raise ValueError(
                f"expected obs ({B}, {HLE_DIM}), legal ({B}, {NUM_ACTIONS}), first ({B},); "
                f"got {obs.shape}, {legal.shape}, {first.shape}"
            )
        if not (self._started | first).all():
            raise ValueError("first must be true on a row's first step after reset")
        self._started |= first
        out = np.empty(B, dtype=np.int64)
        bad = act_rows(self.spec.code, self._params, obs, legal, first, self.seed, self._games, self._rng, self._w, out)
        if bad >= 0:
            raise RuntimeError(f"rule agent {self.spec.id} chose an illegal move in row {bad}")
        self._last = out.copy()
        return out

    def greedy_action(self) -> np.ndarray:
        """int64[B]: the actions of the last ``act`` call (a rule agent does not explore, so they are its greedy
        actions; this makes it a :class:`~lh_bench.harness.protocol.GreedyPolicy` for SAD learners)."""
        return self._last.copy()
