"""Aggregate scores across seeds and partners with the ``rliable`` library (Agarwal et al., NeurIPS 2021).

Each method (a :class:`~.grouping.RunGroup`) gives a score matrix float64[S, T]: S seeds ("runs") by T partners
("tasks"), every entry in 0..1 (Hanabi points / 25 or adaptation). :data:`SCORES` names what an entry is:

- ``final``: the zero-shot score with partner j after the last task, ``a_{T,j} / 25`` (the entries whose mean is
  A_T);
- ``final_few_shot``: the same after the few-shot round;
- ``end_of_task``: the score with partner t at the end of its own task, ``a_{t,t} / 25`` (plasticity);
- ``adaptation``: the share of the gap to partner t's self-play that task t closed (results.json's
  ``adaptation.per_task``; may be negative or above 1).

:func:`aggregate_table` gives, per method, the interquartile mean (IQM), mean, median and optimality gap (the
mean shortfall below 1) with 95% stratified-bootstrap confidence intervals (resampling seeds within each
partner); :func:`improvement_table` the probability of improvement P(X > Y) of every method over every other
on the same task; :func:`performance_profiles` the fraction of (seed, partner) entries above each threshold
tau, with CIs, for a figure. With 5 seeds and 5 partners a matrix has 25 entries: the IQM is the mean of the
middle 13 of them (``scipy.stats.trim_mean`` with 25% cut drops 6 from each end).

``rliable`` is an optional extra (``pip install -e '.[rliable]'``): rliable 1.2.0 pins ``arch < 8`` and arch 7
does not import under pandas 3, so the extra pins ``pandas < 3``. Functions that need it raise
:class:`~lh_bench.errors.LhBenchError` with that instruction when it is missing. The score matrices themselves
(:func:`score_matrix`) need only NumPy.
"""

from __future__ import annotations

import warnings
from collections.abc import Sequence
from contextlib import contextmanager

import numpy as np

from lh_bench.errors import LhBenchError
from lh_bench.harness import metrics

from .grouping import NO_OPTIMIZER, RunGroup, Stat
from .tables import UP, Column, Num, Row, Table, Text, order_groups

SCORES = ("final", "final_few_shot", "end_of_task", "adaptation")
#: (key, title, rliable aggregate function name, higher is better)
AGGREGATES = (
    ("iqm", "IQM", "aggregate_iqm", True),
    ("mean", "Mean", "aggregate_mean", True),
    ("median", "Median", "aggregate_median", True),
    ("optimality_gap", "Optimality gap", "aggregate_optimality_gap", False),
)
INSTALL_HINT = (
    "the rliable aggregates need the rliable library: pip install -e '.[rliable]' (it pins pandas<3; docs/reports.md)"
)


def _rliable():
    """(rliable.library, rliable.metrics), or LhBenchError naming the extra to install."""
    try:
        from rliable import library
        from rliable import metrics as rl_metrics
    except Exception as exc:  # ImportError, or arch failing to import under an incompatible pandas
        raise LhBenchError(f"{INSTALL_HINT}; import failed: {type(exc).__name__}: {exc}".splitlines()[0], 2) from None
    return library, rl_metrics


