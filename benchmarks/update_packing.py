"""Sequence packing for the learner's update: the bare network work on padded vs packed batches, side by side.

    python benchmarks/update_packing.py [--type 1] [--rounds 8]

Builds the R2D2 learner of ``lh-bench bench train`` (one torch thread, 128 self-play games filling its replay)
and decodes 8 of its batches of 32 sequences (their real lengths; each batch padded to its longest sequence).
The bare step (online forward, target forward, backward of the summed Q of the actions taken over the valid
steps, Adam) runs on each batch in two ways on two copies of the same network: *padded*, the LSTM over every
step as lh-bench does, and *packed*, ``nn.utils.rnn.pack_padded_sequence`` so that the LSTM skips the padding.
Prints the share of padded steps, the median step time of each (alternating batch by batch) and their ratio,
and how far the packed Q values of the valid steps are from the padded ones (packing changes the rounding: the
LSTM's matrix products see fewer rows per step, and the gradients are summed in another order).
"""

from __future__ import annotations

import argparse
import copy
import time

import numpy as np
import torch
from torch.nn.utils.rnn import pack_padded_sequence, pad_packed_sequence

from lh_bench.agents.r2d2.bench import bench_learner


def packed_forward(net, x: torch.Tensor, legal: torch.Tensor, lens: torch.Tensor) -> torch.Tensor:
    """Q float32[T, N, A] of ``net`` with the LSTM run on the packed valid steps only (padding gives zeros)."""
    h = net.net(x)
    packed = pack_padded_sequence(h, lens.cpu(), enforce_sorted=False)
    o, _ = net.rnn(packed)
    o, _ = pad_packed_sequence(o, total_length=x.shape[0])
    return net.duel(o, legal)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--type", type=int, default=1)
    ap.add_argument("--rounds", type=int, default=8)
    args = ap.parse_args()
    torch.set_num_threads(1)
    agent, _ = bench_learner(args.type, "iql", games=128, batch=32, device="cpu", threads=1, filled=True)
    cfg = agent.config
    batches = [agent.replay.decode(agent.replay.sample(cfg.batch_size)[0], agent.device) for _ in range(8)]
    nets = {}
    for name in ("padded", "packed"):
        online = copy.deepcopy(agent.online)
        nets[name] = (online, copy.deepcopy(agent.target), torch.optim.Adam(online.parameters(), lr=5e-4, eps=1.5e-5))

    def step(name: str, b: dict) -> torch.Tensor:
        online, target, opt = nets[name]
        x, legal, action, lens = b["x"], b["legal"], b["action"], b["seq_len"]
        rows = x.shape[1]
        lens_rows = lens.repeat_interleave(rows // lens.shape[0])
        mask = (torch.arange(x.shape[0]).unsqueeze(1) < lens_rows.unsqueeze(0)).float()
        if name == "padded":
            q, _, _ = online(x, legal)
            with torch.no_grad():
                target(x, legal)
        else:
            q = packed_forward(online, x, legal, lens_rows)
            with torch.no_grad():
                packed_forward(target, x, legal, lens_rows)
        opt.zero_grad(set_to_none=True)
        (q.gather(2, action.unsqueeze(2)).squeeze(2) * mask).sum().backward()
        opt.step()
        return q.detach(), mask

    steps = sum(int(b["seq_len"].sum()) for b in batches)
    padded = sum(b["x"].shape[0] * b["seq_len"].shape[0] for b in batches)
    print(f"{cfg.arch_label()}: {len(batches)} batches, {100 * (1 - steps / padded):.1f}% of their steps padding")
    q_pad, mask = step("padded", batches[0])
    q_pack, _ = step("packed", batches[0])
    diff = float(((q_pad - q_pack).abs() * mask.unsqueeze(2)).max())
    print(f"first batch, same weights: largest |Q padded - Q packed| over valid steps {diff:.3g}")
    times = {"padded": [], "packed": []}
    for r in range(args.rounds):
        b = batches[r % len(batches)]
        for name in ("padded", "packed") if r % 2 == 0 else ("packed", "padded"):
            t0 = time.perf_counter()
            step(name, b)
            times[name].append(time.perf_counter() - t0)
    ratio = float(np.median(np.asarray(times["padded"]) / np.asarray(times["packed"])))
    print(f"bare step, median of {args.rounds}: padded {1e3 * np.median(times['padded']):.0f} ms, packed "
          f"{1e3 * np.median(times['packed']):.0f} ms; padded / packed {ratio:.2f}")  # fmt: skip


if __name__ == "__main__":
    main()
