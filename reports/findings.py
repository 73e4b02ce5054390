"""The paper's findings, each tested on a set of run groups: the paper's value, lh-bench's with its 95% CI over
seeds, and a verdict (pure: groups in, a :class:`~.tables.Table` out).

Every finding reduces to one statistic per seed (a *paired* statistic: methods are compared on the seeds they
share, the harness giving every method the same initial network, deals and seats for a seed) and the percentile
bootstrap CI of its mean over seeds (:func:`~lh_bench.harness.metrics.bootstrap_ci`). Verdicts:

- ``reproduced``: the CI lies wholly on the paper's side (a difference above 0, a value in the paper's range);
- ``contradicted``: the CI lies wholly on the other side (a direction finding only);
- ``not reproduced``: neither (the CI straddles the boundary, or a magnitude lies outside the paper's range);
- ``too few seeds``: fewer than :data:`MIN_SEEDS` shared seeds (the point value is still shown);
- ``untested``: the runs needed are not among those given (e.g. no SGD runs, no few-shot ablation; the replay
  ablation's ERFIFO and ERReward runs come from ``sweeps/ablation_replay_hard.yaml``).

The paper's numbers are from its Table 1 (hard task, 5 runs), Table 2 and Section 5's text. Scores are /25 unless
a row says points. ``FT`` is the code's average future score, which includes the initial-self column
(docs/paper-protocol.md).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from lh_bench.harness import metrics

from .grouping import RunGroup, Stat
from .tables import Column, Num, Row, Table, Text

MIN_SEEDS = 3
SEQUENTIAL = ("Naive", "EWC", "EWCOnline", "ER", "AGEM")  # every method but multi-task
REPRODUCED, CONTRADICTED, NOT_REPRODUCED, FEW_SEEDS, UNTESTED = (
    "reproduced", "contradicted", "not reproduced", "too few seeds", "untested",
)  # fmt: skip


@dataclass(frozen=True)
class Finding:
    """One tested finding: ``value`` the across-seed :class:`Stat` of its per-seed statistic (None: untested)."""

    claim: str
    paper: str
    statistic: str
    value: Stat | None
    verdict: str
    units: str = ""


class _Runs:
    """The groups of one task and budget, looked up by (method, optimizer), with per-seed values."""

    def __init__(self, groups: Sequence[RunGroup]):
        self.by = {(g.method, g.optimizer): g for g in groups}

    def has(self, *keys: tuple[str, str]) -> bool:
        return all(k in self.by for k in keys)

    def present(self, methods: Sequence[str], optimizer: str) -> list[tuple[str, str]]:
        return [(m, optimizer) for m in methods if (m, optimizer) in self.by]

    def values(self, key: tuple[str, str], fn: Callable[[dict], float]) -> dict[int, float]:
        return {int(s["seed"]): float(fn(s)) for s in self.by[key].seeds}


def _methods(n: int, kind: str = "") -> str:
    """'1 Adam method', '5 Adam methods': the count of methods a statistic averages over."""
    return f"{n} {kind + ' ' if kind else ''}method{'' if n == 1 else 's'}"


def _final(name: str) -> Callable[[dict], float]:
    return lambda s: s["final"][name]


def _paired(series: Sequence[dict[int, float]], combine: Callable[[np.ndarray], float]) -> np.ndarray:
    """float64[S]: ``combine`` of the methods' values (float[M]) on each seed they all have, in seed order."""
    common = sorted(set.intersection(*(set(v) for v in series))) if series else []
    return np.asarray([combine(np.asarray([v[s] for v in series], dtype=np.float64)) for s in common])


def _stat(per_seed: np.ndarray) -> Stat:
    mean, lo, hi = metrics.bootstrap_ci(per_seed, seed=0)
    std = float(per_seed.std(ddof=1)) if per_seed.size > 1 else 0.0
    return Stat(mean, lo, hi, int(per_seed.size), std, tuple(per_seed.tolist()))


def _direction(per_seed: np.ndarray, positive: bool = True) -> tuple[Stat, str]:
    """Verdict for "the statistic is above 0" (``positive``) or below 0."""
    st = _stat(per_seed)
    if st.n < MIN_SEEDS:
        return st, FEW_SEEDS
    lo, hi = (st.low, st.high) if positive else (-st.high, -st.low)
    return st, REPRODUCED if lo > 0 else CONTRADICTED if hi < 0 else NOT_REPRODUCED


