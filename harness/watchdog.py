"""A time limit on agent calls that the agent cannot escape: a watchdog thread and a sentinel process.

:func:`~lh_bench.harness.play.guarded_call` limits a call with ``SIGALRM``: :class:`~lh_bench.harness.play.
CallTimeout` is raised inside the agent's code. An agent can swallow it (``except BaseException``), replace or
cancel the alarm, or sit in compiled code that never gives the interpreter back. While a :class:`Watchdog` is
installed (``lh-bench run --timeout S``), every limited call is also *armed* on it, and two guards stand behind
the signal:

1. a thread that, when a call is still running ``grace`` seconds after its limit, calls ``on_expire(line)`` with
   the one-line error (the run command marks the run directory failed, prints the line and ends the process
   with exit code 1; see :mod:`lh_bench.harness.run_session`);
2. a sentinel process (:mod:`lh_bench.harness.watchdog_sentinel`, standard library only) that reads the armed
   deadline from shared memory and, when the process is still in that call ``extra`` seconds after the thread
   should have acted (compiled code holding the interpreter lock: the thread cannot run), kills it with
   SIGKILL, marks the run directory failed and prints the line itself. The process's exit status is then that of
   SIGKILL (137 in a shell), the only case where it is not 1.

Shared memory layout (little endian): ``u64 seq`` (odd while being written), ``f64 deadline`` (``time.monotonic``
seconds, 0 when nothing is armed), ``u32 len`` + 1024 bytes of the message, ``u32 len`` + 4096 bytes of the run
directory's path (empty until the directory exists).
"""

from __future__ import annotations

import mmap
import os
import struct
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable
from contextlib import contextmanager
from pathlib import Path

SHM_SIZE = 8192
MSG_AT, MSG_MAX = 24, 1024
DIR_AT, DIR_MAX = MSG_AT + MSG_MAX + 4, 4096
TICK = 0.1
SENTINEL = Path(__file__).with_name("watchdog_sentinel.py")

_ACTIVE: Watchdog | None = None


def grace_for(timeout: float) -> float:
    """Seconds the watchdog thread waits past a call's limit before acting: half the limit, in [2, 30]."""
    return min(30.0, max(2.0, 0.5 * float(timeout)))


def active() -> Watchdog | None:
    """The installed watchdog, or None."""
    return _ACTIVE


def timeout_line(agent: str, where: str, what: str, timeout: float) -> str:
    """The one-line error of a call that ran past its limit (the same words as guarded_call's)."""
    return f"agent {agent}: {where}: {what} did not return within {timeout:g} s (timeout)"


class Watchdog:
    """Deadlines of the calls in progress (see the module docstring).

    ``on_expire(line)`` runs on the watchdog thread and must end the process; ``extra``: seconds after the
    thread's moment at which the sentinel acts (None: no sentinel)."""

    def __init__(self, grace: float, on_expire: Callable[[str], None], extra: float | None = 10.0):
        self.grace, self.on_expire, self.extra = float(grace), on_expire, extra
        self._deadline: float | None = None
        self._what: tuple | None = None
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="lh-bench-watchdog", daemon=True)
        self._seq = 0
        self._shm: mmap.mmap | None = None
        self._shm_file = None
        self._sentinel: subprocess.Popen | None = None

    # -------------------------------------------------------------- life cycle
    def start(self) -> Watchdog:
        self._thread.start()
        if self.extra is not None:
            self._start_sentinel()
        return self

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5)
        if self._sentinel is not None:
            try:
                self._sentinel.stdin.close()  # EOF: the sentinel ends
                self._sentinel.wait(timeout=5)
            except (OSError, subprocess.TimeoutExpired):
                self._sentinel.kill()
            self._sentinel = None
        if self._shm is not None:
            self._shm.close()
            self._shm_file.close()
            self._shm = None

    def _start_sentinel(self) -> None:
        self._shm_file = tempfile.TemporaryFile()
        fd = self._shm_file.fileno()
        os.ftruncate(fd, SHM_SIZE)
        self._shm = mmap.mmap(fd, SHM_SIZE)
        try:
            self._sentinel = subprocess.Popen(
                [sys.executable, "-I", "-S", str(SENTINEL), str(fd), str(os.getpid()),
                 repr(self.grace + float(self.extra))],
                stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, pass_fds=(fd,), close_fds=True,
            )  # fmt: skip
        except OSError:  # no sentinel: the thread still guards
            self._sentinel = None

    def set_run_dir(self, path: str | Path) -> None:
        """Tell the sentinel which run directory to mark failed if it has to act."""
        if self._shm is None:
            return
        raw = os.fsencode(str(Path(path).resolve()))[:DIR_MAX]

        def write(shm):
            struct.pack_into("<I", shm, DIR_AT - 4, len(raw))
            shm[DIR_AT : DIR_AT + len(raw)] = raw

        self._write(write)

    # -------------------------------------------------------------- arming
    def arm(self, timeout: float, agent: str, where: str, what: str) -> tuple:
        """Arm a deadline ``timeout`` s from now for the call ``what`` of ``agent`` at ``where``; returns the
        token that :meth:`disarm` takes (the previous state, so that nested calls restore it)."""
        token = (self._deadline, self._what)
        deadline = time.monotonic() + float(timeout)
        self._what = (agent, where, what, float(timeout))
        self._deadline = deadline
        if self._shm is not None:
            self._publish(deadline, timeout_line(agent, where, what, timeout))
        return token

    def disarm(self, token: tuple) -> None:
        self._deadline, self._what = token
        if self._shm is not None:
            if self._deadline is None:
                self._publish(0.0, "")
            else:
                self._publish(self._deadline, timeout_line(*self._what))

    def _publish(self, deadline: float, line: str) -> None:
        raw = line.encode("utf-8", "replace")[:MSG_MAX]

        def write(shm):
            struct.pack_into("<dI", shm, 8, deadline, len(raw))
            shm[MSG_AT : MSG_AT + len(raw)] = raw

        self._write(write)

    def _write(self, fill: Callable) -> None:
        shm = self._shm
        self._seq += 1
        struct.pack_into("<Q", shm, 0, self._seq)  # odd: being written
        fill(shm)
        self._seq += 1
        struct.pack_into("<Q", shm, 0, self._seq)

    # -------------------------------------------------------------- the thread
    def _loop(self) -> None:
        while not self._stop.wait(TICK):
            deadline, what = self._deadline, self._what
            if deadline is None or what is None or time.monotonic() < deadline + self.grace:
                continue
            if (deadline, what) != (self._deadline, self._what):
                continue  # the call ended meanwhile
            line = f"{timeout_line(*what)}; it went on after the timeout signal and was stopped {self.grace:g} s later"
            try:
                self.on_expire(line)
            finally:
                os._exit(1)


@contextmanager
def installed(timeout: float | None, on_expire: Callable[[str], None], sentinel: bool = True):
    """Install a :class:`Watchdog` for calls limited to ``timeout`` seconds (nothing when ``timeout`` is None);
    yields it (or None)."""
    global _ACTIVE
    if timeout is None:
        yield None
        return
    grace = grace_for(timeout)
    dog = Watchdog(grace, on_expire, extra=max(5.0, grace) if sentinel else None).start()
    previous, _ACTIVE = _ACTIVE, dog
    try:
        yield dog
    finally:
        _ACTIVE = previous
        dog.stop()
