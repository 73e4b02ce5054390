"""Cross-play with the learned agents in float32 vs bf16 inference: CPU time and how far the numbers move.

    python benchmarks/cp_precision.py [--games 300]

Plays the matrix of the pool's learned agents plus three rule agents (every pair, self-play included) twice in
this process on one torch thread after a short warm-up, fp32 then bf16, and prints each run's process CPU time,
the mean and largest absolute difference of the pair means, the share of pairs whose difference exceeds two
standard errors, and the learned agents' self-play both ways.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from lh_bench.harness.pool.crossplay import compute_cp
from lh_bench.harness.pool.manifest import load_pool

RULE_AGENTS = ["piers", "gr-noooo-onnnn-co-s1", "gr-ooooo-nnnnn-cn-s1"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--games", type=int, default=300)
    args = ap.parse_args()
    torch.set_num_threads(1)
    pool = load_pool()
    ids = [i for i in pool.ids if pool.get(i).kind != "rule"] + RULE_AGENTS
    for precision in ("fp32", "bf16"):  # warm up: compiled kernels, weights, oneDNN's primitives
        compute_cp(pool, ids[:2], games=4, seed=0, use_cache=False, quiet=True, precision=precision)
    runs = {}
    for precision in ("fp32", "bf16"):
        start = time.process_time()
        m = compute_cp(pool, ids, games=args.games, seed=0, use_cache=False, quiet=True, precision=precision)
        runs[precision] = m
        print(f"{precision}: {time.process_time() - start:.1f} CPU-s for {len(ids)} agents x {args.games} games")
    a, b = runs["fp32"], runs["bf16"]
    iu = np.triu_indices(len(ids))
    d = (b.mean - a.mean)[iu]
    z = np.abs(d) / np.sqrt(a.sem[iu] ** 2 + b.sem[iu] ** 2 + 1e-12)
    print(f"pairs {len(d)}: mean |diff| {np.abs(d).mean():.3f}, max {np.abs(d).max():.3f}, mean diff {d.mean():+.3f}")
    print(f"mean s.e.m. {a.sem[iu].mean():.3f}; pairs beyond 2 s.e. {np.mean(z > 2):.1%}")
    learned = [k for k, i in enumerate(ids) if i not in RULE_AGENTS]
    for k in learned:
        print(f"  SP {ids[k]:24s} fp32 {a.mean[k, k]:6.2f}  bf16 {b.mean[k, k]:6.2f}")


if __name__ == "__main__":
    main()
