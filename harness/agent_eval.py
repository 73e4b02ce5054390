"""One agent against a list of partners: its cross-play (CP) row, what ``lh-bench eval`` and ``lh_bench.evaluate``
print.

Each pair is :func:`~lh_bench.harness.evaluate.play_policy_games` (greedy) on the deals and seats of the pool's
cross-play matrix (:func:`~lh_bench.harness.pool.crossplay.deal_plan` of ``games`` and ``seed``; the shipped
matrix's are 500 and 0, the defaults), so a row is comparable, pair for pair, with the shipped matrix. An agent is
a pool id, a ``MODULE:CLASS`` / ``FILE.py:CLASS`` spec or a policy object; ``"pool"`` among the partners stands
for every agent of the shipped pool. A partner that is the agent itself plays a second instance of it (its
self-play).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from typing import Any

import numpy as np

from lh_bench.errors import LhBenchError

from .evaluate import play_policy_games
from .pool import load_agent, load_pool
from .pool.crossplay import deal_plan

DEFAULT_GAMES = 500
DEFAULT_SEED = 0


def partner_ids(partners: str | Iterable[str]) -> list[str]:
    """The partner list with ``"pool"`` expanded to the shipped pool's ids (in manifest order), duplicates once."""
    items = [partners] if isinstance(partners, str) else list(partners)
    out: list[str] = []
    for item in items:
        for pid in load_pool().ids if item == "pool" else [item]:
            if pid not in out:
                out.append(pid)
    if not out:
        raise LhBenchError("no partners to evaluate against", 2)
    return out


def cp_row(
    agent: str | Any,
    partners: str | Sequence[str] = "pool",
    games: int = DEFAULT_GAMES,
    seed: int = DEFAULT_SEED,
    device: str = "cpu",
    name: str | None = None,
    on_pair: Callable[[dict], None] | None = None,
) -> list[dict]:
    """``[{"partner", "mean", "sem", "perfect_rate", "games"}, ...]``: ``agent`` with each partner, in order
    (``on_pair(row)`` sees each row as it is played). Errors are one line naming the agent or partner."""
    if games < 1:
        raise LhBenchError(f"games must be >= 1, got {games}", 2)
    label = name or (agent if isinstance(agent, str) else type(agent).__name__)

    def make(spec: str):
        return load_agent(spec, device=device)

    first = make(agent) if isinstance(agent, str) else agent
    deals, seat = deal_plan(games, seed)
    rows = []
    for pid in partner_ids(partners):
        if pid == label:
            if not isinstance(agent, str):
                raise LhBenchError(f"{label}: self-play needs the agent as a spec, not an object", 2)
            other = make(agent)
        else:
            other = make(pid)
        scores = play_policy_games(first, other, deals, seat, names=(label, pid)).astype(np.float64)
        sem = float(scores.std(ddof=1) / np.sqrt(games)) if games > 1 else 0.0
        row = {"partner": pid, "mean": float(scores.mean()), "sem": sem, "perfect_rate": float((scores == 25).mean()),
               "games": games}  # fmt: skip
        rows.append(row)
        if on_pair is not None:
            on_pair(row)
    return rows
