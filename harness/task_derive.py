"""Choosing a task's partners (and held-out agents) from a cross-play (CP) matrix.

``M`` is float[N, N] with ``M[i, j]`` the mean score of agent ``ids[i]`` paired with agent ``ids[j]`` (the paper's
``scores_data_100_nrun5.csv``; near-symmetric, the diagonal is self-play). Every rule below works on the
symmetrised matrix ``S = (M + M.T) / 2``; ``S[l, p]`` is "the CP of partner p with learner l".

**Candidates** are all ids except the learner, the ``exclude`` entries and any ``taken`` ids (e.g. held-out agents),
in id order. An ``exclude`` entry is, checked in this order:

1. an agent id (exact, case-sensitive): that agent;
2. a group name, compared case-insensitively with the whole name (``SAD`` is only the SAD group, not SAD+OP): every
   agent of that group;
3. ``has:TOKEN``: every agent whose group name, split on ``+``, contains TOKEN (case-insensitive). With the paper's
   method groups, ``has:SAD`` and ``has:AUX`` drop all SAD and all AUX agents, as the paper did for partners.

Anything else raises :class:`DeriveError`.

**easy** (partners close to the learner): the ``count`` candidates with the highest ``S[l, c]``, in descending order
of ``S[l, c]``, ties broken by id.

**hard** (partners far from the learner and far from each other), greedy with weight ``w`` (default 0.5):

1. first the candidate with the lowest ``S[l, c]``;
2. then repeatedly the remaining candidate with the lowest ``(1 - w) * S[l, c] + w * max_{q chosen} S[c, q]``;

ties broken by id; the order of choice is the task order. ``w = 0`` is "the ``count`` lowest-CP candidates".

**held-out** (agents for GIS / Inter-CP): from all ids except the learner, the partners and ``taken`` (exclusions do
*not* apply, so excluded methods can still be tested on). Within each group (one group if none are given) the members
are sorted by ``(S[l, c], id)`` and read alternately from the low and the high end (lowest, highest, 2nd lowest, ...);
the groups, in name order, then give one agent each per round until ``count`` are chosen.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

DIFFICULTIES = ("easy", "hard")
DEFAULT_DIVERSITY_WEIGHT = 0.5


class DeriveError(ValueError):
    """The derivation cannot be done as asked (unknown id or group, too few candidates, bad matrix)."""


def symmetrise(M: np.ndarray) -> np.ndarray:
    """float64[N, N]: ``(M + M.T) / 2`` of a square float matrix ``M``."""
    M = np.asarray(M, dtype=np.float64)
    if M.ndim != 2 or M.shape[0] != M.shape[1]:
        raise DeriveError(f"the CP matrix must be square, got shape {M.shape}")
    if not np.isfinite(M).all():
        raise DeriveError("the CP matrix has missing or non-finite entries")
    return (M + M.T) / 2.0


def group_tokens(group: str) -> set[str]:
    """Upper-case ``+``-separated parts of a group name: ``"SAD+AUX+OP"`` -> ``{"SAD", "AUX", "OP"}``."""
    return {part.strip().upper() for part in group.split("+") if part.strip()}


def resolve_exclusions(exclude: Iterable[str], ids: Sequence[str], groups: Mapping[str, str] | None = None) -> set[str]:
    """The set of ids that the ``exclude`` entries name (rules in the module docstring); raises DeriveError."""
    id_set = set(ids)
    groups = dict(groups or {})
    by_name: dict[str, set[str]] = {}
    for agent, group in groups.items():
        if agent in id_set:
            by_name.setdefault(group.upper(), set()).add(agent)
    out: set[str] = set()
    for entry in exclude:
        if entry in id_set:
            out.add(entry)
        elif entry.upper() in by_name:
            out |= by_name[entry.upper()]
        elif entry.lower().startswith("has:") and entry[4:].strip():
            token = entry[4:].strip().upper()
            if not by_name:
                raise DeriveError(f"{entry!r} needs agent groups, and none were given")
            hit = {a for name, members in by_name.items() if token in group_tokens(name) for a in members}
            if not hit:
                raise DeriveError(f"no group contains {token!r} (groups: {', '.join(sorted(by_name)) or 'none'})")
            out |= hit
        else:
            hint = "" if by_name else " (no agent groups were given)"
            raise DeriveError(f"unknown agent or group {entry!r}{hint}")
    return out


def _index(ids: Sequence[str], learner: str) -> dict[str, int]:
    index = {agent: i for i, agent in enumerate(ids)}
    if len(index) != len(ids):
        raise DeriveError("the CP matrix ids are not unique")
    if learner not in index:
        raise DeriveError(f"the learner {learner!r} is not in the CP matrix")
    return index


def candidates(
    ids: Sequence[str],
    learner: str,
    exclude: Iterable[str] = (),
    groups: Mapping[str, str] | None = None,
    taken: Iterable[str] = (),
) -> list[str]:
    """Sorted ids that may become partners: all but the learner, the excluded and the taken ones."""
    dropped = resolve_exclusions(exclude, ids, groups) | set(taken) | {learner}
    return sorted(a for a in ids if a not in dropped)


def derive_partners(
    M: np.ndarray,
    ids: Sequence[str],
    learner: str,
    difficulty: str,
    count: int,
    exclude: Iterable[str] = (),
    groups: Mapping[str, str] | None = None,
    taken: Iterable[str] = (),
    diversity_weight: float = DEFAULT_DIVERSITY_WEIGHT,
) -> list[str]:
    """``count`` partner ids for ``learner``, in task order, by the easy/hard rule of the module docstring.

    Args:
        M: float[N, N] CP matrix in the order of ``ids`` (str[N]).
        learner: the learner's id (must be in ``ids``).
        difficulty: ``"easy"`` or ``"hard"``.
        count: number of partners (>= 1).
        exclude: ids, group names or ``has:TOKEN`` entries to leave out.
        groups: agent id -> group name (e.g. method ``"SAD+OP"``), for group exclusions.
        taken: further ids to leave out (held-out agents).
        diversity_weight: ``w`` in [0, 1] of the hard rule.
    """
    if difficulty not in DIFFICULTIES:
        raise DeriveError(f"unknown difficulty {difficulty!r} (expected 'easy' or 'hard')")
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise DeriveError(f"count must be an integer >= 1, got {count!r}")
    if not 0.0 <= float(diversity_weight) <= 1.0:
        raise DeriveError(f"diversity_weight must be in [0, 1], got {diversity_weight!r}")
    S = symmetrise(M)
    if S.shape[0] != len(ids):
        raise DeriveError(f"the CP matrix is {S.shape[0]}x{S.shape[0]} but {len(ids)} ids were given")
    index = _index(ids, learner)
    pool = candidates(ids, learner, exclude, groups, taken)
    if count > len(pool):
        raise DeriveError(f"{count} partners requested but only {len(pool)} candidates remain after exclusions")
    to_learner = {c: S[index[learner], index[c]] for c in pool}
    if difficulty == "easy":
        return sorted(pool, key=lambda c: (-to_learner[c], c))[:count]
    w = float(diversity_weight)
    chosen = [min(pool, key=lambda c: (to_learner[c], c))]
    remaining = [c for c in pool if c != chosen[0]]
    # max CP of each remaining candidate with the partners chosen so far, updated incrementally
    max_to_chosen = {c: S[index[c], index[chosen[0]]] for c in remaining}
    while len(chosen) < count:
        best = min(remaining, key=lambda c: ((1.0 - w) * to_learner[c] + w * max_to_chosen[c], c))
        chosen.append(best)
        remaining.remove(best)
        for c in remaining:
            max_to_chosen[c] = max(max_to_chosen[c], S[index[c], index[best]])
    return chosen


def derive_held_out(
    M: np.ndarray,
    ids: Sequence[str],
    learner: str,
    count: int,
    taken: Iterable[str] = (),
    groups: Mapping[str, str] | None = None,
) -> list[str]:
    """``count`` held-out ids spread over groups and over CP with the learner (rule in the module docstring)."""
    S = symmetrise(M)
    index = _index(ids, learner)
    dropped = set(taken) | {learner}
    pool = sorted(a for a in ids if a not in dropped)
    if count > len(pool):
        raise DeriveError(f"{count} held-out agents requested but only {len(pool)} agents remain")
    members: dict[str, list[str]] = {}
    for agent in pool:
        members.setdefault((groups or {}).get(agent, ""), []).append(agent)
    orders = []
    for name in sorted(members):
        ranked = sorted(members[name], key=lambda c: (S[index[learner], index[c]], c))
        alternating = []
        lo, hi = 0, len(ranked) - 1
        while lo <= hi:
            alternating.append(ranked[lo])
            if hi != lo:
                alternating.append(ranked[hi])
            lo, hi = lo + 1, hi - 1
        orders.append(alternating)
    out: list[str] = []
    for round_ in range(max((len(o) for o in orders), default=0)):
        for order in orders:
            if round_ < len(order) and len(out) < count:
                out.append(order[round_])
    return out


def mean_cp(M: np.ndarray, ids: Sequence[str], learner: str, partners: Sequence[str]) -> float:
    """Mean symmetrised CP of ``learner`` with ``partners`` (NaN for no partners)."""
    S = symmetrise(M)
    index = _index(ids, learner)
    if not partners:
        return math.nan
    return float(np.mean([S[index[learner], index[p]] for p in partners]))
