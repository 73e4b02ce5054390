"""The "value learner" recipe: self-play training whose Q stays a value under further TD training.

Why: a network behaviour-cloned with cross-entropy on softmax(Q) ranks the teacher's move first but its Q is a
logit (the non-teacher moves sit far below their values); any later TD update re-ranks moves and the play
drifts, even with a frozen copy of itself as partner (docs/pool.md, "Value learners"). The recipe
(:func:`train_value_learner`, ``R2D2Config.recipe = "value"``) has three phases:

1. **Imitation** (``init="bc:RULE_AGENT"``, optional): :func:`~lh_bench.agents.r2d2.selfplay.behaviour_clone`
   unchanged (``bc_loss``, ``bc_td_weight``, ...): it fixes the *policy*.
2. **Anchored self-play RL** (``rl_anchor_updates`` updates): ordinary R2D2 self-play (epsilon-greedy, TD on
   the agent's own games) plus ``w(u)`` x a large-margin loss ``max_a [Q(a) + m (a != g)] - Q(g)`` towards the
   greedy move ``g`` of the *anchor*, a frozen copy of the network at the start of RL (the BC clone, or the
   ``r2d2:`` base of an OP/AUX fine-tune), on the steps where the seat is on turn. ``w`` changes linearly from
   ``rl_anchor_weight`` to ``rl_anchor_final`` over the phase. With the policy held, TD is policy evaluation:
   the values of the anchor's moves and of the explored ones are learnt before they can re-rank anything.
3. **Plain self-play RL** (the remaining ``total_updates - rl_anchor_updates``): the TD fixed point the
   continual tasks start from (the no-op task, :mod:`lh_bench.harness.noop_task`, is this phase with a frozen
   partner).

The learning rate of phases 2-3 is ``lr``, decaying linearly to ``rl_lr_final`` when that is > 0. Every
``eval_every`` RL updates the log shows greedy self-play on 200 validation deals and the TD loss per valid step
(Huber, target = online) on 200 of the agent's own greedy self-play games (:func:`own_td`).
"""

from __future__ import annotations

import copy
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from .agent import R2D2Agent
from .config import R2D2Config
from .net import greedy_from_q
from .selfplay import (
    EVAL_SEED0,
    SelfPlayActor,
    TrainResult,
    behaviour_clone,
    evaluate_selfplay,
    final_result,
    new_agent,
    parse_init,
    train_seed_base,
)

TD_SEED0 = 7 << 40  # deals of the TD-measurement games (far from training and evaluation deals)


