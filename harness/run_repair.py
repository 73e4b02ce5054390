"""What a path given as ``--out`` holds, and the repairs a resume makes to what a kill can leave behind.

:func:`inspect_dir` classifies a path without writing anything (:class:`DirState`):

- ``absent`` / ``empty`` (nothing but ``run.lock`` and temp files): a run may be created there;
- ``leftover``: ``run.lock`` (so lh-bench made it) and only the files a run writes before its manifest
  (``spec.yaml``, ``events.jsonl``, an empty ``checkpoints/``): a start that was killed while creating the
  directory, cleared and started again;
- ``run``: ``manifest.json`` is an lh-bench manifest (``"lh_bench_run"``): resume it or choose another ``--out``;
- ``damaged``: ``manifest.json`` cannot be read but the directory looks like a run (``spec.yaml`` or
  ``checkpoints/``): refused, the line names the file;
- ``foreign``: anything else that is not empty, e.g. a user's own ``results.json``: never written to;
- ``not_dir``: a file.

:func:`repair` runs when a resume opens a directory (under its lock): it removes temp files (``*.tmp-<pid>`` of an
atomic write that was cut short) and cuts ``events.jsonl`` back to its last complete line of JSON (a kill in the
middle of an append, or a file truncated by hand, leaves a partial line or NUL bytes). It returns what it did.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from .run_lock import LOCK_NAME

MANIFEST, SPEC, EVENTS, CHECKPOINTS = "manifest.json", "spec.yaml", "events.jsonl", "checkpoints"
TEMP_MARK = ".tmp-"
PRE_MANIFEST = {SPEC, EVENTS, CHECKPOINTS}


@dataclass(frozen=True)
class DirState:
    """``kind`` (see the module docstring) and ``detail``: what decided it, for messages."""

    kind: str
    detail: str = ""


def _is_temp(path: Path) -> bool:
    return TEMP_MARK in path.name


def _entries(path: Path) -> list[Path]:
    return [p for p in path.iterdir() if p.name != LOCK_NAME and not _is_temp(p)]


def _read_manifest(path: Path) -> tuple[dict | None, str]:
    """(manifest, "") or (None, why it cannot be read)."""
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        return None, f"cannot read ({exc.strerror or exc})"
    except (UnicodeDecodeError, ValueError, RecursionError) as exc:
        return None, f"not valid JSON ({type(exc).__name__}: {' '.join(str(exc).split())[:120]})"
    if not isinstance(data, dict):
        return None, "not a JSON object"
    return data, ""


def inspect_dir(path: str | Path) -> DirState:
    """What ``path`` holds, as a :class:`DirState`; reads, never writes."""
    path = Path(path)
    if not path.exists():
        return DirState("absent")
    if not path.is_dir():
        return DirState("not_dir", "it is a file")
    try:
        entries = _entries(path)
    except OSError as exc:
        return DirState("foreign", f"cannot list it ({exc.strerror or exc})")
    names = {p.name for p in entries}
    if not entries:
        return DirState("empty")
    if MANIFEST in names:
        manifest, why = _read_manifest(path / MANIFEST)
        if manifest is not None and manifest.get("lh_bench_run"):
            return DirState("run")
        if manifest is None and names & {SPEC, CHECKPOINTS}:
            return DirState("damaged", f"{path / MANIFEST}: {why}")
        return DirState("foreign", f"{MANIFEST} is not an lh-bench run manifest")
    if (path / LOCK_NAME).exists() and names <= PRE_MANIFEST and _no_checkpoint_files(path / CHECKPOINTS):
        return DirState("leftover", ", ".join(sorted(names)))
    shown = sorted(names)
    more = f" and {len(shown) - 3} more" if len(shown) > 3 else ""
    return DirState("foreign", f"it holds {', '.join(shown[:3])}{more}")


def _no_checkpoint_files(folder: Path) -> bool:
    if not folder.exists():
        return True
    return folder.is_dir() and not any(p.is_file() for p in folder.rglob("*"))


def clear_dir(path: Path) -> None:
    """Remove everything in ``path`` but its lock file (a leftover start, or a sweep cell without a run)."""
    import shutil

    for entry in path.iterdir():
        if entry.name == LOCK_NAME:
            continue
        if entry.is_dir() and not entry.is_symlink():
            shutil.rmtree(entry)
        else:
            entry.unlink()


def remove_temp_files(root: Path, pid: int | None = None) -> list[Path]:
    """Delete the temp files of atomic writes below ``root`` (only process ``pid``'s when given); their paths."""
    pattern = f"*{TEMP_MARK}{pid}" if pid is not None else f"*{TEMP_MARK}*"
    removed = []
    for tmp in root.rglob(pattern):
        if tmp.is_file():
            try:
                tmp.unlink()
                removed.append(tmp)
            except OSError:
                pass
    return removed


def valid_events_length(path: Path) -> int:
    """Bytes of the longest prefix of ``path`` made of complete lines, each a JSON object."""
    good = 0
    with open(path, "rb") as fh:
        for line in fh:
            if not line.endswith(b"\n"):
                break
            try:
                ok = isinstance(json.loads(line), dict)
            except (UnicodeDecodeError, ValueError, RecursionError):
                ok = False
            if not ok:
                break
            good += len(line)
    return good


def repair_events(path: Path) -> str | None:
    """Cut ``events.jsonl`` back to :func:`valid_events_length`; what was cut, or None."""
    if not path.is_file():
        return None
    size = path.stat().st_size
    good = valid_events_length(path)
    if good == size:
        return None
    with open(path, "r+b") as fh:
        fh.truncate(good)
    return f"{path.name}: cut {size - good} byte(s) after the last complete line"


def repair(run_path: Path) -> list[str]:
    """The repairs of a resume (see the module docstring), as lines saying what was done."""
    done = [f"removed {p.relative_to(run_path)}" for p in remove_temp_files(run_path)]
    events = repair_events(run_path / EVENTS)
    if events:
        done.append(events)
    return done
