"""The cross-play matrix's pairs with a learned agent, many pairs in one engine and one network call per agent.

:func:`play_pairs` plays K pairs over the same G deals (agent ``pairs[k][0]`` in seat ``seat_a[g]`` of game g)
as K * G games of one :class:`~lh_bench.suite.engine.HanabiEngine` (row ``k * G + g``). Every step, each learned
agent acts for all its *segments* (one segment = one role of one pair: G rows) in one forward pass, every rule
agent's segment is decided by one Numba call for all rule segments
(:func:`lh_bench.agents.rule_segments.act_segments`), and the engine steps once.

The scores are those of :func:`lh_bench.harness.evaluate.play_policy_games` pair by pair, bit for bit:

- a segment holds the same G rows (finished games and seats not on turn included) with the same inputs and
  recurrent state as the pair's own policy object would; the network computes every row independently of the
  others in its batch (checked in ``tests/harness/test_learned_pairs.py``);
- the greedy move is the paper's ``argmax((1 + adv - adv.min()) * legal)`` with the minimum taken over the
  segment (the batch the pair's own policy would have seen), not over the whole forward pass;
- rule segments draw their randomness as a ``RuleBasedPolicy`` reset with the pair's reset seed (0 for the
  first role, 1 for the second) does;
- the SAD greedy section comes from the move of the seat that moved (a learned agent's greedy move, a rule
  agent's move), zeros on the first step.

A pair whose G games have all ended leaves the forward passes (its rows are dropped from the recurrent state),
which changes nothing for the others. Policies: :class:`~lh_bench.agents.rule_policy.RuleBasedPolicy` and
:class:`~lh_bench.agents.r2d2.agent.R2D2Agent` (the pool's two kinds); the learned ones are run greedily on their
own device, the engine on the CPU.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from lh_bench.errors import LhBenchError
from lh_bench.suite.engine import HanabiEngine
from lh_bench.suite.rules import GameConfig
from lh_bench.suite.thread_choice import ThreadChoice

MAX_STEPS = 1000


class _LearnedSegments:
    """One learned agent's segments: rows, recurrent state, input buffers."""

    def __init__(self, agent, segs: list[tuple[int, int]], G: int):
        import torch

        self.agent, self.net, self.G = agent, agent.online, G
        self.segs = segs  # (pair k, role r)
        self.device = agent.device
        self.hid = self.net.initial_state(len(segs) * G, self.device)
        self.torch = torch
        self.max_threads = torch.get_num_threads()
        self.threads = ThreadChoice(lambda: self.max_threads if self.device.type == "cpu" else 1)

    def drop(self, keep: np.ndarray) -> None:
        """Keep only the segments ``keep`` (bool per segment)."""
        if keep.all():
            return
        rows = np.repeat(keep, self.G)
        idx = self.torch.from_numpy(np.flatnonzero(rows)).to(self.device)
        self.hid = self.hid.index_select(2, idx)
        self.segs = [s for s, k in zip(self.segs, keep) if k]

    def act(self, x: np.ndarray, legal: np.ndarray) -> np.ndarray:
        """Greedy moves int64[S*G] for inputs ``x`` float32[S*G, D] and ``legal`` uint8[S*G, A]."""
        torch = self.torch
        S, G = len(self.segs), self.G
        xt = torch.from_numpy(x).to(self.device)
        lt = torch.from_numpy(legal).to(self.device).float()

        def forward(threads: int):
            torch.set_num_threads(threads)
            try:
                with torch.no_grad():
                    o, hid = self.net.core(xt.unsqueeze(0), self.hid)
                    adv = self.net.fc_a(o[0]).view(S, G, -1)
                    m = adv.reshape(S, -1).min(dim=1).values.view(S, 1, 1)  # each segment's own adv.min()
                    score = (1 + adv - m) * lt.view(S, G, -1)
                    return score.argmax(-1).reshape(S * G), hid
            finally:
                torch.set_num_threads(self.max_threads)

        # one torch thread or all: whichever is faster under the machine's load (the same numbers either way)
        greedy, self.hid = self.threads.run(lambda: forward(1), lambda: forward(self.max_threads), work=S * G)
        return greedy.cpu().numpy() if greedy.device.type != "cpu" else greedy.numpy()


def _rule_arrays(policies: Sequence[Any]):
    from lh_bench.agents.rule_pool import spec_arrays

    return spec_arrays([p.spec for p in policies])


