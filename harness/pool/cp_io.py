"""The two file formats of cross-play data, each with one reader: the CP-matrix CSV and the agent table.

**CP matrix** (``default_cp.csv``, the paper's ``paper_cp_100.csv``): a header row ``,id_1,...,id_N`` and one row
per agent ``id_i,M[i,1],...,M[i,N]`` in the same order; ``M[i, j]`` is the mean score of row agent i with column
agent j. **Agent table** (the paper's ``paper_pool_agents.csv``): one row per agent with at least the columns
``agent_id, train_method, sad, other_play, aux_pred_weight`` and optionally ``roles`` (``;``-separated tags such as
``learner``, ``hard_partner_2``, ``interCP_test20(testing.sh)``).

The paper's published matrix, its s.e.m. and its agent table ship with the package (:data:`PAPER_CP`,
:data:`PAPER_SEM`, :data:`PAPER_AGENTS`). Every reading problem is one :class:`~lh_bench.errors.LhBenchError`
line (exit code 2) naming the file.
"""

from __future__ import annotations

import csv
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from lh_bench.errors import LhBenchError

PAPER_DIR = Path(__file__).resolve().parent / "data" / "paper"
PAPER_CP = PAPER_DIR / "paper_cp_100.csv"
PAPER_SEM = PAPER_DIR / "paper_cp_100_sem.csv"
PAPER_AGENTS = PAPER_DIR / "paper_pool_agents.csv"
AGENT_COLUMNS = ("agent_id", "train_method", "sad", "other_play", "aux_pred_weight")
METHOD_BASES = ("IQL", "VDN", "SAD")
HELD_OUT_ROLE = "interCP_test20"  # the paper's 20 held-out agents (Inter-CP and GIS)
UNSEEN_ROLE = "unseen20"  # the notebook-only alternative list


def _rows(path: Path, what: str) -> list[list[str]]:
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            return [row for row in csv.reader(fh) if row and any(cell.strip() for cell in row)]
    except (OSError, UnicodeDecodeError) as exc:
        raise LhBenchError(f"{path}: cannot read the {what} ({getattr(exc, 'strerror', None) or exc})", 2) from None


def read_cp_csv(path: str | Path) -> tuple[np.ndarray, list[str]]:
    """(M float64[N, N], ids) from a CP-matrix CSV (see the module docstring)."""
    path = Path(path)
    rows = _rows(path, "CP matrix")
    if len(rows) < 2:
        raise LhBenchError(f"{path}: expected a header row of ids and one row per agent", 2)
    ids = [c.strip() for c in rows[0][1:]]
    if len(set(ids)) != len(ids):
        raise LhBenchError(f"{path}: duplicate ids in the header", 2)
    body = rows[1:]
    if len(body) != len(ids):
        raise LhBenchError(f"{path}: {len(ids)} columns but {len(body)} rows", 2)
    M = np.empty((len(ids), len(ids)), dtype=np.float64)
    for i, row in enumerate(body):
        if row[0].strip() != ids[i]:
            raise LhBenchError(
                f"{path}: row {i + 1} is {row[0].strip()!r}, expected {ids[i]!r} (same order as the header)", 2
            )
        if len(row) - 1 != len(ids):
            raise LhBenchError(f"{path}: row {ids[i]!r} has {len(row) - 1} values, expected {len(ids)}", 2)
        try:
            M[i] = [float(v) for v in row[1:]]
        except ValueError:
            raise LhBenchError(f"{path}: row {ids[i]!r} has a non-numeric value", 2) from None
    if not np.isfinite(M).all():
        raise LhBenchError(f"{path}: the matrix holds NaN or inf", 2)
    return M, ids


def method_label(train_method: str, sad, other_play, aux_pred_weight) -> str:
    """The paper's method label: ``SAD`` when ``sad`` (SAD agents are trained as VDN) else ``IQL``/``VDN``, then
    ``+AUX`` when the aux weight is > 0, then ``+OP``. ValueError for an unknown method or a non-number."""
    base = "SAD" if int(float(sad)) else str(train_method).strip().upper()
    if base not in METHOD_BASES:
        raise ValueError(f"unknown train_method {train_method!r}")
    return base + ("+AUX" if float(aux_pred_weight) > 0 else "") + ("+OP" if int(float(other_play)) else "")


def read_agent_table(path: str | Path) -> dict[str, dict[str, str]]:
    """{agent_id: {column: value}} in file order from an agent table (see the module docstring)."""
    path = Path(path)
    rows = _rows(path, "agent table")
    if not rows:
        raise LhBenchError(f"{path}: the agent table is empty", 2)
    head = [c.strip() for c in rows[0]]
    missing = [c for c in AGENT_COLUMNS if c not in head]
    if missing:
        raise LhBenchError(f"{path}: the agent table lacks column(s) {', '.join(missing)}", 2)
    table = {}
    for row in rows[1:]:
        rec = {k: (row[i].strip() if i < len(row) else "") for i, k in enumerate(head)}
        table[rec["agent_id"]] = rec
    return table


def method_groups(table: Mapping[str, Mapping[str, str]], path: str | Path = "agent table") -> dict[str, str]:
    """{agent_id: method label} from an agent table (see :func:`method_label`)."""
    out = {}
    for a, r in table.items():
        try:
            out[a] = method_label(r["train_method"], r["sad"], r["other_play"], r["aux_pred_weight"])
        except (TypeError, ValueError) as exc:
            raise LhBenchError(f"{path}: bad row for {a!r} ({exc})", 2) from None
    return out


def read_method_groups(path: str | Path) -> dict[str, str]:
    """{agent_id: method label} of the agent table at ``path``."""
    return method_groups(read_agent_table(path), path)


def roles(table: Mapping[str, Mapping[str, str]]) -> dict[str, tuple[str, ...]]:
    """{agent_id: role tags}; the ``roles`` column is ';'-separated, each tag's "(source)" suffix dropped."""
    out = {}
    for a, r in table.items():
        tags = [t.strip() for t in (r.get("roles") or "").split(";") if t.strip()]
        out[a] = tuple(t.split("(", 1)[0].strip() for t in tags)
    return out


def agents_with_role(table: Mapping[str, Mapping[str, str]], role: str = HELD_OUT_ROLE) -> list[str]:
    """Ids (in table order) tagged ``role``, e.g. the 20 held-out agents (``interCP_test20``)."""
    return [a for a, tags in roles(table).items() if role in tags]


def task_roles(table: Mapping[str, Mapping[str, str]]) -> dict[str, list[str]]:
    """role -> ids; ``easy_partner_K`` / ``hard_partner_K`` become ``easy`` / ``hard`` lists ordered by K."""
    ranked: dict[str, list[tuple[int, str]]] = {}
    other: dict[str, list[str]] = {}
    for a, r in table.items():
        for role in (t.strip() for t in (r.get("roles") or "").split(";") if t.strip()):
            head, _, num = role.rpartition("_")
            if head in ("easy_partner", "hard_partner") and num.isdigit():
                ranked.setdefault(head.split("_")[0], []).append((int(num), a))
            else:
                other.setdefault(role, []).append(a)
    out = {k: [a for _, a in sorted(v)] for k, v in ranked.items()}
    out.update(other)
    return out
