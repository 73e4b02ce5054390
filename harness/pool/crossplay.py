"""The pool's cross-play (CP) matrix: mean score of every pair of agents on one fixed set of deals.

``M[i, j]`` is the mean score of agent ``ids[i]`` playing with agent ``ids[j]`` (rows = the first agent, as
in the paper's CSV). Every pair plays the same G games: deal seeds and seat assignment come from
``deal_plan(games, seed)``; agent i takes seat ``seat_a[g]`` in game g. Seats are randomised per game, so the
matrix is symmetric up to noise; each unordered pair is played once and mirrored, the diagonal is self-play.

Results are cached by a content hash of (pool entries of the agents, games, seed, the source of the code that
plays the games: :func:`~lh_bench.harness.pool.game_code.game_code_hash`) under ``$LH_BENCH_CACHE`` (default
``~/.cache/lh-bench``), so a rerun is instant and a change of the engine or an agent's code recomputes.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from lh_bench.errors import LhBenchError
from lh_bench.files import atomic_write_text
from lh_bench.version import __version__ as ENGINE_VERSION

from .cp_io import read_cp_csv
from .game_code import game_code_hash
from .manifest import POOL_DIR, Pool

#: learned agents' inference precisions (the keys of lh_bench.agents.r2d2.net.PRECISIONS, which imports torch)
PRECISION_NAMES = ("fp32", "bf16")

DEFAULT_CP_PATH = POOL_DIR / "data" / "default_cp.csv"
DEFAULT_SEM_PATH = POOL_DIR / "data" / "default_cp_sem.csv"
DEFAULT_META_PATH = POOL_DIR / "data" / "default_cp.json"


@dataclass
class CPMatrix:
    """mean float64[N, N], sem float64[N, N] (standard error of the mean over games), ids list[str]."""

    ids: list[str]
    mean: np.ndarray
    sem: np.ndarray
    games: int
    seed: int
    key: str = ""
    agent_hashes: dict[str, str] | None = None  # id -> Pool.content_hash([id]) of the agents that were played
    code: str = ""  # game_code_hash() of the code that played the games ("" when unknown)
    precision: str = "fp32"  # the learned agents' inference precision (R2D2Net.set_inference_precision)

    def to_csv(self, path: str | Path, sem_path: str | Path | None = None) -> None:
        """Write mean (and s.e.m.) as CSV, ids in the header and first column, plus ``.json`` metadata."""
        for p, m in ((path, self.mean), (sem_path, self.sem)):
            if p:
                rows = [",".join(["", *self.ids])]
                rows += [",".join([i, *(f"{v:.4f}" for v in row)]) for i, row in zip(self.ids, m)]
                atomic_write_text(Path(p), "\n".join(rows) + "\n")
        meta = {
            "games": self.games,
            "seed": self.seed,
            "key": self.key,
            "n": len(self.ids),
            "agent_hashes": self.agent_hashes or {},
            "code": self.code,
            "precision": self.precision,
        }
        atomic_write_text(Path(path).with_suffix(".json"), json.dumps(meta, indent=2) + "\n")

    def sub(self, ids: list[str]) -> CPMatrix:
        """The matrix of ``ids`` only (same games, seed, code and precision; no cache key)."""
        idx = [self.ids.index(i) for i in ids]
        hashes = {i: self.agent_hashes[i] for i in ids if i in self.agent_hashes} if self.agent_hashes else None
        mean, sem = self.mean[np.ix_(idx, idx)], self.sem[np.ix_(idx, idx)]
        return CPMatrix(list(ids), mean, sem, self.games, self.seed, "", hashes, self.code, self.precision)


def deal_plan(games: int, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """(deal seeds uint64[G], seat of the row agent int8[G]) — the same for every pair."""
    rng = np.random.Generator(np.random.PCG64(np.random.SeedSequence([seed, 0x4C48])))
    seeds = rng.integers(0, 2**63 - 1, size=games, dtype=np.int64).astype(np.uint64)
    seat = rng.integers(0, 2, size=games).astype(np.int8)
    return seeds, seat


def cache_key(pool: Pool, ids: list[str], games: int, seed: int, precision: str = "fp32") -> str:
    blob = json.dumps(
        {
            "pool": pool.content_hash(ids),
            "ids": ids,
            "games": games,
            "seed": seed,
            "engine": ENGINE_VERSION,
            "code": game_code_hash(),
            "precision": precision,
        },
        sort_keys=True,
    )
    return hashlib.sha256(blob.encode()).hexdigest()[:24]


def cache_dir() -> Path:
    return Path(os.environ.get("LH_BENCH_CACHE", Path.home() / ".cache" / "lh-bench")) / "cp"


def _pair_scores_rule(pool: Pool, ids: list[str], pairs: np.ndarray, seeds, seat) -> np.ndarray:
    return rule_block_job((ids, pairs, seeds, seat))


def rule_block_job(job: tuple) -> np.ndarray:
    """One executor job: ``(ids list[str], pairs int[K, 2], seeds uint64[G], seat int8[G])`` -> int8[K, G] scores
    of those rule-vs-rule pairs. Each pair's games depend only on the pair and the deal plan, not on the block."""
    from lh_bench.agents.rule_games import play_rule_matrix
    from lh_bench.agents.rule_pool import get_rule_agent

    ids, pairs, seeds, seat = job
    pairs = np.asarray(pairs)
    used = np.unique(pairs)  # only the agents these pairs name (``ids`` may hold learned agents too)
    local = np.searchsorted(used, pairs)
    return play_rule_matrix([get_rule_agent(ids[u]) for u in used], local, seeds, seat)


