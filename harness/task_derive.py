"""Choosing a task's partners and held-out agents from a cross-play (CP) matrix, by the paper's definitions.

``M`` is float[N, N] with ``M[i, j]`` the mean score of agent ``ids[i]`` paired with agent ``ids[j]`` (the paper's
``scores_data_100_nrun5.csv``; near-symmetric, the diagonal is self-play). Every rule below works on the
symmetrised matrix ``S = (M + M.T) / 2``; ``S[li, p]`` is "the CP of partner p with learner l".

**Candidates** are the ids whose CP with the learner lies in the partner band (default ``3 <= S[li, c] < 12``: in
the paper every partner starts the learner at a moderate score, 3.2 to 11.3), minus the learner, the ``exclude``
entries and any ``taken`` ids, in id order. An ``exclude`` entry is, checked in this order:

1. an agent id (exact, case-sensitive): that agent;
2. a group name, compared case-insensitively with the whole name (``SAD`` is only the SAD group, not SAD+OP): every
   agent of that group;
3. ``has:TOKEN``: every agent whose group name, split on ``+``, contains TOKEN (case-insensitive). With the paper's
   method groups, ``has:SAD`` and ``has:AUX`` drop all SAD and all AUX agents, as the paper did for partners.

Anything else raises :class:`DeriveError`.

**easy vs hard** is how compatible the partners are *with each other* (the paper's easy partners score 13.0 with
each other, its hard ones 5.6, both starting the learner at about 6-7): among the sets of ``count`` candidates whose
mean CP with the learner is within ``tolerance`` (1 point) of the candidates' median, **easy** takes the set with
the highest mean pairwise CP ``mean_{p < q} S[p, q]``, **hard** the one with the lowest, and with ``partner_cp``
given (a number) the set whose mean pairwise CP is closest to it. Every set is tried when there are at most 3
million (5 partners of up to about 60 candidates); else a greedy build from every candidate followed by single swaps
until none improves. Ties go to the set first in id order. The task order is by CP with the learner, highest first,
ties by id.

**held-out** (the agents of GIS and Inter-CP) come from *unseen* groups: groups that hold neither the learner nor
any partner (exclusions do not apply). Within each such group the members are sorted by ``(S[li, c], id)`` and
read alternately from the low and the high end (lowest, highest, 2nd lowest, ...); the groups, in name order,
then give one agent each per round until ``count`` are chosen. **Seen-group** agents (members of the learner's or
a partner's group that are neither) are chosen the same way into a separate list, except that the learner's own
group comes first in each round: they give the learner's Intra-CP (its family-mates; one seen agent is enough when
the learner's group has another member) and show transfer to the partners' families, reported apart from GIS.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Mapping, Sequence

import numpy as np

DIFFICULTIES = ("easy", "hard")
DEFAULT_BAND = (3.0, 12.0)
LEARNER_CP_TOLERANCE = 1.0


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
    """Sorted ids that may become partners, before the band: all but the learner, the excluded and the taken."""
    dropped = resolve_exclusions(exclude, ids, groups) | set(taken) | {learner}
    return sorted(a for a in ids if a not in dropped)


def _pair_mean(S: np.ndarray, sel: Sequence[int]) -> float:
    sub = S[np.ix_(sel, sel)]
    k = len(sel)
    return float((sub.sum() - np.trace(sub)) / (k * (k - 1))) if k > 1 else 0.0


EXHAUSTIVE_LIMIT = 3_000_000  # sets of candidates tried one by one below this many, else a local search


def _all_sets(S: np.ndarray, cand: list[int], li: int, count: int, objective) -> list[int]:
    """The best set by trying every one (chunks of combinations, vectorised); ties: the first in id order."""
    pairs = list(itertools.combinations(range(count), 2))
    best_v, best = -np.inf, None
    combos = itertools.combinations(range(len(cand)), count)
    c = np.asarray(cand, dtype=np.int64)
    while True:
        chunk = np.array(list(itertools.islice(combos, 200_000)), dtype=np.int64)
        if chunk.size == 0:
            break
        idx = c[chunk]
        pair_mean = np.mean([S[idx[:, a], idx[:, b]] for a, b in pairs], axis=0)
        values = objective(pair_mean, S[li, idx].mean(axis=1))
        k = int(np.argmax(values))
        if values[k] > best_v + 1e-12:
            best_v, best = float(values[k]), [cand[j] for j in chunk[k]]
    return best


def _local_search(S: np.ndarray, cand: list[int], li: int, count: int, objective) -> list[int]:
    """The best set found by a greedy build from every candidate followed by single swaps; ties by id order."""

    def value(sel):
        return float(objective(np.float64(_pair_mean(S, sel)), np.float64(S[li, sel].mean())))

    best: tuple[float, list[int]] | None = None
    for start in cand:
        sel = [start]
        while len(sel) < count:
            rest = [c for c in cand if c not in sel]
            sel.append(max(rest, key=lambda c: (value(sel + [c]), -cand.index(c))))
        v0 = value(sel)
        improved = True
        while improved:
            improved = False
            for i in range(count):
                for c in cand:
                    if c in sel:
                        continue
                    trial = sel[:i] + [c] + sel[i + 1 :]
                    v = value(trial)
                    if v > v0 + 1e-12:
                        sel, v0, improved = trial, v, True
        if best is None or v0 > best[0] + 1e-12:
            best = (v0, sel)
    return best[1]


def _search(S: np.ndarray, cand: list[int], li: int, count: int, objective, limit: int = EXHAUSTIVE_LIMIT):
    if math.comb(len(cand), count) <= limit:
        return _all_sets(S, cand, li, count, objective)
    return _local_search(S, cand, li, count, objective)


def derive_partners(
    M: np.ndarray,
    ids: Sequence[str],
    learner: str,
    difficulty: str,
    count: int,
    exclude: Iterable[str] = (),
    groups: Mapping[str, str] | None = None,
    taken: Iterable[str] = (),
    band: tuple[float, float] = DEFAULT_BAND,
    partner_cp: float | None = None,
) -> list[str]:
    """``count`` partner ids for ``learner``, in task order, by the rule of the module docstring.

    Args:
        M: float[N, N] CP matrix in the order of ``ids`` (str[N]).
        learner: the learner's id (must be in ``ids``).
        difficulty: ``"easy"`` (partners compatible with each other) or ``"hard"`` (incompatible).
        count: number of partners (>= 1).
        exclude: ids, group names or ``has:TOKEN`` entries to leave out.
        groups: agent id -> group name (e.g. method ``"SAD+OP"``), for group exclusions.
        taken: further ids to leave out (held-out agents).
        band: (lo, hi): candidates have ``lo <= S[li, c] < hi``.
        partner_cp: instead of the highest / lowest, the mean pairwise CP to come closest to.
    """
    if difficulty not in DIFFICULTIES:
        raise DeriveError(f"unknown difficulty {difficulty!r} (expected 'easy' or 'hard')")
    if not isinstance(count, int) or isinstance(count, bool) or count < 1:
        raise DeriveError(f"count must be an integer >= 1, got {count!r}")
    lo, hi = (float(v) for v in band)
    if not 0.0 <= lo < hi:
        raise DeriveError(f"the partner band must have 0 <= lo < hi, got {band!r}")
    S = symmetrise(M)
    if S.shape[0] != len(ids):
        raise DeriveError(f"the CP matrix is {S.shape[0]}x{S.shape[0]} but {len(ids)} ids were given")
    index = _index(ids, learner)
    li = index[learner]
    pool = [c for c in candidates(ids, learner, exclude, groups, taken) if lo <= S[li, index[c]] < hi]
    if count > len(pool):
        raise DeriveError(
            f"{count} partners requested but only {len(pool)} candidates have CP {lo:g}-{hi:g} with the learner "
            "after exclusions"
        )
    cand = [index[c] for c in pool]  # in id order
    target = float(np.median(S[li, cand]))
    sign = 1.0 if difficulty == "easy" else -1.0

    def objective(pair_mean: np.ndarray, learner_mean: np.ndarray) -> np.ndarray:
        off = np.maximum(0.0, np.abs(learner_mean - target) - LEARNER_CP_TOLERANCE)
        value = -np.abs(pair_mean - partner_cp) if partner_cp is not None else sign * pair_mean
        return value - 100.0 * off

    if count > 1:
        chosen = _search(S, cand, li, count, objective)
    else:  # one partner: the candidate closest to the median
        chosen = [min(cand, key=lambda c: (abs(S[li, c] - target), ids[c]))]
    return sorted((ids[c] for c in chosen), key=lambda a: (-S[li, index[a]], a))


def _spread(
    S: np.ndarray,
    index: Mapping[str, int],
    learner: str,
    members: Mapping[str, list[str]],
    count: int,
    first: str | None = None,
) -> list[str]:
    orders = []
    for name in sorted(members, key=lambda g: (g != first, g)):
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


def derive_held_out(
    M: np.ndarray,
    ids: Sequence[str],
    learner: str,
    count: int,
    partners: Sequence[str] = (),
    taken: Iterable[str] = (),
    groups: Mapping[str, str] | None = None,
    seen: bool = False,
) -> list[str]:
    """``count`` held-out ids from the groups that hold neither the learner nor a partner (``seen=True``: from
    the groups that do), spread over groups and over CP with the learner (rule in the module docstring).
    Without groups every agent is its own group."""
    S = symmetrise(M)
    index = _index(ids, learner)
    groups = dict(groups or {})
    group_of = {a: groups.get(a, a) for a in ids}
    seen_groups = {group_of[learner]} | {group_of[p] for p in partners}
    dropped = set(taken) | set(partners) | {learner}
    pool = sorted(a for a in ids if a not in dropped and ((group_of[a] in seen_groups) == seen))
    which = "seen" if seen else "unseen"
    if count > len(pool):
        raise DeriveError(f"{count} held-out agents of {which} groups requested but only {len(pool)} remain")
    members: dict[str, list[str]] = {}
    for agent in pool:
        members.setdefault(group_of[agent], []).append(agent)
    first = group_of[learner] if seen else None
    return _spread(S, index, learner, members, count, first=first)


def pair_cp(M: np.ndarray, ids: Sequence[str], agents: Sequence[str]) -> float:
    """Mean symmetrised CP over the pairs of ``agents`` (NaN for fewer than two)."""
    S = symmetrise(M)
    index = {a: i for i, a in enumerate(ids)}
    idx = [index[a] for a in agents]
    return _pair_mean(S, idx) if len(idx) > 1 else math.nan


def mean_cp(M: np.ndarray, ids: Sequence[str], learner: str, partners: Sequence[str]) -> float:
    """Mean symmetrised CP of ``learner`` with ``partners`` (NaN for no partners)."""
    S = symmetrise(M)
    index = _index(ids, learner)
    if not partners:
        return math.nan
    return float(np.mean([S[index[learner], index[p]] for p in partners]))
