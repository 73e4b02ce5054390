"""A small, fast reference learner: a linear Q-learner (Monte-Carlo targets) on the HLE bits, NumPy only.

It implements the whole :class:`~lh_bench.harness.learner.Learner` protocol and is meant for tests, smoke runs
and as a template, not to be competitive.

Model: ``Q(s, a) = W[a] . x(s) + theta[type(a)] . psi(s, a)``.

- ``x`` float64[F], ``F = 658 + 21 + 1``: the seat's HLE canonical bits (uint8[658], times ``bit_scale``), then
  21 numbers read from those bits -- for each own hand slot the probability that the card is playable now and
  that it is dead (uniform over the slot's plausible card types), for each colour / rank whether the partner
  holds a playable card of it whose colour / rank it has not been told, and "one life left" -- then a 1.
  ``W`` float64[A, F], one row per action (``A = 21``).
- ``psi`` float64[A, 3]: features of the action itself, with weights ``theta`` float64[5, 3] shared by the
  actions of one type (discard, play, colour hint, rank hint, no-op), so what is learnt about one slot or
  colour carries over to the others: a play or discard of slot i sees (p playable, p dead) of that slot (a
  play also ``(1 - p playable)`` if one life is left); a hint sees whether it would tell the partner about a
  playable card and how many of its cards it touches (/5).

Acting: greedy over legal actions in ``"eval"`` mode; epsilon-greedy (``epsilon``, uniform over legal moves) in
``"train"`` mode. Ties go to the lowest action id (so the all-zero initial weights discard the oldest card
whenever that is legal). A seat that is not on turn plays the no-op.

Learning: Monte-Carlo Q regression. Each own move is stored when its game ends, with its discounted return
``G_t = sum_k gamma^k R_{t+k}``, where ``R_t`` is the team reward from that move up to the seat's next move
(its own move and the partner's reply). An update takes a minibatch of ``batch_size`` stored moves and makes a
normalised LMS step (``lr / mean(||x||^2 + ||psi||^2)``, averaged per action for ``W`` and per action
type for ``theta``) on the Huber error ``G - Q(s, a)`` (delta 1).
Moves live in a ring buffer of ``replay_transitions`` entries (default ``budget["replay_buffer_size"] * 40``,
about 40 own moves per game); a new buffer starts at each ``begin_task`` (as in the paper) and at the harness's
optional ``begin_few_shot`` hook (``budget["few_shot_buffer_size"] * 40`` entries).

Randomness: ``reset(batch_size, seed)`` seeds the exploration generator; minibatch sampling uses a generator
created from the constructor ``seed``. Both generators' states, the weights, the buffer and every counter are in
:meth:`state_dict`, which returns copies (NumPy arrays, ints, floats, strings, dicts), so
``load_state_dict(state_dict())`` on a fresh instance reproduces the learner exactly.

Constructor keywords the harness passes when present: ``seed``, ``budget`` (dict of the budget preset),
``config`` (the ``GameConfig``); everything else has a default.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np

from lh_bench.suite.encode_hle import hle_offsets
from lh_bench.suite.rules import GameConfig

N_DERIVED = 21  # own slots: p playable, p dead (10); partner hints (10); one life left (1)
K_SHARED = 3  # action features psi(s, a), weighted by theta[type of a]
ACTION_TYPE = np.array([0] * 5 + [1] * 5 + [2] * 5 + [3] * 5 + [4])  # discard, play, colour, rank, no-op
MAX_OWN_MOVES = 128  # own moves kept per game (a 2-player game has well under 100)


def _generator_state(rng: np.random.Generator) -> dict:
    return copy.deepcopy(rng.bit_generator.state)


def _generator_from(state: dict) -> np.random.Generator:
    bg = getattr(np.random, state["bit_generator"])()
    bg.state = copy.deepcopy(state)
    return np.random.Generator(bg)


class LinearQLearner:
    """Linear Q-learner on the HLE bits (see the module docstring)."""

    encoding = "hle"

    def __init__(
        self,
        seed: int = 0,
        budget: dict | None = None,
        config: GameConfig | None = None,
        lr: float = 0.15,
        gamma: float = 0.95,
        epsilon: float = 0.1,
        batch_size: int | None = None,
        replay_transitions: int | None = None,
        init_scale: float = 0.0,
        bit_scale: float = 0.1,
    ):
        self.config = config or GameConfig()
        if self.config.players != 2 or self.config.hand_size != 5:
            raise ValueError("LinearQLearner supports the 2-player, 5-card game only")
        budget = dict(budget or {})
        self.cfg = self.config.kernel_args()
        self.A = self.config.num_actions
        self.noop = self.config.noop
        self.D = self.config.hle_dim
        self.F = self.D + N_DERIVED + 1
        self.lr, self.gamma, self.epsilon = float(lr), float(gamma), float(epsilon)
        self.batch_size = int(batch_size or budget.get("batch_size", 32))
        self.capacity = int(replay_transitions or budget.get("replay_buffer_size", 1000) * 40)
        self.few_shot_capacity = int(budget.get("few_shot_buffer_size", 250) * 40)
        board, _, _, knowledge, _ = hle_offsets(self.cfg)
        self._fw = board + 50 - 2 * 5  # fireworks one-hot block, after the deck-size thermometer (50 - P*H bits)
        self._life = self._fw + 25 + self.config.max_info_tokens
        self._know = knowledge
        self.bit_scale = float(bit_scale)
        init = np.random.default_rng([int(seed), 1])
        self.W = init.normal(0.0, init_scale, size=(self.A, self.F)) if init_scale else np.zeros((self.A, self.F))
        self.theta = np.zeros((5, K_SHARED))
        self.sample_rng = np.random.default_rng([int(seed), 2])
        self.explore_rng = np.random.default_rng([int(seed), 3])
        self.mode = "train"
        self.updates = 0
        self.task = -1
        self._new_buffer(self.capacity)
        self._new_batch(0)

    # ------------------------------------------------------------------ features
    def features(self, obs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(x float64[B, F], psi float64[B, A, K]) from HLE bits uint8[B, 658] (see the module docstring)."""
        obs = np.asarray(obs)
        B, D = obs.shape[0], self.D
        x = np.empty((B, self.F), dtype=np.float64)
        x[:, :D] = obs
        x[:, :D] *= self.bit_scale
        fw = obs[:, self._fw : self._fw + 25].reshape(B, 5, 5).astype(np.int64)
        level = (fw * np.arange(1, 6)).sum(axis=2)  # cards played per colour, int[B, 5]
        ranks = np.arange(5)
        playable = (ranks[None, None, :] == level[:, :, None]).reshape(B, 25)  # bool[B, card]
        dead = (ranks[None, None, :] < level[:, :, None]).reshape(B, 25)
        # own slots: probability (uniform over plausible card types) of playable / dead
        plaus = obs[:, self._know : self._know + 5 * 35].reshape(B, 5, 35)[:, :, :25].astype(np.float64)
        count = np.maximum(plaus.sum(axis=2), 1.0)
        p_play = (plaus * playable[:, None, :]).sum(axis=2) / count  # [B, slot]
        p_dead = (plaus * dead[:, None, :]).sum(axis=2) / count
        # partner's cards (visible): playable ones whose colour / rank the partner does not know yet
        hand = obs[:, :125].reshape(B, 5, 5, 5).astype(np.bool_)  # [B, slot, colour, rank]
        pk = obs[:, self._know + 175 : self._know + 350].reshape(B, 5, 35)
        card_playable = (hand.reshape(B, 5, 25) & playable[:, None, :]).any(axis=2)  # bool[B, slot]
        colour, rank = hand.any(axis=3), hand.any(axis=2)  # bool[B, slot, colour / rank]
        col_new = (colour & (card_playable & (pk[:, :, 25:30].sum(axis=2) == 0))[:, :, None]).any(axis=1)
        rank_new = (rank & (card_playable & (pk[:, :, 30:35].sum(axis=2) == 0))[:, :, None]).any(axis=1)
        one_life = obs[:, self._life : self._life + 3].sum(axis=1) == 1
        x[:, D : D + 5], x[:, D + 5 : D + 10] = p_play, p_dead
        x[:, D + 10 : D + 15], x[:, D + 15 : D + 20] = col_new, rank_new
        x[:, D + 20] = one_life
        x[:, D + 21] = 1.0
        psi = np.zeros((B, self.A, K_SHARED), dtype=np.float64)
        psi[:, 0:5, 0], psi[:, 0:5, 1] = p_play, p_dead  # discard slot i
        psi[:, 5:10, 0], psi[:, 5:10, 1] = p_play, p_dead  # play slot i
        psi[:, 5:10, 2] = (1.0 - p_play) * one_life[:, None]  # a risky play on the last life
        psi[:, 10:15, 0], psi[:, 10:15, 1] = col_new, colour.sum(axis=1) / 5.0  # hint colour c
        psi[:, 15:20, 0], psi[:, 15:20, 1] = rank_new, rank.sum(axis=1) / 5.0  # hint rank r
        return x, psi

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        """float64[B, A]: Q of every action (legal or not)."""
        x, psi = self.features(obs)
        return x @ self.W.T + (psi * self.theta[ACTION_TYPE][None]).sum(axis=2)

    @staticmethod
    def _greedy(q: np.ndarray, legal: np.ndarray) -> np.ndarray:
        return np.where(legal != 0, q, -np.inf).argmax(axis=1)

    # ------------------------------------------------------------------ Policy
    def reset(self, batch_size: int, seed: int) -> None:
        self.explore_rng = np.random.default_rng(int(seed))
        self._new_batch(int(batch_size))

    def set_mode(self, mode: str) -> None:
        if mode not in ("train", "eval"):
            raise ValueError(f"mode must be 'train' or 'eval', got {mode!r}")
        self.mode = mode

    def act(self, obs: np.ndarray, legal: np.ndarray, first: np.ndarray) -> np.ndarray:
        B = legal.shape[0]
        out = np.full(B, self.noop, dtype=np.int64)
        on_turn = legal[:, self.noop] == 0
        if not on_turn.any():
            return out
        rows = np.flatnonzero(on_turn)
        a = self._greedy(self.q_values(obs[rows]), legal[rows])
        if self.mode == "train" and self.epsilon > 0:
            explore = self.explore_rng.random(rows.size) < self.epsilon
            noise = self.explore_rng.random((rows.size, self.A)) * (legal[rows] != 0)
            a = np.where(explore, noise.argmax(axis=1), a)
        out[rows] = a
        return out

    # ------------------------------------------------------------------ Learner
    def observe(self, obs, legal, action, reward, done, first) -> None:
        if self.mode != "train":
            return
        B = legal.shape[0]
        if B != self._B:
            self._new_batch(B)
        self._alive[first] = True
        self._len[first] = 0
        live = self._alive.copy()
        on_turn = live & (legal[:, self.noop] == 0)
        for g in np.flatnonzero(on_turn):  # one own move per row and step at most
            t = self._len[g]
            if t < self._ep_obs.shape[1]:
                self._ep_obs[g, t] = obs[g]
                self._ep_act[g, t] = action[g]
                self._ep_rew[g, t] = 0.0
                self._len[g] = t + 1
        # the team reward of this step belongs to the latest own move of the row (own move or partner's reply)
        has = live & (self._len > 0)
        rows = np.flatnonzero(has)
        self._ep_rew[rows, self._len[rows] - 1] += reward[rows]
        for g in np.flatnonzero(live & done):
            self._store_episode(g)
            self._alive[g] = False
            self._len[g] = 0

    def train(self, num_updates: int) -> dict[str, float]:
        if self.size == 0 or num_updates <= 0:
            return {"updates": 0.0, "replay": float(self.size)}
        losses = []
        rows = np.arange(self.batch_size)
        for _ in range(int(num_updates)):
            idx = self.sample_rng.integers(0, self.size, size=self.batch_size)
            x, psi_all = self.features(self.r_obs[idx])
            a = self.r_act[idx]
            t = ACTION_TYPE[a]
            psi = psi_all[rows, a]  # [batch, K]
            err = self.r_ret[idx] - (x * self.W[a]).sum(axis=1) - (psi * self.theta[t]).sum(axis=1)
            losses.append(float(np.mean(np.where(np.abs(err) <= 1, 0.5 * err**2, np.abs(err) - 0.5))))
            # normalised LMS step on the Huber gradient, averaged per action (W) and per action type (theta)
            g = np.clip(err, -1.0, 1.0)
            norm = max(float(((x * x).sum(axis=1) + (psi * psi).sum(axis=1)).mean()), 1e-6)
            per_a = np.bincount(a, minlength=self.A).astype(np.float64)[a]
            per_t = np.bincount(t, minlength=5).astype(np.float64)[t]
            np.add.at(self.W, a, (self.lr / norm * g / per_a)[:, None] * x)
            np.add.at(self.theta, t, (self.lr / norm * g / per_t)[:, None] * psi)
            self.updates += 1
        return {"loss": float(np.mean(losses)), "updates": float(num_updates), "replay": float(self.size)}

    def begin_task(self, index: int, partner_id: str) -> None:
        self.task = int(index)
        self._new_buffer(self.capacity)

    def end_task(self, index: int, partner_id: str) -> None:
        pass

    def begin_few_shot(self, partner_id: str) -> None:
        """Optional harness hook: a few-shot copy starts with a fresh, smaller buffer (as the paper's clones)."""
        self._new_buffer(self.few_shot_capacity)

    # ------------------------------------------------------------------ state
    def state_dict(self) -> dict[str, Any]:
        n, T = self.size, int(self._len.max(initial=0))  # only the filled parts of the buffers are saved
        return {
            "W": self.W.copy(),
            "theta": self.theta.copy(),
            "replay": {"obs": self.r_obs[:n].copy(), "act": self.r_act[:n].copy(), "ret": self.r_ret[:n].copy()},
            "capacity": self.buffer_capacity,
            "size": n,
            "pos": self.pos,
            "episodes": {
                "obs": self._ep_obs[:, :T].copy(),
                "act": self._ep_act[:, :T].copy(),
                "rew": self._ep_rew[:, :T].copy(),
                "len": self._len.copy(),
                "alive": self._alive.copy(),
            },
            "updates": self.updates,
            "task": self.task,
            "mode": self.mode,
            "sample_rng": _generator_state(self.sample_rng),
            "explore_rng": _generator_state(self.explore_rng),
            "hyper": {
                "lr": self.lr,
                "gamma": self.gamma,
                "epsilon": self.epsilon,
                "bit_scale": self.bit_scale,
                "batch_size": self.batch_size,
                "capacity": self.capacity,
                "few_shot_capacity": self.few_shot_capacity,
            },  # fmt: skip
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        W = np.asarray(state["W"], dtype=np.float64)
        if W.shape != (self.A, self.F):
            raise ValueError(f"state W has shape {W.shape}, expected {(self.A, self.F)}")
        self.W = W.copy()
        self.theta = np.array(state["theta"], dtype=np.float64)
        self._new_buffer(int(state["capacity"]))
        n = int(state["size"])
        rep = state["replay"]
        self.r_obs[:n], self.r_act[:n], self.r_ret[:n] = rep["obs"], rep["act"], rep["ret"]
        self.size, self.pos = n, int(state["pos"])
        ep = state["episodes"]
        self._new_batch(len(ep["len"]))
        T = np.asarray(ep["obs"]).shape[1]
        self._ep_obs[:, :T], self._ep_act[:, :T], self._ep_rew[:, :T] = ep["obs"], ep["act"], ep["rew"]
        self._len[:] = ep["len"]
        self._alive[:] = ep["alive"]
        self.updates, self.task, self.mode = int(state["updates"]), int(state["task"]), str(state["mode"])
        self.sample_rng = _generator_from(state["sample_rng"])
        self.explore_rng = _generator_from(state["explore_rng"])
        h = state["hyper"]
        self.lr, self.gamma, self.epsilon = float(h["lr"]), float(h["gamma"]), float(h["epsilon"])
        self.bit_scale = float(h["bit_scale"])
        self.batch_size, self.capacity = int(h["batch_size"]), int(h["capacity"])
        self.few_shot_capacity = int(h["few_shot_capacity"])

    # ------------------------------------------------------------------ internals
    def _new_buffer(self, capacity: int) -> None:
        n = max(int(capacity), 1)
        self.buffer_capacity = n
        self.r_obs = np.zeros((n, self.D), dtype=np.uint8)
        self.r_act = np.zeros(n, dtype=np.int64)
        self.r_ret = np.zeros(n, dtype=np.float64)
        self.size = 0
        self.pos = 0

    def _new_batch(self, B: int) -> None:
        self._B = B
        self._ep_obs = np.zeros((B, MAX_OWN_MOVES, self.D), dtype=np.uint8)
        self._ep_act = np.zeros((B, MAX_OWN_MOVES), dtype=np.int64)
        self._ep_rew = np.zeros((B, MAX_OWN_MOVES), dtype=np.float64)
        self._len = np.zeros(B, dtype=np.int64)
        self._alive = np.zeros(B, dtype=np.bool_)

    def _store_episode(self, g: int) -> None:
        """Push row g's finished game into the buffer with its discounted returns."""
        T = int(self._len[g])
        ret, G = np.empty(T), 0.0
        for t in range(T - 1, -1, -1):
            G = self._ep_rew[g, t] + self.gamma * G
            ret[t] = G
        n = self.buffer_capacity
        for t in range(T):
            i = self.pos
            self.r_obs[i] = self._ep_obs[g, t]
            self.r_act[i] = self._ep_act[g, t]
            self.r_ret[i] = ret[t]
            self.pos = (i + 1) % n
            self.size = min(self.size + 1, n)
