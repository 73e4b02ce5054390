"""The lite tier learner's bare update in float32 vs bf16 autocast, and with other recurrent cores, side by side.

    python -m pytest -n 0 benchmarks/test_update_precision_speed.py --benchmark-columns=median,mean,rounds

The network of the shipped tasks' learner (Type-1: Linear(783, 256), LSTM 256, dueling head) on one torch
thread: online forward, target forward, backward of the summed Q of the actions taken and an Adam step on a
batch of 32 sequences of 80 steps (random inputs, all moves legal).

- ``test_bare_update``: autocast off (what every run does) or on with bfloat16. This measures what bf16
  *updates* could gain; lh-bench does not train in bf16 (it would change the training dynamics and the tier's
  tuning), only ``pool cp --precision bf16`` infers in it.
- ``test_bare_update_by_core``: the same network with a GRU core of the same width and with an LSTM of half the
  width (the lite tier's fresh learner), in float32. A different core is a different learner (its own
  pre-training, no-op check and tuning), not a speed option.
"""

from __future__ import annotations

import copy

import pytest
import torch

from lh_bench.agents.r2d2.net import R2D2Net


def _bare_step(rnn: str = "lstm", hidden: int = 256, bf16: bool = False):
    """One bare update of a fresh network (seeded) on a fixed random batch, as a callable returning the loss."""
    torch.set_num_threads(1)
    torch.manual_seed(0)
    online = R2D2Net(783, 21, hidden=hidden, rnn=rnn)
    target = copy.deepcopy(online)
    opt = torch.optim.Adam(online.parameters(), lr=5e-4, eps=1.5e-5)
    x, legal = torch.rand(80, 32, 783), torch.ones(80, 32, 21)
    action = torch.randint(0, 21, (80, 32))

    def step() -> float:
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            q, _, _ = online(x, legal)
            with torch.no_grad():
                target(x, legal)
            loss = q.float().gather(2, action.unsqueeze(2)).sum()
        opt.zero_grad(set_to_none=True)
        loss.backward()
        opt.step()
        return float(loss.detach())

    return step


@pytest.mark.parametrize("precision", ["fp32", "bf16"])
def test_bare_update(benchmark, precision):
    benchmark.group = "Type-1 bare update, 32 x 80 sequences"
    loss = benchmark.pedantic(_bare_step(bf16=precision == "bf16"), rounds=8, warmup_rounds=2)
    assert torch.isfinite(torch.tensor(loss))


@pytest.mark.parametrize("rnn,hidden", [("lstm", 256), ("gru", 256), ("lstm", 128)])
def test_bare_update_by_core(benchmark, rnn, hidden):
    benchmark.group = "bare update of 32 x 80 sequences by recurrent core"
    loss = benchmark.pedantic(_bare_step(rnn, hidden), rounds=8, warmup_rounds=2)
    assert torch.isfinite(torch.tensor(loss))
