"""Reading ``lh-bench run`` outputs for reports: run directories, ``results.json`` files, folders of them.

A *source* given on the command line is one of

- a run directory (holds ``results.json``; its ``manifest.json`` and ``spec.yaml`` are read when present);
- a results file (any ``*.json`` with the ``results.json`` layout; a ``manifest.json`` / ``spec.yaml`` beside it
  is read when the file is called ``results.json``);
- a folder of those: every run directory below it (any depth) and every results-like ``*.json`` directly in it;
- ``published:NAME`` (or ``published:NAME/SUB``): the results lh-bench ships in ``reports/published/NAME``
  (e.g. ``published:hard-lite``, the lite tier's Table 1 runs; ``published:`` alone lists them in the error).

Each is validated against ``harness/results_schema.json`` and returned as a :class:`LoadedRun`, whose ``state`` says
how the run stands: its ``status``, except that a ``running`` run whose directory's lock is free (its process was
killed before it could say so) is ``interrupted`` (:func:`~lh_bench.harness.run_lock.lock_holder`). This is the only
module of the reports that touches the file system for reading; everything downstream works on dicts.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from dataclasses import dataclass, field
from pathlib import Path

import jsonschema

from lh_bench.errors import LhBenchError
from lh_bench.yaml_io import YamlError, load_yaml_file

RESULTS = "results.json"
MANIFEST = "manifest.json"
SPEC = "spec.yaml"
PUBLISHED_PREFIX = "published:"
PUBLISHED_DIR = Path(__file__).resolve().parent / "published"


def published_names() -> list[str]:
    """The names of the shipped result sets (folders of :data:`PUBLISHED_DIR`), sorted."""
    if not PUBLISHED_DIR.is_dir():
        return []
    return sorted(p.name for p in PUBLISHED_DIR.iterdir() if p.is_dir() and not p.name.startswith(("_", ".")))


def resolve_source(source: str | Path) -> Path:
    """The path a source names: ``published:NAME[/SUB]`` -> the shipped folder (error naming the shipped sets
    when it does not exist or would leave :data:`PUBLISHED_DIR`); anything else as given."""
    text = str(source)
    if not text.startswith(PUBLISHED_PREFIX):
        return Path(source)
    name = text[len(PUBLISHED_PREFIX) :].strip("/")
    target = (PUBLISHED_DIR / name).resolve()
    inside = target == PUBLISHED_DIR.resolve() or PUBLISHED_DIR.resolve() in target.parents
    if not name or not inside or not target.exists():
        shipped = ", ".join(published_names()) or "none"
        raise LhBenchError(f"{text}: no such published result set (shipped: {shipped})", 2)
    return target


@dataclass
class LoadedRun:
    """One ``results.json`` and what was found beside it (``manifest`` / ``spec``: {} when absent). ``state``:
    ``complete``, ``running`` (``holder``: the PID of the process running it), ``failed`` or ``interrupted``."""

    path: Path
    results: dict
    manifest: dict = field(default_factory=dict)
    spec: dict = field(default_factory=dict)
    state: str = "complete"
    holder: int | None = None
    #: seed -> {updates: few-shot A_T} from a ``few_shot_ablation.json`` beside the results (``lh-bench fewshot``)
    few_shot_ablation: dict = field(default_factory=dict)

    def note(self) -> str | None:
        """A line for a run that is not complete, else None."""
        if self.state == "complete":
            return None
        if self.state == "running":
            return f"{self.path}: still running (PID {self.holder}); its unfinished seeds are left out"
        why = (self.results.get("error") or {}).get("message")
        how = f" ({why})" if why else " (its process ended before it finished)"
        return f"{self.path}: {self.state}{how}; continue it with lh-bench run ... --resume"


def run_state(path: Path, results: dict) -> tuple[str, int | None]:
    """(state, holder PID) of a results file (see the module docstring)."""
    from lh_bench.harness.run_lock import run_state as state_of

    if path.name != RESULTS:
        status = results.get("status", "complete")
        return ("interrupted" if status == "running" else status), None
    return state_of(path.parent, results)


def _read_json(path: Path) -> dict:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise LhBenchError(f"{path}: cannot read ({exc.__class__.__name__}: {exc})", 2) from None
    except json.JSONDecodeError as exc:
        raise LhBenchError(f"{path}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})", 2) from None
    except RecursionError:
        raise LhBenchError(f"{path}: not valid results (JSON nested too deeply)", 2) from None


def _read_side(folder: Path) -> tuple[dict, dict]:
    manifest, spec = {}, {}
    if (folder / MANIFEST).is_file():
        try:
            manifest = json.loads((folder / MANIFEST).read_text(encoding="utf-8"))
        except (OSError, ValueError, RecursionError):
            manifest = {}
    if (folder / SPEC).is_file():
        try:
            spec = load_yaml_file(folder / SPEC) or {}
        except YamlError:
            spec = {}
    return (manifest if isinstance(manifest, dict) else {}), (spec if isinstance(spec, dict) else {})


def load_results_file(path: str | Path) -> LoadedRun:
    """Read and validate one results file (``LhBenchError`` exit 2 on a missing / invalid file)."""
    from lh_bench.harness.run_dir import validate_results

    path = Path(path)
    results = _read_json(path)
    try:
        validate_results(results)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path) or "<root>"
        raise LhBenchError(f"{path}: not a valid results.json ({where}: {exc.message})", 2) from None
    manifest, spec = _read_side(path.parent) if path.name == RESULTS else ({}, {})
    ablation = _read_ablation(path.parent) if path.name == RESULTS else {}
    state, holder = run_state(path, results)
    return LoadedRun(path=path, results=results, manifest=manifest, spec=spec, state=state, holder=holder,
                     few_shot_ablation=ablation)  # fmt: skip


def _read_ablation(folder: Path) -> dict:
    """seed -> {updates (int): few-shot A_T} of ``folder/few_shot_ablation.json`` ({} when absent); a file that
    is not such an ablation is an error naming it."""
    from lh_bench.harness.few_shot_ablation import ABLATION_FILE

    path = folder / ABLATION_FILE
    if not path.is_file():
        return {}
    data = _read_json(path)
    try:
        return {
            int(e["seed"]): {int(u): float(row["few_shot_A"]) for u, row in e["rows"].items()} for e in data["per_seed"]
        }
    except (KeyError, TypeError, ValueError, AttributeError):
        raise LhBenchError(f"{path}: not a few-shot ablation written by lh-bench fewshot", 2) from None


def _looks_like_results(path: Path) -> bool:
    try:
        d = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError, RecursionError):
        return False
    return isinstance(d, dict) and "per_seed" in d and "aggregate" in d


def find_results(source: str | Path) -> list[Path]:
    """The results files a source stands for (see the module docstring), sorted; error if there are none."""
    src = resolve_source(source)
    if src.is_file():
        return [src]
    if not src.is_dir():
        raise LhBenchError(f"{src}: no such run directory or results file", 2)
    if (src / RESULTS).is_file():
        return [src / RESULTS]
    found = sorted(p for p in src.rglob(RESULTS) if p.is_file())
    found += sorted(
        p for p in src.glob("*.json") if p.name != RESULTS and p.name != MANIFEST and _looks_like_results(p)
    )
    if not found:
        raise LhBenchError(f"{src}: holds no results.json (not a run directory, nor a folder of them)", 2)
    return found


def load_sources(sources: Iterable[str | Path]) -> list[LoadedRun]:
    """Every run of every source, in the order given (a file reached twice is read once)."""
    seen: set[Path] = set()
    out: list[LoadedRun] = []
    for src in sources:
        for path in find_results(src):
            key = path.resolve()
            if key in seen:
                continue
            seen.add(key)
            out.append(load_results_file(path))
    if not out:
        raise LhBenchError("no runs given", 2)
    return out
