"""The contents of ``results.json``: pure functions from the harness's per-seed state to the results dict.

:class:`SeedState` is what the continual loop records for one training seed (and what a checkpoint stores);
:class:`ResultsContext` is what the results need to know about the run (task, agent, budget, partners, groups).
:func:`run_results` turns the states of every seed into the ``results.json`` dict (schema
``harness/results_schema.json``): per seed the raw score rows, the online metrics (A, F, FT, current per checkpoint,
zero- and few-shot), GIS, the learner's SP / Intra-CP / Inter-CP before and after, and the final values; across the
complete seeds the mean and a 95% bootstrap CI of every final value. Metrics are divided by 25
(:mod:`lh_bench.harness.metrics`). Nothing here plays, trains or writes.
"""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from . import metrics
from .run_dir import json_safe

RESULTS_FORMAT = 1
FINAL_KEYS = ("A", "F", "F_end_of_task", "FT", "current")


def _score_rows() -> dict:
    return {"mean": [], "sem": [], "perfect_rate": []}


@dataclass
class SeedState:
    """Everything the continual loop has recorded for one training seed.

    ``next_task`` / ``next_epoch``: where training continues; ``counter``: the last checkpoint's index;
    ``checkpoints``: one dict per evaluation (index, task, partner, epoch, global_epoch, end_of_task);
    ``zero_shot`` / ``few_shot``: ``{"mean", "sem", "perfect_rate"}``, each a list (one row per checkpoint) of
    lists (one entry per evaluation agent: the partners, then the initial self); ``before``: the initial
    learner's row; ``held_out`` / ``held_out_seen``: ``{"before": row or None, "end_of_task": [{"task", **row}]}``
    (agents of unseen groups / of the learner's and the partners' groups); ``sp``: the
    learner's self-play ``{"before", "after"}`` in points; ``partner_sp``: each partner's score with a copy of
    itself (points, measured before training); ``train``: one dict per epoch (task, epoch, score, the learner's
    diagnostics).
    """

    seed: int
    complete: bool = False
    next_task: int = 0
    next_epoch: int = 0
    counter: int = 0
    checkpoints: list = field(default_factory=list)
    zero_shot: dict = field(default_factory=_score_rows)
    few_shot: dict = field(default_factory=_score_rows)
    before: dict | None = None
    held_out: dict = field(default_factory=lambda: {"before": None, "end_of_task": []})
    held_out_seen: dict = field(default_factory=lambda: {"before": None, "end_of_task": []})
    sp: dict = field(default_factory=lambda: {"before": None, "after": None})
    partner_sp: list | None = None
    train: list = field(default_factory=list)

    def to_dict(self) -> dict:
        """A deep copy as plain types (what a checkpoint stores)."""
        return copy.deepcopy(asdict(self))

    @classmethod
    def from_dict(cls, d: Mapping) -> SeedState:
        return cls(**copy.deepcopy(dict(d)))


@dataclass(frozen=True)
class ResultsContext:
    """What the results of a run need besides the seed states.

    ``groups``: agent id -> its pool family (None when unknown), for the learner's Intra-CP. ``code``: for each
    agent given as code other than lh-bench's own (the learner, partners, held-out agents), its source file and
    that file's sha256.
    """

    task: dict
    agent: str
    budget: dict
    seeds: tuple[int, ...]
    partners: tuple[str, ...]
    eval_agents: tuple[str, ...]
    held_out: tuple[str, ...]
    held_out_seen: tuple[str, ...]
    eval: dict
    few_shot: bool
    protocol: dict
    learner_id: str | None
    groups: Mapping[str, str | None]
    code: Mapping[str, Mapping[str, str | None]] = field(default_factory=dict)


