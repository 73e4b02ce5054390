"""Acting and recording for many rows at once: the fast path behind :class:`~lh_bench.agents.r2d2.agent.R2D2Agent`'s
``act`` / ``observe`` and the self-play actor (:mod:`lh_bench.agents.r2d2.selfplay`).

A *row* is one seat of one game with its own recurrent state (:class:`RowContext`). Every function takes the
agent first and reads its network, device, epsilon list, exploration generator and replay; none changes what the
Policy and Learner faces of the agent mean.

Shapes for N rows: ``x`` float32[N, D] (the network input), ``legal`` [N, A] of 0/1 (uint8, or float32 to save a
conversion), ``first`` bool[N] (a new game starts in that row), actions int64[N].
"""

from __future__ import annotations

import numpy as np
import torch

from .epsilon_greedy import zero_rows
from .net import R2D2Net
from .pcg64_stream import PCG64Words
from .sequence_replay import EpisodeBuilder


class RowContext:
    """Per-row acting state: recurrent state [S, L, N, H], epsilon per row, the last greedy actions."""

    def __init__(self, net: R2D2Net, rows: int, device):
        self.rows = int(rows)
        self.hid = net.initial_state(self.rows, device)
        self.eps = np.zeros(self.rows, dtype=np.float64)
        self.greedy = np.full(self.rows, net.out_dim - 1, dtype=np.int64)
        self._views: tuple | None = None  # (x, legal, x tensor, legal tensor) sharing the arrays' memory
        self.u = np.zeros(0, dtype=np.float64)  # the last exploring step's per-row uniforms

    def u_buffer(self, n: int) -> np.ndarray:
        """``u`` as a float64[n] buffer kept between steps."""
        if self.u.shape[0] != n:
            self.u = np.empty(n, dtype=np.float64)
        return self.u

    def tensors(self, x: np.ndarray, legal: np.ndarray, device) -> tuple[torch.Tensor, torch.Tensor]:
        """``x`` and ``legal`` as float32 tensors on ``device``. On the CPU, arrays that are already contiguous
        float32 are wrapped without a copy, and a caller that passes the same arrays every step (the
        self-play actor's buffers) gets the same wrapping tensors back, which see the arrays' new contents."""
        v = self._views
        if v is not None and v[0] is x and v[1] is legal:
            return v[2], v[3]
        xt = torch.from_numpy(np.ascontiguousarray(x, dtype=np.float32)).to(device)
        lt = torch.from_numpy(np.ascontiguousarray(legal)).to(device).float()
        shares = (
            xt.device.type == "cpu"
            and isinstance(x, np.ndarray)
            and isinstance(legal, np.ndarray)
            and xt.data_ptr() == x.ctypes.data
            and lt.data_ptr() == legal.ctypes.data
        )
        self._views = (x, legal, xt, lt) if shares else None
        return xt, lt


def new_context(agent, rows: int) -> RowContext:
    """A fresh :class:`RowContext` of ``rows`` rows for ``agent``'s network."""
    return RowContext(agent.online, rows, agent.device)


def act_rows(agent, x: np.ndarray, legal: np.ndarray, first: np.ndarray, ctx: RowContext, explore: bool):
    """Actions int64[N] for N rows (see the module docstring for shapes).

    Rows with ``first`` start from the zero recurrent state (and draw a new epsilon when exploring). The greedy
    actions are left in ``ctx.greedy``."""
    greedy = greedy_rows(agent, x, legal, first, ctx, explore)
    if not explore:
        return greedy.copy()
    return explore_actions(agent, ctx, greedy, legal, np.empty(greedy.shape[0], dtype=np.int64))


