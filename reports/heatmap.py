"""Cross-play heatmap of a pool, agents ordered by group with the group boundaries drawn (the paper's pool figure).

matplotlib is imported lazily and drawn through its Agg canvas directly (no pyplot, no global backend change).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from lh_bench.errors import LhBenchError


def group_order(ids: Sequence[str], groups) -> tuple[np.ndarray, list[tuple[str, int, int]]]:
    """Order agents by (group name, id). Returns (perm int64[N], blocks [(group, start, stop)] in the new order)."""
    labels = [str(groups[i]) for i in ids] if isinstance(groups, Mapping) else [str(g) for g in groups]
    if len(labels) != len(ids):
        raise ValueError(f"need one group per agent ({len(ids)}), got {len(labels)}")
    perm = np.array(sorted(range(len(ids)), key=lambda i: (labels[i], ids[i])), dtype=np.int64)
    blocks: list[tuple[str, int, int]] = []
    for pos, i in enumerate(perm):
        if blocks and blocks[-1][0] == labels[i]:
            blocks[-1] = (labels[i], blocks[-1][1], pos + 1)
        else:
            blocks.append((labels[i], pos, pos + 1))
    return perm, blocks


def plot_cp_heatmap(
    M,
    ids: Sequence[str],
    groups,
    out_png,
    title: str = "cross-play",
    vmin: float = 0.0,
    vmax: float = 25.0,
    show_ids: bool | None = None,
) -> Path:
    """Write a PNG heatmap of ``M`` float[N, N] (rows = partner, columns = agent, as in
    :mod:`~lh_bench.harness.pool.cp_stats`).

    Agents are sorted by group then id, group boundaries are drawn as lines and labelled on both axes. ``groups``:
    str[N] or a mapping id -> group. Agent ids are printed only when ``show_ids`` (default: N <= 40).
    Returns the path written.
    """
    M = np.asarray(M, dtype=np.float64)
    n = len(ids)
    if M.shape != (n, n):
        raise ValueError(f"M must be float[{n}, {n}] for {n} ids, got shape {M.shape}")
    try:
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
    except ImportError as exc:
        raise LhBenchError("plotting needs matplotlib (pip install 'lh-bench[plot]')", 2) from exc

    perm, blocks = group_order(ids, groups)
    A = M[np.ix_(perm, perm)]
    show_ids = n <= 40 if show_ids is None else show_ids
    size = 7.0 if n <= 40 else 9.0
    fig = Figure(figsize=(size + 1.5, size))
    FigureCanvasAgg(fig)
    ax = fig.add_subplot(1, 1, 1)
    im = ax.imshow(A, cmap="viridis", vmin=vmin, vmax=vmax, interpolation="nearest")
    for _, start, _ in blocks[1:]:
        ax.axhline(start - 0.5, color="white", linewidth=1.2)
        ax.axvline(start - 0.5, color="white", linewidth=1.2)
    centres = [(start + stop - 1) / 2 for _, start, stop in blocks]
    names = [name for name, _, _ in blocks]
    if show_ids:
        ax.set_xticks(range(n), [ids[i] for i in perm], rotation=90, fontsize=6)
        ax.set_yticks(range(n), [ids[i] for i in perm], fontsize=6)
        sec_x = ax.secondary_xaxis("top")
        sec_x.set_xticks(centres, names, rotation=45, ha="left", fontsize=8)
        sec_y = ax.secondary_yaxis("right")
        sec_y.set_yticks(centres, names, fontsize=8)
    else:
        ax.set_xticks(centres, names, rotation=45, ha="right", fontsize=8)
        ax.set_yticks(centres, names, fontsize=8)
    ax.set_xlabel("agent")
    ax.set_ylabel("partner")
    ax.set_title(title)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.22 if show_ids else 0.04, label="mean score")
    fig.tight_layout()
    out = Path(out_png)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    return out
