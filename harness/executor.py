"""One executor seam for coarse, embarrassingly parallel jobs (CP blocks of pairs, sweep cells).

:func:`get_executor` returns an object with ``map(fn, items, on_result=None) -> list`` (results in item order;
``on_result(index, result)`` is called as each job finishes, in completion order) and ``close()``; it is also a
context manager. ``fn`` must be a top-level importable function and ``items`` picklable: the backend only decides
*where* a job runs, never what it computes, so results are the same whatever the backend or worker count.

Backends:

- ``local`` with ``workers=1``: runs every job inline, in this process (no pickling, no subprocess).
- ``local`` with ``workers=N>1`` (default: the number of cores): a ``concurrent.futures.ProcessPoolExecutor``
  with the ``spawn`` start method (safe with Numba, torch and threads). A worker that dies fails the map with
  ``BrokenProcessPool``; a sweep is resumable, so rerunning it continues.
- ``ray``: Ray tasks (``ray`` is imported only here, lazily). ``address=None`` starts a private local Ray
  (127.0.0.1, no dashboard, small object store, ``workers`` CPUs); ``address="auto"`` or ``HOST:PORT`` joins a
  running cluster (``ray start --head``). A job whose worker process dies is retried up to ``max_retries`` times.
  Ray reads ``RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER`` when it is imported: if something imported ``ray`` before the
  executor set it, a private Ray binds the host's address instead of 127.0.0.1 (set it in the environment then).
  When ``device`` is CUDA every job asks for ``gpus_per_job`` GPUs (default 1), so Ray places it on a GPU node
  and sets ``CUDA_VISIBLE_DEVICES`` for it.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable
from typing import Any

from lh_bench.errors import LhBenchError

BACKENDS = ("local", "ray")
#: Ray's object store for a private local cluster: results here are small (score arrays, JSON dicts).
RAY_OBJECT_STORE_BYTES = 100 * 1024 * 1024
RAY_ENV = {"RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER": "0", "RAY_USAGE_STATS_ENABLED": "0"}


PARENT_POLL_S = 2.0  # how often a worker process checks that the process that started it is alive
_watching_parent = False


def watch_parent() -> None:
    """In a worker process: SIGTERM to itself as soon as the process that started it is gone, so that a killed
    sweep or ``pool cp`` leaves no workers running (a cell's run marks itself interrupted on SIGTERM). Once per
    process; nothing in the main process."""
    global _watching_parent
    import multiprocessing

    if _watching_parent or multiprocessing.parent_process() is None:
        return
    import signal
    import threading
    import time

    _watching_parent = True
    parent = os.getppid()

    def poll() -> None:
        while os.getppid() == parent:
            time.sleep(PARENT_POLL_S)
        os.kill(os.getpid(), signal.SIGTERM)

    threading.Thread(target=poll, name="lh-bench-watch-parent", daemon=True).start()


def run_job(fn: Callable[[Any], Any], item: Any, threads: int) -> Any:
    """Run one job in a worker with at most ``threads`` Numba / torch threads (the worker's share of the cores:
    without this every worker would start one thread per core and they would fight for them)."""
    import sys

    watch_parent()

    if "numba" in sys.modules or _importable("numba"):
        import numba

        numba.set_num_threads(max(1, min(threads, numba.config.NUMBA_NUM_THREADS)))
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(max(1, threads))
    else:  # a job that imports torch later (a cross-play block with a learned agent) starts with this many
        os.environ["OMP_NUM_THREADS"] = str(max(1, threads))
    return fn(item)


def _importable(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None


class Executor:
    """The seam: ``map`` and ``close``."""

    backend = "?"
    workers = 1

    def map(self, fn: Callable[[Any], Any], items: Iterable[Any], on_result: Callable | None = None) -> list:
        raise NotImplementedError

    def close(self) -> None:
        pass

    def __enter__(self) -> Executor:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"{type(self).__name__}(backend={self.backend!r}, workers={self.workers})"


class InlineExecutor(Executor):
    """Every job in this process, one after the other (``local``, ``workers=1``)."""

    backend = "local"

    def map(self, fn, items, on_result=None) -> list:
        out = []
        for k, item in enumerate(items):
            out.append(fn(item))
            if on_result:
                on_result(k, out[-1])
        return out


class ProcessExecutor(Executor):
    """``concurrent.futures.ProcessPoolExecutor`` (spawn) with ``workers`` processes, created on first use."""

    backend = "local"

    def __init__(self, workers: int):
        self.workers = workers
        self._pool = None

    def map(self, fn, items, on_result=None) -> list:
        import concurrent.futures as cf
        import multiprocessing

        items = list(items)
        if self._pool is None:
            self._pool = cf.ProcessPoolExecutor(self.workers, mp_context=multiprocessing.get_context("spawn"))
        threads = max(1, (os.cpu_count() or 1) // self.workers)
        futures = {self._pool.submit(run_job, fn, item, threads): k for k, item in enumerate(items)}
        out: list[Any] = [None] * len(items)
        try:
            for fut in cf.as_completed(futures):
                k = futures[fut]
                out[k] = fut.result()
                if on_result:
                    on_result(k, out[k])
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise
        return out

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=True)
            self._pool = None


class RayExecutor(Executor):
    """Ray tasks; see the module docstring. Shuts down on ``close`` only the Ray it started itself."""

    backend = "ray"

    def __init__(
        self,
        workers: int | None,
        address: str | None,
        max_retries: int = 3,
        num_gpus: float = 0.0,
        temp_dir: str | None = None,
    ):
        for k, v in RAY_ENV.items():  # before ``import ray``: the loopback address and no usage reporting
            os.environ.setdefault(k, v)
        try:
            import ray
        except ImportError:
            raise LhBenchError("backend 'ray' needs Ray: pip install 'lh-bench[ray]' (or 'ray>=2.9')", 2) from None
        self.ray = ray
        self.max_retries, self.num_gpus = int(max_retries), float(num_gpus)
        self._owned = False
        if not ray.is_initialized():
            kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
            if address is None:
                kwargs.update(
                    num_cpus=workers or os.cpu_count() or 1,
                    object_store_memory=RAY_OBJECT_STORE_BYTES,
                    _node_ip_address="127.0.0.1",
                )
                if temp_dir:
                    kwargs["_temp_dir"] = temp_dir
            else:
                kwargs.pop("include_dashboard")  # a cluster's dashboard is the cluster's business
                kwargs["address"] = address
            try:
                ray.init(**kwargs)
            except (ConnectionError, RuntimeError, ValueError) as exc:
                raise LhBenchError(f"ray: cannot start or join a cluster at {address or 'local'}: {exc}", 2) from exc
            self._owned = True
        self.workers = int(ray.cluster_resources().get("CPU", workers or 1))
        self._remote = None

    def map(self, fn, items, on_result=None) -> list:
        ray = self.ray
        if self._remote is None:
            self._remote = ray.remote(run_job).options(
                num_cpus=1, num_gpus=self.num_gpus, max_retries=self.max_retries, retry_exceptions=False
            )
        refs = [self._remote.remote(fn, item, 1) for item in items]
        index = {ref: k for k, ref in enumerate(refs)}
        out: list[Any] = [None] * len(refs)
        pending = list(refs)
        try:
            while pending:
                done, pending = ray.wait(pending, num_returns=1)
                for ref in done:
                    k = index[ref]
                    out[k] = ray.get(ref)
                    if on_result:
                        on_result(k, out[k])
        except BaseException:
            for ref in pending:
                ray.cancel(ref, force=True)
            raise
        return out

    def close(self) -> None:
        if self._owned and self.ray.is_initialized():
            self.ray.shutdown()
        self._owned = False


def is_cuda(device: str | None) -> bool:
    return bool(device) and str(device).startswith("cuda")


def get_executor(
    backend: str = "local",
    workers: int | None = None,
    address: str | None = None,
    *,
    device: str = "cpu",
    max_retries: int = 3,
    gpus_per_job: float | None = None,
    ray_temp_dir: str | None = None,
) -> Executor:
    """The executor of ``backend`` (``local`` or ``ray``); see the module docstring.

    ``workers``: processes (``local``; default ``os.cpu_count()``; 1 = inline) or CPUs of a private local Ray.
    ``address``: a Ray cluster to join (``auto`` or ``HOST:PORT``); only for ``ray``. ``device``: the device the
    jobs use; CUDA makes Ray jobs request ``gpus_per_job`` GPUs (default 1).
    """
    if backend not in BACKENDS:
        raise LhBenchError(f"unknown backend {backend!r} (expected one of {', '.join(BACKENDS)})", 2)
    if workers is not None and (not isinstance(workers, int) or workers < 1):
        raise LhBenchError(f"workers must be an integer >= 1, got {workers!r}", 2)
    if backend == "local":
        if address is not None:
            raise LhBenchError("--address is only for the ray backend", 2)
        n = workers or os.cpu_count() or 1
        return InlineExecutor() if n == 1 else ProcessExecutor(n)
    gpus = (1.0 if gpus_per_job is None else float(gpus_per_job)) if is_cuda(device) else 0.0
    return RayExecutor(workers, address, max_retries=max_retries, num_gpus=gpus, temp_dir=ray_temp_dir)


def add_executor_arguments(parser) -> None:
    """``--backend``, ``--workers`` and ``--address`` on an argparse parser (for CLI commands)."""
    parser.add_argument("--backend", default="local", choices=BACKENDS, help="where jobs run (default local)")
    parser.add_argument(
        "--workers", type=int, default=None, metavar="N", help="worker processes (default: cores; 1 = in-process)"
    )
    parser.add_argument(
        "--address", default=None, help="ray only: join this cluster (auto or HOST:PORT) instead of a local Ray"
    )


def executor_from_args(args, device: str = "cpu") -> Executor:
    return get_executor(args.backend, args.workers, args.address, device=device)
