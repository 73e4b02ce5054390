"""Continual-learning metrics of a Lifelong Hanabi run, exactly as the paper's code computes them.

Every function is pure (no I/O, no global state) and restates its shape contract. Conventions
(docs/paper-protocol.md#metrics; rliable style):

- ``a``: float[C, N+1] **score matrix**. Row ``c`` is a checkpoint (an evaluation of the learner, in time order
  over the whole run), column ``j < N`` is task partner ``j`` (in task order) and column ``N`` is the learner's
  *initial* self (a frozen copy of the learner before continual training). ``a[c, j]`` = mean score of
  checkpoint ``c`` with partner ``j``, in points (0..25).
- ``task_of``: int[C], non-decreasing, the task (0-based partner index, ``0 <= k < N``) during which checkpoint
  ``c`` was taken.
- ``scale``: divide the result by this number; ``scale=25`` gives the paper's normalised values (0..1), ``1``
  (the default) keeps points. Applied after every other step (all metrics are linear in the scores).

Per checkpoint ``c`` in task ``k`` (NaN where a metric is undefined):

- **current** = ``a[c, k]`` (the code's ``eval_score_zs_curtask``; its last value / 25 is the paper's "A_T");
- **A** = mean over ``j <= k`` of ``a[c, j]`` (``avg_zs_score``);
- **FT** = mean over ``k < j <= N`` of ``a[c, j]`` -- *including* the initial-self column, so at the last task
  it is the initial-self score alone (``avg_future_zs_score``);
- **F**, for ``k > 0``, = mean over ``j < k`` of ``M_j - a[c, j]`` (``avg_zs_forgetting``; NaN for ``k == 0``).
  ``reference="running_max"`` (default, the code): ``M_j`` = max of ``a[c', j]`` over every checkpoint ``c'``
  of the tasks ``0..k-1`` (the code's running ``prev_max``, frozen into ``prev_task_max`` at each task
  boundary). ``reference="end_of_task"`` (Avalanche / Continual World): ``M_j`` = ``a[c_j, j]`` with ``c_j``
  the last checkpoint of task ``j``.

The few-shot metrics use the same functions on the few-shot matrix.

**GIS** (generalisation improvement score): ``m``: float[T+1], ``m[0]`` the learner's mean score over the
held-out agents before continual training and ``m[t]`` that mean at the end of task ``t`` (1..T).

- ``variant="intended"``: float[T], ``GIS_t = (m[t] - m[0]) / scale`` for t = 1..T (the paper's definition);
- ``variant="full_convolution"``: float[T+1], t = 0..T, what ``results/Testing.ipynb`` plots:
  ``y = np.convolve(m, [.5, .5], "full")[:-1]`` (so ``y[0] = m[0]/2`` and ``y[t] = (m[t-1] + m[t])/2``),
  ``GIS_t = (y[t] - y[0]) / scale``. Against a 2-point-smoothed intended curve this is offset by
  ``+m[0] / (2 scale)``.

Learner cross-play summaries (the pool-level versions live in :mod:`lh_bench.harness.pool.cp_stats`): SP is the score
of the learner with a copy of itself, Inter-CP its mean over the held-out agents, Intra-CP its mean over the
agents of its own group.

**Adaptation** (:func:`adaptation`): per task, the share of the gap between the initial learner's score with the
partner and the partner's own self-play that the task's training closed; **SP retention** (:func:`sp_retention`):
the learner's self-play after over before.

Across seeds: :func:`bootstrap_ci` (percentile bootstrap of the mean over seeds, seeded) and
:func:`across_seeds` (mean and 95% CI per entry of float[S, ...]).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

MAX_SCORE = 25.0
FORGETTING_REFERENCES = ("running_max", "end_of_task")
GIS_VARIANTS = ("intended", "full_convolution")


# ------------------------------------------------------------------------------------------------ validation
def _scores(a) -> np.ndarray:
    a = np.asarray(a, dtype=np.float64)
    if a.ndim != 2 or a.shape[1] < 2:
        raise ValueError(f"the score matrix must be float[C, N+1] with N >= 1 partners, got shape {a.shape}")
    return a


def _tasks(task_of, a: np.ndarray) -> np.ndarray:
    t = np.asarray(task_of)
    C, n_partners = a.shape[0], a.shape[1] - 1
    if t.shape != (C,):
        raise ValueError(f"task_of must be int[{C}] (one task per checkpoint), got shape {t.shape}")
    if C and t.dtype.kind not in "iu":
        raise ValueError(f"task_of must hold integers, got dtype {t.dtype}")
    t = t.astype(np.int64)
    if C and (t.min() < 0 or t.max() >= n_partners):
        raise ValueError(f"task_of values must be in 0..{n_partners - 1} (N = {n_partners} partners)")
    if C and (np.diff(t) < 0).any():
        raise ValueError("task_of must be non-decreasing (checkpoints in time order)")
    return t


def _scale(x, scale: float):
    if not scale or not np.isfinite(scale):
        raise ValueError(f"scale must be a finite non-zero number, got {scale!r}")
    return np.asarray(x, dtype=np.float64) / float(scale)


def normalize(scores, scale: float = MAX_SCORE) -> np.ndarray:
    """float64 array of ``scores / scale`` (any shape); ``scale=25`` maps points to the paper's 0..1."""
    return _scale(scores, scale)