@contextmanager
def _quiet():
    """arch warns on every bootstrap that ``random_state`` is deprecated (rliable 1.2.0 still passes it)."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", category=FutureWarning, module=r"arch\..*")
        yield


def score_matrix(group: RunGroup, scores: str = "final") -> np.ndarray:
    """float64[S, T]: one row per complete seed of ``group`` (in seed order), one column per partner (task
    order), the entries named by ``scores`` (one of :data:`SCORES`; see the module docstring)."""
    if scores not in SCORES:
        raise ValueError(f"scores must be one of {', '.join(SCORES)}, got {scores!r}")
    T = len(group.partners)
    rows = []
    for s in group.seeds:
        if scores in ("final", "final_few_shot"):
            mode = "zero_shot" if scores == "final" else "few_shot"
            block = s.get(mode) or {}
            means = block.get("mean") or []
            if not means:
                raise LhBenchError(f"{group.label} on {group.task}, seed {s['seed']}: no {mode} scores", 2)
            row = np.asarray(means[-1][:T], dtype=np.float64) / metrics.MAX_SCORE
        elif scores == "end_of_task":
            row = np.asarray(s["adaptation"]["end_of_task"], dtype=np.float64) / metrics.MAX_SCORE
        else:
            row = np.asarray(s["adaptation"]["per_task"], dtype=np.float64)
        if row.shape != (T,) or not np.isfinite(row).all():
            raise LhBenchError(
                f"{group.label} on {group.task}, seed {s['seed']}: {scores} scores are not {T} finite numbers", 2
            )
        rows.append(row)
    return np.asarray(rows, dtype=np.float64).reshape(len(rows), T)


def _by_task(groups: Sequence[RunGroup]) -> dict[tuple, list[RunGroup]]:
    out: dict[tuple, list[RunGroup]] = {}
    for g in order_groups(groups):
        out.setdefault((g.task, g.task_version, g.budget), []).append(g)
    return out


def _stat(point: float, interval: np.ndarray, n: int) -> Stat:
    return Stat(float(point), float(interval[0]), float(interval[1]), n, None)


def aggregate_table(
    groups: Sequence[RunGroup], scores: str = "final", reps: int = 2000, seed: int = 0, digits: int = 3
) -> Table:
    """IQM, mean, median and optimality gap of each method's :func:`score_matrix`, each with its 95%
    stratified-bootstrap CI (``reps`` resamples, NumPy ``RandomState(seed)``)."""
    library, rl_metrics = _rliable()
    by_task = _by_task(groups)
    many = len(by_task) > 1
    cols = [Column("task", "Task")] if many else []
    cols += [Column("method", "Method"), Column("optimizer", "Optimizer"), Column("seeds", "Seeds")]
    cols += [Column(key, title, None, UP if up else "down", numeric=True) for key, title, _, up in AGGREGATES]
    funcs = [getattr(rl_metrics, name) for _, _, name, _ in AGGREGATES]

    def aggregate(x: np.ndarray) -> np.ndarray:
        return np.array([f(x) for f in funcs])

    rows: list[Row] = []
    for (task, _version, budget), members in by_task.items():
        mats = {g.label: score_matrix(g, scores) for g in members}
        with _quiet():
            points, intervals = library.get_interval_estimates(
                mats, aggregate, reps=reps, random_state=np.random.RandomState(seed)
            )
        for i, g in enumerate(members):
            cells = {
                "task": Text(g.task_label),
                "method": Text(g.method),
                "optimizer": Text("" if g.optimizer == NO_OPTIMIZER else g.optimizer),
                "seeds": Text(str(g.n)),
            }
            for k, (key, *_rest) in enumerate(AGGREGATES):
                cells[key] = Num(_stat(points[g.label][k], intervals[g.label][:, k], g.n), digits)
            meta = {"task": task, "budget": budget, "method": g.method, "optimizer": g.optimizer, "seeds": g.n}
            rows.append(Row(cells, meta, rule_above=many and i == 0 and bool(rows)))
    caption = (
        f"rliable aggregates of the {describe(scores)} over seeds x partners: interquartile mean, mean, median "
        "and optimality gap (mean shortfall below 1; lower is better), each ± half its 95% stratified-bootstrap "
        f"CI ({reps} resamples of the seeds within each partner)."
    )
    return Table("rliable", "Aggregate scores (rliable)", caption, cols, rows)


def improvement_table(
    groups: Sequence[RunGroup], scores: str = "final", reps: int = 2000, seed: int = 0, digits: int = 2
) -> list[Table]:
    """One table per task: P(row method's entry > column method's entry) for a random partner, from
    rliable's probability of improvement (a Mann-Whitney statistic per partner, averaged over partners), ±
    half its 95% stratified-bootstrap CI. The diagonal is empty."""
    library, rl_metrics = _rliable()
    out = []
    for (task, _version, budget), members in _by_task(groups).items():
        if len(members) < 2:
            continue
        mats = {g.label: score_matrix(g, scores) for g in members}
        pairs = {f"{x.label},{y.label}": (mats[x.label], mats[y.label]) for x in members for y in members if x is not y}
        with _quiet():
            points, intervals = library.get_interval_estimates(
                pairs, rl_metrics.probability_of_improvement, reps=reps, random_state=np.random.RandomState(seed)
            )
        cols = [Column("method", "P(row > column)")] + [
            Column(f"vs:{g.label}", g.label, None, UP, numeric=True) for g in members
        ]
        rows = []
        for x in members:
            cells = {"method": Text(x.label)}
            for y in members:
                key = f"{x.label},{y.label}"
                cells[f"vs:{y.label}"] = (
                    Text("") if x is y else Num(_stat(points[key], np.ravel(intervals[key]), min(x.n, y.n)), digits)
                )
            rows.append(Row(cells, {"task": task, "budget": budget, "method": x.method, "optimizer": x.optimizer}))
        caption = (
            f"Probability of improvement on {members[0].task_label}, {describe(scores)}: the chance that the row "
            "method beats the column method on a random partner (0.5: no difference), ± half its 95% "
            f"stratified-bootstrap CI ({reps} resamples)."
        )
        out.append(Table(f"improvement:{task}:{budget}", "Probability of improvement (rliable)", caption, cols, rows))
    return out


def performance_profiles(
    groups: Sequence[RunGroup], taus: np.ndarray, scores: str = "final", reps: int = 2000, seed: int = 0
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """``{label: (profile float64[K], ci float64[2, K])}``: the fraction of a method's (seed, partner) entries
    above each threshold of ``taus`` float[K], with its 95% stratified-bootstrap band. Labels carry the task
    when the groups span several."""
    library, _ = _rliable()
    by_task = _by_task(groups)
    many = len(by_task) > 1
    mats = {}
    for members in by_task.values():
        for g in members:
            mats[f"{g.label} ({g.task_label})" if many else g.label] = score_matrix(g, scores)
    tau = np.asarray(taus, dtype=np.float64)

    def profile(x: np.ndarray) -> np.ndarray:  # rliable's score distribution (create_performance_profile's)
        return library.score_distributions(x, tau)

    with _quiet():
        profiles, cis = library.get_interval_estimates(
            mats, profile, reps=reps, random_state=np.random.RandomState(seed)
        )
    return {k: (np.asarray(profiles[k], dtype=np.float64), np.asarray(cis[k], dtype=np.float64)) for k in mats}


def describe(scores: str) -> str:
    """What an entry of :func:`score_matrix` is, in words (for captions and axis labels)."""
    return {
        "final": "final zero-shot score with each partner (/25)",
        "final_few_shot": "final few-shot score with each partner (/25)",
        "end_of_task": "score with each partner at the end of its task (/25)",
        "adaptation": "adaptation per task",
    }[scores]
