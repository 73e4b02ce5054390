"""The learner's whole update, eager vs ``torch.compile``, side by side in one process.

    python benchmarks/update_compile.py [--target loss|net] [--updates 16] [--type 1]

Builds the R2D2 learner of ``lh-bench bench train`` (one torch thread, 128 self-play games filling its replay,
batches of 32 sequences of up to 80 steps), deep-copies it and compiles the copy: ``--target loss`` compiles
``R2D2Agent.loss`` (the two forward passes, the n-step double-Q loss, the priorities), ``--target net`` the two
networks' ``forward``. Both copies start from the same state, so their first update samples the same batch; the
script prints how far the compiled loss is from the eager one, the time the first compiled updates took, and
then the update times of the two in alternating slices of two (median ratio eager / compiled > 1 means the
compiled update is faster).
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np
import torch

from lh_bench.agents.r2d2.bench import bench_learner


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--target", choices=("loss", "net"), default="loss")
    ap.add_argument("--updates", type=int, default=16)
    ap.add_argument("--type", type=int, default=1)
    args = ap.parse_args()
    torch.set_num_threads(1)
    eager, _ = bench_learner(args.type, "iql", games=128, batch=32, device="cpu", threads=1, filled=True)
    cfg = eager.config
    compiled = copy.deepcopy(eager)
    if args.target == "loss":
        compiled.loss = torch.compile(compiled.loss, dynamic=True)
    else:
        for net in (compiled.online, compiled.target):
            net.forward = torch.compile(net.forward, dynamic=True)
    print(f"{cfg.arch_label()}, compiling {args.target}")
    first_eager = eager.update()["loss"]
    t0 = time.perf_counter()
    first_compiled = compiled.update()["loss"]
    for _ in range(2):
        compiled.update()
        eager.update()
    print(f"first 3 compiled updates (compilation included): {time.perf_counter() - t0:.1f} s")
    print(f"first update's loss: eager {first_eager!r}, compiled {first_compiled!r}, |diff| "
          f"{abs(first_eager - first_compiled):.3g}")  # fmt: skip
    t_eager, t_comp = [], []
    for _ in range(max(1, args.updates // 2)):
        for agent, out in ((eager, t_eager), (compiled, t_comp)):
            t0 = time.perf_counter()
            agent.update()
            agent.update()
            out.append((time.perf_counter() - t0) / 2)
    ratio = float(np.median(np.asarray(t_eager) / np.asarray(t_comp)))
    print(f"update, median of {len(t_eager)} slices: eager {1e3 * np.median(t_eager):.0f} ms, compiled "
          f"{1e3 * np.median(t_comp):.0f} ms; eager / compiled {ratio:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
