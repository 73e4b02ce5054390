"""Hostile and malformed files for the reliability corpus (tests/harness/test_hostile_inputs.py): YAML bombs,
deep nesting, broken weights, code that must not run, and a snapshot of a folder to prove nothing changed."""

from __future__ import annotations

import hashlib
import textwrap
from pathlib import Path

import yaml
from cl_helpers import SMOKE, write_task

EVIL_MARKER = "EXECUTED"
#: a module that leaves a marker file when it is imported: if the marker appears, code ran
EVIL_MODULE = textwrap.dedent(
    f"""
    import numpy as np
    open({EVIL_MARKER!r}, "w").write("this code ran")

    class Evil:
        encoding = "hle"

        def reset(self, batch_size, seed):
            pass

        def act(self, obs, legal, first):
            return np.argmax(legal, axis=1)
    """
)


def billion_laughs(levels: int = 9, width: int = 9) -> str:
    """A YAML document of a few hundred bytes whose aliases expand to ``width ** levels`` strings."""
    lines = [f"a0: &a0 [{', '.join(['lol'] * width)}]"]
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]")
    return "\n".join(lines) + "\n"


def task_text(**changes) -> str:
    """The tiny task of cl_helpers.write_task as YAML, with top-level keys replaced by ``changes``."""
    spec = {
        "id": "t-cl",
        "version": 1,
        "encoding": "hle",
        "learner": "van-den-bergh",
        "partners": ["piers", "iggi"],
        "held_out": ["outer"],
        "evaluation": {"eval_every": 1, "games": 16, "few_shot": {"enabled": True, "updates": 2}},
        "seeds": {"train": [3, 4, 5, 6, 7], "eval": 77},
        "budgets": {"smoke": dict(SMOKE)},
    }
    spec.update(changes)
    return yaml.safe_dump(spec, sort_keys=False)


def smoke_budget(**changes) -> dict:
    return {"smoke": {**SMOKE, **changes}}


def write(path: Path, text: str | bytes) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text)
    return path


def weights_task(area: Path, payload: bytes, name: str = "w.pt") -> Path:
    """A task whose learner is the weights file ``payload`` (with its true sha256), in ``area``."""
    write(area / name, payload)
    sha = hashlib.sha256(payload).hexdigest()
    return write(area / "task.yaml", task_text(learner={"weights": name, "sha256": sha, "id": "r2d2-iql-t1-s1"}))


def wrong_shape_weights() -> bytes:
    """A pool R2D2 weights file with one tensor of the wrong shape (a valid torch file, a useless network)."""
    import io

    import torch

    from lh_bench.harness.pool import POOL_DIR

    d = torch.load(POOL_DIR / "pool_weights" / "r2d2-iql-t1-s1.pt", weights_only=True)
    first = next(iter(d["net"]))
    d["net"][first] = torch.zeros(3, 3)
    buf = io.BytesIO()
    torch.save(d, buf)
    return buf.getvalue()


def pickle_payload() -> bytes:
    """A torch file whose unpickling would run code (os.system): weights_only loading must refuse it."""
    import io
    import os

    import torch

    class Payload:
        def __reduce__(self):
            return (os.system, ("touch PWNED",))

    buf = io.BytesIO()
    torch.save({"format": "x", "net": Payload()}, buf)
    return buf.getvalue()


def tree(root: Path, exclude: Path | None = None) -> dict[str, str]:
    """relative path -> sha256 (files) or "dir" of everything below ``root`` but ``exclude`` and ``__pycache__``
    (Python's bytecode cache of an imported agent file)."""
    out = {}
    for p in sorted(root.rglob("*")):
        if "__pycache__" in p.parts:
            continue
        if exclude is not None and (p == exclude or exclude in p.parents):
            continue
        rel = str(p.relative_to(root))
        out[rel] = "dir" if p.is_dir() else hashlib.sha256(p.read_bytes()).hexdigest()
    return out


__all__ = ["EVIL_MARKER", "EVIL_MODULE", "billion_laughs", "smoke_budget", "task_text", "tree", "weights_task",
           "write", "write_task", "wrong_shape_weights", "pickle_payload"]  # fmt: skip
