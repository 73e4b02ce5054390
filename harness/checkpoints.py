"""Checkpoints of a continual run: writing them, pruning old ones, and finding where to resume.

A checkpoint (``checkpoints/seed<S>/ckpt_<NNNNNN>.pt``, index 0 before training, then 1, 2, ... at every
evaluation) holds the learner's ``state_dict``, the seed's :class:`~lh_bench.harness.results.SeedState`, the
global random generators' states and the events log's length; ``checkpoints/seed<S>/initial.pt`` holds the
learner as it was built. Writing goes through :func:`~lh_bench.harness.run_dir.save_checkpoint` (atomic).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from lh_bench.errors import LhBenchError

from .results import SeedState
from .run_dir import RunDir, RunDirError, global_rng_states, load_checkpoint, save_checkpoint

CHECKPOINT_FORMAT = 1
KEEP_CHOICES = ("all", "task_ends", "last")
NUMBERED_KEYS = ("format", "seed", "index", "kind", "learner", "harness", "rng", "events_offset")
RNG_KEYS = ("python", "numpy", "torch")


def checked_payload(path: Path, payload: object, keys: Sequence[str]) -> dict:
    """``payload`` if it is a checkpoint of this format with ``keys`` (a numbered one: a valid seed state and
    generator states too); else :class:`RunDirError` naming the file."""
    why = None
    if not isinstance(payload, dict) or payload.get("format") != CHECKPOINT_FORMAT:
        why = f"not an lh-bench checkpoint of format {CHECKPOINT_FORMAT}"
    elif missing := [k for k in keys if k not in payload]:
        why = f"it lacks {', '.join(missing)}"
    elif "harness" in keys:
        rng = payload["rng"]
        if not isinstance(rng, dict) or any(k not in rng for k in RNG_KEYS):
            why = "its random generator states are incomplete"
        else:
            try:
                SeedState.from_dict(payload["harness"])
            except (TypeError, ValueError, KeyError) as exc:
                why = f"its harness state cannot be read ({type(exc).__name__}: {exc})"
    if why is not None:
        raise RunDirError(f"{path}: {why}; delete it to resume from the checkpoint before, or start a new run")
    return payload


class Checkpointer:
    """Checkpoints of one run directory; ``keep``: which numbered checkpoints survive (see :data:`KEEP_CHOICES`:
    every one, those at task ends plus the initial and the latest, or the latest)."""

    def __init__(self, run_dir: RunDir, keep: str = "task_ends"):
        if keep not in KEEP_CHOICES:
            raise LhBenchError(f"keep_checkpoints must be one of {', '.join(KEEP_CHOICES)}", 2)
        self.dir, self.keep = run_dir, keep

    # -------------------------------------------------------------- the learner as built
    def save_initial(self, seed: int, learner_sd: dict) -> None:
        save_checkpoint(self.dir.checkpoint_path(seed, None), {"format": CHECKPOINT_FORMAT, "learner": learner_sd})

    def initial(self, seed: int) -> dict:
        """The learner's ``state_dict`` as it was built for ``seed``."""
        path = self.dir.checkpoint_path(seed, None)
        return checked_payload(path, load_checkpoint(path), ("format", "learner"))["learner"]

    # -------------------------------------------------------------- numbered checkpoints
    def save(self, state: SeedState, kind: str, learner_sd: dict, log: Callable[[dict], None]) -> Path:
        """Write checkpoint ``state.counter`` (0 for ``kind`` "before", else the next index; ``state.counter`` is
        updated), after logging its ``checkpoint`` event with ``log``, then prune; returns its path."""
        index = state.counter if kind == "before" else state.counter + 1
        state.counter = index
        path = self.dir.checkpoint_path(state.seed, index)
        log({"event": "checkpoint", "kind": kind, "checkpoint": index, "file": path.name})
        payload = {
            "format": CHECKPOINT_FORMAT,
            "seed": state.seed,
            "index": index,
            "kind": kind,
            "learner": learner_sd,
            "harness": state.to_dict(),
            "rng": global_rng_states(),
            "events_offset": self.dir.events.offset(),
        }
        save_checkpoint(path, payload)
        self._prune(state, path)
        return path

    def _prune(self, state: SeedState, latest: Path) -> None:
        if self.keep == "all":
            return
        keep = {latest}
        if self.keep == "task_ends":
            keep |= {self.dir.checkpoint_path(state.seed, 0)}
            keep |= {self.dir.checkpoint_path(state.seed, c["index"]) for c in state.checkpoints if c["end_of_task"]}
        self.dir.prune(state.seed, keep)

    def latest(self, seed: int) -> tuple[Path, dict] | None:
        """(path, payload) of ``seed``'s latest numbered checkpoint, or None."""
        path = self.dir.latest_checkpoint(seed)
        return (path, checked_payload(path, load_checkpoint(path), NUMBERED_KEYS)) if path is not None else None

    def seed_start_offset(self, seeds: Sequence[int], index: int) -> int:
        """Events-log length when seed ``seeds[index]`` started: the previous seed's final checkpoint's, or 0."""
        if index == 0:
            return 0
        prev = self.latest(int(seeds[index - 1]))
        return int(prev[1]["events_offset"]) if prev is not None else 0