# ------------------------------------------------------------------------------------------------ per checkpoint
def current_task_score(a, task_of, scale: float = 1.0) -> np.ndarray:
    """float64[C]: ``a[c, task_of[c]]`` (score with the partner being trained on)."""
    a = _scores(a)
    t = _tasks(task_of, a)
    return _scale(a[np.arange(a.shape[0]), t], scale)


def average_score(a, task_of, scale: float = 1.0) -> np.ndarray:
    """float64[C]: A = mean over j <= task_of[c] of ``a[c, j]``."""
    a = _scores(a)
    t = _tasks(task_of, a)
    out = np.array([a[c, : t[c] + 1].mean() for c in range(a.shape[0])], dtype=np.float64)
    return _scale(out, scale)


def future_score(a, task_of, scale: float = 1.0) -> np.ndarray:
    """float64[C]: FT = mean over task_of[c] < j <= N of ``a[c, j]`` (includes the initial-self column N)."""
    a = _scores(a)
    t = _tasks(task_of, a)
    out = np.array([a[c, t[c] + 1 :].mean() for c in range(a.shape[0])], dtype=np.float64)
    return _scale(out, scale)


def forgetting_reference(a, task_of, reference: str = "running_max") -> np.ndarray:
    """float64[C, N]: ``M_j`` used by checkpoint ``c`` for partner ``j`` (NaN where undefined: j >= task_of[c]).

    See the module docstring for the two references.
    """
    a = _scores(a)
    t = _tasks(task_of, a)
    if reference not in FORGETTING_REFERENCES:
        raise ValueError(f"reference must be one of {', '.join(FORGETTING_REFERENCES)}, got {reference!r}")
    C, n = a.shape[0], a.shape[1] - 1
    ref = np.full((C, n), np.nan)
    for c in range(C):
        k = t[c]
        if k == 0:
            continue
        if reference == "running_max":
            earlier = t < k  # every checkpoint of tasks 0..k-1 (all precede c: task_of is non-decreasing)
            ref[c, :k] = a[earlier, :k].max(axis=0)
        else:
            for j in range(k):
                rows = np.flatnonzero(t == j)
                if rows.size == 0:
                    raise ValueError(f"reference='end_of_task' needs a checkpoint in task {j}, found none")
                ref[c, j] = a[rows[-1], j]
    return ref


def forgetting_per_partner(a, task_of, reference: str = "running_max", scale: float = 1.0) -> np.ndarray:
    """float64[C, N]: ``M_j - a[c, j]`` for j < task_of[c], NaN elsewhere (the code's ``forgetting_zs_j``)."""
    a = _scores(a)
    ref = forgetting_reference(a, task_of, reference)
    return _scale(ref - a[:, :-1], scale)


def forgetting(a, task_of, reference: str = "running_max", scale: float = 1.0) -> np.ndarray:
    """float64[C]: F = mean over j < task_of[c] of ``M_j - a[c, j]``; NaN in task 0."""
    per = forgetting_per_partner(a, task_of, reference, scale)
    out = np.full(per.shape[0], np.nan)
    for c in range(per.shape[0]):
        row = per[c][~np.isnan(per[c])]
        if row.size:
            out[c] = row.mean()
    return out


def online_metrics(a, task_of, reference: str = "running_max", scale: float = 1.0) -> dict[str, np.ndarray]:
    """{"current", "A", "F", "FT"}: each float64[C] (see the module docstring)."""
    return {
        "current": current_task_score(a, task_of, scale),
        "A": average_score(a, task_of, scale),
        "F": forgetting(a, task_of, reference, scale),
        "FT": future_score(a, task_of, scale),
    }


def end_of_task_rows(task_of, n_tasks: int | None = None) -> np.ndarray:
    """int64[T]: index of the last checkpoint of each task 0..T-1 (-1 for a task with no checkpoint)."""
    t = np.asarray(task_of, dtype=np.int64)
    T = int(t.max()) + 1 if n_tasks is None and t.size else int(n_tasks or 0)
    out = np.full(T, -1, dtype=np.int64)
    for c, k in enumerate(t):
        if k < T:
            out[k] = c
    return out


# ------------------------------------------------------------------------------------------------ GIS
def gis(m, variant: str = "intended", scale: float = MAX_SCORE) -> np.ndarray:
    """Generalisation improvement score from ``m`` float[T+1] (held-out means: before, end of task 1..T).

    ``"intended"`` -> float[T] (t = 1..T); ``"full_convolution"`` -> float[T+1] (t = 0..T, the notebook's curve).
    ``scale`` defaults to 25 like the paper.
    """
    m = np.asarray(m, dtype=np.float64)
    if m.ndim != 1 or m.shape[0] < 1:
        raise ValueError(f"m must be float[T+1] (before training, then one mean per task), got shape {m.shape}")
    if variant == "intended":
        return _scale(m[1:] - m[0], scale)
    if variant == "full_convolution":
        y = np.convolve(m, [0.5, 0.5], "full")[:-1]
        return _scale(y - y[0], scale)
    raise ValueError(f"variant must be one of {', '.join(GIS_VARIANTS)}, got {variant!r}")


