"""The learner's update next to the bare network work of the same batch (``lh-bench bench train``).

An update (:meth:`R2D2Agent.update`) is: prioritized sampling of the batch's sequences, decoding the packed
observations into the network input, the target network's forward pass, the online forward pass, the double-Q
loss (n-step returns, Huber, importance weights, priorities, AUX and BC terms when on), backward, gradient
clipping, Adam and the priority update. The *bare* reference is the network work alone on batches decoded
beforehand (a few in turn): the online forward pass, the target forward pass, ``backward`` of the summed Q of
the actions taken, and an Adam step, on copies of the two networks (the agent's own are untouched). The harness
share is ``t_update / t_bare - 1``; the two alternate in slices so that both see the same machine.
"""

from __future__ import annotations

import copy
import time

import numpy as np
import torch

BATCHES = 8  # decoded batches the bare reference cycles through


def bare_step_fn(agent, batch_size: int):
    """A callable doing one bare forward + backward + Adam step of ``agent``'s network on one fixed batch."""
    online = copy.deepcopy(agent.online)
    target = copy.deepcopy(agent.target)
    opt = torch.optim.Adam(online.parameters(), lr=agent.lr, eps=agent.config.adam_eps)
    batches = [agent.replay.decode(agent.replay.sample(batch_size)[0], agent.device) for _ in range(BATCHES)]
    turn = [0]

    def step() -> None:
        b = batches[turn[0] % BATCHES]  # a few sampled batches in turn: lengths (T) as the updates see them
        turn[0] += 1
        x, legal, action = b["x"], b["legal"], b["action"]
        q, _, _ = online(x, legal)
        with torch.no_grad():
            target(x, legal)
        opt.zero_grad(set_to_none=True)
        q.gather(2, action.unsqueeze(2)).sum().backward()
        opt.step()

    step.batch_steps = [
        int(b["x"].shape[0]) for b in batches
    ]  # T (its longest sequence) of each batch: an update's cost scales with it
    return step


def update_vs_bare(agent, updates: int = 20, slice_len: int = 2, sync=lambda: None) -> dict:
    """Updates/s and bare steps/s of ``agent`` (its replay ready), ``updates`` of each in alternating slices of
    ``slice_len``; ``harness_share`` is the median over slices of update time / bare time - 1."""
    cfg = agent.config
    bs = cfg.batch_size
    if agent.replay.layout.seats > 1 and cfg.vdn_halves:
        bs = max(1, bs // agent.replay.layout.seats)
    bare = bare_step_fn(agent, bs)
    agent.update()
    bare()  # warm-up
    up_t, bare_t = [], []
    for _ in range(max(1, updates // slice_len)):
        sync()
        t0 = time.perf_counter()
        for _ in range(slice_len):
            agent.update()
        sync()
        up_t.append((time.perf_counter() - t0) / slice_len)
        t0 = time.perf_counter()
        for _ in range(slice_len):
            bare()
        sync()
        bare_t.append((time.perf_counter() - t0) / slice_len)
    ratio = np.asarray(up_t) / np.asarray(bare_t)
    return {
        "updates_per_s": 1.0 / float(np.median(up_t)),
        "bare_steps_per_s": 1.0 / float(np.median(bare_t)),
        "harness_share": float(np.median(ratio)) - 1.0,
        "harness_share_quartiles": [float(v) - 1.0 for v in np.percentile(ratio, [25, 75])],
        "slices": len(up_t),
        "batch_steps_mean": float(np.mean(bare.batch_steps)),
    }
