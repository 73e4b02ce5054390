"""One process's hold on a run directory: check it, lock it, create or resume it, and say how the run ended.

:class:`RunSession` is what ``lh-bench run`` and a sweep cell go through:

1. :meth:`RunSession.precheck` (reads only, before the preflight): the path is absent, empty, a leftover of a killed
   start, or -- with ``resume`` -- a run of the same task, agent, budget, seeds and resolved spec; a non-empty
   folder that is not an lh-bench run is refused (exit 2, nothing written), a corrupt ``manifest.json`` /
   ``spec.yaml`` is a line naming the file, a directory locked by a live process is refused naming its PID;
2. ``with session as run_dir:`` takes the lock (:mod:`~lh_bench.harness.run_lock`), checks again under it (two
   starts racing for one ``--out``: exactly one wins), then creates the directory or opens it for resuming
   (repairing what a kill left, :func:`~lh_bench.harness.run_repair.repair`; the manifest's ``resumes`` entry
   records the repairs and the state it resumed from, e.g. ``interrupted``), and turns SIGTERM / SIGHUP into
   :class:`~lh_bench.exit_codes.Terminated`;
3. when the block raises, the run is marked ``failed`` (or ``interrupted`` for a signal) in ``results.json`` and
   ``events.jsonl`` with the exception's one line and exit code (:func:`~lh_bench.exit_codes.classify`), this
   process's temp files are removed, and the exception goes on; the lock is released in every case.

:meth:`RunSession.watchdog_expired` is the :mod:`~lh_bench.harness.watchdog`'s ``on_expire``: it marks the run
failed, prints the line and ends the process with exit code 1.
"""

from __future__ import annotations

import os
import signal
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path

from lh_bench.exit_codes import AGENT_FAILURE, INTERRUPTED, TERMINATED, Terminated, classify

from .run_dir import RunDir, RunDirError
from .run_lock import RunBusy, RunLock, lock_holder
from .run_repair import clear_dir, inspect_dir, remove_temp_files

_STOPPING = threading.Lock()  # whoever marks the run stopped first (main thread or watchdog) holds it to the end
RESUMABLE = "(run directory {} is resumable with --resume)"


def _raise_terminated(signum, frame):
    raise Terminated()


class RunSession:
    """See the module docstring. ``identity``: the manifest keys a resume must match (task, agent, budget, seeds);
    ``resolved``: the resolved spec; ``manifest``: builds the manifest of a new run; ``start_over``: a folder that
    holds no run is cleared and used (sweep cells, whose folders are the sweep's own)."""

    def __init__(
        self,
        path: str | Path,
        resume: bool,
        identity: dict,
        resolved: dict,
        manifest: Callable[[], dict],
        start_over: bool = False,
    ):
        self.path = Path(path)
        self.resume, self.identity, self.resolved = resume, identity, resolved
        self.make_manifest, self.start_over = manifest, start_over
        self.run_dir = RunDir(self.path)
        self.lock = RunLock(self.path)
        self.opened = False  # the directory holds this run (created or opened): failures are recorded in it
        self._signals: dict[int, object] = {}

    # -------------------------------------------------------------- checks
    def precheck(self) -> None:
        """The checks of step 1 (reads only)."""
        self._check_state(under_lock=False)
        if self.resume:
            self._check_identity()

    def _check_state(self, under_lock: bool) -> str:
        state = inspect_dir(self.path)
        out = self.path
        if state.kind == "not_dir":
            raise RunDirError(f"{out} exists and is not a directory; choose another --out")
        if not under_lock:
            pid = lock_holder(out) if state.kind not in ("absent",) else None
            if pid is not None:
                raise RunBusy(out, pid)
        if self.start_over:
            return state.kind
        if state.kind == "damaged":
            raise RunDirError(f"{state.detail}; the run directory {out} is damaged")
        if state.kind == "foreign":
            raise RunDirError(f"{out} is not empty and holds no lh-bench run ({state.detail}); nothing was written, "
                              "choose an empty or new --out")  # fmt: skip
        if self.resume and state.kind != "run":
            raise RunDirError(f"{out} holds no run to resume (no spec.yaml / manifest.json)")
        if not self.resume and state.kind == "run":
            raise RunDirError(f"{out} already holds a run; add --resume to continue it or choose another --out")
        return state.kind

    def _check_identity(self) -> None:
        manifest = self.run_dir.read_manifest()
        stored = {k: manifest.get(k) for k in self.identity}
        if stored != self.identity or self.run_dir.read_spec() != self.resolved:
            diff = [k for k in self.identity if stored[k] != self.identity[k]] or ["the resolved task spec"]
            raise RunDirError(f"{self.path}: --resume with a different {', '.join(diff)} than the run it holds")

    # -------------------------------------------------------------- open / close
    def __enter__(self) -> RunDir:
        self.lock.acquire()
        try:
            kind = self._check_state(under_lock=True)
            if self.start_over and kind != "run":
                clear_dir(self.path)
                kind = "empty"
            if kind == "run" and (self.resume or self.start_over):
                self._check_identity()
                manifest = self.run_dir.open()
                entry = {"time": time.time(), "command_line": list(sys.argv), "from": self._previous_state()}
                if self.run_dir.repairs:
                    entry["repairs"] = list(self.run_dir.repairs)
                manifest.setdefault("resumes", []).append(entry)
                self.run_dir.write_manifest(manifest)
                self.resume = True
            else:
                if kind == "leftover":
                    clear_dir(self.path)
                self.run_dir.create(self.resolved, self.make_manifest())
                self.resume = False
            self.opened = True
            self._catch_signals()
        except BaseException:
            self.lock.release()
            raise
        return self.run_dir

    def _previous_state(self) -> str:
        """How the run stood before this resume (its lock is ours now, so ``running`` means interrupted)."""
        try:
            status = (self.run_dir.read_results() or {}).get("status", "none")
        except RunDirError:
            return "unreadable results.json"
        return "interrupted" if status == "running" else status

    def __exit__(self, kind, exc, tb) -> None:
        try:
            if exc is not None and self.opened:
                with _STOPPING:
                    self.record_stop(exc)
        finally:
            self._restore_signals()
            self.lock.release()

    def record_stop(self, exc: BaseException) -> None:
        """Mark the run stopped by ``exc`` (see the module docstring) and remove this process's temp files."""
        code, line = classify(exc)
        status = "interrupted" if code in (INTERRUPTED, TERMINATED) else "failed"
        remove_temp_files(self.path, os.getpid())
        self.run_dir.mark_stopped(status, line, code)

    def watchdog_expired(self, line: str) -> None:
        """The watchdog's ``on_expire``: record, print, end the process (exit code 1)."""
        _STOPPING.acquire(timeout=10)  # never released: the process ends here
        try:
            if self.opened:
                self.run_dir.mark_stopped("failed", line, AGENT_FAILURE)
                line = f"{line} {RESUMABLE.format(self.path)}"
            os.write(2, f"lh-bench: error: {line}\n".encode("utf-8", "replace"))  # not sys.stderr: its lock may be held
        finally:
            os._exit(AGENT_FAILURE)

    # -------------------------------------------------------------- signals
    def _catch_signals(self) -> None:
        if threading.current_thread() is not threading.main_thread():
            return
        for sig in (signal.SIGTERM, signal.SIGHUP):
            self._signals[sig] = signal.signal(sig, _raise_terminated)

    def _restore_signals(self) -> None:
        for sig, old in self._signals.items():
            signal.signal(sig, old)
        self._signals.clear()
