"""Serial, parallel and the engine's timed choice with two CPU-bound background processes on the machine.

    python -m pytest -n 0 benchmarks/test_threads_under_load.py -s

Starts the load itself (:func:`lh_bench.suite.bench_load.background_load`), measures random play with the
encoding of both seats at B = 4096 in interleaved slices (:func:`lh_bench.suite.bench_load.threads_under_load`)
and prints the medians; ``lh-bench bench engine --load 2`` prints the same.
"""

from __future__ import annotations

import json

from lh_bench.suite.bench_load import threads_under_load


def test_threads_under_load():
    res = threads_under_load(batch=4096, load=2, rounds=6, seconds=0.5)
    res.pop("slices")
    print(json.dumps(res, indent=2))
    assert set(res["steps_per_s"]) == {"serial", "parallel", "auto"}
