"""The lock of a run directory: one process at a time runs or resumes it.

``DIR/run.lock`` carries an exclusive ``flock`` for as long as a process works in ``DIR``, and that process's PID
as text. The kernel drops the lock when the process ends, however it ends (``kill -9`` included), so a lock is
never stale and nothing needs cleaning up. The file itself stays: deleting it would let a process that opened the
old file believe it holds a lock that a newcomer, who created a new file, holds too.

Readers (``report``, ``compare``, a second ``run``) ask :func:`lock_holder`: the PID holding the lock, or None.
A run whose ``results.json`` says ``running`` while its lock is free was stopped without being able to say so
(``kill -9``, a power cut): it is *interrupted*.
"""

from __future__ import annotations

import errno
import fcntl
import os
import time
from pathlib import Path

from lh_bench.errors import LhBenchError
from lh_bench.exit_codes import BAD_INPUT, EnvironmentFailure

LOCK_NAME = "run.lock"
UNKNOWN_PID = -1


class RunBusy(LhBenchError):
    """The run directory is locked by another process (``pid``; :data:`UNKNOWN_PID` if it wrote none yet)."""

    def __init__(self, directory: Path, pid: int):
        self.pid = pid
        self.holder = f"PID {pid}" if pid != UNKNOWN_PID else "a process that has not written its PID yet"
        super().__init__(
            f"{directory} is in use by another lh-bench process ({self.holder}, holding {directory / LOCK_NAME}); "
            "wait for it to end or choose another --out",
            BAD_INPUT,
        )


def _read_pid(fd: int) -> int | None:
    try:
        raw = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return None
    return int(raw) if raw.isdigit() else None


def lock_holder(directory: str | Path, wait: float = 0.5) -> int | None:
    """PID of the process holding ``directory``'s lock (:data:`UNKNOWN_PID` if it has not written it within
    ``wait`` seconds), or None when nobody holds it (or there is no lock file)."""
    path = Path(directory) / LOCK_NAME
    try:
        fd = os.open(path, os.O_RDONLY | os.O_CLOEXEC)
    except OSError:
        return None
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_SH | fcntl.LOCK_NB)
        except OSError as exc:
            if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                return None
            deadline = time.monotonic() + wait
            while True:
                pid = _read_pid(fd)
                if pid is not None or time.monotonic() > deadline:
                    return pid if pid is not None else UNKNOWN_PID
                time.sleep(0.02)
        fcntl.flock(fd, fcntl.LOCK_UN)
        return None
    finally:
        os.close(fd)


def run_state(directory: str | Path, results: dict | None) -> tuple[str, int | None]:
    """(state, holder PID) of the run in ``directory`` whose results.json holds ``results``: its ``status``
    (``complete``, ``failed``, ``interrupted``; ``none`` before its first checkpoint), except that a ``running`` run
    whose lock is free is ``interrupted`` (its process was killed before it could say so)."""
    status = (results or {}).get("status", "none")
    if status not in ("running", "none"):
        return status, None
    holder = lock_holder(directory)
    if holder is not None:
        return "running", holder
    return ("interrupted" if status == "running" else "none"), None


class RunLock:
    """The exclusive lock of one run directory (see the module docstring); a context manager.

    :meth:`acquire` creates the directory (and its parents) when missing, then takes the lock, retrying for
    ``wait`` seconds (a reader's probe holds it for microseconds); :class:`RunBusy` if another process holds
    it, :class:`~lh_bench.exit_codes.EnvironmentFailure` if the directory cannot be created."""

    def __init__(self, directory: str | Path, wait: float = 1.0):
        self.directory = Path(directory)
        self.path = self.directory / LOCK_NAME
        self.wait = wait
        self.fd: int | None = None

    def acquire(self) -> RunLock:
        try:
            self.directory.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise EnvironmentFailure(
                f"{self.directory}: cannot create the run directory ({exc.strerror or exc})"
            ) from None
        deadline = time.monotonic() + self.wait
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as exc:
                raise EnvironmentFailure(f"{self.path}: cannot create the lock file ({exc.strerror or exc})") from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except OSError as exc:
                os.close(fd)
                if exc.errno not in (errno.EWOULDBLOCK, errno.EAGAIN):
                    raise EnvironmentFailure(f"{self.path}: cannot lock ({exc.strerror or exc})") from None
                if time.monotonic() > deadline:
                    holder = lock_holder(self.directory)
                    if holder is not None:
                        raise RunBusy(self.directory, holder) from None
                time.sleep(0.05)
                continue
            if not self._same_file(fd):  # the file was replaced while we waited: lock the new one
                os.close(fd)
                continue
            os.ftruncate(fd, 0)
            os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
            self.fd = fd
            return self

    def _same_file(self, fd: int) -> bool:
        try:
            now = os.stat(self.path)
        except FileNotFoundError:
            return False
        mine = os.fstat(fd)
        return (mine.st_dev, mine.st_ino) == (now.st_dev, now.st_ino)

    def release(self) -> None:
        """Drop the lock (its PID is erased first)."""
        if self.fd is None:
            return
        try:
            os.ftruncate(self.fd, 0)
        except OSError:
            pass
        os.close(self.fd)  # closing the only descriptor of the open file releases the flock
        self.fd = None

    def __enter__(self) -> RunLock:
        return self.acquire() if self.fd is None else self

    def __exit__(self, *exc) -> None:
        self.release()
