"""Greedy evaluation of a pair of policies on fixed deals: the paper's pair evaluation.

:func:`evaluate_pair` (the released code's pair evaluation; docs/paper-protocol.md) plays greedily
(``set_mode("eval")`` where the policy has it) over ``games`` fixed deals, seats randomised per game, the same deals
and seats for every pair that uses the same ``seed``. It returns ``{"mean", "sem", "perfect_rate", "scores"}`` with
``sem = std(ddof=0) / sqrt(games)``. :func:`play_policy_games` plays one batch of given deals (the cross-play
matrix's pairs with a learned agent). Both run :func:`lh_bench.harness.play.play_games`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from lh_bench.suite.engine import HanabiEngine
from lh_bench.suite.rules import GameConfig

from .play import Timeout, derive_seed, guarded_call, play_games, role_timeouts

#: the stream tag of evaluation deals in derive_seed (never reuse a tag for another purpose)
EVAL_STREAM = 0xE7A1


def play_policy_games(
    policy_a: Any,
    policy_b: Any,
    deal_seeds: np.ndarray,
    seat_a: np.ndarray,
    *,
    names: Sequence[str] = ("A", "B"),
    cfg: GameConfig | None = None,
    reset_seeds: Sequence[int] = (0, 1),
) -> np.ndarray:
    """Final scores int8[G] of ``policy_a`` with ``policy_b`` on the deals ``deal_seeds`` uint64[G], ``policy_a``
    in seat ``seat_a`` int[G] (0/1) of each game, all G games in one batch, greedy (``set_mode("eval")`` when
    the policy has it). The cross-play matrix plays every pair that involves a non-rule agent through this."""
    if policy_a is policy_b:
        raise ValueError("play_policy_games needs two distinct policy objects (make a copy for self-play)")
    for pol, name in zip((policy_a, policy_b), names):
        if hasattr(pol, "set_mode"):
            guarded_call(name, "cross-play", "set_mode", pol.set_mode, "eval")
    deal_seeds = np.asarray(deal_seeds, dtype=np.uint64)
    eng = HanabiEngine(cfg or GameConfig(), batch=len(deal_seeds))
    scores = play_games(eng, (policy_a, policy_b), names, deal_seeds, np.asarray(seat_a), reset_seeds)
    return scores.astype(np.int8)


def eval_deals(games: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(deal seeds uint64[games], seat of policy A int64[games]) for evaluation ``seed``; shared by all pairs."""
    rng = np.random.default_rng(derive_seed(EVAL_STREAM, seed))
    deals = rng.integers(0, 2**63 - 1, size=games, dtype=np.int64).astype(np.uint64)
    seat_a = rng.integers(0, 2, size=games, dtype=np.int64)
    return deals, seat_a


def evaluate_pair(
    policy_a: Any,
    policy_b: Any,
    games: int,
    seed: int,
    cfg: GameConfig | None = None,
    *,
    names: Sequence[str] = ("A", "B"),
    batch: int | None = 1024,
    timeout: Timeout = None,
    where: str = "",
) -> dict[str, Any]:
    """Greedy play of ``policy_a`` with ``policy_b`` over ``games`` fixed deals.

    Returns ``{"mean": float, "sem": float, "perfect_rate": float, "scores": int64[games]}``. Deals and seats come
    from :func:`eval_deals` (``seed``), so every pair evaluated with one seed plays the same games. Games run
    ``batch`` at a time (chunk ``i`` resets the policies with ``derive_seed(EVAL_STREAM, seed, i, role)``).
    ``policy_a`` and ``policy_b`` must be distinct objects (use two copies for self-play). ``timeout``: per-call
    limit in seconds for both policies, or a pair (a, b).
    """
    if policy_a is policy_b:
        raise ValueError("evaluate_pair needs two distinct policy objects (make a copy for self-play)")
    if games < 1:
        raise ValueError(f"games must be >= 1, got {games}")
    cfg = cfg or GameConfig()
    limits = role_timeouts(timeout)
    for pol, name, limit in zip((policy_a, policy_b), names, limits):
        if hasattr(pol, "set_mode"):
            guarded_call(name, where or "evaluation", "set_mode", pol.set_mode, "eval", timeout=limit)
    deals, seat_a = eval_deals(games, seed)
    size = games if not batch else min(games, int(batch))
    scores = np.empty(games, dtype=np.int64)
    engines: dict[int, HanabiEngine] = {}
    for i, lo in enumerate(range(0, games, size)):
        hi = min(games, lo + size)
        if hi - lo not in engines:
            engines[hi - lo] = HanabiEngine(cfg, batch=hi - lo)
        eng = engines[hi - lo]
        seeds = [derive_seed(EVAL_STREAM, seed, i, 0), derive_seed(EVAL_STREAM, seed, i, 1)]
        scores[lo:hi] = play_games(
            eng, (policy_a, policy_b), names, deals[lo:hi], seat_a[lo:hi], seeds,
            where=where, timeout=timeout, game_offset=lo,
        )  # fmt: skip
    s = scores.astype(np.float64)
    return {
        "mean": float(s.mean()),
        "sem": float(s.std() / np.sqrt(games)),
        "perfect_rate": float((scores == 25).mean()),
        "scores": scores,
    }
