"""Copy a sweep's finished cells into a published result set (``reports/published/``), as Table 1's cells were.

    python sweeps/publish_cells.py runs/table1            # every finished cell with its few-shot ablation
    python sweeps/publish_cells.py runs/table1 --dry-run  # list what would be copied

A cell is finished when the last line of its ``events.jsonl`` is ``run_end``; it is published once
``lh-bench fewshot CELL --updates 10 50`` has written its ``few_shot_ablation.json`` (cells without one are
listed and skipped). Each goes to ``reports/published/<task>-<budget>/<Method>-seed<N>/`` (the method is the
class name of the run's ``--agent``): ``results.json``, ``manifest.json``, ``spec.yaml`` and
``few_shot_ablation.json``, byte for byte. A file that is already published is never overwritten: if it differs,
the cell is reported and nothing of it is copied.
"""

import argparse
import filecmp
import json
import shutil
import sys
from pathlib import Path

FILES = ("results.json", "manifest.json", "spec.yaml", "few_shot_ablation.json")
PUBLISHED = Path(__file__).resolve().parent.parent / "reports" / "published"


def finished(cell: Path) -> bool:
    """Whether the cell's run ended (its last event is ``run_end``)."""
    events = cell / "events.jsonl"
    if not events.is_file():
        return False
    lines = events.read_text().strip().splitlines()
    return bool(lines) and json.loads(lines[-1]).get("event") == "run_end"


def destination(cell: Path, published: Path) -> Path:
    """``<published>/<task>-<budget>/<Method>-seed<N>`` for a cell with one training seed."""
    m = json.loads((cell / "manifest.json").read_text())
    if len(m["seeds"]) != 1:
        raise ValueError(f"{cell}: a published run has one seed, this one has {m['seeds']}")
    method = m["agent"].rsplit(":", 1)[-1]
    return published / f"{m['task']}-{m['budget']}" / f"{method}-seed{m['seeds'][0]}"


def publish(cells_dir: Path, published: Path = PUBLISHED, dry_run: bool = False) -> int:
    """Copy every finished cell of ``cells_dir`` (a sweep's ``cells/`` folder); returns the count of conflicts."""
    conflicts = 0
    for cell in sorted(p for p in cells_dir.iterdir() if p.is_dir()):
        if not finished(cell):
            continue
        dest = destination(cell, published)
        if not (cell / "few_shot_ablation.json").is_file():
            print(f"{cell.name}: no few_shot_ablation.json yet (lh-bench fewshot {cell} --updates 10 50); skipped")
            continue
        differ = [f for f in FILES if (dest / f).exists() and not filecmp.cmp(cell / f, dest / f, shallow=False)]
        if differ:
            print(f"{cell.name}: {dest} already holds other {', '.join(differ)}; nothing copied", file=sys.stderr)
            conflicts += 1
            continue
        new = [f for f in FILES if not (dest / f).exists()]
        if new:
            print(f"{cell.name} -> {dest.relative_to(published.parent)}: {', '.join(new)}")
        if new and not dry_run:
            dest.mkdir(parents=True, exist_ok=True)
            for f in new:
                shutil.copy2(cell / f, dest / f)
    return conflicts


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("sweep_dir", type=Path, help="the sweep's --out directory (its cells are in cells/)")
    ap.add_argument("--published", type=Path, default=PUBLISHED, help="the published sets' folder")
    ap.add_argument("--dry-run", action="store_true")
    args = ap.parse_args()
    cells = args.sweep_dir / "cells"
    if not cells.is_dir():
        print(f"{cells}: not a sweep's cells folder", file=sys.stderr)
        return 2
    return 1 if publish(cells, args.published, args.dry_run) else 0


if __name__ == "__main__":
    sys.exit(main())
