"""A two-network actor: a learner playing a different R2D2 agent (e.g. a frozen copy of itself, the no-op task)
on the batched engine, feeding the learner's replay with the learner's seat only or with both seats."""

from __future__ import annotations

import copy

import numpy as np

from . import act_kernels, acting
from .agent import R2D2Agent, load_r2d2_policy
from .selfplay import SelfPlayActor


class PairActor(SelfPlayActor):
    """B games of ``agent`` (the learner) with ``partner`` (another R2D2Agent, e.g. a frozen copy), the learner
    in seat ``g % P`` of game slot g (fixed per slot, as the paper's code fixes it per task and actor device).

    ``regime`` "a": only the learner's seat goes into the learner's replay (what the continual harness does);
    "b": both seats go in (the paper's code: the partner's trajectories, encoded for the learner, are added).
    The learner explores (its epsilon list); the partner plays greedily unless ``partner_explore``.
    Items are IQL (one seat each) whatever the learner's method; no Other-Play."""

    def __init__(
        self,
        agent: R2D2Agent,
        partner: R2D2Agent,
        num_games: int,
        seed_base: int,
        *,
        regime: str = "a",
        partner_explore: bool = False,
    ):
        if agent.config.method != "iql":
            raise ValueError("PairActor stores IQL items: give the learner method='iql'")
        if partner.config.sad != agent.config.sad:
            raise ValueError("PairActor needs learner and partner with the same encoding")
        if regime not in ("a", "b"):
            raise ValueError(f"regime must be 'a' or 'b', got {regime!r}")
        super().__init__(agent, num_games, seed_base, explore=True, store=True, other_play=False)
        self.partner = partner
        self.regime = regime
        self.partner_explore = partner_explore
        P, B = self.P, self.B
        seat_l = np.arange(B) % P
        self.rows_l = np.arange(B) * P + seat_l  # learner rows of the B*P network rows
        mask = np.ones(B * P, np.bool_)
        mask[self.rows_l] = False
        self.rows_p = np.flatnonzero(mask)
        self.ctx_l = acting.new_context(agent, B)
        self.ctx_p = acting.new_context(partner, len(self.rows_p))
        self._greedy_all = np.zeros(B * P, np.int64)
        self._acts_all = np.zeros(B * P, np.int64)

    def _store_begin(self) -> None:
        if self.regime == "b":
            acting.observe_begin(self.agent, self._step_fields, self.first & self.live, 1, self.P)
        else:
            f = {k: v[self.rows_l] for k, v in self._step_fields.items()}
            acting.observe_begin(self.agent, f, self.first & self.live, 1, 1)

    def _store_end(self, actions: np.ndarray, reward: np.ndarray, done: np.ndarray) -> int:
        a = actions.reshape(self.B * self.P, 1)
        if self.regime == "b":
            return acting.observe_end(self.agent, a, reward, done, self.P)
        return acting.observe_end(self.agent, np.ascontiguousarray(a[self.rows_l]), reward, done, 1)

    def step(self) -> int:
        eng, B, P, cfg = self.engine, self.B, self.P, self.cfg
        self._observe()
        self._store_begin()
        first_rows = np.repeat(self.first, P)
        ag, pa = self.agent, self.partner
        rl, rp = self.rows_l, self.rows_p
        xl, ll = self._x[rl], self._legal_f[rl]
        gl = acting.greedy_rows(ag, xl, ll, first_rows[rl], self.ctx_l, True)
        al = acting.explore_actions(ag, self.ctx_l, gl, ll, np.empty(len(rl), np.int64))
        xp, lp = self._x[rp], self._legal_f[rp]
        gp = acting.greedy_rows(pa, xp, lp, first_rows[rp], self.ctx_p, self.partner_explore)
        ap = gp
        if self.partner_explore:
            ap = acting.explore_actions(pa, self.ctx_p, gp, lp, np.empty(len(rp), np.int64))
        greedy = self._greedy_all
        greedy[rl], greedy[rp] = gl, gp
        acts = self._acts_all
        acts[rl], acts[rp] = al, ap
        actions = np.ascontiguousarray(acts.reshape(B, P), dtype=np.int64)
        eng.require_reset()
        fn = act_kernels.advance_parallel if eng.parallel else act_kernels.advance_serial
        code, _, _, n_run = fn(
            eng.state,
            eng.cfg,
            self._perm_arg,
            False,
            actions,
            greedy,
            bool(cfg.sad),
            self._greedy_true,
            self._greedy_next,
            bool(cfg.truncation_penalty),
            self.live,
            self._running,
            self._reward,
            self._done,
        )
        if code != 0:
            eng.check_actions(actions)
            raise AssertionError("advance kernel and engine disagree on an action")
        reward, done = self._reward, self._done
        self.stats.env_steps += n_run
        pushed = self._store_end(actions, reward, done)
        if cfg.sad:
            self._swap_greedy()
        self._finish_games(done)
        return pushed


def load_trainable(path, sha256: str | None = None, seed: int = 0, device: str = "cpu", **overrides) -> R2D2Agent:
    """A trainable R2D2Agent with the weights of ``path`` (online and target) and its config with ``overrides``
    (one torch thread unless ``overrides`` say otherwise)."""
    src = load_r2d2_policy(path, sha256)
    cfg = src.config.replace(**{"torch_threads": 1, **overrides})
    ag = R2D2Agent(cfg, device=device, seed=seed, game=src.game)
    ag.online.load_state_dict(src.online.state_dict())
    ag.target.load_state_dict(src.online.state_dict())
    return ag


def frozen_copy(path_or_agent, sha256: str | None = None) -> R2D2Agent:
    """An eval-mode agent that never updates: from a weights file or a copy of an agent's online net."""
    if isinstance(path_or_agent, R2D2Agent):
        p = copy.deepcopy(path_or_agent)
        p.replay, p.builder, p.partner_builder = None, None, None
    else:
        p = load_r2d2_policy(path_or_agent, sha256)
    p.config = p.config.replace(torch_threads=1)
    p.set_mode("eval")
    for prm in p.online.parameters():
        prm.requires_grad_(False)
    return p
