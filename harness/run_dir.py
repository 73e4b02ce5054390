"""A run directory: everything one ``lh-bench run`` writes, each file complete or absent.

Layout::

    DIR/
      run.lock         the lock (an flock) of the process working in DIR, and its PID (harness/run_lock.py)
      spec.yaml        the resolved task spec (``TaskSpec.resolved()``), written once
      manifest.json    git commit, package versions, seeds, engine version, device, command line, resumes;
                       written last when the directory is created: it marks DIR as a run
      events.jsonl     one JSON object per line (``{"event": NAME, "seed": S, ...}``), append-only
      checkpoints/     seed<S>/initial.pt and seed<S>/ckpt_<NNNNNN>.pt (torch.save; see below)
      results.json     scores and metrics (``harness/results_schema.json``), rewritten at every checkpoint

``results.json``'s ``status``: ``running`` while a process works on it, ``complete`` at the end, ``failed`` (with
``error``: the one line and the exit code) or ``interrupted`` when the process stopped on an error or a signal;
a process killed outright cannot say so, and readers call a ``running`` run whose lock is free interrupted.

Atomicity: JSON, YAML and checkpoint files are written to ``NAME.tmp-<pid>`` in the same folder, flushed, fsynced
and moved over ``NAME`` with ``os.replace``; a crash at any moment leaves the previous version intact. ``events.jsonl``
is append-only; each checkpoint records its byte length, and a resumed run cuts the file back to that length, so the
log never holds the events of work that was redone. Opening a directory to resume it repairs what a kill can leave
(``harness/run_repair.py``): leftover temp files are removed and a half-written last line of ``events.jsonl`` is cut.

Checkpoints are read with ``torch.load(weights_only=True)``. NumPy arrays inside a payload (the learner's
``state_dict`` may hold them) are stored as ``{"__ndarray__": uint8 tensor, "dtype": str, "shape": [...]}`` and
NumPy scalars as Python numbers; :func:`pack` / :func:`unpack` do the round trip exactly.
"""

from __future__ import annotations

import json
import os
import platform
import sys
import time
from functools import lru_cache
from importlib import resources
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import yaml

from lh_bench.errors import LhBenchError, one_line
from lh_bench.exit_codes import AGENT_FAILURE
from lh_bench.files import atomic_write_bytes, atomic_write_json, atomic_write_text
from lh_bench.provenance import git, git_dirty, package_versions
from lh_bench.yaml_io import YamlError, load_yaml_file

from .run_repair import repair

SCHEMA_FILE = "results_schema.json"
ND_TAG = "__ndarray__"


class RunDirError(LhBenchError):
    """A run directory that cannot be used as asked (exit code 2)."""


class CheckpointError(LhBenchError):
    """A learner state that ``torch.save`` cannot store (exit code 1: the learner's ``state_dict`` is at fault)."""

    def __init__(self, message: str):
        super().__init__(message, AGENT_FAILURE)