def _pair_scores_policies(
    pool: Pool, ids: list[str], pairs: np.ndarray, seeds, seat, device, loaded: dict | None = None, precision="fp32"
) -> np.ndarray:
    """int8[K, G] scores of pairs that involve a learned (or other non-rule) agent, played in this process;
    ``loaded`` (id -> policy) keeps each agent's policy across calls (self-play gets a second copy)."""
    from lh_bench.harness.evaluate import play_policy_games

    loaded = {} if loaded is None else loaded

    def policy(i: str):
        if i not in loaded:
            loaded[i] = pool.make_policy(i, device=device, precision=precision)
        return loaded[i]

    out = np.zeros((len(pairs), len(seeds)), dtype=np.int8)
    for k, (i, j) in enumerate(pairs):
        pa = policy(ids[i])
        pb = pool.make_policy(ids[j], device=device, precision=precision) if i == j else policy(ids[j])
        out[k] = play_policy_games(pa, pb, seeds, seat, names=(ids[i], ids[j]))
    return out


#: pairs sharing a learned agent that play in one engine (K * G games; 4 x 500 = 2000 rows per forward pass)
PAIRS_PER_BLOCK = 4
_POLICIES: dict[tuple, object] = {}  # (pool hash of the agent, id, device, precision) -> policy, for the process


def learned_blocks(ids: list[str], pairs: np.ndarray, is_learned: np.ndarray) -> list[np.ndarray]:
    """``pairs`` int[K, 2] (each with a learned agent) grouped by their first learned agent, in blocks of at most
    :data:`PAIRS_PER_BLOCK` pairs (one engine and one forward pass per agent and step for each block)."""
    pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
    key = np.where(is_learned[pairs[:, 0]], pairs[:, 0], pairs[:, 1]) if len(pairs) else np.zeros(0, np.int64)
    out = []
    for agent in dict.fromkeys(key.tolist()):
        mine = pairs[key == agent]
        out += [mine[i : i + PAIRS_PER_BLOCK] for i in range(0, len(mine), PAIRS_PER_BLOCK)]
    return out


def learned_block_job(job: tuple) -> np.ndarray:
    """One executor job: ``(pool, ids, pairs int[K, 2], seeds uint64[G], seat int8[G], device, precision)`` ->
    int8[K, G] scores of pairs with a learned agent, all K in one engine (:func:`lh_bench.harness.pool.learned_pairs.
    play_pairs`); the same numbers as playing each pair alone with ``play_policy_games``. Policies are loaded
    once per process."""
    from .learned_pairs import play_pairs

    pool, ids, pairs, seeds, seat, device, precision = job
    pairs = np.asarray(pairs, dtype=np.int64)
    used = list(dict.fromkeys(pairs.reshape(-1).tolist()))
    policies = []
    for u in used:
        key = (pool.content_hash([ids[u]]), ids[u], str(device), precision)
        if key not in _POLICIES:
            _POLICIES[key] = pool.make_policy(ids[u], device=device, precision=precision)
        policies.append(_POLICIES[key])
    local = {u: n for n, u in enumerate(used)}
    return play_pairs([(local[a], local[b]) for a, b in pairs], policies, [ids[u] for u in used], seeds, seat)