def _in_range(per_seed: np.ndarray, low: float, high: float) -> tuple[Stat, str]:
    """Verdict for "the statistic lies in [low, high]": reproduced when its CI overlaps the range."""
    st = _stat(per_seed)
    if st.n < MIN_SEEDS:
        return st, FEW_SEEDS
    return st, REPRODUCED if st.high >= low and st.low <= high else NOT_REPRODUCED


def _untested(claim: str, paper: str, statistic: str, why: str) -> Finding:
    return Finding(claim, paper, f"{statistic} ({why})", None, UNTESTED)


def _best_by(runs: _Runs, target: tuple[str, str], rivals: Sequence[tuple[str, str]], key: str, lower: bool):
    """Per seed: target minus the best rival (``lower``: best = lowest, and the sign is flipped so that > 0
    means the target is best)."""
    series = [runs.values(target, _final(key))] + [runs.values(r, _final(key)) for r in rivals]
    if lower:
        return _paired(series, lambda v: float(v[1:].min() - v[0]))
    return _paired(series, lambda v: float(v[0] - v[1:].max()))


def _best_finding(
    runs: _Runs,
    claim: str,
    paper: str,
    target: tuple[str, str],
    rivals: Sequence[tuple[str, str]],
    key: str,
    lower: bool,
    statistic: str,
) -> Finding:
    """ "``target`` has the best ``final[key]``" (lowest when ``lower``) against ``rivals``, on shared seeds."""
    rivals = [k for k in rivals if k != target]
    if not (runs.has(target) and rivals):
        return _untested(claim, paper, statistic, f"needs {' '.join(target)} and a rival")
    v = _best_by(runs, target, rivals, key, lower=lower)
    count = f"{len(rivals)} rival" + ("s" if len(rivals) != 1 else "")
    return Finding(claim, paper, f"{statistic} ({count})", *_direction(v))


def _adam_minus_sgd(runs: _Runs, pairs: Sequence[str], key: str) -> np.ndarray:
    """Per seed: mean over ``pairs`` (method names with both optimizers) of ``final[key]`` with Adam minus SGD."""
    series = [runs.values((m, "Adam"), _final(key)) for m in pairs] + [
        runs.values((m, "SGD"), _final(key)) for m in pairs
    ]
    return _paired(series, lambda x: float(x[: len(pairs)].mean() - x[len(pairs) :].mean()))


def _ft_rise_and_fall(seed: dict) -> tuple[float, float]:
    """(mean rise of FT from a task's end to the next task's first checkpoint, mean change of FT from a task's
    first checkpoint to its end), over the tasks where FT covers at least one later partner."""
    ck = seed["checkpoints"]
    ft = seed["zero_shot"]["metrics"]["FT"]
    tasks = sorted({c["task"] for c in ck})
    first = {k: next(i for i, c in enumerate(ck) if c["task"] == k) for k in tasks}
    end = {k: max(i for i, c in enumerate(ck) if c["task"] == k) for k in tasks}
    usable = [k for k in tasks[:-1] if first[k] != end[k] and ft[first[k]] is not None and ft[end[k]] is not None]
    rise = [ft[first[k]] - ft[end[k - 1]] for k in usable if k - 1 in end and ft[end[k - 1]] is not None]
    fall = [ft[end[k]] - ft[first[k]] for k in usable]
    return (float(np.mean(rise)) if rise else float("nan"), float(np.mean(fall)) if fall else float("nan"))


