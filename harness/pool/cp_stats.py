"""Cross-play (CP) statistics of a pool, as the paper's notebook computes them (docs/paper-protocol.md).

Conventions (shape contracts, rliable style; every function is pure):

- ``M``: float[N, N] cross-play matrix. **Row = weight_1 (the seat partner), column = the agent**: the statistics
  of agent ``a`` read column ``a`` (``M[b, a]``), like the notebook's ``M[a][others]`` on the transposed frame.
  The paper's matrix is nearly symmetric (seats are random), max |M - M^T| = 2.9.
- ``groups``: str[N] (or a mapping id -> group), the family / training method of each agent.
- ``held_out``: indices (int[K]) or bool[N] mask of held-out agents, or ids in the id-based helpers.

Per agent ``a`` with group ``G(a)``:

- self-play ``SP(a) = M[a, a]``;
- ``Intra-CP(a)`` = mean over ``b != a`` with ``G(b) == G(a)`` of ``M[b, a]`` (NaN for a singleton group);
- ``Inter-CP(a)`` = mean over the held-out agents ``t`` of ``M[t, a]`` -- **including** ``t == a`` and agents of
  ``a``'s own group when they are held out, exactly as the notebook (that is what reproduces its table); with
  ``include_self=False`` the diagonal is left out. With **no held-out list**, the mean runs over every agent
  outside ``a``'s group (the "between-family" cross-play).

Per group: SP = mean of the diagonal of the block; Intra = mean over all off-diagonal pairs of the block (equal
to the mean of the per-agent Intra-CP); Inter = mean of the per-agent Inter-CP.

The files these functions read come from :mod:`lh_bench.harness.pool.cp_io`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

METHODS = ("IQL", "IQL+AUX", "IQL+OP", "SAD", "SAD+AUX", "SAD+AUX+OP", "SAD+OP", "VDN", "VDN+AUX", "VDN+OP")


# --------------------------------------------------------------------------------------------- validation
def _matrix(M) -> np.ndarray:
    M = np.asarray(M, dtype=np.float64)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise ValueError(f"the CP matrix must be square float[N, N], got shape {M.shape}")
    if not np.isfinite(M).all():
        raise ValueError("the CP matrix holds NaN or inf")
    return M


def group_labels(groups, ids: Sequence[str] | None = None, n: int | None = None) -> np.ndarray:
    """``groups`` (str[N] or a mapping id -> group) as an object array str[N] aligned with ``ids``."""
    if isinstance(groups, Mapping):
        if ids is None:
            raise ValueError("groups given as a mapping need the agent ids")
        missing = [i for i in ids if i not in groups]
        if missing:
            raise ValueError(f"no group for {len(missing)} agent(s), e.g. {missing[0]!r}")
        labels = np.array([str(groups[i]) for i in ids], dtype=object)
    else:
        labels = np.array([str(g) for g in groups], dtype=object)
    want = len(ids) if ids is not None else n
    if want is not None and labels.shape != (want,):
        raise ValueError(f"groups must have one label per agent ({want}), got {labels.shape[0]}")
    return labels


def held_out_mask(held_out, n: int, ids: Sequence[str] | None = None) -> np.ndarray:
    """bool[N] from held-out indices, a bool mask, or ids (``ids`` needed); raises on unknown ids/indices."""
    arr = list(held_out) if not isinstance(held_out, np.ndarray) else held_out
    if isinstance(arr, np.ndarray) and arr.dtype == np.bool_:
        if arr.shape != (n,):
            raise ValueError(f"a held-out mask must be bool[{n}], got {arr.shape}")
        return arr.copy()
    mask = np.zeros(n, dtype=np.bool_)
    if len(arr) and isinstance(arr[0], str):
        if ids is None:
            raise ValueError("held-out ids need the agent ids")
        pos = {a: i for i, a in enumerate(ids)}
        unknown = [h for h in arr if h not in pos]
        if unknown:
            raise ValueError(f"unknown held-out agent(s): {', '.join(unknown)}")
        idx = [pos[h] for h in arr]
    else:
        idx = [int(i) for i in arr]
        if any(not 0 <= i < n for i in idx):
            raise ValueError(f"held-out indices must be in 0..{n - 1}")
    if len(set(idx)) != len(idx):
        raise ValueError("the held-out list has duplicates")
    mask[idx] = True
    return mask


# --------------------------------------------------------------------------------------------- per agent
def self_play(M) -> np.ndarray:
    """float64[N]: SP(a) = M[a, a]."""
    return np.diag(_matrix(M)).copy()


def intra_cp(M, groups) -> np.ndarray:
    """float64[N]: mean over b != a in a's group of M[b, a]; NaN when a is alone in its group."""
    M = _matrix(M)
    g = group_labels(groups, n=M.shape[0])
    same = g[:, None] == g[None, :]  # same[b, a]
    np.fill_diagonal(same, False)
    count = same.sum(axis=0)
    total = np.where(same, M, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


def inter_cp(M, groups, held_out=None, include_self: bool = True) -> np.ndarray:
    """float64[N]: Inter-CP per agent (see the module docstring).

    ``held_out``: None (mean over every agent outside a's group), int[K] indices or bool[N]. ``include_self``
    only matters with a held-out list: whether ``M[a, a]`` counts when a is itself held out (the notebook: yes).
    """
    M = _matrix(M)
    n = M.shape[0]
    g = group_labels(groups, n=n)
    if held_out is None:
        use = g[:, None] != g[None, :]  # use[t, a]
    else:
        use = np.repeat(held_out_mask(held_out, n)[:, None], n, axis=1)
        if not include_self:
            np.fill_diagonal(use, False)
    count = use.sum(axis=0)
    total = np.where(use, M, 0.0).sum(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(count > 0, total / np.maximum(count, 1), np.nan)


@dataclass(frozen=True)
class AgentCP:
    """Per-agent statistics, every array float64[N] aligned with ``ids``."""

    ids: tuple[str, ...]
    groups: tuple[str, ...]
    sp: np.ndarray
    intra: np.ndarray
    inter: np.ndarray

    def row(self, agent: str) -> dict:
        i = self.ids.index(agent)
        return {
            "id": agent,
            "group": self.groups[i],
            "sp": float(self.sp[i]),
            "intra": float(self.intra[i]),
            "inter": float(self.inter[i]),
        }


def agent_cp(M, ids: Sequence[str], groups, held_out=None, include_self: bool = True) -> AgentCP:
    """SP, Intra-CP and Inter-CP of every agent; ``held_out`` may be ids, indices, a mask or None."""
    M = _matrix(M)
    ids = tuple(ids)
    if len(ids) != M.shape[0] or len(set(ids)) != len(ids):
        raise ValueError(f"need {M.shape[0]} distinct ids, got {len(ids)} ({len(set(ids))} distinct)")
    g = group_labels(groups, ids=ids)
    mask = None if held_out is None else held_out_mask(held_out, len(ids), ids)
    return AgentCP(ids, tuple(g), self_play(M), intra_cp(M, g), inter_cp(M, g, mask, include_self))


# --------------------------------------------------------------------------------------------- per group
@dataclass(frozen=True)
class GroupCP:
    """Method-level statistics of one group of ``n`` agents."""

    group: str
    n: int
    sp: float
    intra: float  # mean over all off-diagonal pairs of the block
    inter: float  # mean of the per-agent Inter-CP
    inter_std: float  # population std (ddof 0) of the per-agent Inter-CP


def group_cp(M, ids: Sequence[str], groups, held_out=None, include_self: bool = True) -> list[GroupCP]:
    """One :class:`GroupCP` per group, groups sorted by name."""
    M = _matrix(M)
    per = agent_cp(M, ids, groups, held_out, include_self)
    g = np.array(per.groups, dtype=object)
    out = []
    for name in sorted(set(per.groups)):
        idx = np.flatnonzero(g == name)
        block = M[np.ix_(idx, idx)]
        k = len(idx)
        intra = (block.sum() - np.trace(block)) / (k * (k - 1)) if k > 1 else float("nan")
        inter = per.inter[idx]
        out.append(
            GroupCP(
                group=name,
                n=k,
                sp=float(np.diag(block).mean()),
                intra=float(intra),
                inter=float(np.mean(inter)),
                inter_std=float(np.std(inter)),
            )
        )
    return out