# ------------------------------------------------------------------------------------------ checkpoint payloads
def pack(obj: Any) -> Any:
    """A copy of ``obj`` that ``torch.load(weights_only=True)`` can read (NumPy arrays/scalars converted)."""
    import torch

    if isinstance(obj, np.ndarray):
        if obj.dtype.hasobject:
            raise TypeError("object arrays cannot be checkpointed")
        arr = np.ascontiguousarray(obj)
        raw = torch.from_numpy(arr.reshape(-1).view(np.uint8).copy())
        return {ND_TAG: raw, "dtype": arr.dtype.str, "shape": list(arr.shape)}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {k: pack(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [pack(v) for v in obj]
    if isinstance(obj, tuple):
        return tuple(pack(v) for v in obj)
    return obj


def unpack(obj: Any) -> Any:
    """Inverse of :func:`pack`."""
    if isinstance(obj, dict):
        if ND_TAG in obj and set(obj) == {ND_TAG, "dtype", "shape"}:
            raw = obj[ND_TAG].numpy().tobytes()
            return np.frombuffer(raw, dtype=np.dtype(obj["dtype"])).reshape(obj["shape"]).copy()
        return {k: unpack(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [unpack(v) for v in obj]
    if isinstance(obj, tuple):
        return tuple(unpack(v) for v in obj)
    return obj


def save_checkpoint(path: Path, payload: dict) -> None:
    """``torch.save(pack(payload))`` to ``path`` atomically."""
    import io

    import torch

    buf = io.BytesIO()
    try:
        torch.save(pack(payload), buf)
    except (OSError, MemoryError):
        raise
    except Exception as exc:
        raise CheckpointError(f"{path}: the learner's state cannot be checkpointed ({one_line(exc)})") from None
    atomic_write_bytes(Path(path), buf.getvalue())


def load_checkpoint(path: Path) -> dict:
    """The payload of a checkpoint written by :func:`save_checkpoint` (``weights_only=True``)."""
    import torch

    try:
        raw = torch.load(Path(path), map_location="cpu", weights_only=True)
    except Exception as exc:
        first = str(exc).splitlines()[0] if str(exc) else ""
        raise RunDirError(f"{path}: cannot read the checkpoint ({type(exc).__name__}: {first})") from None
    try:
        return unpack(raw)
    except Exception as exc:
        raise RunDirError(f"{path}: corrupt checkpoint ({one_line(exc)})") from None


# ------------------------------------------------------------------------------------------ RNG states
def global_rng_states() -> dict:
    """States of Python's ``random``, NumPy's legacy global generator and torch's CPU (and CUDA) generators."""
    import random

    import torch

    st = np.random.get_state()  # noqa: NPY002 - saved so that learners using the global generator resume
    out = {
        "python": random.getstate(),
        "numpy": {"name": st[0], "keys": st[1].copy(), "pos": int(st[2]), "gauss": [int(st[3]), float(st[4])]},
        "torch": torch.get_rng_state(),
    }
    if torch.cuda.is_available() and torch.cuda.is_initialized():
        out["torch_cuda"] = torch.cuda.get_rng_state_all()
    return out


def set_global_rng_states(states: dict) -> None:
    import random

    import torch

    py = states["python"]
    random.setstate((py[0], tuple(py[1]), py[2]))
    n = states["numpy"]
    keys = np.asarray(n["keys"], dtype=np.uint32)
    np.random.set_state((n["name"], keys, n["pos"], n["gauss"][0], n["gauss"][1]))  # noqa: NPY002
    torch.set_rng_state(states["torch"])
    if "torch_cuda" in states and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(states["torch_cuda"])


# ------------------------------------------------------------------------------------------ events
class EventLog:
    """Append-only JSON-lines log; :meth:`offset` is the byte length to record in a checkpoint."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.path.touch(exist_ok=True)

    def append(self, event: dict) -> None:
        line = json.dumps(event, sort_keys=False, allow_nan=False, default=_json_default) + "\n"
        with open(self.path, "a", encoding="utf-8") as fh:
            fh.write(line)
            fh.flush()

    def offset(self) -> int:
        return self.path.stat().st_size

    def truncate(self, offset: int) -> None:
        """Cut the log back to ``offset`` bytes (what it held at a checkpoint); a shorter log is left as it is."""
        with open(self.path, "r+b") as fh:
            fh.truncate(min(int(offset), os.fstat(fh.fileno()).st_size))
            fh.flush()
            os.fsync(fh.fileno())

    def read(self) -> list[dict]:
        return [json.loads(line) for line in self.path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _json_default(obj: Any):
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    raise TypeError(f"cannot write {type(obj).__name__} to JSON")


def json_safe(obj: Any) -> Any:
    """``obj`` with NumPy values as Python values and non-finite floats as None (for strict JSON)."""
    if isinstance(obj, dict):
        return {str(k): json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [json_safe(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return json_safe(obj.tolist())
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not np.isfinite(obj):
        return None
    return obj


# ------------------------------------------------------------------------------------------ results schema
@lru_cache(maxsize=1)
def results_schema() -> dict:
    """The JSON Schema (draft 2020-12) of ``results.json``."""
    text = resources.files("lh_bench.harness").joinpath(SCHEMA_FILE).read_text(encoding="utf-8")
    return json.loads(text)


def validate_results(results: dict) -> None:
    """Raise ``jsonschema.ValidationError`` if ``results`` does not follow the schema."""
    schema = results_schema()
    jsonschema.Draft202012Validator(schema).validate(results)


# ------------------------------------------------------------------------------------------ manifest
ENGINE_FILES = ("rules.py", "state.py", "kernels.py", "encode_hle.py", "engine.py", "encode_sad.py", "observe.py")


def engine_fingerprint() -> dict:
    """lh-bench's version and a sha256 over the engine's source files (what the scores depend on)."""
    import hashlib

    from lh_bench.version import __version__

    digest = hashlib.sha256()
    suite = Path(resources.files("lh_bench.suite"))
    for name in ENGINE_FILES:
        f = suite / name
        if f.exists():
            digest.update(name.encode() + b"\0" + f.read_bytes())
    return {"version": __version__, "sources_sha256": digest.hexdigest()}


def build_manifest(**fields: Any) -> dict:
    """The run manifest: ``fields`` (agent, budget, seeds, device, ...) plus git, versions, engine, host."""
    return {
        "lh_bench_run": 1,
        **fields,
        "command_line": list(sys.argv),
        "git": {"commit": git("rev-parse", "HEAD"), "dirty": git_dirty()},
        "versions": package_versions(),
        "engine": engine_fingerprint(),
        "host": {"platform": platform.platform(), "machine": platform.machine(), "cpus": os.cpu_count()},
        "resumes": [],
    }


# ------------------------------------------------------------------------------------------ the directory
class RunDir:
    """Paths and I/O of one run directory (see the module docstring)."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.spec_path = self.path / "spec.yaml"
        self.manifest_path = self.path / "manifest.json"
        self.results_path = self.path / "results.json"
        self.checkpoints = self.path / "checkpoints"
        self._events: EventLog | None = None
        self.repairs: list[str] = []

    @property
    def events(self) -> EventLog | None:
        """The events log of a directory that holds a run (None otherwise: nothing is created in other folders)."""
        if self._events is None and self.manifest_path.exists():
            self._events = EventLog(self.path / "events.jsonl")
        return self._events

    @events.setter
    def events(self, log: EventLog) -> None:
        self._events = log

    # -------------------------------------------------------------- create / open
    def exists(self) -> bool:
        return self.spec_path.exists() and self.manifest_path.exists()

    def create(self, resolved_spec: dict, manifest: dict) -> None:
        """Make the directory with its spec and manifest (it must not hold a run already)."""
        if self.exists():
            raise RunDirError(f"{self.path} already holds a run; pass --resume to continue it or choose another --out")
        try:
            self.checkpoints.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RunDirError(f"{self.path}: cannot create the run directory ({exc.strerror or exc})") from exc
        self.events = EventLog(self.path / "events.jsonl")
        self.events.truncate(0)
        atomic_write_text(self.spec_path, yaml.safe_dump(resolved_spec, sort_keys=False))
        atomic_write_json(self.manifest_path, manifest)

    def open(self) -> dict:
        """Open an existing run for resuming (its lock held); returns its manifest. What a kill can leave is
        repaired first (:func:`~lh_bench.harness.run_repair.repair`); ``self.repairs`` says what was done."""
        if not self.exists():
            raise RunDirError(f"{self.path} holds no run to resume (no spec.yaml / manifest.json)")
        manifest = self.read_manifest()
        self.read_spec()
        self.repairs = repair(self.path)
        self.checkpoints.mkdir(exist_ok=True)
        self.events = EventLog(self.path / "events.jsonl")
        return manifest

    def read_manifest(self) -> dict:
        """The manifest; :class:`RunDirError` naming the file when it cannot be read or is not an object."""
        try:
            data = json.loads(self.manifest_path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise RunDirError(f"{self.manifest_path}: cannot read ({exc.strerror or exc})") from None
        except (UnicodeDecodeError, ValueError, RecursionError) as exc:
            raise RunDirError(f"{self.manifest_path}: corrupt, not valid JSON ({one_line(exc)})") from None
        if not isinstance(data, dict):
            raise RunDirError(f"{self.manifest_path}: corrupt, not a JSON object")
        return data

    def read_spec(self) -> dict:
        """The resolved spec; :class:`RunDirError` naming the file when it cannot be read or is not a mapping."""
        try:
            data = load_yaml_file(self.spec_path)
        except YamlError as exc:
            raise RunDirError(f"{self.spec_path}: corrupt ({exc.problem})") from None
        if not isinstance(data, dict):
            raise RunDirError(f"{self.spec_path}: corrupt, not a mapping")
        return data

    def write_manifest(self, manifest: dict) -> None:
        atomic_write_json(self.manifest_path, manifest)

    # -------------------------------------------------------------- checkpoints
    def seed_dir(self, seed: int) -> Path:
        d = self.checkpoints / f"seed{int(seed)}"
        d.mkdir(parents=True, exist_ok=True)
        return d

    def checkpoint_path(self, seed: int, index: int | None) -> Path:
        """``initial.pt`` for ``index=None``, else ``ckpt_<index>.pt`` (index = checkpoint counter)."""
        name = "initial.pt" if index is None else f"ckpt_{int(index):06d}.pt"
        return self.seed_dir(seed) / name

    def latest_checkpoint(self, seed: int) -> Path | None:
        files = sorted(self.seed_dir(seed).glob("ckpt_*.pt"))
        return files[-1] if files else None

    def prune(self, seed: int, keep: set[Path]) -> None:
        """Delete the seed's numbered checkpoints that are not in ``keep``."""
        for f in self.seed_dir(seed).glob("ckpt_*.pt"):
            if f not in keep:
                try:
                    f.unlink()
                except OSError:
                    pass

    # -------------------------------------------------------------- results
    def write_results(self, results: dict) -> None:
        """Validate ``results`` against the schema and replace ``results.json`` atomically."""
        safe = json_safe(results)
        try:
            validate_results(safe)
        except jsonschema.ValidationError as exc:
            where = "/".join(str(p) for p in exc.absolute_path) or "<root>"
            raise RuntimeError(f"results.json would not match its schema at {where}: {exc.message}") from exc
        atomic_write_json(self.results_path, safe)

    def read_results(self) -> dict | None:
        """results.json, or None when there is none; :class:`RunDirError` naming the file when it is corrupt."""
        if not self.results_path.exists():
            return None
        try:
            return json.loads(self.results_path.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, ValueError, RecursionError) as exc:
            raise RunDirError(f"{self.results_path}: cannot be read ({one_line(exc)})") from None

    def mark_stopped(self, status: str, message: str, exit_code: int) -> None:
        """Record that the process stops before the run is complete: an ``error`` (or ``interrupted``) event, and
        results.json's ``status`` set to ``status`` (``failed`` / ``interrupted``) with ``error`` = ``{"message",
        "exit_code"}``. Best effort (on a full disk the writes may fail; readers then see an interrupted run)."""
        event = {"event": "error" if status == "failed" else "interrupted", "message": message,
                 "exit_code": int(exit_code), "time": round(time.time(), 3)}  # fmt: skip
        try:
            if self.events is not None:
                self.events.append(event)
        except OSError:
            pass
        try:
            results = self.read_results()
            if isinstance(results, dict) and results.get("status") != "complete":
                results["status"] = status
                results["error"] = {"message": message, "exit_code": int(exit_code)}
                atomic_write_json(self.results_path, results)
        except (OSError, LhBenchError):
            pass
