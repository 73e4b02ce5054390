"""The paper's Table 1 and Table 2 built from run groups (pure: no I/O; :mod:`.render` turns them into text).

**Table 1** (LLL benchmark): one row per (task, method, optimizer), the zero-shot and few-shot ``A_T`` and
``F_T`` of the last checkpoint, /25 (0..1), then adaptation (mean over tasks) and SP retention (results.json's
``adaptation.mean`` and ``sp_retention``), mean ± half the 95% bootstrap CI over seeds. ``A_T`` is the final
average score ``A`` (mean over every partner, the paper's definition; ``a_metric="current"`` takes the score
with the last partner instead, the number ``results/Continual_training.ipynb`` prints); ``F_T`` is the final
forgetting ``F`` against the running maximum of the earlier tasks (the paper's code; ``forgetting=
"F_end_of_task"`` takes the end-of-task reference instead). Rows: Adam methods, then SGD methods, then the
others, multi-task (``MTL*``) last within each; best values in bold (highest A_T, lowest F_T) when there are
two rows or more.

**Adaptation per task** (``--tables adapt``): one row per group, the adaptation of each task t
(``(a_t,t - a_0,t) / (SP_t - a_0,t)``: the share of the gap between the learner's score with partner t before
any training and that partner's self-play that task t closed; results.json's ``adaptation.per_task``) and
their mean, then the score with partner t at the end of task t in points, mean ± half CI over seeds. Its notes
give, per task, the partners' scores with the untrained learner and their self-play (the mean over the groups'
seeds) when every group ran the same task.

**Table 2** (comparison with MARL methods): for each group, the learner before continual training and after
it (one before-row for consecutive groups whose initial learner scored the same on the same seeds, as the
R2D2 baselines do from one seeded initial network), in points (0..25) like the paper: SP (score with a copy
of itself), Intra-CP (mean over the agents of its own pool family among partners and held-out agents),
Inter-CP (mean over the held-out agents), each mean ± half CI, the after-row with its change ``(↑ d)`` /
``(↓ d)`` (difference of the seed means), and the paper's Limitations codes (:func:`~.grouping.limitations`).
A row names the task's learner (``ID (before; ER)``, ``ID + ER``) only when the runs' manifests say the learner
started from its weights (:func:`~.grouping.initial_loaded`); otherwise it names the method alone (``MyLearner
(before)``, ``MyLearner (after)``) and Intra-CP is undefined (the task learner's family says nothing about it).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from lh_bench.harness import metrics

from .grouping import EMPTY, NO_OPTIMIZER, RunGroup, Stat, final_stat, limitations, stat_of

UP, DOWN = "up", "down"


@dataclass(frozen=True)
class Column:
    """``title``: plain text, or a math expression with ``_`` subscripts when ``math`` (``A_T``);
    ``group``: a spanning header above it (``Zero-shot``); ``arrow``: ``up`` / ``down`` (better direction)."""

    key: str
    title: str
    group: str | None = None
    arrow: str | None = None
    math: bool = False
    numeric: bool = False
    wrap: str | None = None  # LaTeX: a paragraph column of this width (e.g. "6cm") for long labels


@dataclass(frozen=True)
class Text:
    text: str


@dataclass(frozen=True)
class Num:
    """A statistic to print with ``digits`` decimals; ``delta`` (after - before) printed as ``(↑ d)``."""

    stat: Stat
    digits: int = 2
    delta: float | None = None
    bold: bool = False


Cell = Text | Num


@dataclass
class Row:
    cells: dict[str, Cell]
    meta: dict = field(default_factory=dict)
    rule_above: bool = False  # a \midrule (a section break) before this row


@dataclass
class Table:
    name: str
    title: str
    caption: str
    columns: list[Column]
    rows: list[Row]
    notes: list[str] = field(default_factory=list)


# ------------------------------------------------------------------------------------------ helpers
def _opt_rank(opt: str) -> int:
    return {"Adam": 0, "SGD": 1}.get(opt, 2)


def order_groups(groups: Sequence[RunGroup]) -> list[RunGroup]:
    """Tasks in order of first appearance; within a task Adam, SGD, others; multi-task last; else input order."""
    task_pos: dict[tuple, int] = {}
    for g in groups:
        task_pos.setdefault((g.task, g.task_version, g.budget), len(task_pos))
    idx = {id(g): i for i, g in enumerate(groups)}
    return sorted(
        groups,
        key=lambda g: (
            task_pos[(g.task, g.task_version, g.budget)], _opt_rank(g.optimizer),
            g.method.upper().startswith("MTL"), idx[id(g)],
        ),
    )  # fmt: skip


def _many_tasks(groups: Sequence[RunGroup]) -> bool:
    return len({(g.task, g.task_version, g.budget) for g in groups}) > 1


def _section(prev: RunGroup | None, g: RunGroup) -> bool:
    if prev is None:
        return False
    if (prev.task, prev.task_version, prev.budget) != (g.task, g.task_version, g.budget):
        return True
    if _opt_rank(prev.optimizer) != _opt_rank(g.optimizer):
        return True
    return prev.method.upper().startswith("MTL") != g.method.upper().startswith("MTL")


def _seeds_text(g: RunGroup) -> str:
    out = str(g.n)
    if g.incomplete:
        out += f" (+{len(g.incomplete)} incomplete)"
    return out


def _method_cells(g: RunGroup) -> dict[str, Cell]:
    """The label cells of a method row: task, method, optimizer, seeds."""
    return {
        "task": Text(g.task_label),
        "method": Text(g.method),
        "optimizer": Text("" if g.optimizer == NO_OPTIMIZER else g.optimizer),
        "seeds": Text(_seeds_text(g)),
    }


def _mark_best(rows: list[Row], key: str, lower_better: bool) -> None:
    cand = [(r, r.cells[key]) for r in rows if isinstance(r.cells.get(key), Num) and r.cells[key].stat.mean is not None]
    if len(cand) < 2:
        return
    pick = min if lower_better else max
    best = pick(c.stat.mean for _, c in cand)
    for r, c in cand:
        if round(c.stat.mean, c.digits) == round(best, c.digits):
            r.cells[key] = Num(c.stat, c.digits, c.delta, bold=True)


# ------------------------------------------------------------------------------------------ Table 1
def table1(
    groups: Sequence[RunGroup],
    digits: int = 2,
    a_metric: str = "A",
    forgetting: str = "F",
    bold_best: bool = True,
) -> Table:
    """Table 1 (see the module docstring) of ``groups``."""
    if a_metric not in ("A", "current"):
        raise ValueError(f"a_metric must be 'A' or 'current', got {a_metric!r}")
    if forgetting not in ("F", "F_end_of_task"):
        raise ValueError(f"forgetting must be 'F' or 'F_end_of_task', got {forgetting!r}")
    groups = order_groups(groups)
    cols = [Column("task", "Task")] if _many_tasks(groups) else []
    cols += [Column("method", "Method"), Column("optimizer", "Optimizer"), Column("seeds", "Seeds")]
    for mode, head in (("zero_shot", "Zero-shot"), ("few_shot", "Few-shot")):
        cols.append(Column(f"{mode}.A_T", "A_T", head, UP, math=True, numeric=True))
        cols.append(Column(f"{mode}.F_T", "F_T", head, DOWN, math=True, numeric=True))
    cols.append(Column("adaptation", "Adapt.", None, UP, numeric=True))
    cols.append(Column("sp_retention", "SP ret.", None, UP, numeric=True))
    rows: list[Row] = []
    prev = None
    for g in groups:
        cells = _method_cells(g)
        for mode in ("zero_shot", "few_shot"):
            cells[f"{mode}.A_T"] = Num(final_stat(g, f"{mode}.{a_metric}"), digits)
            cells[f"{mode}.F_T"] = Num(final_stat(g, f"{mode}.{forgetting}"), digits)
        cells["adaptation"] = Num(final_stat(g, "adaptation.mean"), digits)
        cells["sp_retention"] = Num(final_stat(g, "sp_retention"), digits)
        meta = {"task": g.task, "budget": g.budget, "method": g.method, "optimizer": g.optimizer, "seeds": g.n}
        rows.append(Row(cells, meta, rule_above=_section(prev, g)))
        prev = g
    if bold_best:
        for tk in {(g.task, g.task_version, g.budget) for g in groups}:
            sub = [r for r, g in zip(rows, groups) if (g.task, g.task_version, g.budget) == tk]
            for mode in ("zero_shot", "few_shot"):
                _mark_best(sub, f"{mode}.A_T", lower_better=False)
                _mark_best(sub, f"{mode}.F_T", lower_better=True)
    tasks = ", ".join(sorted({g.task_label for g in groups}))
    a_text = "average score A over all partners" if a_metric == "A" else "score with the last partner"
    f_text = "running maximum of earlier tasks" if forgetting == "F" else "end-of-task score"
    caption = (
        f"Benchmarking LLL methods on {tasks}: final {a_text} (A_T, higher is better) and forgetting "
        f"(F_T, against the {f_text}; lower is better), zero-shot and few-shot, scores / 25; adaptation (the "
        "share of the gap to each partner's self-play that its task closed, mean over tasks) and SP retention "
        "(the learner's self-play after / before); mean ± half the 95% bootstrap CI over seeds."
    )
    return Table("table1", "Table 1: LLL benchmark", caption, cols, rows)


# ------------------------------------------------------------------------------------------ adaptation per task
def _adaptation_stat(g: RunGroup, key: str, t: int) -> Stat:
    """Across-seed Stat of ``adaptation[key][t]`` (EMPTY where a seed has no such task)."""
    vals = []
    for s in g.seeds:
        row = (s.get("adaptation") or {}).get(key) or []
        if t >= len(row):
            return EMPTY
        vals.append(row[t])
    return stat_of(vals)


def adaptation_table(groups: Sequence[RunGroup], digits: int = 2) -> Table:
    """Adaptation per task and the end-of-task scores (see the module docstring) of ``groups``."""
    groups = order_groups(groups)
    n_tasks = max((len(s.get("adaptation", {}).get("per_task") or []) for g in groups for s in g.seeds), default=0)
    cols = [Column("task", "Task")] if _many_tasks(groups) else []
    cols += [Column("method", "Method"), Column("optimizer", "Optimizer"), Column("seeds", "Seeds")]
    cols += [Column(f"adapt.{t}", str(t + 1), "Adapt.", UP, numeric=True) for t in range(n_tasks)]
    cols.append(Column("adapt.mean", "mean", "Adapt.", UP, numeric=True))
    cols += [Column(f"end.{t}", str(t + 1), "End (pts)", UP, numeric=True) for t in range(n_tasks)]
    rows: list[Row] = []
    prev = None
    for g in groups:
        cells = _method_cells(g)
        for t in range(n_tasks):
            cells[f"adapt.{t}"] = Num(_adaptation_stat(g, "per_task", t), digits)
            cells[f"end.{t}"] = Num(_adaptation_stat(g, "end_of_task", t), digits)
        cells["adapt.mean"] = Num(final_stat(g, "adaptation.mean"), digits)
        meta = {"task": g.task, "budget": g.budget, "method": g.method, "optimizer": g.optimizer, "seeds": g.n}
        rows.append(Row(cells, meta, rule_above=_section(prev, g)))
        prev = g
    notes = []
    if groups and len({(g.task, g.task_version) for g in groups}) == 1:
        seeds = [s for g in groups for s in g.seeds]
        for key, what in (
            ("before", "The untrained learner's score with partner t"),
            ("partner_sp", "Partner t's self-play"),
        ):
            rows_of = [(s.get("adaptation") or {}).get(key) or [] for s in seeds]
            if n_tasks and all(len(r) >= n_tasks for r in rows_of):
                per_task = [stat_of([r[t] for r in rows_of]).mean for t in range(n_tasks)]
                notes.append(f"{what}: " + ", ".join(f"{v:.2f}" for v in per_task) + " points.")
    tasks = ", ".join(sorted({g.task_label for g in groups}))
    caption = (
        f"Adaptation on {tasks}: for each task t, the share of the gap between the learner's score with partner t "
        "before any training and that partner's self-play that task t closed, their mean, and the score with "
        "partner t at the end of task t (points, 0..25); mean ± half the 95% bootstrap CI over seeds."
    )
    return Table("adaptation", "Adaptation per task", caption, cols, rows, notes)


# ------------------------------------------------------------------------------------------ Table 2
def _before_label(learner: str | None, labels: Sequence[str]) -> str:
    """``ID (before; ER, EWC)`` for learners that started from pool agent ``ID``, else ``ER, EWC (before)``."""
    return f"{learner} (before; {', '.join(labels)})" if learner else f"{', '.join(labels)} (before)"


CP_KEYS = (("sp", "SP"), ("intra_cp", "Intra-CP"), ("inter_cp", "Inter-CP"))


def _initial_learner(g: RunGroup, scale: float) -> tuple[tuple, str | None, dict, dict]:
    """(identity of the group's initial learner, its pool id or None, before- and after-stats in points)."""
    learner = g.learner if g.initial_loaded else None  # a pool id only when its weights were loaded
    before = {k: final_stat(g, f"learner_cp.before.{k}").scaled(scale) for k, _ in CP_KEYS}
    after = {k: final_stat(g, f"learner_cp.after.{k}").scaled(scale) for k, _ in CP_KEYS}
    if learner is None:  # the learner's own start: the task learner's family says nothing about it
        before["intra_cp"] = after["intra_cp"] = EMPTY
    ident = (g.task, g.task_version, g.budget, learner, tuple(g.seed_ids), limitations(g, "before"),
             tuple((k, before[k].values) for k, _ in CP_KEYS))  # fmt: skip
    return ident, learner, before, after


def table2(groups: Sequence[RunGroup], digits: int = 2) -> Table:
    """Table 2 (see the module docstring) of ``groups``: two rows each (before / after), in points."""
    groups = order_groups(groups)
    cols = [Column("task", "Task")] if _many_tasks(groups) else []
    cols += [Column("method", "Training method", wrap="6cm"), Column("seeds", "Seeds")]
    cols += [Column(k, title, arrow=UP, numeric=True) for k, title in CP_KEYS]
    cols.append(Column("limitations", "Limitations"))
    rows: list[Row] = []
    scale = metrics.MAX_SCORE
    starts = [_initial_learner(g, scale) for g in groups]
    # methods that start from the same learner (same seeds, same scores) sit together under one before-row, in
    # the order of each start's first method
    first = {}
    for j, (ident, *_) in enumerate(starts):
        first.setdefault(ident, j)
    order = sorted(range(len(groups)), key=lambda j: first[starts[j][0]])  # stable: method order kept within
    shared: tuple | None = None  # identity of the last before-row, and the labels it stands for
    for i, j in enumerate(order):
        g, (ident, learner, before, after) = groups[j], starts[j]
        entries = [("after", f"{learner} + {g.label}" if learner else f"{g.label} (after)", after)]
        if shared is not None and shared[0] == ident:
            # the same initial learner (same seeds, same scores) as the row above: one before-row for both
            shared[1].append(g.label)
            shared[2].cells["method"] = Text(_before_label(learner, shared[1]))
        else:
            entries.insert(0, ("before", _before_label(learner, [g.label]), before))
        for when, label, stats in entries:
            cells: dict[str, Cell] = {
                "task": Text(g.task_label),
                "method": Text(label),
                "seeds": Text(_seeds_text(g)),
                "limitations": Text(limitations(g, when)),
            }
            for k, _ in CP_KEYS:
                delta = None
                if when == "after" and stats[k].mean is not None and before[k].mean is not None:
                    delta = stats[k].mean - before[k].mean
                cells[k] = Num(stats[k], digits, delta)
            meta = {"task": g.task, "budget": g.budget, "method": g.method, "optimizer": g.optimizer, "when": when}
            row = Row(cells, meta, rule_above=(when == "before" and i > 0))
            rows.append(row)
            if when == "before":
                shared = (ident, [g.label], row)
    tasks = ", ".join(sorted({g.task_label for g in groups}))
    caption = (
        f"The learner on {tasks} before and after continual training: self-play (SP), cross-play with the agents "
        "of its own pool family (Intra-CP) and with the held-out agents (Inter-CP), in points (0..25), mean ± half "
        "the 95% bootstrap CI over seeds; (↑/↓ d) is the change after continual training. Limitations: C "
        "centralised training, GA greedy action shared, L true card labels, SYM game symmetries, P pre-trained "
        "partners in sequence, UP all pre-trained partners at once."
    )
    notes = []
    if any(g.initial_loaded and final_stat(g, "learner_cp.before.intra_cp").mean is None for g in groups):
        notes.append("Intra-CP is undefined (-) where no partner or held-out agent shares the learner's family.")
    if any(not g.initial_loaded for g in groups):
        notes.append("A row that names no pool agent is a learner that did not start from the task's learner's "
                     "weights (its run manifest's learner_init); its Intra-CP is undefined (-).")  # fmt: skip
    return Table("table2", "Table 2: the learner before / after continual training", caption, cols, rows, notes)
