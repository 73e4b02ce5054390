"""Score-regression checks: a NEW set of runs against a BASELINE, seed-variance aware (pure; see docs/reports.md).

Both sides are grouped like the reports (:func:`~.grouping.group_runs`); groups are matched by (task, version,
budget, method, optimizer) -- or, when each side holds exactly one group, those two are compared whatever their
names. For every matched group and every metric (a ``final`` key, /25 units; default :data:`DEFAULT_METRICS`):

- ``b`` / ``n``: the baseline / new mean over seeds; ``se_b``, ``se_n``: their standard errors over seeds,
  ``std(ddof=1) / sqrt(S)`` (0 for a single seed, whose variance cannot be estimated);
- tolerance ``tol = max(abs_tol, k * sqrt(se_b**2 + se_n**2))`` (defaults ``abs_tol = 0.02``, i.e. half a point,
  and ``k = 2``; ``abs_tol`` may be set per metric);
- ``gain = n - b`` for higher-is-better metrics, ``b - n`` for forgetting (``F``, ``F_end_of_task``);
- **regressed** if ``gain < -tol``; **improved** if ``gain > tol`` (a failure too with ``two_sided``, reported as
  **changed**: the baseline check uses it so that a silent change of scores fails until the baseline is
  regenerated); **ok** otherwise. A metric defined in the baseline and undefined (None) in NEW is **missing**
  (a failure, counted apart from the regressions); a baseline group with no NEW counterpart is **missing** too.

Runs of different tasks (id, version) or budgets are not comparable: when each side holds one group and they
differ there, :func:`compare_groups` refuses (``LhBenchError``, exit 2) unless ``force`` (then a note says what
was compared with what).

``exact`` additionally compares every per-seed number that the scores consist of -- seed list, zero-shot and
few-shot score matrices, the before row, the held-out rows and every ``final`` value -- within ``exact_tol``
(default 1e-9), and fails on the first differences (up to 20 listed). Training diagnostics (``train``) are
never compared.
"""

from __future__ import annotations

import fnmatch
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from lh_bench.errors import LhBenchError

from .grouping import RunGroup, Stat, final_keys, final_stat
from .tolerance import (
    DEFAULT_EXACT_TOL,
    DEFAULT_METRICS,
    FAILING,
    Tolerance,
    lower_is_better,
)


@dataclass
class MetricCheck:
    group: str
    metric: str
    base: Stat
    new: Stat
    delta: float | None
    tol: float | None
    status: str  # ok, improved, regressed, changed, missing, n/a, new


@dataclass
class Comparison:
    checks: list[MetricCheck] = field(default_factory=list)
    exact_diffs: list[str] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    missing_groups: list[str] = field(default_factory=list)

    @property
    def failed(self) -> bool:
        return bool(self.missing_groups or self.exact_diffs or any(c.status in FAILING for c in self.checks))

    @property
    def failures(self) -> list[MetricCheck]:
        return [c for c in self.checks if c.status in FAILING]

    @property
    def missing_metrics(self) -> list[MetricCheck]:
        """The failing checks of metrics the baseline has and NEW does not."""
        return [c for c in self.checks if c.status == "missing"]


def check_metric(base: Stat, new: Stat, abs_tol: float, k: float, lower_better: bool, two_sided: bool = False):
    """(status, delta = new - base or None, tol or None) for one metric (the rule of the module docstring)."""
    if base.mean is None:
        return ("n/a" if new.mean is None else "new"), None, None
    if new.mean is None:
        return "missing", None, None
    se_b, se_n = base.sem or 0.0, new.sem or 0.0
    tol = max(float(abs_tol), float(k) * math.sqrt(se_b**2 + se_n**2))
    delta = new.mean - base.mean
    gain = -delta if lower_better else delta
    if gain < -tol:
        return "regressed", delta, tol
    if gain > tol:
        return ("changed" if two_sided else "improved"), delta, tol
    return "ok", delta, tol


def select_metrics(patterns: Sequence[str] | None, available: Sequence[str]) -> list[str]:
    """Metric keys from names / fnmatch patterns (``all`` = every available key); default :data:`DEFAULT_METRICS`."""
    if not patterns:
        return list(DEFAULT_METRICS)
    out: list[str] = []
    for p in patterns:
        hits = list(available) if p == "all" else [m for m in available if fnmatch.fnmatchcase(m, p)] or [p]
        out += [m for m in hits if m not in out]
    return out


def match_groups(new: Sequence[RunGroup], base: Sequence[RunGroup]):
    """[(base group, new group or None)], plus the new groups without a baseline."""
    if len(new) == 1 and len(base) == 1:
        return [(base[0], new[0])], []
    by_key = {g.key: g for g in new}
    pairs = [(b, by_key.pop(b.key, None)) for b in base]
    return pairs, list(by_key.values())


def _name(g: RunGroup) -> str:
    return f"{g.label} @ {g.task} ({g.budget})"


