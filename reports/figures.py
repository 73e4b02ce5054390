"""The paper's figures from run groups (matplotlib through its Agg canvas; no pyplot, no global backend change).

Each figure is written as ``STEM.png`` and ``STEM.pdf`` in the output folder, per task (``SLUG`` = task id and
budget):

- ``online_SLUG`` (Figure 3): a zero-shot and a few-shot row, and four panels each -- current score, average
  score A, forgetting F, average future score FT (/25) -- against the global epoch of every checkpoint; one line
  per method (mean over seeds) with its 95% bootstrap band, task boundaries dashed.
- ``gis_SLUG`` (Figure 4b): GIS after each task (intended definition, /25), mean and 95% CI per method.
- ``cp_SLUG_METHOD`` (Figure 2): the learner's scores (points, mean over seeds) before (top) and after (bottom)
  continual training, with its partners and its initial self, (A) / (D), and with the held-out agents, (C) /
  (E); (B) the partners' cross-play among themselves, from the shipped pool matrix when it holds them all.
- ``train_SLUG_METHOD``: training over epochs, one panel per value of the seeds' ``train`` records (the epoch's
  training score and each diagnostic the learner's ``train`` returned: losses, ...), mean over seeds with the
  range of the seeds, task boundaries dashed (at most :data:`MAX_TRAIN_PANELS` panels).
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from lh_bench.errors import LhBenchError

from .grouping import INITIAL_SELF, RunGroup, checkpoint_epochs, cp_rows, curve, gis_curve, task_boundaries

PANELS = (("current", "current score ↑"), ("A", "average score A ↑"), ("F", "forgetting F ↓"),
          ("FT", "average future score FT ↑"))  # fmt: skip
MODES = (("zero_shot", "zero-shot"), ("few_shot", "few-shot"))
FORMATS = ("png", "pdf")
MAX_TRAIN_PANELS = 8


def _mpl():
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise LhBenchError("figures need matplotlib (pip install 'lh-bench[plot]')", 2) from exc
    return Figure, FigureCanvasAgg


def slug(text: str) -> str:
    """A file-name-safe version of ``text`` (letters, digits, ``.``, ``-``, ``_``)."""
    s = re.sub(r"[^A-Za-z0-9._-]+", "-", str(text)).strip("-.")
    return s or "x"


def _save(fig, out_dir: Path, stem: str, formats: Sequence[str] = FORMATS) -> list[Path]:
    out_dir.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in formats:
        p = out_dir / f"{stem}.{ext}"
        fig.savefig(p, dpi=110)
        paths.append(p)
    return paths


def smooth(y: np.ndarray, window: int) -> np.ndarray:
    """Trailing moving average of float[C] over ``window`` points (NaN-aware; 1 = unchanged)."""
    y = np.asarray(y, dtype=np.float64)
    if window <= 1 or y.size == 0:
        return y
    out = np.full_like(y, np.nan)
    for i in range(y.size):
        w = y[max(0, i - window + 1) : i + 1]
        w = w[~np.isnan(w)]
        if w.size:
            out[i] = w.mean()
    return out


def _by_task(groups: Sequence[RunGroup]) -> dict[tuple, list[RunGroup]]:
    out: dict[tuple, list[RunGroup]] = {}
    for g in groups:
        if g.n:
            out.setdefault((g.task, g.task_version, g.budget), []).append(g)
    return out


def _colors(n: int):
    _mpl()
    import matplotlib

    cmap = matplotlib.colormaps["tab10" if n <= 10 else "tab20"]
    return [cmap(i % cmap.N) for i in range(n)]


# ------------------------------------------------------------------------------------------ Figure 3
def plot_online(groups: Sequence[RunGroup], out_dir: Path, stem: str, smooth_window: int = 1) -> list[Path]:
    """The 2 x 4 panels of Figure 3 for groups of one task; returns the files written."""
    Figure, Canvas = _mpl()
    fig = Figure(figsize=(16, 7.2))
    Canvas(fig)
    axes = fig.subplots(2, 4, squeeze=False)
    colors = _colors(len(groups))
    from matplotlib.ticker import MaxNLocator

    bounds = task_boundaries(groups[0]) if groups else []
    xs = [checkpoint_epochs(g) for g in groups]
    xs = [x for x in xs if x.size]
    xr = (min(int(x.min()) for x in xs) - 0.5, max(int(x.max()) for x in xs) + 0.5) if xs else None
    for r, (mode, mode_title) in enumerate(MODES):
        for c, (metric, title) in enumerate(PANELS):
            ax = axes[r][c]
            for g, color in zip(groups, colors):
                cur = curve(g, mode, metric)
                if cur["values"].shape[0] == 0:
                    continue
                x = cur["x"]
                m, lo, hi = (smooth(cur[k], smooth_window) for k in ("mean", "ci_low", "ci_high"))
                ax.plot(x, m, color=color, marker="o", markersize=3, linewidth=1.5, label=g.label)
                if g.n > 1:
                    ax.fill_between(x, lo, hi, color=color, alpha=0.2, linewidth=0)
            for b in bounds:
                ax.axvline(b, color="grey", linestyle="--", linewidth=0.8)
            if xr is not None:
                ax.set_xlim(xr)
            ax.xaxis.set_major_locator(MaxNLocator(integer=True))
            ax.set_title(f"{mode_title}: {title}", fontsize=10)
            ax.set_xlabel("epoch")
            if c == 0:
                ax.set_ylabel("score / 25")
            ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    if handles:
        fig.legend(handles, labels, loc="lower center", ncol=min(len(labels), 8), frameon=False)
    g0 = groups[0] if groups else None
    if g0 is not None:
        fig.suptitle(
            f"{g0.task} ({g0.budget}): zero-shot (top) and few-shot (bottom); {seeds_text(groups)}", fontsize=11
        )
    fig.tight_layout(rect=(0, 0.06, 1, 0.95))
    return _save(fig, out_dir, stem)


def seeds_text(groups: Sequence[RunGroup]) -> str:
    """``"2 seeds each"``, or the most common count with the groups that differ: ``"1 seed each, Naive Adam 2"``."""
    from collections import Counter

    common, _ = Counter(g.n for g in groups).most_common(1)[0]
    text = f"{common} seed{'s' if common != 1 else ''} each"
    others = [f"{g.label} {g.n}" for g in groups if g.n != common]
    return ", ".join([text, *others])


# ------------------------------------------------------------------------------------------ GIS
def plot_gis(groups: Sequence[RunGroup], out_dir: Path, stem: str) -> list[Path]:
    """GIS (intended, /25) after each task, one line per method with 95% CI error bars; [] if none has GIS."""
    curves = [(g, gis_curve(g)) for g in groups]
    curves = [(g, c) for g, c in curves if c is not None]
    if not curves:
        return []
    Figure, Canvas = _mpl()
    fig = Figure(figsize=(7, 4.5))
    Canvas(fig)
    ax = fig.add_subplot(1, 1, 1)
    colors = _colors(len(curves))
    n = len(curves)
    for i, ((g, c), color) in enumerate(zip(curves, colors)):
        dx = (i - (n - 1) / 2) * 0.06  # spread overlapping error bars a little
        err = np.vstack([c["mean"] - c["ci_low"], c["ci_high"] - c["mean"]])
        ax.errorbar(c["t"] + dx, c["mean"], yerr=err, color=color, marker="o", capsize=3, label=f"{g.label} (n={g.n})")
    ax.axhline(0.0, color="black", linewidth=0.8)
    ax.set_xticks(curves[0][1]["t"])
    ax.set_xlabel("after task")
    ax.set_ylabel("GIS (held-out mean - before) / 25")
    g0 = curves[0][0]
    ax.set_title(f"GIS with {len(g0.held_out)} held-out agents: {g0.task} ({g0.budget})", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return _save(fig, out_dir, stem)


# ------------------------------------------------------------------------------------------ Figure 2
def partner_cp(partners: Sequence[str], cp=None) -> np.ndarray | None:
    """float64[N, N] cross-play among ``partners`` (rows = partner i, columns = partner j) from ``cp`` (a
    :class:`~lh_bench.harness.pool.crossplay.CPMatrix`; default the shipped pool matrix), None if it lacks one."""
    if cp is None:
        try:
            from lh_bench.harness.pool.crossplay import load_default_cp

            cp = load_default_cp()
        except Exception:
            return None
    if not all(p in cp.ids for p in partners):
        return None
    return cp.sub(list(partners)).mean


def _strip(ax, values, labels, title, fig, vmax=25.0):
    vals = np.asarray(values, dtype=np.float64).reshape(1, -1)
    im = ax.imshow(vals, cmap="viridis", vmin=0.0, vmax=vmax, aspect="equal")
    for j, v in enumerate(vals[0]):
        ax.text(j, 0, f"{v:.1f}", ha="center", va="center", color="white" if v < vmax * 0.6 else "black", fontsize=8)
    ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right", fontsize=7)
    ax.set_yticks([0], ["learner"], fontsize=8)
    ax.set_title(title, fontsize=9)
    return im


def _matrix(ax, M, labels, title, vmax=25.0):
    im = ax.imshow(M, cmap="viridis", vmin=0.0, vmax=vmax)
    for i in range(M.shape[0]):
        for j in range(M.shape[1]):
            v = M[i, j]
            ax.text(j, i, f"{v:.1f}", ha="center", va="center", color="white" if v < vmax * 0.6 else "black",
                    fontsize=7)  # fmt: skip
    ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(labels)), labels, fontsize=7)
    ax.set_title(title, fontsize=9)
    return im


def plot_cp(group: RunGroup, out_dir: Path, stem: str, cp=None) -> list[Path]:
    """Figure 2 panels (A)-(E) for one group (see the module docstring); [] when it has no complete seed."""
    rows = cp_rows(group)
    if rows["before"] is None:
        return []
    Figure, Canvas = _mpl()
    fig = Figure(figsize=(13, 6.5), layout="constrained")
    Canvas(fig)
    axes = fig.subplots(2, 3, squeeze=False)
    ev = [("initial self" if a == INITIAL_SELF else a) for a in rows["eval_agents"]]
    ev_after = [("original learner" if a == INITIAL_SELF else a) for a in rows["eval_agents"]]
    im = _strip(axes[0][0], rows["before"], ev, "(A) before: learner with its partners", fig)
    Mp = partner_cp(group.partners, cp)
    if Mp is not None:
        _matrix(axes[0][1], Mp, group.partners, "(B) partners' cross-play (pool matrix)")
    else:
        axes[0][1].axis("off")
        axes[0][1].text(0.5, 0.5, "(B) partners' cross-play:\nnot in the shipped pool matrix", ha="center",
                        va="center", fontsize=9)  # fmt: skip
    _strip(axes[1][0], rows["after"], ev_after, "(D) after: learner with its partners", fig)
    axes[1][1].axis("off")
    if rows["held_out_before"] is not None:
        _strip(axes[0][2], rows["held_out_before"], group.held_out, "(C) before: learner with held-out agents", fig)
        _strip(axes[1][2], rows["held_out_after"], group.held_out, "(E) after: learner with held-out agents", fig)
        hb, ha = float(np.mean(rows["held_out_before"])), float(np.mean(rows["held_out_after"]))
        summary = f"held-out mean {hb:.2f} -> {ha:.2f}"
    else:
        for ax in (axes[0][2], axes[1][2]):
            ax.axis("off")
            ax.text(0.5, 0.5, "no held-out agents", ha="center", va="center", fontsize=9)
        summary = ""
    pb, pa = float(np.mean(rows["before"][:-1])), float(np.mean(rows["after"][:-1]))
    axes[1][1].text(
        0.5, 0.5,
        f"{group.label}\n{group.task} ({group.budget}), {group.n} seed(s)\n\npartners' mean {pb:.2f} -> {pa:.2f}\n"
        f"{summary}\n(points, mean over seeds)",
        ha="center", va="center", fontsize=9,
    )  # fmt: skip
    fig.colorbar(im, ax=axes.ravel().tolist(), shrink=0.6, label="mean score (points)")
    fig.suptitle(f"Cross-play before (top) and after (bottom) continual training: {group.label}", fontsize=11)
    return _save(fig, out_dir, stem)


# ------------------------------------------------------------------------------------------ all
def training_curves(group: RunGroup) -> dict[str, np.ndarray]:
    """Value name -> float[S, E]: each complete seed's ``train`` records (epoch order), for the names every seed
    has at every epoch (``score`` first); the seeds are cut to the shortest record."""
    records = [s.get("train") or [] for s in group.seeds]
    if not records or not all(records):
        return {}
    n = min(len(r) for r in records)
    names = [k for k in records[0][0] if k not in ("task", "epoch")]
    out = {}
    for name in sorted(names, key=lambda k: (k != "score", k)):
        try:
            vals = np.array([[float(e[name]) for e in r[:n]] for r in records], dtype=np.float64)
        except (KeyError, TypeError, ValueError):
            continue
        out[name] = vals
    return out


def plot_training(group: RunGroup, out_dir: Path, stem: str, smooth_window: int = 1) -> list[Path]:
    """Training score and diagnostics against the epoch (see the module docstring); [] without records."""
    curves = dict(list(training_curves(group).items())[:MAX_TRAIN_PANELS])
    if not curves:
        return []
    Figure, Canvas = _mpl()
    cols = min(4, len(curves))
    rows = -(-len(curves) // cols)
    fig = Figure(figsize=(4 * cols, 3.2 * rows))
    Canvas(fig)
    axes = fig.subplots(rows, cols, squeeze=False)
    tasks = [e["task"] for e in (group.seeds[0].get("train") or [])]
    bounds = [i + 0.5 for i in range(1, len(tasks)) if tasks[i] != tasks[i - 1]]
    for ax, (name, vals) in zip(axes.flat, curves.items()):
        x = np.arange(1, vals.shape[1] + 1)
        ax.plot(x, smooth(vals.mean(axis=0), smooth_window), linewidth=1.5)
        if vals.shape[0] > 1:
            ax.fill_between(x, vals.min(axis=0), vals.max(axis=0), alpha=0.2, linewidth=0)
        for b in bounds:
            ax.axvline(b, color="grey", linestyle="--", linewidth=0.8)
        ax.set_title("training score (points)" if name == "score" else name, fontsize=10)
        ax.set_xlabel("epoch")
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(curves) :]:
        ax.set_visible(False)
    fig.suptitle(f"{group.label} on {group.task} ({group.budget}): training, {group.n} seed(s)", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    return _save(fig, out_dir, stem)


def write_figures(groups: Sequence[RunGroup], out_dir: str | Path, smooth_window: int = 1, cp=None) -> list[Path]:
    """Every figure of the module docstring for ``groups``; returns the files written (PNG and PDF)."""
    out_dir = Path(out_dir)
    written: list[Path] = []
    for (task, _version, budget), gs in _by_task(groups).items():
        tslug = slug(f"{task}-{budget}")
        written += plot_online(gs, out_dir, f"online_{tslug}", smooth_window)
        written += plot_gis(gs, out_dir, f"gis_{tslug}")
        for g in gs:
            written += plot_cp(g, out_dir, f"cp_{tslug}_{slug(g.label)}", cp)
            written += plot_training(g, out_dir, f"train_{tslug}_{slug(g.label)}", smooth_window)
    return written


# ------------------------------------------------------------------------------------------ rliable
def plot_performance_profiles(
    profiles: dict[str, tuple[np.ndarray, np.ndarray]], taus: np.ndarray, out_dir: str | Path, stem: str, xlabel: str
) -> list[Path]:
    """One panel: for each method ``label -> (profile float[K], ci float[2, K])`` (from
    :func:`~.rliable_tables.performance_profiles`), the fraction of (seed, partner) entries above each threshold
    of ``taus`` float[K], with its CI band; returns the files written."""
    Figure, Canvas = _mpl()
    fig = Figure(figsize=(6.4, 4.2))
    Canvas(fig)
    ax = fig.subplots()
    for color, (label, (profile, ci)) in zip(_colors(len(profiles)), profiles.items()):
        ax.plot(taus, profile, color=color, label=label)
        ax.fill_between(taus, ci[0], ci[1], color=color, alpha=0.2, linewidth=0)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("fraction of (seed, partner) entries > tau")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    return _save(fig, Path(out_dir), stem)
