"""Gymnasium environments for training ONE seat against a fixed partner policy; the partner moves inside ``step``.

Optional: needs the ``pettingzoo`` extra (Gymnasium >= 1.1); importing this module without Gymnasium raises
``ImportError``.

- :class:`HanabiPartnerVectorEnv` (a ``gymnasium.vector.VectorEnv``): B games batched on one
  :class:`~lh_bench.suite.engine.HanabiEngine`, next-step autoreset (``metadata["autoreset_mode"]``).
- :class:`HanabiPartnerEnv` (a ``gymnasium.Env``): the same with B = 1 and no autoreset (call ``reset`` after the
  game ends); this is the one Gymnasium's ``check_env`` checks, and it passes with the defaults (its
  ``action_space.sample()`` draws a legal move: :class:`LegalMoves`).

One ``step`` is one move of the learner followed by the partner's reply, so the learner is on turn in every
running game whenever ``step`` returns. Shapes for B games (2 players, HLE's rules):

- observation: the learner's view, ``encoding="hle"`` uint8[B, 658] (``Box(0, 1)``) or ``"sad"`` float32[B, 783]
  (the Lifelong-Hanabi layout, :func:`lh_bench.suite.observe.encode_sad`);
- action: int[B], a move uid in ``Discrete(num_moves)`` (20; no no-op: the learner only acts on its turn);
- reward float64[B]: the score change of the learner's move plus the partner's reply (losing the last life gives
  ``-score``); a partner move made before the learner's first turn of a game is added to that first step's
  reward, so a game's rewards always sum to its final score (0 after a bomb);
- terminated / truncated bool[B]: the game ended (``truncated`` only for ``GameConfig.max_moves``);
- infos: ``action_mask`` int8[B, 20] (the learner's legal moves; all zeros in a finished game), ``score``
  int64[B], ``seat`` int64[B] (the learner's seat) and, in rows where a game ended, ``episode_score`` with its
  Gymnasium mask ``_episode_score``.

Next-step autoreset: the step after a row returns terminated/truncated ignores that row's action and returns
the first observation of a new game (reward 0, not done). Seats: ``seat=0`` or ``1`` fixes the learner's seat,
``"random"`` draws it per game. Deals, seats and the partner's reset seed come from the env's generator
(``numpy.random.default_rng(seed)`` of the last seeded ``reset``); ``deal_seeds`` uint64[B] and
``partner_seed`` record them (an engine reset with ``deal_seeds`` deals the current games again).

The partner is any :class:`~lh_bench.harness.protocol.Policy` (or a spec for
:func:`~lh_bench.harness.pool.load_agent`, e.g. ``"iggi"``). As in
:func:`~lh_bench.harness.play.play_games` it is called at every engine step with its own encoding for all B
games (answering the no-op where it is not on turn), ``first`` marking a row's first step of a new game; it is
put in ``"eval"`` mode where it has ``set_mode``.

Threads: the first env of a process gives torch one intra-op thread for the rest of the process unless
:func:`lh_bench.harness.threads.configure` was called before (``LH_BENCH_TORCH_THREADS`` sets the count), and the
count is put back before every partner call (docs/performance.md).

Illegal learner actions raise :class:`~lh_bench.suite.engine.EngineInputError` (``illegal_action="raise"``) or,
with ``"random"``, are replaced by a random legal move (``infos["illegal_action"]`` marks the rows).
"""

from __future__ import annotations

import warnings
import weakref
from typing import Any

import gymnasium
import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from lh_bench.harness import threads
from lh_bench.harness.play import Observer, validate_actions
from lh_bench.suite.engine import EngineInputError, HanabiEngine
from lh_bench.suite.rules import TRUNCATED, GameConfig

ENCODINGS = ("hle", "sad")
ILLEGAL_MODES = ("raise", "random")
ENV_ID = "lh_bench/HanabiPartner-v0"


def make_partner(partner: Any) -> tuple[str, Any]:
    """(name, policy) of a partner given as an agent spec (a pool id, a rule agent id, MODULE:CLASS) or a policy."""
    if isinstance(partner, str):
        from lh_bench.harness.pool import load_agent

        return partner, load_agent(partner)
    return type(partner).__name__, partner


