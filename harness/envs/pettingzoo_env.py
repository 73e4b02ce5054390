"""PettingZoo environments over one engine game: :class:`HanabiAECEnv` (turn-based) and :class:`HanabiParallelEnv`.

Optional: needs the ``pettingzoo`` extra (``pip install lh-bench[pettingzoo]``); importing this module without
PettingZoo raises ``ImportError``.

Agents are ``"player_0"`` .. ``"player_{P-1}"`` (seat p; ``player_0`` moves first). Each agent observes a dict:

- ``"observation"``: uint8[hle_dim] (658 for 2 players), HLE's canonical bits of that seat's view
  (:meth:`HanabiEngine.encode_hle_seat`), a ``Box(0, 1)``;
- ``"action_mask"``: int8[A], 1 where the action is legal (the dtype ``Discrete.sample(mask)`` wants).

Actions are HLE move uids (:func:`lh_bench.suite.rules.move_name`):

- AEC: ``Discrete(num_moves)`` (20 for 2 players); only the agent on turn acts, so the mask of the others is all
  zeros (they are never selected while the game runs);
- parallel: ``Discrete(num_actions)`` (21): every agent acts at every step; the agent on turn gets its legal
  moves, the others only the no-op ``num_moves`` (the JaxMARL/SAD convention of :mod:`lh_bench.harness.protocol`).

Hanabi is cooperative: every agent receives the same reward, the engine's score change of the move (losing the
last life gives ``-score``, so a bombed game's rewards sum to 0). A finished game terminates every agent
(``truncations`` instead when ``GameConfig.max_moves`` cut it short); ``infos[agent]`` then holds ``score`` and
``status``.

Seeding: ``reset(seed=s)`` restarts the env's generator ``numpy.random.default_rng(s)``; every reset (with or
without a seed) deals a game from the next draw of that generator, so a seeded env replays the same sequence of
deals. ``illegal_action="raise"`` (default) raises :class:`~lh_bench.suite.engine.EngineInputError` for an
illegal action; ``"random"`` replaces it by a uniformly random legal action from the same generator and sets
``infos[agent]["illegal_action"]`` (useful for tests that sample actions without the mask).

``render_mode="ansi"``: :meth:`render` returns :meth:`HanabiEngine.render`'s text.

**Pool partners** (AEC only): ``partners={"player_1": "iggi"}`` seats a fixed partner, a pool id, a registered
rule agent, ``MODULE:CLASS`` / ``FILE.py:CLASS`` or a protocol policy object, in those seats. Their agents
leave ``possible_agents``: the env plays their moves inside ``reset`` and ``step`` (in the partner's own
``encoding``, greedy: ``set_mode("eval")`` when it has one), so the caller only ever sees its own agents on turn.
The rewards of partner moves are added to the next reward the caller's agents receive (a partner move before
their first turn counts in their first step's reward), so an agent's rewards over a game still sum to the final
score. ``infos[agent]["partner_moves"]`` counts the partner moves made since that agent's last step.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import AECEnv, ParallelEnv
from pettingzoo.utils import wrappers

from lh_bench.harness import threads
from lh_bench.harness.envs.gym_env import make_partner
from lh_bench.harness.play import Observer, validate_actions
from lh_bench.suite.engine import EngineInputError, HanabiEngine
from lh_bench.suite.rules import STATUS_NAMES, TRUNCATED, GameConfig

ILLEGAL_MODES = ("raise", "random")


class _HanabiGame:
    """What both environments share: one engine game, the generator, the spaces and the observation dicts."""

    def _setup(self, config: GameConfig | None, render_mode: str | None, illegal_action: str, num_actions: int):
        if render_mode not in (None, "ansi"):
            raise ValueError(f"render_mode must be None or 'ansi', got {render_mode!r}")
        if illegal_action not in ILLEGAL_MODES:
            raise ValueError(f"illegal_action must be one of {ILLEGAL_MODES}, got {illegal_action!r}")
        self.config = config or GameConfig()
        self.render_mode = render_mode
        self.illegal_action = illegal_action
        self.engine = HanabiEngine(self.config, batch=1, parallel=False)
        self.possible_agents = [f"player_{p}" for p in range(self.config.players)]
        self._seat = {a: p for p, a in enumerate(self.possible_agents)}
        self._num_actions = num_actions
        self._obs_space = spaces.Dict(
            {
                "observation": spaces.Box(0, 1, shape=(self.config.hle_dim,), dtype=np.uint8),
                "action_mask": spaces.Box(0, 1, shape=(num_actions,), dtype=np.int8),
            }
        )
        self._observation_spaces = {a: self._obs_space for a in self.possible_agents}
        self._action_spaces = {a: spaces.Discrete(num_actions) for a in self.possible_agents}
        self._rng: np.random.Generator | None = None
        self.agents: list[str] = []
        self._move = np.zeros(1, dtype=np.int64)  # step_current's argument
        self._masks: np.ndarray | None = None  # int8[P, num_actions] of the current state (None: not yet built)

    def observation_space(self, agent: str) -> spaces.Space:
        return self._observation_spaces[agent]

    def action_space(self, agent: str) -> spaces.Space:
        return self._action_spaces[agent]

    def _deal(self, seed: int | None) -> None:
        if seed is not None or self._rng is None:
            self._rng = np.random.default_rng(seed)
        deal_seed = int(self._rng.integers(0, 2**63 - 1))
        self.engine.reset(np.array([deal_seed], dtype=np.uint64))
        self._masks = None

    def _legal(self) -> np.ndarray:
        """int8[P, num_actions]: every seat's mask in the current state (built once per state)."""
        if self._masks is None:
            self._masks = self.engine.legal_mask()[0, :, : self._num_actions].astype(np.int8)
        return self._masks

    def _step_engine(self, actions: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        self._masks = None
        return self.engine.step(actions)

    def _obs(self, agent: str) -> dict[str, np.ndarray]:
        seat = self._seat[agent]
        return {"observation": self.engine.encode_hle_seat(0, seat), "action_mask": self._legal()[seat].copy()}

    def _checked(self, agent: str, action: Any) -> tuple[int, bool]:
        """(legal action id, whether it replaced an illegal one) for ``agent``."""
        mask = self._legal()[self._seat[agent]]
        try:
            a = int(action)
        except (TypeError, ValueError):
            a = -1
        if 0 <= a < self._num_actions and mask[a]:
            return a, False
        if self.illegal_action == "raise":
            legal = np.flatnonzero(mask).tolist()
            raise EngineInputError(f"{agent}: action {action!r} is illegal (legal: {legal})")
        return int(self._rng.choice(np.flatnonzero(mask))), True

    def _end_info(self) -> dict[str, Any]:
        return {"score": int(self.engine.score[0]), "status": STATUS_NAMES[int(self.engine.status[0])]}

    def render(self) -> str | None:
        if self.render_mode is None:
            return None
        return self.engine.render(0)

    def close(self) -> None:
        pass


class HanabiAECEnv(_HanabiGame, AECEnv):
    """Turn-based PettingZoo env over one game (see the module docstring for spaces, rewards and seeding).

    Args:
        config: the rules (default 2 players, HLE's).
        render_mode: None or ``"ansi"``.
        illegal_action: ``"raise"`` or ``"random"``.
        partners: agent name -> partner (see "Pool partners" in the module docstring); those seats are the env's.
    """

    metadata = {"render_modes": ["ansi"], "name": "lh_bench_hanabi_v0", "is_parallelizable": False}

    def __init__(
        self,
        config: GameConfig | None = None,
        render_mode: str | None = None,
        illegal_action="raise",
        partners: dict[str, Any] | None = None,
    ):
        super().__init__()
        cfg = config or GameConfig()
        self._setup(cfg, render_mode, illegal_action, cfg.num_moves)
        self._partners: dict[int, tuple[str, Any]] = {}  # seat -> (name, policy)
        for agent, spec in (partners or {}).items():
            if agent not in self._seat:
                raise ValueError(f"partners: unknown agent {agent!r}; agents are {', '.join(self.possible_agents)}")
            self._partners[self._seat[agent]] = make_partner(spec)
        if len(self._partners) == cfg.players:
            raise ValueError("partners: every seat is a partner; leave at least one agent to the caller")
        self.possible_agents = [a for a in self.possible_agents if self._seat[a] not in self._partners]
        self._observer = None
        if self._partners:
            if threads.configured() is None:  # torch's threads for a learned partner
                threads.configure()
            self._observer = Observer(self.engine, [pol.encoding for _, pol in self._partners.values()])
            for _, pol in self._partners.values():
                if hasattr(pol, "set_mode"):
                    pol.set_mode("eval")
        self._pending = 0.0  # rewards of partner moves not yet given to the caller's agents
        self._partner_moves = 0
        self._partner_first: dict[int, bool] = {}
        self.rewards: dict[str, float] = {}
        self._cumulative_rewards: dict[str, float] = {}
        self.terminations: dict[str, bool] = {}
        self.truncations: dict[str, bool] = {}
        self.infos: dict[str, dict] = {}
        self.agent_selection = self.possible_agents[0]

    def reset(self, seed: int | None = None, options: dict | None = None) -> None:
        self._deal(seed)
        self.agents = self.possible_agents[:]
        self.rewards = dict.fromkeys(self.agents, 0.0)
        self._cumulative_rewards = dict.fromkeys(self.agents, 0.0)
        self.terminations = dict.fromkeys(self.agents, False)
        self.truncations = dict.fromkeys(self.agents, False)
        self.infos = {a: {} for a in self.agents}
        self._skip_agent_selection = None
        self._pending, self._partner_moves = 0.0, 0
        if self._partners:
            self._observer.start()
            self._partner_first = dict.fromkeys(self._partners, True)
            for seat, (_, pol) in self._partners.items():
                pol.reset(1, int(self._rng.integers(0, 2**31 - 1)) + seat)
            self._play_partners()  # a game ends on the caller's turn at the earliest (partners never all seats)
        self.agent_selection = self._all_agents[int(self.engine.cur_player[0])]

    @property
    def _all_agents(self) -> list[str]:
        return [f"player_{p}" for p in range(self.config.players)]

    def _before_step(self, greedy: int) -> None:
        """sad_greedy partners: remember the greedy move of the seat about to move."""
        if self._observer is not None and self._observer.needs_greedy:
            self._observer.before_step(np.array([greedy], dtype=np.int64))

    def _play_partners(self) -> bool:
        """Play partner moves while a partner is on turn and the game runs; their rewards go to ``_pending``.
        Returns whether the game ended."""
        while self._partners and int(self.engine.status[0]) == 0:
            seat = int(self.engine.cur_player[0])
            if seat not in self._partners:
                return False
            name, pol = self._partners[seat]
            obs = self._observer.observe()[pol.encoding][:, seat]
            legal = self.engine.legal_mask()[:, seat]
            threads.pin()
            out = pol.act(obs, legal, np.array([self._partner_first[seat]]))
            self._partner_first[seat] = False
            move = int(validate_actions(name, "partner", out, legal)[0])
            greedy = int(np.asarray(pol.greedy_action())[0]) if hasattr(pol, "greedy_action") else move
            self._before_step(greedy)
            self._move[0] = move
            self._masks = None
            reward, done = self.engine.step_current(self._move)
            self._pending += float(reward[0])
            self._partner_moves += 1
            if done[0]:
                return True
        return int(self.engine.status[0]) != 0

    def observe(self, agent: str) -> dict[str, np.ndarray]:
        return self._obs(agent)

    def step(self, action: Any) -> None:
        agent = self.agent_selection
        if self.terminations[agent] or self.truncations[agent]:
            self._was_dead_step(action)
            return
        move, replaced = self._checked(agent, action)
        self._cumulative_rewards[agent] = 0.0
        self._move[0] = move  # the agent selected is the seat on turn
        self._masks = None
        self._before_step(move)
        reward, done = self.engine.step_current(self._move)
        r = float(reward[0]) + self._pending
        self._pending = 0.0
        if self._partners and not done[0]:
            done = np.array([self._play_partners()])
            r += self._pending
            self._pending = 0.0
        self.rewards = dict.fromkeys(self.agents, r)
        for a in self.agents:
            self.infos[a] = {"partner_moves": self._partner_moves} if self._partners else {}
        self._partner_moves = 0
        if replaced:
            self.infos[agent]["illegal_action"] = True
        if done[0]:
            truncated = int(self.engine.status[0]) == TRUNCATED
            for a in self.agents:
                self.terminations[a] = not truncated
                self.truncations[a] = truncated
                self.infos[a].update(self._end_info())
            self.agent_selection = agent
            self._deads_step_first()
        else:
            self.agent_selection = self._all_agents[int(self.engine.cur_player[0])]
        self._accumulate_rewards()


class HanabiParallelEnv(_HanabiGame, ParallelEnv):
    """Simultaneous-move PettingZoo env over one game: every agent acts at every step, those not on turn with the
    no-op (see the module docstring). Same arguments as :class:`HanabiAECEnv`."""

    metadata = {"render_modes": ["ansi"], "name": "lh_bench_hanabi_parallel_v0"}

    def __init__(self, config: GameConfig | None = None, render_mode: str | None = None, illegal_action="raise"):
        cfg = config or GameConfig()
        self._setup(cfg, render_mode, illegal_action, cfg.num_actions)

    def reset(self, seed: int | None = None, options: dict | None = None):
        self._deal(seed)
        self.agents = self.possible_agents[:]
        return {a: self._obs(a) for a in self.agents}, {a: {} for a in self.agents}

    def step(self, actions: dict[str, Any]):
        if not self.agents:
            raise EngineInputError("the game is over: call reset()")
        missing = [a for a in self.agents if a not in actions]
        if missing:
            raise EngineInputError(f"step: no action for {', '.join(missing)}")
        row = np.full((1, self.config.players), self.config.noop, dtype=np.int64)
        infos: dict[str, dict] = {a: {} for a in self.agents}
        for a in self.agents:
            move, replaced = self._checked(a, actions[a])
            row[0, self._seat[a]] = move
            if replaced:
                infos[a]["illegal_action"] = True
        reward, done = self._step_engine(row)
        r = float(reward[0])
        live = self.agents
        truncated = bool(done[0]) and int(self.engine.status[0]) == TRUNCATED
        terminated = bool(done[0]) and not truncated
        obs = {a: self._obs(a) for a in live}
        rewards = dict.fromkeys(live, r)
        terms = dict.fromkeys(live, terminated)
        truncs = dict.fromkeys(live, truncated)
        if done[0]:
            for a in live:
                infos[a].update(self._end_info())
            self.agents = []
        return obs, rewards, terms, truncs, infos


def raw_env(**kwargs) -> HanabiAECEnv:
    """The unwrapped AEC env (keyword arguments as :class:`HanabiAECEnv`)."""
    return HanabiAECEnv(**kwargs)


class _OrderEnforcing(wrappers.OrderEnforcingWrapper):
    """PettingZoo's order-enforcing wrapper with ``last()`` answered by the wrapped env in one call (the
    inherited ``last`` reads five attributes through the wrapper's ``__getattr__``, a third of a move's time)."""

    def last(self, observe: bool = True):
        if not self._has_reset:
            raise AttributeError("agent_selection cannot be accessed before reset")
        return self.env.last(observe)


def env(**kwargs):
    """The AEC env wrapped in PettingZoo's order-enforcing wrapper (the usual ``env()`` factory)."""
    return _OrderEnforcing(raw_env(**kwargs))


def parallel_env(**kwargs) -> HanabiParallelEnv:
    """The parallel env (keyword arguments as :class:`HanabiParallelEnv`)."""
    return HanabiParallelEnv(**kwargs)
