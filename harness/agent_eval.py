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


def pair_scores(a: Any, b: Any, names: tuple[str, str], games: int, seed: int) -> np.ndarray:
    """float64[games]: ``a`` (in the row seat of the matrix's deal plan) with ``b``, greedy."""
    deals, seat = deal_plan(games, seed)
    return play_policy_games(a, b, deals, seat, names=names).astype(np.float64)


def cp_with_code(ids: Sequence[str], games: int, seed: int, pool_matrix: Callable[[list[str]], Any], device="cpu"):
    """The cross-play matrix (a :class:`~lh_bench.harness.pool.crossplay.CPMatrix`) of ``ids``, some of them code
    (``MODULE:CLASS`` / ``FILE.py:CLASS``): the pool agents' pairs from ``pool_matrix(pool_ids)`` (the pool's
    cached computation), every pair with a code agent played here on the same deal plan (a code agent with itself:
    two instances). ``agent_hashes`` of a code agent is ``source:<sha256 of its source file>``."""
    from .agent_loading import source_record
    from .pool.crossplay import CPMatrix
    from .pool.game_code import game_code_hash

    ids = list(dict.fromkeys(ids))
    code = [i for i in ids if ":" in i]
    pool_ids = [i for i in ids if ":" not in i]
    base = pool_matrix(pool_ids) if pool_ids else None
    n = len(ids)
    mean, sem = np.zeros((n, n)), np.zeros((n, n))
    if base is not None:
        at = [ids.index(i) for i in base.ids]
        mean[np.ix_(at, at)], sem[np.ix_(at, at)] = base.mean, base.sem
    agents = {i: load_agent(i, device=device) for i in ids}
    for ci in code:
        i = ids.index(ci)
        for j, other in enumerate(ids):
            if other in code and ids.index(other) < i:
                continue  # that pair was played from the other side
            partner = load_agent(other, device=device) if other == ci else agents[other]
            s = pair_scores(agents[ci], partner, (ci, other), games, seed)
            mean[i, j] = mean[j, i] = s.mean()
            sem[i, j] = sem[j, i] = s.std(ddof=1) / np.sqrt(games) if games > 1 else 0.0
    hashes = dict(base.agent_hashes or {}) if base is not None else {}
    hashes.update({c: f"source:{source_record(c)['sha256']}" for c in code})
    return CPMatrix(ids, mean, sem, games, seed, key="", agent_hashes=hashes, code=game_code_hash())


def place_in_matrix(rows: Sequence[dict], matrix: Any, exclude: str | None = None) -> dict | None:
    """Where a CP row stands among the rows of ``matrix`` (a CPMatrix): ``mean`` (the row's mean over the partners
    that are in the matrix, ``exclude`` left out), ``rank`` (1 = highest) among the ``of`` = N + 1 agents, each pool
    agent's mean taken over the same partners except itself, and the pool agents just ``above`` and ``below``
    (id, mean). None when no partner is in the matrix."""
    scores = {r["partner"]: r["mean"] for r in rows if r["partner"] in matrix.ids and r["partner"] != exclude}
    if not scores:
        return None
    cols = [matrix.ids.index(p) for p in scores]
    own = float(np.mean(list(scores.values())))
    others = []
    for a, i in ((a, matrix.ids.index(a)) for a in matrix.ids):
        js = [j for j in cols if j != i]
        if js:
            others.append((a, float(matrix.mean[i, js].mean())))
    others.sort(key=lambda t: -t[1])
    above = [t for t in others if t[1] > own]
    below = [t for t in others if t[1] <= own]
    return {"mean": own, "partners": len(scores), "rank": len(above) + 1, "of": len(others) + 1,
            "above": above[-1] if above else None, "below": below[0] if below else None}  # fmt: skip
