"""Serial or parallel: each batch call site times both drivers and keeps the faster one.

Every batch kernel comes as a serial driver and a ``prange`` driver that give identical results (each game is
worked on by one thread, whatever the split). Which is faster depends on the machine's load, not on the work: on
two idle cores the parallel driver of a 4096-game batch is about 1.5x faster, but with two CPU-bound processes
beside it the threads of a parallel region wait for each other at every join (a descheduled thread holds the
region up for a time slice) and the parallel driver was 3x *slower* than the serial one. So the choice is made
by measurement, per call site:

- the first call of each driver only warms it up (it may load or compile the kernel); then the two drivers
  alternate until each has ``START`` timings, and from then on the driver with the lower mean cost per unit of
  work over its last ``WINDOW`` timings runs;
- every ``probe`` calls the other driver runs once more so that a change of load is seen; a probe that
  confirms the choice doubles the interval (up to ``MAX_PROBE``), one that reverses it resets it.

The mode can be fixed for the process with ``LH_BENCH_THREADS=auto|serial|parallel`` (or :func:`set_mode`);
with one Numba thread the serial driver always runs.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

MODES = ("auto", "serial", "parallel")
START = 3
WINDOW = 4
MIN_PROBE = 8
MAX_PROBE = 64

_mode = os.environ.get("LH_BENCH_THREADS", "auto").strip().lower() or "auto"
if _mode not in MODES:
    raise ValueError(f"LH_BENCH_THREADS must be one of {', '.join(MODES)}, got {_mode!r}")


def set_mode(mode: str) -> str:
    """Fix the choice for the whole process (``"serial"``, ``"parallel"``) or let it adapt (``"auto"``);
    returns the previous mode."""
    global _mode
    if mode not in MODES:
        raise ValueError(f"mode must be one of {', '.join(MODES)}, got {mode!r}")
    old, _mode = _mode, mode
    return old


def get_mode() -> str:
    return _mode


def numba_threads() -> int:
    """Numba's current thread count (1 when Numba runs serially)."""
    import numba

    return int(numba.get_num_threads())


class ThreadChoice:
    """The serial / parallel choice of one call site (see the module docstring).

    ``run(serial, parallel, *args, work=1.0)`` calls one of the two drivers with ``args`` and returns its result;
    ``work`` is the amount of work of this call (e.g. games x steps) when it varies between calls. ``threads``:
    how many threads the parallel driver would use (default: Numba's count); below 2 the serial one runs.
    """

    __slots__ = ("costs", "seen", "calls", "probe", "next_probe", "last", "threads")

    def __init__(self, threads: Callable[[], int] | None = None) -> None:
        self.threads = threads or numba_threads  # how many threads the parallel driver would get
        self.costs: tuple[list[float], list[float]] = ([], [])  # last WINDOW seconds per unit: serial, parallel
        self.seen = [0, 0]  # calls of each driver so far
        self.calls = 0
        self.probe = MIN_PROBE
        self.next_probe = MIN_PROBE
        self.last = False  # the driver of the last call (True: parallel)

    def cost(self, parallel: bool) -> float | None:
        """Mean seconds per unit of work of a driver over its last timings (None before any)."""
        c = self.costs[int(parallel)]
        return sum(c) / len(c) if c else None

    def preferred(self) -> bool:
        """The driver that currently looks faster (True: parallel); parallel until both are measured."""
        if _mode != "auto":
            return _mode == "parallel"
        s, p = self.cost(False), self.cost(True)
        if s is None or p is None:
            return True
        return p < s

    def pick(self) -> bool:
        """The driver for the next call (True: parallel)."""
        if _mode != "auto":
            return _mode == "parallel"
        if self.threads() < 2:
            return False
        if min(self.seen) < START + 1:  # warm-up, then alternate until both have START timings
            return self.seen[1] <= self.seen[0]
        best = self.preferred()
        if self.calls >= self.next_probe:
            return not best
        return best

    def record(self, parallel: bool, seconds: float, work: float = 1.0) -> None:
        """Book one call of the driver ``parallel`` that took ``seconds`` for ``work`` units."""
        k = int(parallel)
        self.seen[k] += 1
        self.calls += 1
        if self.seen[k] == 1:  # the warm-up call (kernel load or compile): not a timing
            return
        old_best = self.preferred()
        c = self.costs[k]
        c.append(seconds / max(work, 1e-12))
        if len(c) > WINDOW:
            del c[0]
        if self.seen[k] == START + 1 and self.seen[1 - k] >= START + 1:  # the start phase ends here
            self.next_probe = self.calls + self.probe
        elif min(self.seen) > START and self.calls >= self.next_probe and parallel != old_best:
            self.probe = MIN_PROBE if self.preferred() != old_best else min(MAX_PROBE, 2 * self.probe)
            self.next_probe = self.calls + self.probe

    def run(self, serial: Callable, parallel: Callable, *args, work: float = 1.0):
        par = self.pick()
        self.last = par
        t0 = time.perf_counter()
        out = (parallel if par else serial)(*args)
        self.record(par, time.perf_counter() - t0, work)
        return out