def compare_groups(
    new: Sequence[RunGroup],
    base: Sequence[RunGroup],
    metrics: Sequence[str] | None = None,
    tolerance: Tolerance | None = None,
    two_sided: bool = False,
    exact: bool = False,
    exact_tol: float = DEFAULT_EXACT_TOL,
    force: bool = False,
) -> Comparison:
    """Compare ``new`` against ``base`` (see the module docstring)."""
    tol = tolerance or Tolerance()
    out = Comparison()
    pairs, extra = match_groups(new, base)
    for g in extra:
        out.notes.append(f"{_name(g)}: not in the baseline (not compared)")
    keys = select_metrics(metrics, final_keys(list(new) + list(base)))
    for b, n in pairs:
        if n is None:
            out.missing_groups.append(_name(b))
            continue
        if n.key[:3] != b.key[:3] and not force:
            raise LhBenchError(
                f"NEW is {_name(n)} (task {n.task} v{n.task_version}), BASELINE {_name(b)} (task {b.task} "
                f"v{b.task_version}): runs of different tasks or budgets; --force compares them anyway", 2
            )  # fmt: skip
        if n.key != b.key:
            out.notes.append(f"comparing {_name(n)} against {_name(b)}")
        if n.incomplete:
            out.notes.append(f"{_name(n)}: incomplete seeds {n.incomplete} left out")
        for m in keys:
            bs, ns = final_stat(b, m), final_stat(n, m)
            status, delta, t = check_metric(bs, ns, tol.abs_for(m), tol.k, lower_is_better(m), two_sided)
            out.checks.append(MetricCheck(_name(b), m, bs, ns, delta, t, status))
        if exact:
            out.exact_diffs += [f"{_name(b)}: {d}" for d in exact_differences(n, b, exact_tol)]
    return out


# ------------------------------------------------------------------------------------------ exact
def _walk(a, b, path: str, tol: float, out: list[str], limit: int) -> None:
    if len(out) >= limit:
        return
    if isinstance(a, Mapping) and isinstance(b, Mapping):
        for k in sorted(set(a) | set(b), key=str):
            if k not in a or k not in b:
                out.append(f"{path}.{k}: present on one side only")
                continue
            _walk(a[k], b[k], f"{path}.{k}", tol, out, limit)
        return
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} != {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            _walk(x, y, f"{path}[{i}]", tol, out, limit)
        return
    if isinstance(a, bool) or isinstance(b, bool) or not isinstance(a, (int, float)) or not isinstance(b, (int, float)):
        if a != b:
            out.append(f"{path}: {a!r} != {b!r}")
        return
    if not (abs(float(a) - float(b)) <= tol):
        out.append(f"{path}: {a!r} != {b!r}")


EXACT_FIELDS = ("before", "zero_shot", "few_shot", "held_out", "gis", "learner_cp", "final", "checkpoints")


def exact_differences(new: RunGroup, base: RunGroup, tol: float = DEFAULT_EXACT_TOL, limit: int = 20) -> list[str]:
    """Per-seed differences of the score fields (:data:`EXACT_FIELDS`) beyond ``tol``; [] when identical."""
    if new.seed_ids != base.seed_ids:
        return [f"seeds {new.seed_ids} != baseline seeds {base.seed_ids}"]
    out: list[str] = []
    for sn, sb in zip(new.seeds, base.seeds):
        for f in EXACT_FIELDS:
            _walk(sn.get(f), sb.get(f), f"seed {sn['seed']}: {f}", tol, out, limit)
    return out


# ------------------------------------------------------------------------------------------ text
def _stat_text(s: Stat, digits: int = 4) -> str:
    if s.mean is None:
        return "-" if s.n == 0 else f"- (n={s.n})"
    se = s.sem or 0.0
    return f"{s.mean:.{digits}f} ± {se:.{digits}f} (n={s.n})"


def render_comparison(cmp: Comparison, show: str = "all") -> str:
    """A readable diff table (``show="failures"`` lists only failing metrics), then notes and a verdict."""
    from tabulate import tabulate

    rows = []
    for c in cmp.checks:
        if show == "failures" and c.status not in FAILING:
            continue
        arrow = "lower" if lower_is_better(c.metric) else "higher"
        rows.append(
            [
                c.group, f"{c.metric} ({arrow} better)", _stat_text(c.base), _stat_text(c.new),
                "" if c.delta is None else f"{c.delta:+.4f}", "" if c.tol is None else f"{c.tol:.4f}",
                c.status.upper() if c.status in FAILING else c.status,
            ]
        )  # fmt: skip
    head = ["run", "metric", "baseline mean ± se", "new mean ± se", "delta", "tolerance", "status"]
    parts = [tabulate(rows, headers=head, tablefmt="simple", disable_numparse=True)] if rows else []
    for g in cmp.missing_groups:
        parts.append(f"MISSING: {g} is in the baseline but not in the new runs")
    if cmp.exact_diffs:
        parts.append("EXACT: per-seed scores differ from the baseline:")
        parts += [f"  {d}" for d in cmp.exact_diffs]
    parts += [f"note: {n}" for n in cmp.notes]
    n_fail = len(cmp.failures) + len(cmp.missing_groups) + (1 if cmp.exact_diffs else 0)
    n_missing = len(cmp.missing_metrics)
    beyond = len(cmp.failures) - n_missing
    what = [f"{beyond} metric(s) beyond tolerance"] if beyond or not n_missing else []
    what += [f"{n_missing} metric(s) missing in NEW"] if n_missing else []
    what += ["missing runs"] if cmp.missing_groups else []
    what += ["exact differences"] if cmp.exact_diffs else []
    verdict = (
        f"FAIL: {n_fail} problem(s) ({', '.join(what)})"
        if cmp.failed
        else f"PASS: {len(cmp.checks)} metric check(s) within tolerance"
    )
    parts.append(verdict)
    return "\n".join(parts) + "\n"