def play_pairs(
    pairs: Sequence[tuple[int, int]],
    policies: Sequence[Any],
    names: Sequence[str],
    deal_seeds: np.ndarray,
    seat_a: np.ndarray,
    cfg: GameConfig | None = None,
) -> np.ndarray:
    """int8[K, G] final scores of the K ``pairs`` (indices into ``policies`` / ``names``) over the deals
    ``deal_seeds`` uint64[G], the pair's first agent in seat ``seat_a[g]`` of game g; see the module docstring.
    A policy object may appear in several pairs and twice in one (self-play): each (pair, role) is its own
    segment with its own recurrent state or generators."""
    from lh_bench.agents.r2d2.agent import R2D2Agent
    from lh_bench.agents.rule_policy import RuleBasedPolicy
    from lh_bench.agents.rule_segments import act_segments
    from lh_bench.agents.rule_view import VIEW_LEN
    from lh_bench.suite.observe import encode_sad, greedy_section

    cfg = cfg or GameConfig()
    pairs = [(int(a), int(b)) for a, b in pairs]
    deal_seeds = np.asarray(deal_seeds, dtype=np.uint64)
    G, K = len(deal_seeds), len(pairs)
    seat_a = np.asarray(seat_a, dtype=np.int64)
    for p in policies:
        if not isinstance(p, RuleBasedPolicy | R2D2Agent):
            raise TypeError(f"play_pairs plays rule-based and R2D2 policies, got {type(p).__name__}")
    B = K * G
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(np.tile(deal_seeds, K))
    seat = np.empty((2, B), dtype=np.int64)  # seat of each role in each row
    seat[0] = np.tile(seat_a, K)
    seat[1] = 1 - seat[0]

    learned: dict[int, _LearnedSegments] = {}
    rule_segs: list[tuple[int, int]] = []
    for k, (a, b) in enumerate(pairs):
        for r, i in enumerate((a, b)):
            if isinstance(policies[i], R2D2Agent):
                learned.setdefault(i, []).append((k, r))
            else:
                rule_segs.append((k, r))
    learned = {i: _LearnedSegments(policies[i], segs, G) for i, segs in learned.items()}
    needs_hle = bool(rule_segs)
    needs_greedy = any(policies[i].encoding == "sad_greedy" for i in learned)
    rule_ids = sorted({pairs[k][r] for k, r in rule_segs})
    if rule_segs:
        codes, params = _rule_arrays([policies[i] for i in rule_ids])
        local = {i: n for n, i in enumerate(rule_ids)}
        n_rule = len(rule_segs) * G
        rule_games = np.zeros(n_rule, dtype=np.int64)
        rule_rng = np.zeros(n_rule, dtype=np.uint64)
        rule_out = np.empty(n_rule, dtype=np.int64)
        w = np.zeros(VIEW_LEN, dtype=np.int64)

    def seg_rows(segs):
        """(rows int64[S*G], seats int64[S*G]) of segments (k, r)."""
        if not segs:
            return np.zeros(0, np.int64), np.zeros(0, np.int64)
        rows = np.concatenate([np.arange(k * G, (k + 1) * G) for k, _ in segs])
        seats = np.concatenate([seat[r, k * G : (k + 1) * G] for k, r in segs])
        return rows, seats

    P, noop = cfg.players, cfg.noop
    hle = np.empty((B, P, cfg.hle_dim), dtype=np.uint8) if needs_hle else None
    sad = np.empty((B, P, cfg.sad_dim), dtype=np.float32)
    tail = np.zeros((B, P, cfg.last_action_dim), dtype=np.float32) if needs_greedy else None
    finished = np.zeros(B, dtype=np.bool_)
    pair_done = np.zeros(K, dtype=np.bool_)
    rule_rows, rule_seats = seg_rows(rule_segs)
    rule_meta = None
    for step in range(MAX_STEPS):
        mask = eng.legal_mask()
        actions = np.full((B, P), noop, dtype=np.int64)
        if learned:
            encode_sad(eng, out=sad)
        for i, ls in learned.items():
            rows, seats = seg_rows(ls.segs)
            if not len(rows):
                continue
            x = sad[rows, seats]
            if policies[i].encoding == "sad_greedy":
                x = np.concatenate([x, tail[rows, seats]], axis=1)
            legal = mask[rows, seats]
            a = ls.act(np.ascontiguousarray(x), np.ascontiguousarray(legal))
            if not (legal[np.arange(len(a)), a] != 0).all():
                raise LhBenchError(f"agent {names[i]} chose an illegal move at step {step}")
            actions[rows, seats] = a
        if rule_segs and len(rule_rows):
            eng.encode_hle(hle)
            if rule_meta is None or rule_meta[0] != len(rule_segs):
                seg_agent = np.array([local[pairs[k][r]] for k, r in rule_segs], dtype=np.int64)
                seg_seed = np.array([r for _, r in rule_segs], dtype=np.int64)  # play_policy_games' reset seeds
                rule_meta = (len(rule_segs), seg_agent, seg_seed)
            _, seg_agent, seg_seed = rule_meta
            obs = np.ascontiguousarray(hle[rule_rows, rule_seats])
            legal = np.ascontiguousarray(mask[rule_rows, rule_seats])
            first = np.full(len(rule_rows), step == 0, dtype=np.bool_)
            n = len(rule_rows)
            bad = act_segments(codes, params, seg_agent, seg_seed, G, obs, legal, first, rule_games[:n],
                               rule_rng[:n], w, rule_out[:n])  # fmt: skip
            if bad >= 0:
                k, r = rule_segs[bad // G]
                raise LhBenchError(f"rule agent {names[pairs[k][r]]} chose an illegal move in row {bad % G}")
            actions[rule_rows, rule_seats] = rule_out[:n]
        if needs_greedy:
            cur = eng.cur_player.astype(np.int64)
            greedy = np.where(finished, -1, actions[np.arange(B), cur])
            greedy = np.where(greedy == noop, -1, greedy)
            greedy_section(eng, greedy, out=tail)
        _, done = eng.step(actions)
        finished |= done
        now_done = finished.reshape(K, G).all(axis=1)
        if now_done.all():
            return eng.score.reshape(K, G).astype(np.int8)
        if (now_done != pair_done).any():
            pair_done = now_done
            for ls in learned.values():
                ls.drop(np.array([not pair_done[k] for k, _ in ls.segs], dtype=np.bool_))
            keep = np.array([not pair_done[k] for k, _ in rule_segs], dtype=np.bool_)
            if rule_segs and not keep.all():
                rows_keep = np.repeat(keep, G)
                m = int(rows_keep.sum())
                rule_games[:m] = rule_games[: len(rows_keep)][rows_keep]
                rule_rng[:m] = rule_rng[: len(rows_keep)][rows_keep]
                rule_segs = [s for s, kk in zip(rule_segs, keep) if kk]
                rule_rows, rule_seats = seg_rows(rule_segs)
    raise RuntimeError(f"games still running after {MAX_STEPS} steps (engine bug?)")
