"""How many threads torch uses beside Numba: a fixed split for learners and learned partners, and the warning
when the environment asks for more threads than this process has cores.

The engine's batch kernels run on Numba's threads (serial or parallel by timing: :mod:`lh_bench.suite.
thread_choice`); the learner's and the learned partners' networks run on torch's intra-op threads. torch
starts with one thread per core, and Numba's ``omp`` threading layer resets torch's count to its own after every
parallel region; a small network acting on B games then spends its time waking and joining threads: on a busy
2-core machine a user's torch learner acted 15-30x slower than with one thread (docs/performance.md).

So the harness (``lh-bench run``, ``check agent``, ``eval``, ``lh_bench.run``) calls :func:`configure` once:
torch gets ``threads`` intra-op threads (``--threads N``; default ``LH_BENCH_TORCH_THREADS`` or 1), Numba keeps
its own count, and :func:`pin` (called by :func:`~lh_bench.harness.play.guarded_call` before every call into a
policy) puts torch's count back whenever a Numba region changed it. It warns, once, when ``OMP_NUM_THREADS``,
``MKL_NUM_THREADS``, ``NUMBA_NUM_THREADS`` or the torch count exceeds the cores this process may run on.
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable

from lh_bench.errors import LhBenchError

ENV = "LH_BENCH_TORCH_THREADS"
THREAD_VARIABLES = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")

_torch_threads: int | None = None  # the configured count (None: not configured, torch is left alone)


def available_cores() -> int:
    """The cores this process may run on (its CPU affinity, else the machine's count)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):
        return max(1, os.cpu_count() or 1)


def default_threads() -> int:
    """``LH_BENCH_TORCH_THREADS`` when set (a positive integer), else 1."""
    raw = os.environ.get(ENV, "").strip()
    if not raw:
        return 1
    if not raw.isdigit() or int(raw) < 1:
        raise LhBenchError(f"{ENV}={raw!r}: expected a positive integer", 2)
    return int(raw)


def oversubscription(torch_threads: int, cores: int, environ: dict | None = None) -> list[str]:
    """The thread settings above ``cores``: ``NAME=N`` for each variable of :data:`THREAD_VARIABLES` and the
    torch count (pure)."""
    environ = os.environ if environ is None else environ
    out = []
    for name in THREAD_VARIABLES:
        raw = str(environ.get(name, "")).strip()
        if raw.isdigit() and int(raw) > cores:
            out.append(f"{name}={raw}")
    if torch_threads > cores:
        out.append(f"torch threads {torch_threads}")
    return out


def configure(threads: int | None = None, warn: Callable[[str], None] | None = None) -> dict:
    """Give torch ``threads`` intra-op threads (default :func:`default_threads`) for the rest of the process and
    warn (``warn(line)``, default stderr) about oversubscription; returns ``{"torch", "numba", "cores"}`` (what
    the run manifest records)."""
    global _torch_threads
    if threads is not None and threads < 1:
        raise LhBenchError(f"--threads must be >= 1, got {threads}", 2)
    n = int(threads) if threads is not None else default_threads()
    cores = available_cores()
    import numba
    import torch

    numba_threads = int(numba.get_num_threads())  # first: Numba's omp layer may set torch's count as it starts
    torch.set_num_threads(n)
    _torch_threads = n
    problems = oversubscription(n, cores)
    if problems:
        line = (f"lh-bench: warning: {', '.join(problems)} but this process may use {cores} core(s): threads will "
                "wait for each other (see docs/performance.md)")  # fmt: skip
        (warn or (lambda text: print(text, file=sys.stderr)))(line)
    return {"torch": n, "numba": numba_threads, "cores": cores}


def pin() -> None:
    """Put torch's thread count back to the configured one if something (a parallel Numba region) changed it;
    nothing when :func:`configure` was not called or torch is not loaded."""
    if _torch_threads is None:
        return
    torch = sys.modules.get("torch")
    if torch is not None and torch.get_num_threads() != _torch_threads:
        torch.set_num_threads(_torch_threads)


def configured() -> int | None:
    """The configured torch thread count (None before :func:`configure`)."""
    return _torch_threads
