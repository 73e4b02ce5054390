"""Grouping runs into methods and summarising them over seeds (pure: dicts in, dataclasses / arrays out).

A **method** is the learner's class name (the part of ``--agent MODULE:CLASS`` after the colon) and its
**optimizer**: the ``cl.optimizer`` the learner recorded in the run manifest (``learner_init``; the R2D2
baselines do), else ``SGD`` when the class name ends in ``SGD``, else ``-``. A trailing ``SGD`` is dropped from
the name when the optimizer is SGD, so ``ERSGD`` is the row (``ER``, ``SGD``) like the paper's "ER SGD".

Runs are grouped by (task id, task version, budget name, method, optimizer). Within a group every run must
have the same partners, evaluation agents, held-out agents, budget values and evaluation games/seed (else
``LhBenchError``); their complete seeds are pooled (a seed present twice must hold the same results; it is kept
once). Incomplete seeds are left out and counted in :attr:`RunGroup.incomplete`.

Across seeds: :func:`final_stat` (mean and the 95% percentile-bootstrap CI of :func:`lh_bench.harness.metrics.
bootstrap_ci`, seed 0, 2000 resamples, exactly as the harness's ``aggregate``) and :func:`curve` (the same per
checkpoint through :func:`~lh_bench.harness.metrics.across_seeds`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lh_bench.errors import LhBenchError
from lh_bench.harness import metrics

from .results_io import LoadedRun

INITIAL_SELF = "initial_self"
OPTIMIZER_NAMES = {"adam": "Adam", "sgd": "SGD"}
NO_OPTIMIZER = "-"


# ------------------------------------------------------------------------------------------ method names
def _optimizer_from_manifest(manifest: Mapping) -> str | None:
    inits = manifest.get("learner_init") if isinstance(manifest, Mapping) else None
    if not isinstance(inits, Mapping):
        return None
    for info in inits.values():
        if not isinstance(info, Mapping):
            continue
        cl = info.get("cl") if isinstance(info.get("cl"), Mapping) else {}
        opt = cl.get("optimizer", info.get("optimizer"))
        if isinstance(opt, str) and opt:
            return opt
    return None


def method_of(agent: str, manifest: Mapping | None = None) -> tuple[str, str]:
    """(method, optimizer) of a learner spec ``MODULE:CLASS`` / ``FILE.py:CLASS`` (see the module docstring); a run
    given learner arguments (the manifest's ``learner_args``) or made at a point of a sweep's ``set`` grid (the
    manifest's ``sweep_set``) is its own method, ``MLPLearner[hidden=32]``, ``Naive[updates_per_epoch=90]``."""
    cls = agent.rpartition(":")[2] or agent
    opt = _optimizer_from_manifest(manifest or {})
    if opt is None and cls.endswith("SGD") and len(cls) > 3:
        opt = "sgd"
    suffix = _variant_suffix(manifest or {})
    if opt is None:
        return cls + suffix, NO_OPTIMIZER
    shown = OPTIMIZER_NAMES.get(opt.lower(), opt)
    if shown == "SGD" and cls.endswith("SGD") and len(cls) > 3:
        cls = cls[:-3]
    return cls + suffix, shown


def _variant_suffix(manifest: Mapping) -> str:
    """``[k=v,...]``: the run's learner arguments, then its sweep's ``set`` point (``budget.`` dropped); the
    ``--set`` overrides of a single run do not rename it."""
    if not isinstance(manifest, Mapping):
        return ""
    args = manifest.get("learner_args")
    parts = [f"{k}={v}" for k, v in sorted(args.items())] if isinstance(args, Mapping) else []
    point = manifest.get("sweep_set")
    if isinstance(point, Mapping):
        parts += [f"{k.removeprefix('budget.')}={v}" for k, v in sorted(point.items())]
    return f"[{','.join(parts)}]" if parts else ""


def initial_loaded(manifest: Mapping | None) -> bool:
    """Whether a run's learner started from the task's learner: every seed's ``learner_init`` in the manifest
    has ``source`` "pool" or "weights" (and no ``initial: ignored``); a run that records nothing did not."""
    inits = manifest.get("learner_init") if isinstance(manifest, Mapping) else None
    if not isinstance(inits, Mapping) or not inits:
        return False
    return all(
        isinstance(i, Mapping) and i.get("source") in ("pool", "weights") and i.get("initial") != "ignored"
        for i in inits.values()
    )


def learner_id_of(spec: Mapping | None) -> str | None:
    """The task's learner id from a resolved spec (``learner: ID`` or ``learner: {id: ID, ...}``)."""
    learner = (spec or {}).get("learner")
    if isinstance(learner, str):
        return learner
    if isinstance(learner, Mapping):
        lid = learner.get("id")
        return str(lid) if lid else None
    return None


# ------------------------------------------------------------------------------------------ groups
@dataclass
class RunGroup:
    """The complete seeds of one (task, budget, method, optimizer); ``seeds``: per-seed results sorted by seed.

    ``learner`` is the task's learner id; ``initial_loaded`` is true when every run's manifest says the learner
    started from that learner's weights (:func:`initial_loaded`)."""

    task: str
    task_version: int
    budget: str
    method: str
    optimizer: str
    agent: str
    learner: str | None
    learner_group: str | None
    partners: list[str]
    eval_agents: list[str]
    held_out: list[str]
    initial_loaded: bool = False
    seeds: list[dict] = field(default_factory=list)
    incomplete: list[int] = field(default_factory=list)
    sources: list[str] = field(default_factory=list)

    @property
    def key(self) -> tuple[str, int, str, str, str]:
        return (self.task, self.task_version, self.budget, self.method, self.optimizer)

    @property
    def label(self) -> str:
        """``method optimizer`` (just ``method`` without an optimizer), e.g. ``ER Adam``."""
        return self.method if self.optimizer == NO_OPTIMIZER else f"{self.method} {self.optimizer}"

    @property
    def task_label(self) -> str:
        return f"{self.task} ({self.budget})"

    @property
    def n(self) -> int:
        return len(self.seeds)

    @property
    def seed_ids(self) -> list[int]:
        return [int(s["seed"]) for s in self.seeds]


def _identity(res: Mapping) -> dict:
    """What every run of one group must share."""
    budget = dict(res["budget"])
    return {
        "partners": list(res["partners"]),
        "eval_agents": list(res["eval_agents"]),
        "held_out": list(res["held_out"]),
        "budget": budget,
        "eval": dict(res["eval"]),
        "task source": res["task"].get("source_sha256"),
    }


def group_runs(runs: Iterable[LoadedRun]) -> list[RunGroup]:
    """Group runs by (task, version, budget, method, optimizer), in order of first appearance."""
    groups: dict[tuple, RunGroup] = {}
    idents: dict[tuple, dict] = {}
    for run in runs:
        res = run.results
        method, opt = method_of(res["agent"], run.manifest)
        key = (res["task"]["id"], int(res["task"]["version"]), res["budget"]["name"], method, opt)
        ident = _identity(res)
        if key not in groups:
            first = next((s for s in res["per_seed"]), None)
            groups[key] = RunGroup(
                task=key[0], task_version=key[1], budget=key[2], method=method, optimizer=opt, agent=res["agent"],
                learner=learner_id_of(run.spec), learner_group=(first or {}).get("learner_cp", {}).get("group"),
                partners=ident["partners"], eval_agents=ident["eval_agents"], held_out=ident["held_out"],
                initial_loaded=initial_loaded(run.manifest),
            )  # fmt: skip
            idents[key] = ident
        g = groups[key]
        for name, value in ident.items():
            ref = idents[key][name]
            if name == "task source" and (value is None or ref is None):
                continue
            if value != ref:
                raise LhBenchError(
                    f"{run.path}: runs of {g.label} on task {g.task} ({g.budget}) differ in {name} "
                    f"({ref!r} in {g.sources[0]}, {value!r} here); they cannot be pooled",
                    2,
                )
        if g.learner is None:
            g.learner = learner_id_of(run.spec)
        g.initial_loaded = g.initial_loaded and initial_loaded(run.manifest)
        g.sources.append(str(run.path))
        have = {int(s["seed"]): s for s in g.seeds}
        for s in res["per_seed"]:
            seed = int(s["seed"])
            if not s["complete"]:
                if seed not in have and seed not in g.incomplete:
                    g.incomplete.append(seed)
                continue
            if seed in have:
                if _canon(have[seed]) != _canon(s):
                    raise LhBenchError(
                        f"{run.path}: seed {seed} of {g.label} on task {g.task} also appears in an earlier run "
                        "with different results; give each seed once",
                        2,
                    )
                continue
            if seed in g.incomplete:
                g.incomplete.remove(seed)
            if seed in run.few_shot_ablation:
                s = {**s, "few_shot_ablation": run.few_shot_ablation[seed]}
            g.seeds.append(s)
            have[seed] = s
    for g in groups.values():
        g.seeds.sort(key=lambda s: int(s["seed"]))
    return list(groups.values())


def _canon(seed_result: Mapping) -> str:
    """Comparable form of a seed's results (training diagnostics left out: they may differ in the last bits)."""
    return json.dumps({k: v for k, v in seed_result.items() if k not in ("train", "few_shot_ablation")}, sort_keys=True)


# ------------------------------------------------------------------------------------------ statistics
@dataclass(frozen=True)
class Stat:
    """Across-seed summary of one value: ``mean``, 95% bootstrap CI ``[low, high]`` (None where undefined), the
    number of seeds ``n`` and the sample standard deviation ``std`` (ddof 1; 0 for one seed)."""

    mean: float | None
    low: float | None
    high: float | None
    n: int
    std: float | None
    values: tuple = ()

    @property
    def half_width(self) -> float | None:
        """(high - low) / 2, what the tables print after the ``±``."""
        if self.low is None or self.high is None:
            return None
        return (self.high - self.low) / 2.0

    @property
    def sem(self) -> float | None:
        """Standard error of the mean over seeds, std / sqrt(n) (0 for one seed)."""
        if self.std is None or self.n == 0:
            return None
        return self.std / math.sqrt(self.n)

    def scaled(self, factor: float) -> Stat:
        def f(x):
            return None if x is None else x * factor

        return Stat(f(self.mean), f(self.low), f(self.high), self.n, f(self.std), tuple(f(v) for v in self.values))


EMPTY = Stat(None, None, None, 0, None)


def stat_of(values: Sequence[float | None]) -> Stat:
    """:class:`Stat` of per-seed values float[S]; undefined (None) if S == 0 or any value is None / NaN."""
    vals = list(values)
    if not vals:
        return EMPTY
    if any(v is None or (isinstance(v, float) and math.isnan(v)) for v in vals):
        return Stat(None, None, None, len(vals), None, tuple(vals))
    arr = np.asarray(vals, dtype=np.float64)
    mean, lo, hi = metrics.bootstrap_ci(arr, seed=0)
    std = float(arr.std(ddof=1)) if arr.size > 1 else 0.0
    return Stat(mean, lo, hi, int(arr.size), std, tuple(float(v) for v in arr))


def final_stat(group: RunGroup, key: str) -> Stat:
    """Across-seed :class:`Stat` of ``final[key]`` (e.g. ``zero_shot.A``, ``learner_cp.after.sp``), /25 units."""
    vals = []
    for s in group.seeds:
        if key not in s["final"]:
            return Stat(None, None, None, group.n, None)
        vals.append(s["final"][key])
    return stat_of(vals)


def final_keys(groups: Sequence[RunGroup]) -> list[str]:
    """Every ``final`` key of every group, in first-seen order."""
    out: list[str] = []
    for g in groups:
        for s in g.seeds:
            for k in s["final"]:
                if k not in out:
                    out.append(k)
    return out


def _nan(x) -> float:
    return float("nan") if x is None else float(x)


def checkpoint_epochs(group: RunGroup) -> np.ndarray:
    """int64[C]: global epoch of every checkpoint (the same for every seed of a group, else LhBenchError)."""
    if not group.seeds:
        return np.zeros(0, dtype=np.int64)
    ref = [c["global_epoch"] for c in group.seeds[0]["checkpoints"]]
    for s in group.seeds[1:]:
        if [c["global_epoch"] for c in s["checkpoints"]] != ref:
            raise LhBenchError(f"{group.label} on {group.task}: seeds have different checkpoint schedules", 2)
    return np.asarray(ref, dtype=np.int64)


def task_boundaries(group: RunGroup) -> list[float]:
    """Global epochs between tasks (for dashed lines in plots): ``k * epochs_per_task + 0.5`` for k = 1..T-1."""
    if not group.seeds:
        return []
    ck = group.seeds[0]["checkpoints"]
    out = []
    for a, b in zip(ck, ck[1:]):
        if b["task"] != a["task"]:
            out.append(a["global_epoch"] + 0.5)
    return out


def curve(group: RunGroup, mode: str, metric: str) -> dict[str, np.ndarray]:
    """{"x": int64[C] global epochs, "values": float64[S, C], "mean"/"ci_low"/"ci_high": float64[C]} of the online
    metric ``metric`` (current, A, F, F_end_of_task, FT; /25) of ``mode`` (zero_shot, few_shot). NaN = undefined."""
    x = checkpoint_epochs(group)
    rows = []
    for s in group.seeds:
        block = s.get(mode)
        if block is None:
            return {"x": x, "values": np.zeros((0, x.size)), **_nan_summary(x.size)}
        rows.append([_nan(v) for v in block["metrics"][metric]])
    vals = np.asarray(rows, dtype=np.float64).reshape(len(rows), x.size)
    if vals.shape[0] == 0:
        return {"x": x, "values": vals, **_nan_summary(x.size)}
    return {"x": x, "values": vals, **metrics.across_seeds(vals, seed=0)}


def _nan_summary(c: int) -> dict[str, np.ndarray]:
    return {k: np.full(c, np.nan) for k in ("mean", "ci_low", "ci_high")}


def gis_curve(group: RunGroup, variant: str = "intended") -> dict[str, np.ndarray] | None:
    """{"t": int64[T] (1..T), "values": float64[S, T], "mean"/"ci_low"/"ci_high"} of GIS per task (/25), None when
    a seed has no GIS (no held-out agents). ``variant="full_convolution"`` gives t = 0..T (the notebook's curve)."""
    if not group.seeds or any(s["gis"] is None for s in group.seeds):
        return None
    rows = [[_nan(v) for v in s["gis"][variant]] for s in group.seeds]
    vals = np.asarray(rows, dtype=np.float64)
    start = 1 if variant == "intended" else 0
    t = np.arange(start, start + vals.shape[1], dtype=np.int64)
    return {"t": t, "values": vals, **metrics.across_seeds(vals, seed=0)}


def cp_rows(group: RunGroup) -> dict[str, Any]:
    """Mean over seeds of the learner's scores in points (Figure 2 panels):

    - ``eval_agents`` str[N+1] (partners then ``initial_self``), ``before`` float64[N+1] (the initial learner),
      ``after`` float64[N+1] (last zero-shot checkpoint);
    - ``held_out`` str[H], ``held_out_before`` / ``held_out_after`` float64[H] (after = end of the last task),
      None when there are no held-out agents.
    """
    S = group.n
    out: dict[str, Any] = {"eval_agents": list(group.eval_agents), "held_out": list(group.held_out)}
    if S == 0:
        return {**out, "before": None, "after": None, "held_out_before": None, "held_out_after": None}
    out["before"] = np.mean([s["before"]["mean"] for s in group.seeds], axis=0)
    out["after"] = np.mean([s["zero_shot"]["mean"][-1] for s in group.seeds], axis=0)
    if group.held_out and all(s["held_out"]["before"] is not None for s in group.seeds):
        out["held_out_before"] = np.mean([s["held_out"]["before"]["mean"] for s in group.seeds], axis=0)
        out["held_out_after"] = np.mean([s["held_out"]["end_of_task"][-1]["mean"] for s in group.seeds], axis=0)
    else:
        out["held_out_before"] = out["held_out_after"] = None
    return out


# ------------------------------------------------------------------------------------------ Table 2 limitations
#: The paper's Table 2 codes: C centralised training, GA greedy action shared (SAD), L true card labels (AUX),
#: SYM game symmetries (OP), P pre-trained partners in sequence, UP all pre-trained partners at once.
LIMITATION_CODES = ("C", "GA", "L", "SYM", "P", "UP")


def pretraining_limitations(learner_group: str | None, learner_id: str | None = None) -> list[str]:
    """Codes implied by how the learner was pre-trained, read from its pool family / id (``sad`` -> C + GA,
    ``vdn`` -> C, ``aux`` -> L, ``op`` -> SYM; IQL and rule-based learners none)."""
    text = " ".join(x for x in (learner_group, learner_id) if x).lower().replace("-", "_")
    tokens = set(text.replace("+", "_").replace(" ", "_").split("_"))
    codes = []
    if "sad" in tokens or "vdn" in tokens:
        codes.append("C")
    if "sad" in tokens:
        codes.append("GA")
    if "aux" in tokens:
        codes.append("L")
    if "op" in tokens:
        codes.append("SYM")
    return codes


def limitations(group: RunGroup, when: str) -> str:
    """The Limitations cell for the learner ``before`` / ``after`` continual training ("-" for none): the
    pre-training codes, plus UP after training for a multi-task learner (class name starting with MTL) or P for
    any other continual learner."""
    codes = pretraining_limitations(group.learner_group, group.learner)
    if when == "after":
        codes.append("UP" if group.method.upper().startswith("MTL") else "P")
    return " + ".join(codes) if codes else "-"
