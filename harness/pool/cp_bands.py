"""How graded a pool's compatibility is: the CP band histogram, within- vs between-group means, a learner's view.

Pure functions (rliable style). ``M``: float[N, N] cross-play matrix (row = partner, column = agent, as
:mod:`lh_bench.harness.pool.cp_stats`); every statistic here reads the **symmetrised** matrix
``S = (M + M.T) / 2`` over **unordered pairs**, the diagonal (self-play) excluded. ``groups``: str[N] or a
mapping id -> group (family or method).

- :func:`band_histogram`: the share of the N (N - 1) / 2 pairs in each band of :data:`BANDS` (``lo <= cp < hi``,
  the last band closed at 25) and the shares of the two ranges the benchmark's targets name, 5-15 and 15-25;
- :func:`group_means`: mean pair CP within groups and between groups, and their ratio;
- :func:`learner_view`: the CP of one agent (the learner) with every other agent: counts per band, the share and
  the groups of the agents at CP 3-12 (where a continual task draws its partners) and at 5-15;
- :func:`convention_clusters`: the finest partition of some agents (e.g. the learned ones) such that agents of
  different clusters score at most a share (60%) of their self-play together.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np

from .cp_stats import group_labels

BANDS: tuple[tuple[float, float], ...] = ((0, 2), (2, 5), (5, 10), (10, 15), (15, 20), (20, 25))
PARTNER_BAND = (3.0, 12.0)
MID_BAND = (5.0, 15.0)
HIGH_BAND = (15.0, 25.0)


def symmetrised(M) -> np.ndarray:
    """float64[N, N]: (M + M.T) / 2 of a square, finite matrix."""
    M = np.asarray(M, dtype=np.float64)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"the CP matrix must be square float[N, N], got shape {M.shape}")
    if not np.isfinite(M).all():
        raise ValueError("the CP matrix holds NaN or inf")
    return (M + M.T) / 2.0


def pair_values(M) -> np.ndarray:
    """float64[N (N - 1) / 2]: the symmetrised CP of every unordered pair (upper triangle, row-major)."""
    S = symmetrised(M)
    iu, ju = np.triu_indices(S.shape[0], k=1)
    return S[iu, ju]


def _in_band(values: np.ndarray, lo: float, hi: float) -> np.ndarray:
    return (values >= lo) & ((values < hi) | ((hi >= 25.0) & (values <= hi)))


def band_shares(values, bands: Sequence[tuple[float, float]] = BANDS) -> np.ndarray:
    """float64[len(bands)]: the fraction of ``values`` (float[K]) in each band; NaN for K = 0."""
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if v.size == 0:
        return np.full(len(bands), np.nan)
    return np.array([_in_band(v, lo, hi).mean() for lo, hi in bands])


@dataclass(frozen=True)
class BandHistogram:
    """Pair statistics of one matrix: ``shares`` float[len(BANDS)] in BANDS order."""

    agents: int
    pairs: int
    shares: tuple[float, ...]
    share_5_15: float
    share_15_25: float
    mean: float
    median: float

    def to_dict(self) -> dict:
        d = asdict(self)
        d["bands"] = [f"{lo:g}-{hi:g}" for lo, hi in BANDS]
        return d


def band_histogram(M) -> BandHistogram:
    """The band histogram of the pairs of ``M`` (see the module docstring)."""
    v = pair_values(M)
    return BandHistogram(
        agents=int(np.asarray(M).shape[0]),
        pairs=int(v.size),
        shares=tuple(float(x) for x in band_shares(v)),
        share_5_15=float(band_shares(v, [MID_BAND])[0]),
        share_15_25=float(band_shares(v, [HIGH_BAND])[0]),
        mean=float(v.mean()) if v.size else float("nan"),
        median=float(np.median(v)) if v.size else float("nan"),
    )


@dataclass(frozen=True)
class GroupMeans:
    """Mean pair CP within groups (pairs of one group) and between groups; ``ratio`` = between / within."""

    within: float
    between: float
    ratio: float
    within_pairs: int
    between_pairs: int

    def to_dict(self) -> dict:
        return asdict(self)


def group_means(M, groups, ids: Sequence[str] | None = None) -> GroupMeans:
    """Within- and between-group means of the pair CP (NaN where a kind of pair does not occur)."""
    S = symmetrised(M)
    g = group_labels(groups, ids=ids, n=S.shape[0])
    iu, ju = np.triu_indices(S.shape[0], k=1)
    same = g[iu] == g[ju]
    v = S[iu, ju]
    within = float(v[same].mean()) if same.any() else float("nan")
    between = float(v[~same].mean()) if (~same).any() else float("nan")
    ratio = between / within if within and np.isfinite(within) and np.isfinite(between) else float("nan")
    return GroupMeans(within, between, float(ratio), int(same.sum()), int((~same).sum()))


@dataclass(frozen=True)
class LearnerView:
    """The learner's CP with every other agent: ``counts`` int[len(BANDS)]; ``partner_band`` (3-12): the share of
    the other agents there, how many groups they come from, and how many agents each of those groups gives."""

    learner: str
    others: int
    counts: tuple[int, ...]
    share_3_12: float
    groups_3_12: int
    per_group_3_12: dict
    share_5_15: float

    def to_dict(self) -> dict:
        d = asdict(self)
        d["bands"] = [f"{lo:g}-{hi:g}" for lo, hi in BANDS]
        return d


def learner_view(M, ids: Sequence[str], learner: str, groups) -> LearnerView:
    """The view of ``learner`` (an id of ``ids``) over the rest of the pool (see :class:`LearnerView`)."""
    S = symmetrised(M)
    ids = list(ids)
    if learner not in ids:
        raise ValueError(f"the learner {learner!r} is not in the matrix")
    g = group_labels(groups, ids=ids, n=S.shape[0])
    i = ids.index(learner)
    others = np.array([j for j in range(len(ids)) if j != i], dtype=np.int64)
    v = S[i, others]
    counts = tuple(int(_in_band(v, lo, hi).sum()) for lo, hi in BANDS)
    in_partner = _in_band(v, *PARTNER_BAND)
    per_group: dict[str, int] = {}
    for j in others[in_partner]:
        per_group[str(g[j])] = per_group.get(str(g[j]), 0) + 1
    return LearnerView(
        learner=learner,
        others=int(others.size),
        counts=counts,
        share_3_12=float(in_partner.mean()) if others.size else float("nan"),
        groups_3_12=len(per_group),
        per_group_3_12=dict(sorted(per_group.items())),
        share_5_15=float(_in_band(v, *MID_BAND).mean()) if others.size else float("nan"),
    )


#: Two agents whose pair CP exceeds this share of their mean self-play share a convention cluster.
CLUSTER_SHARE = 0.6


def convention_clusters(M, ids: Sequence[str], members: Sequence[str], share: float = CLUSTER_SHARE) -> list[list[str]]:
    """The convention clusters of ``members`` (ids of ``ids``; ``M`` float[N, N] with self-play on its diagonal).

    Two members are linked when their symmetrised CP exceeds ``share`` x the mean of their two self-play scores;
    the clusters are the connected components of that graph, so members of different clusters score at most
    ``share`` of their self-play together (and it is the finest partition with that property). Each cluster is
    sorted; clusters are ordered by their first member's position in ``members``.
    """
    S = symmetrised(M)
    ids = list(ids)
    missing = [m for m in members if m not in ids]
    if missing:
        raise ValueError(f"not in the matrix: {', '.join(missing)}")
    idx = [ids.index(m) for m in members]
    parent = list(range(len(idx)))

    def root(a: int) -> int:
        while parent[a] != a:
            parent[a] = parent[parent[a]]
            a = parent[a]
        return a

    for a in range(len(idx)):
        for b in range(a + 1, len(idx)):
            i, j = idx[a], idx[b]
            if S[i, j] > share * (S[i, i] + S[j, j]) / 2.0:
                parent[root(b)] = root(a)
    clusters: dict[int, list[str]] = {}
    for a, m in enumerate(members):
        clusters.setdefault(root(a), []).append(m)
    return [sorted(c) for c in clusters.values()]