def compute_cp(
    pool: Pool,
    ids: list[str] | None = None,
    games: int = 500,
    seed: int = 0,
    use_cache: bool = True,
    quiet: bool = False,
    device: str = "cpu",
    reuse: CPMatrix | None = None,
    executor=None,
    precision: str = "fp32",
) -> CPMatrix:
    """The CP matrix of ``ids`` (all pool agents by default) over ``games`` deals from ``seed``.

    ``executor``: a :func:`lh_bench.harness.executor.get_executor` executor; the rule-vs-rule pairs go to it in
    blocks (:func:`rule_block_job`), then the pairs with a learned agent in blocks of pairs sharing one
    (:func:`learned_block_job`). ``None`` plays everything in this process. The numbers are the same whatever
    the executor or its worker count.

    ``reuse``: an earlier matrix (e.g. the shipped one); pairs whose two agents it played with identical manifest
    entries, on the same games and seed and with the same game code (:func:`game_code_hash`), are copied from it
    instead of replayed (they would come out the same). A matrix that does not record its code is not reused.

    ``precision``: the learned agents' inference precision, ``fp32`` (the shipped matrix's) or ``bf16`` (about
    twice as fast for the pairs with a learned agent on CPUs with native bf16, with slightly different numbers;
    rule-vs-rule pairs are the same either way).
    """
    ids = list(ids or pool.ids)
    for i in ids:
        pool.get(i)
    if games < 1:
        raise LhBenchError(f"games must be >= 1, got {games}")
    if precision not in PRECISION_NAMES:
        raise LhBenchError(f"precision must be one of {', '.join(PRECISION_NAMES)}, got {precision!r}")
    key = cache_key(pool, ids, games, seed, precision)
    path = cache_dir() / f"{key}.npz"
    code = game_code_hash()
    hashes = {i: pool.content_hash([i]) for i in ids}
    if use_cache and path.exists():
        z = np.load(path, allow_pickle=False)
        return CPMatrix(ids, z["mean"], z["sem"], games, seed, key, hashes, code, precision)
    seeds, seat = deal_plan(games, seed)
    n = len(ids)
    mean = np.zeros((n, n))
    sem = np.zeros((n, n))
    iu, ju = np.triu_indices(n)
    pairs = np.stack([iu, ju], axis=1)
    same_run = (reuse.games, reuse.seed, reuse.code, reuse.precision) if reuse is not None else None
    if reuse is not None and reuse.agent_hashes and same_run == (games, seed, code, precision):
        same = np.array([reuse.agent_hashes.get(i) == hashes[i] for i in ids])
        old = np.array([reuse.ids.index(i) if s else -1 for i, s in zip(ids, same)])
        known = same[pairs[:, 0]] & same[pairs[:, 1]]
        for i, j in pairs[known]:
            mean[i, j] = mean[j, i] = reuse.mean[old[i], old[j]]
            sem[i, j] = sem[j, i] = reuse.sem[old[i], old[j]]
        pairs = pairs[~known]
    is_rule = np.array([pool.get(i).kind == "rule" for i in ids])
    rule_pairs = pairs[is_rule[pairs[:, 0]] & is_rule[pairs[:, 1]]]
    other_pairs = pairs[~(is_rule[pairs[:, 0]] & is_rule[pairs[:, 1]])]
    from tqdm import tqdm

    prog = tqdm(total=len(pairs), desc=f"cross-play {n}x{n}, {games} games/pair", unit="pair", disable=quiet or None)

    def store(block_pairs, scores):
        m = scores.mean(axis=1)
        s = scores.std(axis=1, ddof=1) / np.sqrt(games) if games > 1 else np.zeros(len(m))
        for (i, j), mi, si in zip(block_pairs, m, s):
            mean[i, j] = mean[j, i] = mi
            sem[i, j] = sem[j, i] = si
        prog.update(len(block_pairs))

    chunk = max(1, len(rule_pairs) // max(40, 4 * getattr(executor, "workers", 1)))
    blocks = [rule_pairs[start : start + chunk] for start in range(0, len(rule_pairs), chunk)]
    jobs = [(ids, block, seeds, seat) for block in blocks]
    if executor is None:
        for k, job in enumerate(jobs):
            store(blocks[k], rule_block_job(job).astype(np.float64))
    else:
        executor.map(rule_block_job, jobs, on_result=lambda k, r: store(blocks[k], r.astype(np.float64)))
    lblocks = learned_blocks(ids, other_pairs, ~is_rule)
    ljobs = [(pool, ids, block, seeds, seat, device, precision) for block in lblocks]
    if executor is None:
        for k, job in enumerate(ljobs):
            store(lblocks[k], learned_block_job(job).astype(np.float64))
    else:
        executor.map(learned_block_job, ljobs, on_result=lambda k, r: store(lblocks[k], r.astype(np.float64)))
    prog.close()
    result = CPMatrix(ids, mean, sem, games, seed, key, hashes, code, precision)
    if use_cache:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_suffix(".tmp.npz")
        np.savez(tmp, mean=mean, sem=sem)
        os.replace(tmp, path)
    return result


def load_cp_csv(path: str | Path, sem_path: str | Path | None = None) -> CPMatrix:
    """A CP matrix from a CSV with agent ids in the header and the first column (the paper's format too), with
    its s.e.m. matrix and a ``.json`` of metadata (games, seed, key) beside it when present."""
    mean, ids = read_cp_csv(path)
    sem = np.zeros_like(mean)
    if sem_path and Path(sem_path).exists():
        sem, sem_ids = read_cp_csv(sem_path)
        if sem_ids != ids:
            raise LhBenchError(f"{sem_path}: ids differ from those of {path}")
    meta_path = Path(path).with_suffix(".json")
    meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
    return CPMatrix(
        ids,
        mean,
        sem,
        int(meta.get("games", 0)),
        int(meta.get("seed", 0)),
        meta.get("key", ""),
        meta.get("agent_hashes") or None,
        meta.get("code", ""),
        meta.get("precision", "fp32"),
    )


def load_default_cp() -> CPMatrix:
    """The shipped matrix of the default pool."""
    if not DEFAULT_CP_PATH.exists():
        raise LhBenchError(f"{DEFAULT_CP_PATH}: the shipped CP matrix is missing (run 'lh-bench pool cp --ship')")
    return load_cp_csv(DEFAULT_CP_PATH, DEFAULT_SEM_PATH)
