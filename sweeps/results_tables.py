"""Regenerate (or check) the generated tables of ``docs/results.md`` from the published result sets.

    python sweeps/results_tables.py           # rewrite the two generated blocks of docs/results.md in place
    python sweeps/results_tables.py --check   # exit 1, naming the block, if docs/results.md is out of date

Each block is the unedited output of one ``lh-bench report`` command on a shipped set, with its ``###``
headings demoted to ``####`` to sit under the page's sections:

- hard task: ``lh-bench report published:hard-lite --digits 3 --tables 1,adapt,2 --findings``, between the line
  ending ``The generated tables, unedited:`` and the hard task's ``![Figure 3 panels](`` image;
- easy task: ``lh-bench report published:easy-lite --digits 3 --tables 1,adapt,2``, between ``The generated
  tables of the easy task, unedited:`` and ``![Figure 3 panels, easy task]``.

The narrative around the blocks (counts of cells, per-seed lists) is written by hand and is not checked here.
"""

import argparse
import re
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parent.parent
DOC = REPO / "docs" / "results.md"

BLOCKS = (
    (
        "hard-lite",
        ["published:hard-lite", "--digits", "3", "--tables", "1,adapt,2", "--findings"],
        "The generated tables, unedited:",
        "![Figure 3 panels](",
    ),
    (
        "easy-lite",
        ["published:easy-lite", "--digits", "3", "--tables", "1,adapt,2"],
        "The generated tables of the easy task, unedited:",
        "![Figure 3 panels, easy task]",
    ),
)


def report(args: list[str]) -> str:
    """The stdout of ``lh-bench report ARGS`` (run as ``python -m lh_bench`` by this interpreter), stripped."""
    done = subprocess.run(
        [sys.executable, "-m", "lh_bench", "report", *args], check=True, capture_output=True, text=True, cwd=REPO
    )
    return done.stdout.strip()


def demote(markdown: str) -> str:
    """``### heading`` lines become ``#### heading``; nothing else changes."""
    return re.sub(r"^### ", "#### ", markdown, flags=re.M)


def splice(text: str, start: str, end: str, body: str) -> str:
    """``text`` with what lies between the ``start`` marker and the next ``end`` marker replaced by ``body``.

    Raises ValueError naming the marker when either is missing."""
    i = text.find(start)
    if i < 0:
        raise ValueError(f"marker not found: {start!r}")
    i += len(start)
    j = text.find(end, i)
    if j < 0:
        raise ValueError(f"marker not found after {start!r}: {end!r}")
    return text[:i] + "\n\n" + body + "\n\n" + text[j:]


def regenerate(text: str, generate=report) -> tuple[str, list[str]]:
    """The page with every block regenerated, and the names of the blocks that changed."""
    changed = []
    for name, args, start, end in BLOCKS:
        new = splice(text, start, end, demote(generate(args)))
        if new != text:
            changed.append(name)
        text = new
    return text, changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="change nothing; exit 1 if a block is out of date")
    parser.add_argument("--doc", type=Path, default=DOC, help="the page (default docs/results.md)")
    args = parser.parse_args(argv)
    try:
        text = args.doc.read_text()
        new, changed = regenerate(text)
    except (OSError, ValueError) as exc:
        print(f"error: {args.doc}: {exc}", file=sys.stderr)
        return 2
    except subprocess.CalledProcessError as exc:
        print(f"error: lh-bench report {' '.join(exc.cmd[4:])} failed: {exc.stderr.strip()}", file=sys.stderr)
        return 2
    if args.check:
        for name in changed:
            print(f"{args.doc}: the {name} tables are out of date (python sweeps/results_tables.py)", file=sys.stderr)
        return 1 if changed else 0
    if changed:
        tmp = args.doc.with_name(args.doc.name + ".tmp")
        tmp.write_text(new)
        tmp.replace(args.doc)
    print(f"{args.doc}: {', '.join(changed) or 'nothing'} regenerated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
