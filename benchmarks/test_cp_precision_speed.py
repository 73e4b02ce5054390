"""The cross-play matrix's learned pairs in float32 vs bf16 inference, side by side in one run.

    python -m pytest -n 0 benchmarks/test_cp_precision_speed.py --benchmark-columns=median,mean,rounds

One block of :data:`~lh_bench.harness.pool.crossplay.PAIRS_PER_BLOCK` pairs (a learned IQL agent with three rule
agents and itself) over 200 deals, on one torch thread, with ``precision="fp32"`` (the shipped matrix's) and
``"bf16"`` (``lh-bench pool cp --precision bf16``). On CPUs without native bf16 dot products (no AVX-512 BF16
or AMX) bf16 is emulated and may be slower.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from lh_bench.harness.pool.crossplay import deal_plan, learned_block_job
from lh_bench.harness.pool.manifest import load_pool

IDS = ["r2d2-iql-t1-s1", "piers", "van-den-bergh", "gr-noooo-onnnn-co-s1"]
PAIRS = np.array([[0, 1], [0, 2], [0, 3], [0, 0]])


@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_learned_block(benchmark, precision):
    benchmark.group = "CP learned block, 4 pairs x 200 games"
    torch.set_num_threads(1)
    pool = load_pool()
    seeds, seat = deal_plan(200, 0)
    job = (pool, IDS, PAIRS, seeds, seat, "cpu", precision)
    scores = benchmark.pedantic(learned_block_job, args=(job,), rounds=3, warmup_rounds=1)
    assert scores.shape == (4, 200)
