"""The parallel path next to the serial one while CPU-bound background processes share the machine.

:func:`background_load` starts ``n`` processes that spin in a Python loop (each keeps one core busy, as a
training job or a sweep beside the user's run does) and stops them on exit. :func:`threads_under_load` measures
random play with the encoding of every seat (the work of ``lh-bench bench engine``) with the serial driver, the
parallel driver and the engine's choice (:class:`~lh_bench.suite.thread_choice.ThreadChoice`), interleaved in
short slices so that every mode sees the same load; each mode's figure is the median over its slices.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import time

import numpy as np

from .bench import _numba_threads
from .random_play import random_play_parallel, random_play_serial
from .rules import GameConfig
from .state import allocate_state
from .thread_choice import ThreadChoice

MODES = ("serial", "parallel", "auto")


@contextlib.contextmanager
def background_load(n: int):
    """``n`` CPU-bound child processes for the duration of the block (none for ``n = 0``)."""
    procs = [
        subprocess.Popen([sys.executable, "-c", "while True: pass"], stdin=subprocess.DEVNULL)
        for _ in range(max(0, int(n)))
    ]
    try:
        time.sleep(0.5 if procs else 0.0)  # let them start spinning
        yield procs
    finally:
        for p in procs:
            p.kill()
        for p in procs:
            p.wait()


class _Player:
    """One batch of random-play games driven in one mode."""

    def __init__(self, batch: int, mode: str, seed: int = 0):
        cfg = GameConfig()
        self.state = allocate_state(batch)
        self.cfg = cfg.kernel_args()
        self.obs = np.zeros((batch, cfg.players, cfg.hle_dim), dtype=np.uint8)
        self.rng = np.arange(seed + 1, seed + 1 + batch, dtype=np.uint64) * np.uint64(2654435761)
        self.next_seed = np.arange(seed, seed + batch, dtype=np.uint64)
        self.state.status[:] = 1  # every game is dealt on its first step
        self.batch, self.mode, self.choice = batch, mode, ThreadChoice()
        self.iters = max(1, 20000 // batch)

    def call(self) -> None:
        args = (self.state, self.cfg, self.rng, self.next_seed, self.iters, True, self.obs)
        if self.mode == "auto":
            self.choice.run(random_play_serial, random_play_parallel, *args)
        else:
            (random_play_parallel if self.mode == "parallel" else random_play_serial)(*args)

    def steps_per_second(self, seconds: float) -> float:
        steps, t0 = 0, time.perf_counter()
        while True:
            self.call()
            steps += self.iters * self.batch
            dt = time.perf_counter() - t0
            if dt >= seconds:
                return steps / dt


def threads_under_load(batch: int = 4096, load: int = 2, rounds: int = 6, seconds: float = 0.5) -> dict:
    """Steps/s of each mode in ``MODES`` with ``load`` background processes, median over ``rounds`` interleaved
    slices of ``seconds`` (after one warm-up slice each)."""
    players = {m: _Player(batch, m) for m in MODES}
    for p in players.values():
        p.call()  # compile / load the kernels before the load starts
    per: dict[str, list[float]] = {m: [] for m in MODES}
    with background_load(load):
        load_avg = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
        for p in players.values():
            p.steps_per_second(seconds / 2)
        for r in range(rounds):
            order = MODES if r % 2 == 0 else MODES[::-1]
            for m in order:
                per[m].append(players[m].steps_per_second(seconds))
    med = {m: float(np.median(v)) for m, v in per.items()}
    auto = players["auto"].choice
    return {
        "batch": batch,
        "background_processes": load,
        "numba_threads": _numba_threads(),
        "cpu_count": os.cpu_count(),
        "load_average_1min_at_start": load_avg,
        "rounds": rounds,
        "slice_seconds": seconds,
        "steps_per_s": med,
        "slices": per,
        "auto_parallel_share": auto.seen[1] / max(1, sum(auto.seen)),
        "auto_vs_serial": med["auto"] / med["serial"],
        "parallel_vs_serial": med["parallel"] / med["serial"],
    }