def run_results(ctx: ResultsContext, states: Sequence[SeedState]) -> dict:
    """The ``results.json`` dict of a run whose seeds have the given states (complete or not)."""
    per_seed = [seed_results(ctx, st) for st in states]
    complete = [r for r in per_seed if r["complete"]]
    return {
        "format": RESULTS_FORMAT,
        "status": "complete" if len(complete) == len(ctx.seeds) else "running",
        "task": dict(ctx.task),
        "agent": ctx.agent,
        "budget": dict(ctx.budget),
        "seeds": [int(s) for s in ctx.seeds],
        "scale": metrics.MAX_SCORE,
        "partners": list(ctx.partners),
        "eval_agents": list(ctx.eval_agents),
        "held_out": list(ctx.held_out),
        "held_out_seen": list(ctx.held_out_seen),
        "eval": dict(ctx.eval),
        "protocol": dict(ctx.protocol),
        **({"code": {k: dict(v) for k, v in ctx.code.items()}} if ctx.code else {}),
        "per_seed": per_seed,
        "aggregate": aggregate(complete),
    }


def seed_results(ctx: ResultsContext, st: SeedState) -> dict:
    """Scores and metrics of one seed (metrics divided by 25)."""
    ck = st.checkpoints
    task_of = np.array([c["task"] for c in ck], dtype=np.int64)
    out: dict[str, Any] = {
        "seed": st.seed,
        "complete": bool(st.complete),
        "checkpoints": ck,
        "before": st.before,
        "zero_shot": {**st.zero_shot, "metrics": online(st.zero_shot["mean"], task_of)},
        "few_shot": None,
        "held_out": st.held_out,
        "held_out_seen": st.held_out_seen,
        "train": st.train,
    }
    if ctx.few_shot:
        out["few_shot"] = {**st.few_shot, "metrics": online(st.few_shot["mean"], task_of)}
    out["gis"] = gis(ctx.held_out, st.held_out)
    out["gis_seen"] = gis(ctx.held_out_seen, st.held_out_seen)
    out["learner_cp"] = learner_cp(ctx, st)
    out["adaptation"] = adaptation(ctx, st)
    out["final"] = final_values(out)
    return out


def online(rows: list, task_of: np.ndarray) -> dict:
    """A/F/FT/current per checkpoint, /25, for a score matrix given as rows (None entries when undefined)."""
    if not rows:
        return {"current": [], "A": [], "F": [], "F_end_of_task": [], "FT": []}
    a = np.asarray(rows, dtype=np.float64)
    out = metrics.online_metrics(a, task_of, "running_max", metrics.MAX_SCORE)
    out["F_end_of_task"] = metrics.forgetting(a, task_of, "end_of_task", metrics.MAX_SCORE)
    return json_safe({k: out[k] for k in ("current", "A", "F", "F_end_of_task", "FT")})


def gis(agents: Sequence[str], ho: dict) -> dict | None:
    """The mean score over ``agents`` (the held-out rows ``ho``) before training and at each task's end, and GIS
    (both variants); None without such agents."""
    if not agents or ho["before"] is None:
        return None
    m = [float(np.mean(ho["before"]["mean"]))] + [float(np.mean(r["mean"])) for r in ho["end_of_task"]]
    return {
        "held_out_mean": m,
        "intended": metrics.gis(m, "intended").tolist(),
        "full_convolution": metrics.gis(m, "full_convolution").tolist(),
    }


def learner_cp(ctx: ResultsContext, st: SeedState) -> dict:
    """The learner's SP, Intra-CP (over the partners and the held-out agents of both lists that are of its own
    group) and Inter-CP (over the held-out agents of unseen groups), before and after continual training, /25."""
    group = ctx.groups.get(ctx.learner_id or "")
    out: dict[str, Any] = {"group": group}
    for when in ("before", "after"):
        if when == "before":
            zs = st.before["mean"][:-1] if st.before else None
            ho = st.held_out["before"]["mean"] if st.held_out["before"] else None
            hs = st.held_out_seen["before"]["mean"] if st.held_out_seen["before"] else None
        else:
            last_task = len(ctx.partners) - 1
            zs = st.zero_shot["mean"][-1][:-1] if st.complete and st.zero_shot["mean"] else None
            ho, hs = (_last_row(rows, last_task) for rows in (st.held_out, st.held_out_seen))
        sp = st.sp[when]
        scores, same = [], []
        if zs is not None:
            scores += list(zs)
            same += [group is not None and ctx.groups.get(p) == group for p in ctx.partners]
        if ho is not None:
            scores += list(ho)
            same += [group is not None and ctx.groups.get(h) == group for h in ctx.held_out]
        if hs is not None:
            scores += list(hs)
            same += [group is not None and ctx.groups.get(h) == group for h in ctx.held_out_seen]
        out[when] = {
            "sp": None if sp is None else metrics.self_play_score(sp, metrics.MAX_SCORE),
            "intra_cp": metrics.learner_intra_cp(scores, same, metrics.MAX_SCORE) if scores else None,
            "inter_cp": metrics.learner_inter_cp(ho, metrics.MAX_SCORE) if ho is not None else None,
        }
    return json_safe(out)


