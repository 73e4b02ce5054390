"""The tolerances of the score-regression check (:mod:`lh_bench.reports.compare`), in a module light enough for
the command line's parser to read its defaults."""

from __future__ import annotations

import fnmatch
from collections.abc import Mapping
from dataclasses import dataclass, field

DEFAULT_METRICS = (
    "zero_shot.A", "zero_shot.F", "zero_shot.FT", "zero_shot.current",
    "few_shot.A", "few_shot.F", "few_shot.FT", "few_shot.current",
    "gis.intended", "learner_cp.after.sp", "learner_cp.after.intra_cp", "learner_cp.after.inter_cp",
)  # fmt: skip
DEFAULT_ABS_TOL = 0.02
DEFAULT_K = 2.0
DEFAULT_EXACT_TOL = 1e-9
FAILING = ("regressed", "missing", "changed")


def lower_is_better(metric: str) -> bool:
    """Forgetting metrics (``*.F``, ``*.F_end_of_task``) are better when lower; everything else when higher."""
    return metric.rsplit(".", 1)[-1] in ("F", "F_end_of_task")


@dataclass(frozen=True)
class Tolerance:
    """``abs_tol`` for every metric unless ``per_metric`` names it (exact key or fnmatch pattern); ``k`` standard
    errors."""

    abs_tol: float = DEFAULT_ABS_TOL
    k: float = DEFAULT_K
    per_metric: Mapping[str, float] = field(default_factory=dict)

    def abs_for(self, metric: str) -> float:
        if metric in self.per_metric:
            return float(self.per_metric[metric])
        for pat, v in self.per_metric.items():
            if fnmatch.fnmatchcase(metric, pat):
                return float(v)
        return float(self.abs_tol)