def findings(groups: Sequence[RunGroup]) -> list[Finding]:
    """Every finding of the module docstring, tested on ``groups`` (of one task and budget)."""
    runs = _Runs(groups)
    out: list[Finding] = []
    adam = runs.present(SEQUENTIAL, "Adam")
    sgd = runs.present(SEQUENTIAL, "SGD")

    # 1. the level of A_T
    claim, paper = "LLL methods reach a zero-shot A_T of 0.38-0.55", "0.38-0.55 (10 methods)"
    seq = adam + sgd
    if seq:
        v = _paired([runs.values(k, _final("zero_shot.A")) for k in seq], lambda x: float(x.mean()))
        out.append(Finding(claim, paper, f"mean A_T of {_methods(len(seq))}", *_in_range(v, 0.38, 0.55)))
    else:
        out.append(_untested(claim, paper, "mean A_T", "no sequential runs"))

    # 2. self-play survives continual training
    claim, paper = "the learner keeps its self-play (SP falls 1.5-3 points)", "-2.98 (IQL+ER), -2.96 (MTL)"
    if runs.has(("ER", "Adam")):
        v = _paired(
            [runs.values(("ER", "Adam"), lambda s: (s["final"]["learner_cp.after.sp"]
                                                    - s["final"]["learner_cp.before.sp"]) * metrics.MAX_SCORE)],
            lambda x: float(x[0]),
        )  # fmt: skip
        out.append(Finding(claim, paper, "ER Adam: SP after - before (points)", *_in_range(v, -3.5, 0.0), "points"))
    else:
        out.append(_untested(claim, paper, "ER Adam SP change", "no ER Adam runs"))

    # 3. MTL is the upper bound; 4. ER forgets least among Adam methods (7 and 8 below)
    best = {
        3: ("multi-task Adam has the highest zero-shot A_T", "0.70 vs <= 0.55", ("MTL", "Adam"), seq,
            "zero_shot.A", False, "MTL Adam - best sequential A_T"),
        4: ("ER forgets least among the Adam methods", "F_T 0.26 vs 0.28-0.62", ("ER", "Adam"), adam,
            "zero_shot.F", True, "lowest other Adam F_T - ER's"),
        7: ("ER SGD forgets least of the sequential methods", "F_T 0.05 vs >= 0.11", ("ER", "SGD"), seq,
            "zero_shot.F", True, "lowest other F_T - ER SGD's"),
        8: ("online EWC Adam has the best sequential A_T", "0.55 vs <= 0.52", ("EWCOnline", "Adam"), seq,
            "zero_shot.A", False, "EWC online Adam - best other A_T"),
    }  # fmt: skip
    out += [_best_finding(runs, *best[3]), _best_finding(runs, *best[4])]

    # 5. few-shot beats zero-shot with Adam
    claim, paper = "few-shot A_T exceeds zero-shot A_T (Adam)", "+0.08 to +0.19"
    if adam:
        v = _paired(
            [runs.values(k, lambda s: s["final"]["few_shot.A"] - s["final"]["zero_shot.A"]) for k in adam],
            lambda x: float(x.mean()),
        )
        out.append(Finding(claim, paper, f"few - zero-shot A_T, mean of {_methods(len(adam), 'Adam')}", *_direction(v)))
    else:
        out.append(_untested(claim, paper, "few - zero-shot A_T", "no Adam runs"))

    # 6. SGD forgets less, Adam adapts more; 7. ER SGD forgets least of all
    pairs = [m for m, _ in adam if (m, "SGD") in runs.by]
    for claim, paper, key, what in (
        ("SGD forgets less than Adam", "F_T lower with SGD for all 5 methods", "zero_shot.F", "F_T"),
        ("Adam adapts more than SGD", "Adam's current score rises faster (Figure 3)", "adaptation.mean", "adaptation"),
    ):
        statistic = f"{what} Adam - SGD, mean of {_methods(len(pairs))}"
        if pairs:
            out.append(Finding(claim, paper, statistic, *_direction(_adam_minus_sgd(runs, pairs, key))))
        else:
            out.append(_untested(claim, paper, f"{what} Adam - SGD", "needs a method with both optimizers"))
    out.append(_best_finding(runs, *best[7]))

    # 8. online EWC has the best A_T
    out.append(_best_finding(runs, *best[8]))

    # 9. Intra-CP and Inter-CP rise
    for key, name, paper in (("intra_cp", "Intra-CP", "+7.06 (IQL+ER)"), ("inter_cp", "Inter-CP", "+8.09 (IQL+ER)")):
        claim = f"continual training raises the learner's {name}"
        if runs.has(("ER", "Adam")):
            after, before = f"learner_cp.after.{key}", f"learner_cp.before.{key}"
            vals = runs.values(
                ("ER", "Adam"),
                lambda s, a=after, b=before: (
                    (s["final"][a] - s["final"][b]) * metrics.MAX_SCORE
                    if s["final"].get(a) is not None and s["final"].get(b) is not None
                    else float("nan")
                ),
            )
            v = _paired([vals], lambda x: float(x[0]))
            if np.isnan(v).any():
                out.append(_untested(claim, paper, f"ER Adam {name} change", f"{name} undefined in these runs"))
            else:
                out.append(Finding(claim, paper, f"ER Adam: {name} after - before (points)", *_direction(v), "points"))
        else:
            out.append(_untested(claim, paper, f"ER Adam {name} change", "no ER Adam runs"))

    # 10. FT rises at a task's start, then falls
    claim, paper = "FT rises when a new partner starts, then falls", "Section 5, Figure 3 (last column)"
    if adam:
        rises = _paired([runs.values(k, lambda s: _ft_rise_and_fall(s)[0]) for k in adam], lambda x: float(x.mean()))
        falls = _paired([runs.values(k, lambda s: _ft_rise_and_fall(s)[1]) for k in adam], lambda x: float(x.mean()))
        if np.isnan(rises).any() or np.isnan(falls).any():
            out.append(_untested(claim, paper, "FT rise / fall", "needs two checkpoints per task"))
        else:
            st_r, v_r = _direction(rises)
            st_f, v_f = _direction(falls, positive=False)
            out.append(Finding(claim + " (rise)", paper, "FT first checkpoint - previous task's end", st_r, v_r))
            out.append(Finding(claim + " (fall)", paper, "FT task end - first checkpoint", st_f, v_f))
    else:
        out.append(_untested(claim, paper, "FT rise / fall", "no Adam runs"))

    # 11-12. ablations that need their own runs
    claim, paper = "50 few-shot updates help much more than 10", "Section 5 (ablation figure)"
    have = [k for k in adam if all({10, 50} <= set(s.get("few_shot_ablation", {})) for s in runs.by[k].seeds)]
    if have:
        v = _paired(
            [runs.values(k, lambda s: s["few_shot_ablation"][50] - s["few_shot_ablation"][10]) for k in have],
            lambda x: float(x.mean()),
        )
        out.append(Finding(claim, paper, f"few-shot A_T, 50 - 10 updates, mean of {_methods(len(have), 'Adam')}",
                           *_direction(v)))  # fmt: skip
    else:
        out.append(
            _untested(claim, paper, "few-shot A_T, 50 - 10 updates", "needs lh-bench fewshot RUN --updates 10 50")
        )
    claim, paper = "prioritised ER beats FIFO and Reward replay", "Section 5 (ablation)"
    rivals = runs.present(("ERFIFO", "ERReward"), "Adam")
    out.append(_best_finding(runs, claim, paper, ("ER", "Adam"), rivals, "zero_shot.A", False,
                             "ER A_T - best of ERFIFO / ERReward (sweeps/ablation_replay_hard.yaml)"))  # fmt: skip
    return out


