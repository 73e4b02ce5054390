"""The R2D2 network of the paper's agents (Types 1-5): feed-forward trunk, LSTM or GRU core, dueling head with
the legal-move mask, and the AUX own-hand prediction head.

Layers (docs/paper-protocol.md): ``[Linear(D, H), ReLU] + (num_ff - 1) x [Linear(H, H), ReLU]``, then
``nn.LSTM``/``nn.GRU(H, H, num_layers=num_rnn)`` time-major, then ``fc_v = Linear(H, 1)``,
``fc_a = Linear(H, A)`` and ``pred = Linear(H, hand_size * 3)`` (always present, used only with AUX).

Dueling: ``legal_a = a * legal; q = v + legal_a - legal_a.mean(-1)`` (mean over all A actions, illegal ones
counted as 0). The greedy action is the argmax of the advantage over legal actions (the same as over Q).

Shapes: D = 783 (sad) or 838 (sad_greedy), A = 21, H = hidden. Time-major: ``x`` float32[T, N, D], ``legal``
float32[T, N, A]. The recurrent state is one tensor ``hid`` float32[S, L, N, H] with S = 2 for LSTM (h, c)
and S = 1 for GRU; zeros are the initial state (the original uses no stored h0).

Precision: ``set_inference_precision("bf16")`` runs the trunk and the RNN under bfloat16 autocast whenever
autograd is off (acting, evaluation, cross-play), ``set_training_precision("bf16")`` whenever it is on
(updates); features and the recurrent state come back as float32, and the heads and losses run in float32. The
default, ``"fp32"`` for both, computes everything in float32, as every run does. bf16 is about twice as fast on
CPUs with native bf16 dot products (AVX-512 BF16) and changes the numbers (moves differ where two actions'
advantages are within bf16's rounding; gradients are rounded).
"""

from __future__ import annotations

import torch
from torch import nn

from .config import R2D2Config

#: precisions: name -> the autocast dtype of the trunk and RNN (None = float32, no autocast)
PRECISIONS = {"fp32": None, "bf16": torch.bfloat16}


class R2D2Net(nn.Module):
    """Q network of one R2D2 agent."""

    def __init__(
        self,
        in_dim: int,
        out_dim: int = 21,
        hidden: int = 256,
        num_ff: int = 1,
        num_rnn: int = 1,
        rnn: str = "lstm",
        hand_size: int = 5,
    ):
        super().__init__()
        if rnn not in ("lstm", "gru"):
            raise ValueError(f"rnn must be 'lstm' or 'gru', got {rnn!r}")
        self.in_dim, self.out_dim, self.hidden = int(in_dim), int(out_dim), int(hidden)
        self.num_ff, self.num_rnn, self.rnn_type, self.hand_size = int(num_ff), int(num_rnn), rnn, int(hand_size)
        layers: list[nn.Module] = [nn.Linear(self.in_dim, self.hidden), nn.ReLU()]
        for _ in range(self.num_ff - 1):
            layers += [nn.Linear(self.hidden, self.hidden), nn.ReLU()]
        self.net = nn.Sequential(*layers)
        cls = nn.LSTM if rnn == "lstm" else nn.GRU
        self.rnn = cls(self.hidden, self.hidden, num_layers=self.num_rnn)
        self.fc_v = nn.Linear(self.hidden, 1)
        self.fc_a = nn.Linear(self.hidden, self.out_dim)
        self.pred = nn.Linear(self.hidden, self.hand_size * 3)
        self.inference_precision = "fp32"
        self.training_precision = "fp32"

    @classmethod
    def from_config(cls, cfg: R2D2Config, in_dim: int, out_dim: int = 21, hand_size: int = 5) -> R2D2Net:
        return cls(in_dim, out_dim, cfg.hidden, cfg.num_ff, cfg.num_rnn, cfg.rnn, hand_size)

    @property
    def state_slots(self) -> int:
        """S: 2 (LSTM h, c) or 1 (GRU h)."""
        return 2 if self.rnn_type == "lstm" else 1

    def initial_state(self, n: int, device=None) -> torch.Tensor:
        """Zero recurrent state float32[S, L, n, H]."""
        return torch.zeros(self.state_slots, self.num_rnn, n, self.hidden, device=device)

    def set_inference_precision(self, precision: str) -> None:
        """``"fp32"`` (default) or ``"bf16"``: the precision of :meth:`core` when autograd is off."""
        self.inference_precision = _checked(precision)

    def set_training_precision(self, precision: str) -> None:
        """``"fp32"`` (default) or ``"bf16"``: the precision of :meth:`core` when autograd is on."""
        self.training_precision = _checked(precision)

    def core(self, x: torch.Tensor, hid: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        """Trunk + RNN: ``x`` [T, N, D] -> (features float32[T, N, H], new state float32[S, L, N, H])."""
        precision = self.training_precision if torch.is_grad_enabled() else self.inference_precision
        dtype = PRECISIONS[precision]
        if dtype is None:
            return self._core(x, hid)
        with torch.autocast(x.device.type, dtype=dtype):
            o, hn = self._core(x, hid)
        return o.float(), hn.float()

    def _core(self, x: torch.Tensor, hid: torch.Tensor | None) -> tuple[torch.Tensor, torch.Tensor]:
        h = self.net(x)
        if self.rnn_type == "lstm":
            o, (hn, cn) = self.rnn(h, None if hid is None else (hid[0].contiguous(), hid[1].contiguous()))
            return o, torch.stack((hn, cn))
        o, hn = self.rnn(h, None if hid is None else hid[0].contiguous())
        return o, hn.unsqueeze(0)

    def duel(self, o: torch.Tensor, legal: torch.Tensor) -> torch.Tensor:
        """Q [..., A] from features [..., H] and the legal mask [..., A] (0/1 floats)."""
        v = self.fc_v(o)
        legal_a = self.fc_a(o) * legal
        return v + legal_a - legal_a.mean(-1, keepdim=True)

    def forward(
        self, x: torch.Tensor, legal: torch.Tensor, hid: torch.Tensor | None = None
    ) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """Unroll: ``x`` [T, N, D], ``legal`` [T, N, A] -> (q [T, N, A], features [T, N, H], state)."""
        o, hn = self.core(x, hid)
        return self.duel(o, legal), o, hn

    def act(self, x: torch.Tensor, legal: torch.Tensor, hid: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        """One step for N rows: ``x`` [N, D], ``legal`` [N, A], ``hid`` [S, L, N, H] -> (greedy int64[N], state).

        Uses the advantage head only: ``argmax((1 + adv - adv.min()) * legal)``, so illegal actions are never
        chosen (the original's ``R2D2Net.act``)."""
        o, hn = self.core(x.unsqueeze(0), hid)
        adv = self.fc_a(o[0])
        score = (1 + adv - adv.min()) * legal
        return score.argmax(-1), hn

    def aux_logits(self, o: torch.Tensor) -> torch.Tensor:
        """Own-hand trinary logits [..., hand_size, 3] from features [..., H]."""
        return self.pred(o).view(*o.shape[:-1], self.hand_size, 3)


def _checked(precision: str) -> str:
    if precision not in PRECISIONS:
        raise ValueError(f"precision must be one of {', '.join(PRECISIONS)}, got {precision!r}")
    return precision


def greedy_from_q(q: torch.Tensor, legal: torch.Tensor) -> torch.Tensor:
    """argmax over legal actions of ``q`` [..., A] (legal 0/1 floats) -> int64[...]."""
    return (q - (1.0 - legal) * 1e9).argmax(-1)


def num_params(net: nn.Module) -> int:
    return sum(p.numel() for p in net.parameters())