def adaptation(ctx: ResultsContext, st: SeedState) -> dict:
    """Per task: the partner's self-play, the initial and the end-of-task zero-shot score with it, and the share
    of the gap closed (:func:`lh_bench.harness.metrics.adaptation`); the learner's SP retention."""
    n = len(ctx.partners)
    ends = [c["index"] - 1 for c in st.checkpoints if c["end_of_task"]]  # rows of the zero-shot matrix
    rows = st.zero_shot["mean"]
    end = [rows[ends[k]][k] if k < len(ends) and ends[k] < len(rows) else None for k in range(n)]
    before = st.before["mean"][:n] if st.before else [None] * n
    sp = list(st.partner_sp) if st.partner_sp is not None else [None] * n
    per_task = [None] * n
    for k in range(n):
        if None not in (end[k], before[k], sp[k]):
            per_task[k] = float(metrics.adaptation([end[k]], [before[k]], [sp[k]])[0])
    sp_b, sp_a = st.sp["before"], st.sp["after"]
    retention = metrics.sp_retention(sp_b, sp_a) if sp_b is not None and sp_a is not None else None
    return json_safe({"partner_sp": sp, "before": before, "end_of_task": end, "per_task": per_task,
                      "sp_retention": retention})  # fmt: skip


def _last_row(rows: dict, task: int) -> list | None:
    ends = [r for r in rows["end_of_task"] if r["task"] == task]
    return ends[-1]["mean"] if ends else None


def final_values(seed_res: dict) -> dict:
    """Last-checkpoint values of the online metrics (zero- and few-shot), GIS of the last task, learner CP."""
    out: dict[str, Any] = {}
    for mode in ("zero_shot", "few_shot"):
        block = seed_res.get(mode)
        if block is None:
            continue
        for key in FINAL_KEYS:
            vals = block["metrics"][key]
            out[f"{mode}.{key}"] = vals[-1] if vals else None
    g = seed_res.get("gis")
    out["gis.intended"] = g["intended"][-1] if g and g["intended"] else None
    out["gis.full_convolution"] = g["full_convolution"][-1] if g and g["full_convolution"] else None
    g = seed_res.get("gis_seen")
    out["gis_seen.intended"] = g["intended"][-1] if g and g["intended"] else None
    for when in ("before", "after"):
        for key in ("sp", "intra_cp", "inter_cp"):
            out[f"learner_cp.{when}.{key}"] = seed_res["learner_cp"][when][key]
    ad = seed_res.get("adaptation") or {}
    vals = [v for v in ad.get("per_task") or [] if v is not None and v == v]
    out["adaptation.mean"] = float(np.mean(vals)) if vals else None
    out["sp_retention"] = ad.get("sp_retention")
    return out


def aggregate(per_seed: Sequence[dict]) -> dict:
    """Across-seed mean and 95% bootstrap CI (seeded) of every final value, and of the GIS curve."""
    if not per_seed:
        return {"seeds": 0, "final": {}, "gis_intended": None}
    final = {}
    for key in per_seed[0]["final"]:
        vals = [r["final"][key] for r in per_seed]
        if any(v is None for v in vals):
            final[key] = {"values": vals, "mean": None, "ci_low": None, "ci_high": None}
            continue
        mean, lo, hi = metrics.bootstrap_ci(vals, seed=0)
        final[key] = {"values": vals, "mean": mean, "ci_low": lo, "ci_high": hi}
    curve = None
    if all(r["gis"] is not None for r in per_seed):
        curves = np.array([r["gis"]["intended"] for r in per_seed], dtype=np.float64)
        curve = {k: v.tolist() for k, v in metrics.across_seeds(curves, seed=0).items()}
    return json_safe({"seeds": len(per_seed), "final": final, "gis_intended": curve})