def findings_table(groups: Sequence[RunGroup], digits: int = 3) -> list[Table]:
    """One findings table per (task, budget) among ``groups``."""
    by_task: dict[tuple, list[RunGroup]] = {}
    for g in groups:
        by_task.setdefault((g.task, g.task_version, g.budget), []).append(g)
    cols = [
        Column("claim", "Finding of the paper"),
        Column("paper", "Paper"),
        Column("statistic", "Statistic (per seed)"),
        Column("value", "lh-bench", numeric=True),
        Column("seeds", "Seeds"),
        Column("verdict", "Verdict"),
    ]
    tables = []
    for (task, _version, budget), gs in by_task.items():
        rows = []
        for f in findings(gs):
            cells = {
                "claim": Text(f.claim),
                "paper": Text(f.paper),
                "statistic": Text(f.statistic),
                "value": Num(f.value, digits) if f.value is not None else Text("-"),
                "seeds": Text(str(f.value.n) if f.value is not None else "-"),
                "verdict": Text(f.verdict),
            }
            rows.append(Row(cells, {"task": task, "budget": budget}))
        caption = (
            f"The paper's findings on {gs[0].task_label}: each statistic per seed (methods paired on shared seeds), "
            f"its mean ± half the 95% bootstrap CI over seeds; reproduced / contradicted when the CI lies wholly on "
            f"the paper's / the other side, not reproduced otherwise; a verdict needs {MIN_SEEDS} seeds or more. "
            "Scores /25 unless the statistic says points."
        )
        tables.append(Table(f"findings:{task}:{budget}", "Findings of the paper", caption, cols, rows))
    return tables
