"""Pairs with learned agents played many at once (one engine, one forward pass per agent and step) give the
scores of playing each pair alone, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.harness.pool.crossplay import _pair_scores_policies, deal_plan, learned_block_job, learned_blocks
from lh_bench.harness.pool.manifest import load_pool


@pytest.fixture(scope="module")
def pool():
    return load_pool()


def test_batched_learned_pairs_equal_pair_by_pair(pool):
    ids = pool.ids
    learned = [i for i, a in enumerate(ids) if pool.get(a).kind == "learned"]
    rule = [i for i, a in enumerate(ids) if pool.get(a).kind == "rule"]
    sad = next(i for i in learned if pool.get(ids[i]).encoding == "sad_greedy")
    iql = next(i for i in learned if i != sad)
    pairs = [tuple(sorted((iql, r))) for r in rule[:5:2]] + [tuple(sorted((sad, r))) for r in rule[1:4:2]]
    pairs += [(iql, iql), (sad, sad), tuple(sorted((iql, sad)))]
    pairs = np.array(pairs)
    seeds, seat = deal_plan(500, 0)
    seeds, seat = seeds[:48], seat[:48]
    ref = _pair_scores_policies(pool, ids, pairs, seeds, seat, "cpu")
    is_learned = np.array([pool.get(a).kind == "learned" for a in ids])
    got = {}
    blocks = learned_blocks(ids, pairs, is_learned)
    assert sum(len(b) for b in blocks) == len(pairs)
    for block in blocks:
        for (i, j), row in zip(block, learned_block_job((pool, ids, block, seeds, seat, "cpu", "fp32"))):
            got[(i, j)] = row
    for k, (i, j) in enumerate(pairs):
        assert np.array_equal(got[(i, j)], ref[k]), (ids[i], ids[j])


def test_network_rows_do_not_depend_on_their_batch_or_thread_count(pool):
    """What the batching relies on: each row's advantage and recurrent state are the same whatever rows share
    its forward pass and whatever the torch thread count."""
    import torch

    agent = pool.make_policy(next(a for a in pool.ids if pool.get(a).kind == "learned"))
    net = agent.online
    rng = np.random.default_rng(0)
    n = 300
    x = torch.from_numpy((rng.random((4 * n, agent.in_dim)) < 0.2).astype(np.float32))
    h = torch.from_numpy(rng.standard_normal((2, 1, 4 * n, net.hidden)).astype(np.float32))
    before = torch.get_num_threads()

    def run(xs, hs, threads):
        torch.set_num_threads(threads)
        with torch.no_grad():
            o, hn = net.core(xs.unsqueeze(0), hs)
            return net.fc_a(o[0]), hn

    try:
        big_a, big_h = run(x, h, before)
        for k in range(4):
            rows = slice(k * n, (k + 1) * n)
            for threads in {1, before}:
                a, hn = run(x[rows], h[:, :, rows].contiguous(), threads)
                assert torch.equal(a, big_a[rows]) and torch.equal(hn, big_h[:, :, rows])
    finally:
        torch.set_num_threads(before)