# ------------------------------------------------------------------------------------------------ learner CP
def self_play_score(score: float, scale: float = 1.0) -> float:
    """SP of the learner: its score with a copy of itself (float)."""
    return float(_scale(score, scale))


def learner_inter_cp(held_out_scores, scale: float = 1.0) -> float:
    """Inter-CP of the learner: mean of float[H] scores with the held-out agents (NaN if H == 0)."""
    s = np.asarray(held_out_scores, dtype=np.float64).reshape(-1)
    return float(_scale(s.mean(), scale)) if s.size else float("nan")


def learner_intra_cp(scores, same_group, scale: float = 1.0) -> float:
    """Intra-CP of the learner: mean of float[K] scores over the agents with ``same_group`` bool[K] true.

    NaN when no agent shares the learner's group.
    """
    s = np.asarray(scores, dtype=np.float64).reshape(-1)
    g = np.asarray(same_group, dtype=np.bool_).reshape(-1)
    if s.shape != g.shape:
        raise ValueError(f"scores and same_group must have the same length, got {s.shape} and {g.shape}")
    return float(_scale(s[g].mean(), scale)) if g.any() else float("nan")


# ------------------------------------------------------------------------------------------------ adaptation
def adaptation(end_of_task, before, partner_sp) -> np.ndarray:
    """float64[T]: per task t, the share of the gap to the partner's self-play that training with it closed,
    ``(end_of_task[t] - before[t]) / (partner_sp[t] - before[t])``: ``end_of_task`` float[T] the learner's score
    with partner t at the end of task t, ``before`` float[T] the initial learner's score with it, ``partner_sp``
    float[T] the partner's score with a copy of itself. NaN where the gap ``partner_sp - before`` is below 0.5
    points (nothing to close)."""
    e, b, sp = (np.asarray(x, dtype=np.float64).reshape(-1) for x in (end_of_task, before, partner_sp))
    if not (e.shape == b.shape == sp.shape):
        raise ValueError(f"end_of_task, before and partner_sp must have one score per task, got {e.shape}, "
                         f"{b.shape}, {sp.shape}")  # fmt: skip
    gap = sp - b
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(gap >= 0.5, (e - b) / np.where(gap >= 0.5, gap, 1.0), np.nan)


def sp_retention(before: float, after: float) -> float:
    """The learner's self-play after continual training over its self-play before (NaN if before is 0)."""
    return float(after) / float(before) if before else float("nan")


# ------------------------------------------------------------------------------------------------ across seeds
def bootstrap_ci(values, confidence: float = 0.95, reps: int = 2000, seed: int = 0) -> tuple[float, float, float]:
    """(mean, low, high) of float[S] per-seed values; percentile bootstrap of the mean, resampling seeds.

    Deterministic under ``seed``. One value gives (v, v, v); any NaN gives NaNs.
    """
    v = np.asarray(values, dtype=np.float64).reshape(-1)
    if v.size == 0:
        raise ValueError("bootstrap_ci needs at least one value")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    if np.isnan(v).any():
        return float("nan"), float("nan"), float("nan")
    mean = float(v.mean())
    if v.size == 1:
        return mean, mean, mean
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, v.size, size=(int(reps), v.size))
    stats = v[idx].mean(axis=1)
    alpha = (1.0 - confidence) / 2.0
    lo, hi = np.quantile(stats, [alpha, 1.0 - alpha])
    return mean, float(lo), float(hi)


def across_seeds(values, confidence: float = 0.95, reps: int = 2000, seed: int = 0) -> dict[str, np.ndarray]:
    """{"mean", "ci_low", "ci_high"}: each float64[...] for per-seed values float[S, ...] (bootstrap per entry)."""
    v = np.asarray(values, dtype=np.float64)
    if v.ndim < 1 or v.shape[0] < 1:
        raise ValueError(f"values must be float[S, ...] with S >= 1 seeds, got shape {v.shape}")
    flat = v.reshape(v.shape[0], -1)
    res = np.array([bootstrap_ci(flat[:, i], confidence, reps, seed) for i in range(flat.shape[1])])
    res = res.reshape((flat.shape[1], 3)) if flat.shape[1] else np.zeros((0, 3))
    shape = v.shape[1:]
    return {
        "mean": res[:, 0].reshape(shape),
        "ci_low": res[:, 1].reshape(shape),
        "ci_high": res[:, 2].reshape(shape),
    }


def sem(scores: Sequence[float] | np.ndarray) -> float:
    """Standard error of the mean of float[G] game scores as the paper's eval.py: ``std(ddof=0) / sqrt(G)``."""
    s = np.asarray(scores, dtype=np.float64).reshape(-1)
    return float(s.std() / np.sqrt(s.size)) if s.size else float("nan")