class HanabiPartnerVectorEnv(VectorEnv):
    """B games of a learner seat against a fixed partner (see the module docstring).

    Args:
        num_envs: B.
        partner: a protocol policy or an agent spec (default ``"iggi"``).
        config: the rules; 2 players only.
        seat: the learner's seat, 0, 1 or ``"random"`` (per game).
        encoding: the learner's observation, ``"hle"`` or ``"sad"``.
        illegal_action: ``"raise"`` or ``"random"``.
        render_mode: None or ``"ansi"`` (``render`` returns a tuple of B strings).
        parallel: the engine's ``prange`` kernels (default: the engine's choice, on from B = 256).
    """

    metadata = {"render_modes": ["ansi"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        partner: Any = "iggi",
        config: GameConfig | None = None,
        seat: int | str = "random",
        encoding: str = "hle",
        illegal_action: str = "raise",
        render_mode: str | None = None,
        parallel: bool | None = None,
    ):
        self.config = config or GameConfig()
        if self.config.players != 2:
            raise ValueError("the partner env plays 2-player games")
        if seat not in (0, 1, "random"):
            raise ValueError(f"seat must be 0, 1 or 'random', got {seat!r}")
        if encoding not in ENCODINGS:
            raise ValueError(f"encoding must be one of {ENCODINGS}, got {encoding!r}")
        if illegal_action not in ILLEGAL_MODES:
            raise ValueError(f"illegal_action must be one of {ILLEGAL_MODES}, got {illegal_action!r}")
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        if self.config.max_moves == 1:
            raise ValueError("max_moves=1 would end a game before the learner's first turn")
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.num_envs = int(num_envs)
        self.seat_mode, self.encoding = seat, encoding
        self.illegal_action, self.render_mode = illegal_action, render_mode
        if threads.configured() is None:  # torch's threads for a learned partner (and the caller's networks)
            threads.configure(warn=lambda line: warnings.warn(line, stacklevel=3))
        self.partner_name, self.partner = make_partner(partner)
        if hasattr(self.partner, "set_mode"):
            self.partner.set_mode("eval")
        B, cfg = self.num_envs, self.config
        self.engine = HanabiEngine(cfg, batch=B, parallel=parallel)
        self._observer = Observer(self.engine, [encoding, self.partner.encoding])
        if encoding == "hle":
            self.single_observation_space = spaces.Box(0, 1, shape=(cfg.hle_dim,), dtype=np.uint8)
        else:
            self.single_observation_space = spaces.Box(0.0, 1.0, shape=(cfg.sad_dim,), dtype=np.float32)
        self.single_action_space = spaces.Discrete(cfg.num_moves)
        self.observation_space = batch_space(self.single_observation_space, B)
        self.action_space = batch_space(self.single_action_space, B)
        self._rows = np.arange(B)
        self._seat = np.zeros(B, dtype=np.int64)
        self._pending = np.zeros(B, dtype=np.float64)
        self._needs_reset = np.zeros(B, dtype=np.bool_)
        self._partner_first = np.ones(B, dtype=np.bool_)
        self._rng: np.random.Generator | None = None
        self._started = False
        self.deal_seeds = np.zeros(B, dtype=np.uint64)  # the deal seed of each row's current game
        self.partner_seed = 0  # the seed of the partner's last reset

    # ------------------------------------------------------------------ internals
    def _draw_games(self, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(deal seeds uint64[n], learner seats int64[n]) for ``rows`` (int[n]) from the env's generator."""
        n = rows.size
        deals = self._rng.integers(0, 2**63 - 1, size=n, dtype=np.int64).astype(np.uint64)
        if self.seat_mode == "random":
            seats = self._rng.integers(0, 2, size=n, dtype=np.int64)
        else:
            seats = np.full(n, int(self.seat_mode), dtype=np.int64)
        return deals, seats

    def _start(self, rows: np.ndarray, deals: np.ndarray) -> None:
        """Deal new games in ``rows`` (int[n]) with ``deals`` (uint64[n])."""
        if rows.size == 0:
            return
        seeds = np.zeros(self.num_envs, dtype=np.uint64)  # rows left alone ignore their seed
        seeds[rows] = deals
        where = np.zeros(self.num_envs, dtype=np.bool_)
        where[rows] = True
        self.engine.reset(seeds, where=where)
        self.deal_seeds[rows] = deals
        self._partner_first[rows] = True
        self._observer._tail[rows] = 0.0  # sad_greedy: no previous greedy move in a new game

    def _engine_step(self, learner_moves: np.ndarray | None) -> np.ndarray:
        """One engine step: the partner acts in every game (no-op where not on turn); the learner's moves
        int64[B] go to the running games where the learner is on turn (``None``: it is on turn nowhere).
        Returns the reward float32[B] (0 in games that were already over)."""
        eng, rows = self.engine, self._rows
        pseat = 1 - self._seat
        obs = self._observer.observe()
        mask = eng.legal_mask()
        lg = mask[rows, pseat]
        threads.pin()
        out = self.partner.act(obs[self.partner.encoding][rows, pseat], lg, self._partner_first.copy())
        p_act = validate_actions(self.partner_name, "partner", out, lg)
        self._partner_first[:] = False
        running = eng.status == 0
        actions = np.full((self.num_envs, 2), self.config.noop, dtype=np.int64)
        actions[rows, pseat] = p_act
        if learner_moves is not None:
            on = running & (eng.cur_player == self._seat)
            actions[rows[on], self._seat[on]] = learner_moves[on]
        if self._observer.needs_greedy:
            cur = eng.cur_player.astype(np.int64)
            greedy = np.where(running, actions[rows, cur], -1)
            if hasattr(self.partner, "greedy_action"):
                pg = np.asarray(self.partner.greedy_action(), dtype=np.int64)
                greedy = np.where(running & (cur == pseat), pg, greedy)
            self._observer.before_step(np.where(greedy == self.config.noop, -1, greedy))
        reward, _ = eng.step(actions)
        return np.where(running, reward, np.float32(0.0))

    def _learner_mask(self) -> np.ndarray:
        """int8[B, num_moves]: the learner's legal moves now."""
        m = self.engine.legal_mask()[self._rows, self._seat, : self.config.num_moves]
        return m.astype(np.int8)

    def _learner_obs(self) -> np.ndarray:
        obs = self._observer.observe()[self.encoding]
        return obs[self._rows, self._seat].copy()

    def _infos(self) -> dict[str, Any]:
        return {
            "action_mask": self._learner_mask(),
            "score": self.engine.score.astype(np.int64),
            "seat": self._seat.copy(),
        }

    # ------------------------------------------------------------------ API
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start B new games; returns (observations, infos)."""
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        B = self.num_envs
        self.partner_seed = int(self._rng.integers(0, 2**62))
        self.partner.reset(B, self.partner_seed)
        self._observer.start()
        deals, self._seat = self._draw_games(self._rows)
        self.engine.reset(deals)
        self.deal_seeds[:] = deals
        self._pending[:] = 0.0
        self._needs_reset[:] = False
        second = self._seat == 1
        self._partner_first[:] = True
        if second.any():
            # the partner opens the games where the learner sits second. In the others the learner is on turn:
            # they take a throw-away move in this opening step and are dealt again (the same deal) after it; the
            # partner has seen their opening state with ``first`` set, so it is not set again (a recurrent
            # partner sees that opening state twice)
            dummy = np.argmax(self.engine.legal_mask()[self._rows, self._seat, : self.config.num_moves], axis=1)
            self._pending += np.where(second, self._engine_step(np.where(second, 0, dummy)), 0.0)
            self._start(self._rows[~second], deals[~second])
            self._partner_first[~second] = False
        self._started = True
        return self._learner_obs(), self._infos()

    def step(self, actions):
        """One learner move and the partner's reply in every game; returns (obs, reward, terminated, truncated,
        infos) as in the module docstring."""
        if not self._started:
            raise EngineInputError("call reset() before step()")
        B, eng = self.num_envs, self.engine
        a = np.asarray(actions)
        if a.shape != (B,) or a.dtype.kind not in "iu":
            raise EngineInputError(f"actions must be integers of shape ({B},), got {a.dtype}{a.shape}")
        a = a.astype(np.int64)
        running = eng.status == 0
        mask = self._learner_mask()
        ok = (a >= 0) & (a < self.config.num_moves)
        ok[ok] = mask[np.flatnonzero(ok), a[ok]] != 0
        bad = running & ~ok
        if bad.any():
            if self.illegal_action == "raise":
                g = int(np.flatnonzero(bad)[0])
                legal = np.flatnonzero(mask[g]).tolist()
                raise EngineInputError(f"step: game {g}: learner action {int(a[g])} is illegal (legal: {legal})")
            for g in np.flatnonzero(bad):
                a[g] = self._rng.choice(np.flatnonzero(mask[g]))
        restart = self._needs_reset.copy()
        new_rows = np.flatnonzero(restart)
        deals, seats = self._draw_games(new_rows)
        self._seat[new_rows] = seats
        reward = self._pending.copy()
        self._pending[:] = 0.0
        reward += self._engine_step(np.where(running, a, 0))  # the learner moves
        opens = seats == 1
        self._start(new_rows[opens], deals[opens])  # new games that the partner opens
        self._pending[new_rows[opens]] = 0.0
        r = self._engine_step(None)  # the partner replies (or opens)
        reward += np.where(running, r, 0.0)
        self._pending[new_rows[opens]] += r[new_rows[opens]]
        self._start(new_rows[~opens], deals[~opens])  # new games that the learner opens
        reward[restart] = 0.0
        ended = running & (eng.status != 0)
        truncated = ended & (eng.status == TRUNCATED)
        terminated = ended & ~truncated
        self._needs_reset = ended.copy()
        infos = self._infos()
        if bad.any():
            infos["illegal_action"] = bad.copy()
        if ended.any():
            infos["episode_score"] = np.where(ended, eng.score, 0).astype(np.int64)
            infos["_episode_score"] = ended.copy()
        return self._learner_obs(), reward, terminated, truncated, infos

    def render(self) -> tuple[str, ...] | None:
        if self.render_mode is None:
            return None
        return tuple(self.engine.render(g) for g in range(self.num_envs))

    def close_extras(self, **kwargs: Any) -> None:
        pass


class LegalMoves(spaces.Discrete):
    """``Discrete(n)`` whose ``sample()`` without a mask draws among the moves legal now in ``env`` (its
    ``_legal_now()`` int8[n]; any move when no game runs), so random agents and Gymnasium's ``check_env`` play
    legal games. The env is held weakly; a pickled or deep-copied space samples like a plain ``Discrete``."""

    def __init__(self, n: int, env: Any, seed: int | None = None):
        super().__init__(n, seed=seed)
        self._env = weakref.ref(env)

    def sample(self, mask: np.ndarray | None = None, probability: np.ndarray | None = None) -> np.int64:
        env = self._env() if self._env is not None else None
        if mask is None and probability is None and env is not None:
            now = np.asarray(env._legal_now(), dtype=np.int8)
            if now.any():
                mask = now
        return super().sample(mask=mask, probability=probability)

    def __getstate__(self) -> dict:
        return {**super().__getstate__(), "_env": None}


class HanabiPartnerEnv(gymnasium.Env):
    """One game of a learner seat against a fixed partner (B = 1, no autoreset); arguments as
    :class:`HanabiPartnerVectorEnv` less ``num_envs``. ``step`` returns a float reward and bools, ``info`` the
    per-game entries of the vector env's infos (``action_mask`` int8[20], ``score``, ``seat``, ...).
    ``action_space`` is :class:`LegalMoves`: ``action_space.sample()`` is a legal move, so ``check_env`` passes with
    the default ``illegal_action="raise"``."""

    metadata = {"render_modes": ["ansi"]}

    def __init__(
        self,
        partner: Any = "iggi",
        config: GameConfig | None = None,
        seat: int | str = "random",
        encoding: str = "hle",
        illegal_action: str = "raise",
        render_mode: str | None = None,
    ):
        self._vec = HanabiPartnerVectorEnv(1, partner, config, seat, encoding, illegal_action, render_mode)
        self.observation_space = self._vec.single_observation_space
        self.action_space = LegalMoves(self._vec.single_action_space.n, self)
        self.render_mode = render_mode
        self._over = True

    @property
    def engine(self) -> HanabiEngine:
        return self._vec.engine

    def _legal_now(self) -> np.ndarray:
        """int8[num_moves]: the learner's legal moves in the running game (zeros when none runs)."""
        return self._vec._learner_mask()[0] if not self._over else np.zeros(self.action_space.n, dtype=np.int8)

    @staticmethod
    def _one(infos: dict[str, Any]) -> dict[str, Any]:
        return {k: (v[0].copy() if k == "action_mask" else v[0].item()) for k, v in infos.items() if k[0] != "_"}

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        obs, infos = self._vec.reset(seed=int(self.np_random.integers(0, 2**63 - 1)))
        self._over = False
        return obs[0], self._one(infos)

    def step(self, action):
        if self._over:
            raise EngineInputError("the game is over (or not started): call reset()")
        obs, reward, terminated, truncated, infos = self._vec.step(np.array([int(action)], dtype=np.int64))
        self._over = bool(terminated[0] or truncated[0])
        return obs[0], float(reward[0]), bool(terminated[0]), bool(truncated[0]), self._one(infos)

    def render(self) -> str | None:
        out = self._vec.render()
        return None if out is None else out[0]


def register_envs() -> None:
    """Register :data:`ENV_ID` (``gymnasium.make`` gives :class:`HanabiPartnerEnv`, ``gymnasium.make_vec(...,
    vectorization_mode="vector_entry_point")`` :class:`HanabiPartnerVectorEnv`); calling it twice is harmless."""
    if ENV_ID in gymnasium.registry:
        return
    gymnasium.register(
        ENV_ID,
        entry_point="lh_bench.harness.envs.gym_env:HanabiPartnerEnv",
        vector_entry_point="lh_bench.harness.envs.gym_env:HanabiPartnerVectorEnv",
    )