def greedy_rows(agent, x: np.ndarray, legal: np.ndarray, first: np.ndarray, ctx: RowContext, explore: bool):
    """The first half of :func:`act_rows`: the new recurrent state and epsilon of ``first`` rows, one network step,
    the greedy actions int64[N] (also left in ``ctx.greedy``); with ``explore``, :func:`explore_actions` follows."""
    agent._pin_threads()
    first = np.asarray(first, dtype=np.bool_)
    if first.any():
        f = np.flatnonzero(first)
        if agent._on_cpu and not ctx.hid.requires_grad:
            zero_rows(ctx.hid.numpy(), first)  # in place, as index_fill_ would (without torch's dispatch)
        else:
            ctx.hid.index_fill_(2, torch.from_numpy(f).to(agent.device), 0.0)
        if explore:
            ctx.eps[f] = agent.eps_list[agent.rng.integers(0, len(agent.eps_list), size=f.shape[0])]
    xt, lt = ctx.tensors(x, legal, agent.device)
    if torch.is_grad_enabled():
        with torch.no_grad():
            greedy, ctx.hid = agent.online.act(xt, lt, ctx.hid)
    else:  # the caller turned autograd off around many steps (SelfPlayActor.run)
        greedy, ctx.hid = agent.online.act(xt, lt, ctx.hid)
    greedy = greedy.numpy() if agent._on_cpu else greedy.cpu().numpy()
    ctx.greedy = greedy
    return greedy


def explore_actions(agent, ctx: RowContext, greedy: np.ndarray, legal: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Epsilon-greedy moves ``out`` int64[N] of the rows with greedy moves ``greedy`` int64[N] and legal masks
    ``legal`` [N, A]: row n explores when ``u[n] < ctx.eps[n]`` and then takes the first argmax of
    ``noise[n] * legal[n]``, ``u`` and ``noise`` being the draw ``rng.random(N * (A + 1))`` split as [N] + [N, A].
    The generator ends where that draw leaves it, but only the uniforms that are read are computed
    (:mod:`lh_bench.agents.r2d2.pcg64_stream`); the u's are left in ``ctx.u``."""
    words = agent._rng_words
    if words is None or words.rng is not agent.rng:  # the generator was replaced (reset, load)
        words = agent._rng_words = PCG64Words(agent.rng)
    words.draw(greedy, ctx.eps, np.ascontiguousarray(legal), ctx.u_buffer(greedy.shape[0]), out)
    return out


def _builder_for(agent, rows: int, seats: int) -> EpisodeBuilder:
    b, r = agent.builder, agent.replay
    # ensure_replay would change nothing when the builder fits and shares the replay's layout (the hot path)
    if (
        b is None
        or r is None
        or b.rows != rows
        or b.layout.seats != seats
        or not (b.layout is r.layout or b.layout == r.layout)
    ):
        agent.ensure_replay(seats=seats, rows=rows)
    return agent.builder


def observe_rows(agent, step: dict[str, np.ndarray], first, done, seats: int = 1, rows_per_game: int = 1) -> int:
    """One step of R rows into the agent's episode builder (fields [R, seats, bytes] packed or [R, seats, bits]
    unpacked; ``reward``, ``first``, ``done`` per group of ``rows_per_game`` rows; see
    :meth:`~lh_bench.agents.r2d2.sequence_replay.EpisodeBuilder.add`); returns the episodes pushed."""
    return _builder_for(agent, step["action"].shape[0], seats).add(step, first, done, agent.replay, rows_per_game)


def observe_begin(agent, step: dict[str, np.ndarray], first, seats: int = 1, rows_per_game: int = 1) -> None:
    """:func:`observe_rows` in two halves (the self-play actor's hot path): the observation fields of the step
    (``obs``, ``legal``, optional ``greedy``, ``aux``) now, ..."""
    _builder_for(agent, step["obs"].shape[0], seats).begin(step, first, rows_per_game)


def observe_end(agent, action, reward, done, rows_per_game: int = 1) -> int:
    """... and ``action`` int[R, seats], ``reward``, ``done`` once the move is made (same rows as the
    :func:`observe_begin` before it, nothing else in between). Returns the episodes pushed."""
    return agent.builder.end(action, reward, done, agent.replay, rows_per_game)