# ---------------------------------------------------------------------------------------------- measurements
def selfplay_replay(agent: R2D2Agent, games: int = 1000, seed0: int = TD_SEED0, method: str | None = None):
    """(scratch agent with ``agent``'s weights, its replay holding ``games`` greedy self-play games of it, their
    mean score). ``method`` "iql": one item per seat; "vdn": one per game (default: the agent's own)."""
    m = method or agent.config.method
    ag = R2D2Agent(agent.config.replace(method=m, bc_updates=0), device="cpu", seed=0, game=agent.game)
    ag.online.load_state_dict(agent.online.state_dict())
    ag.target.load_state_dict(agent.online.state_dict())
    seats = ag.game.players if m == "vdn" else 1
    ag.ensure_replay(seats=seats, capacity=games * ag.game.players // seats)
    act = SelfPlayActor(ag, min(games, 500), seed0, explore=False, max_games=games, other_play=False)
    while not act.done_all:
        act.run(64)
    return ag, ag.replay, act.stats.score_sum / max(1, act.stats.episodes)


def td_per_step(agent: R2D2Agent, replay, chunk: int = 128) -> dict:
    """Huber TD loss per valid step (not per sequence) of ``agent``'s online net, with the target net set to
    the online one, over every item of ``replay``; also per sequence."""
    saved = copy.deepcopy(agent.target.state_dict())
    agent.target.load_state_dict(agent.online.state_dict())
    bc, loss_steps, steps, items = agent.bc_mode, 0.0, 0.0, 0
    agent.bc_mode = False
    try:
        with torch.no_grad():
            for s0 in range(0, len(replay), chunk):
                b = replay.decode(np.arange(s0, min(len(replay), s0 + chunk)), agent.device)
                K = b["reward"].shape[1]
                _, _, st = agent.loss(b, torch.ones(K, device=agent.device))
                loss_steps += st["rl_loss"] * K
                steps += float(b["seq_len"].sum())
                items += K
    finally:
        agent.target.load_state_dict(saved)
        agent.bc_mode = bc
    return {"td_per_step": loss_steps / max(1.0, steps), "td_per_seq": loss_steps / max(1, items)}


def own_td(agent: R2D2Agent, games: int = 1000, method: str | None = None) -> dict:
    """TD loss per step of ``agent`` on ``games`` of its own greedy self-play (training truncation at 80 moves)."""
    ag, rep, score = selfplay_replay(agent, games, method=method)
    out = td_per_step(ag, rep)
    out["score"] = score
    return out


# ---------------------------------------------------------------------------------------------- anchored update
class AnchoredUpdater:
    """R2D2 updates of ``agent`` with an optional large-margin term towards ``anchor``'s greedy moves (see the
    module docstring). Uses the agent's own :meth:`R2D2Agent.loss` (the online net's Q of that forward pass is
    captured with a forward hook, so nothing is computed twice)."""

    def __init__(self, agent: R2D2Agent, anchor_net: torch.nn.Module | None, margin: float):
        self.agent, self.anchor, self.margin = agent, anchor_net, float(margin)
        self._q = None
        self._hook = agent.online.register_forward_hook(self._capture)

    def _capture(self, module, inputs, output):
        self._q = output[0]

    def close(self) -> None:
        self._hook.remove()

    def update(self, weight: float) -> dict[str, float]:
        """One :meth:`R2D2Agent.update` with the anchor term at ``weight`` (none at 0); its stats, plus the TD loss
        per valid step of the batch and, with the anchor, the anchor loss and agreement."""
        seen: dict[str, float] = {}

        def extra(batch, wt, stats):
            seen["items"], seen["steps"] = int(batch["reward"].shape[1]), float(batch["seq_len"].sum())
            if weight > 0 and self.anchor is not None:
                return weight * self._anchor_loss(batch, wt, stats)
            return None

        self._q = None
        stats = self.agent.update(extra_loss=extra)
        stats["td_per_step"] = stats.get("rl_loss", 0.0) * seen["items"] / max(1.0, seen["steps"])
        return stats

    def _anchor_loss(self, batch, wt: torch.Tensor, stats: dict) -> torch.Tensor:
        """The large-margin loss towards the anchor's greedy moves on the on-turn steps (IS-weighted mean)."""
        ag = self.agent
        q, legal, lens = self._q, batch["legal"], batch["seq_len"]
        T, N = batch["action"].shape
        K = lens.shape[0]
        S = N // K
        with torch.no_grad():
            qa, _, _ = self.anchor(batch["x"], legal)
            g = greedy_from_q(qa, legal)
            t = torch.arange(T, device=q.device).unsqueeze(1)
            step_mask = (t < lens.unsqueeze(0)).float().repeat_interleave(S, dim=1)
            on_turn = (legal[..., : ag.noop].sum(-1) > 0).float() * step_mask
        m = self.margin * (1.0 - F.one_hot(g, ag.num_actions).float())
        best = (q + m - (1.0 - legal) * 1e9).max(-1).values
        per = best - q.gather(2, g.unsqueeze(2)).squeeze(2)
        anc = (per * on_turn).sum(0).view(K, S).sum(-1)
        with torch.no_grad():
            agree = ((greedy_from_q(q.detach(), legal) == g).float() * on_turn).sum() / on_turn.sum().clamp(min=1)
        stats["anchor_loss"] = float(anc.detach().mean())
        stats["anchor_agreement"] = float(agree)
        return (anc * wt).mean()


def anchor_weight(cfg: R2D2Config, u: int) -> float:
    """The anchor weight at RL update ``u`` (0-based): linear from rl_anchor_weight to rl_anchor_final over
    rl_anchor_updates updates, 0 afterwards."""
    n = cfg.rl_anchor_updates
    if cfg.rl_anchor_weight <= 0 or u >= n:
        return 0.0
    return cfg.rl_anchor_weight + (cfg.rl_anchor_final - cfg.rl_anchor_weight) * u / max(1, n - 1)


# ---------------------------------------------------------------------------------------------- the recipe
def train_value_learner(
    config: R2D2Config,
    seed: int = 0,
    *,
    init: str | None = None,
    device: str = "auto",
    log=print,
    eval_games: int | None = None,
    weights_dir: str | Path = ".",
    checkpoint=None,
) -> TrainResult:
    """Train one agent with the value recipe (module docstring); the same interface as ``train_selfplay``, plus
    ``checkpoint(agent, rl_updates)``, called at every RL evaluation point (e.g. to save the weights)."""
    t_start = time.perf_counter()
    teacher = parse_init(init)
    agent = new_agent(config, seed, init, device, weights_dir, log)
    history: list = []
    teacher_steps, bc_updates = 0, 0
    if teacher is not None and config.bc_updates > 0:
        bc = behaviour_clone(agent, teacher, seed, log)
        teacher_steps, bc_updates = bc["teacher_steps"], agent.num_updates
        sp = evaluate_selfplay(agent, 200, seed0=EVAL_SEED0 + 100_000)
        td = own_td(agent, 200)
        log(f"after warm start: greedy self-play {sp['mean']:.2f} on 200 validation deals, own TD/step "
            f"{td['td_per_step']:.4f}")  # fmt: skip
        history.append({"phase": "bc", "updates": agent.num_updates, "sp_val": sp["mean"],
                        "td_per_step": td["td_per_step"], "log": bc["history"]})  # fmt: skip
    env_steps = 0
    if config.total_updates > 0:
        agent.set_lr(config.lr)
        anchor = None
        if config.rl_anchor_weight > 0 and config.rl_anchor_updates > 0:
            anchor = copy.deepcopy(agent.online)
            for p in anchor.parameters():
                p.requires_grad_(False)
        upd = AnchoredUpdater(agent, anchor, config.bc_margin)
        actor = SelfPlayActor(agent, config.num_games, train_seed_base(seed))
        agent.ensure_replay(seats=actor.seats_per_item, rows=actor.B * (1 if actor.vdn else actor.P))
        t0 = time.perf_counter()
        while not agent.ready():
            actor.run(config.act_steps_per_round)
        log(f"rl: replay warm-up {len(agent.replay)} items, {actor.stats.env_steps} steps, "
            f"{time.perf_counter() - t0:.0f}s")  # fmt: skip
        acc: dict[str, float] = {}
        n_acc = 0
        t0 = time.perf_counter()
        for u in range(config.total_updates):
            if config.rl_lr_final > 0:
                frac = u / max(1, config.total_updates - 1)
                agent.set_lr(config.lr + (config.rl_lr_final - config.lr) * frac, fresh=False)
            actor.run(config.act_steps_per_round)
            w = anchor_weight(config, u)
            for k, v in upd.update(w).items():
                acc[k] = acc.get(k, 0.0) + v
            n_acc += 1
            done = u + 1
            if done % config.eval_every == 0 or done == config.total_updates:
                sp = evaluate_selfplay(agent, 200, seed0=EVAL_SEED0 + 100_000)
                td = own_td(agent, 200)
                row = {k: v / max(1, n_acc) for k, v in acc.items()}
                row.update(phase="rl", updates=done, anchor_weight=w, lr=agent.lr, env_steps=actor.stats.env_steps,
                           train_score=actor.stats.mean_recent(), sp_val=sp["mean"],
                           own_td_per_step=td["td_per_step"], s=time.perf_counter() - t0)  # fmt: skip
                history.append(row)
                extra = f", anchor w {w:.3f} agree {row['anchor_agreement']:.3f}" if "anchor_agreement" in row else ""
                log(f"rl update {done}/{config.total_updates}: train-game score {row['train_score']:.2f}, greedy "
                    f"self-play {sp['mean']:.2f} (200 val deals), own TD/step {td['td_per_step']:.4f}, batch "
                    f"TD/step {row['td_per_step']:.4f}{extra}, lr {agent.lr:.2g}, {row['s']:.0f}s")  # fmt: skip
                acc, n_acc = {}, 0
                if checkpoint is not None:
                    checkpoint(agent, done)
        upd.close()
        env_steps = actor.stats.env_steps
    agent.drop_replay()
    return final_result(agent, config, eval_games, log, env_steps, teacher_steps, bc_updates, t_start, history)
