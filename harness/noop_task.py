"""The no-op task: a learner trained with a frozen copy of itself as its only partner must keep its play.

:func:`run_noop` loads the learner from a weights file as the continual harness trains it (IQL, no Other-Play,
no AUX, a fresh Adam at ``lr``), loads the same weights again as a frozen greedy partner, plays ``games`` games
in parallel (learner in seat ``g % 2`` of game slot g, epsilon-greedy with its list) and runs ``updates``
prioritized updates of ``batch`` sequences, ``act_steps`` engine steps before each. Data regime "a": only the
learner's seat goes into its replay (the continual harness); "b": both seats (the paper's code).

Measured before and after (:func:`measure`): greedy self-play on deals 1..``eval_games`` (bomb 0), the score
with the frozen copy on the same deals (seats alternate; before training it is the self-play), and the Huber TD
loss per valid step (target = online) on ``td_games`` of the learner's own greedy self-play
(:func:`~lh_bench.agents.r2d2.value_recipe.own_td`). During training: the TD loss per valid step of the training
batches averaged over the first and the last 200 updates, and a short self-play curve on validation deals.

The task passes when self-play falls by at most ``SP_TOLERANCE`` (1.0 point, 2,000 deals) and the own-games TD
loss per step after training is at most ``TD_FLAT`` times the one before (flat or falling).
``lh-bench pool noop LEARNER`` is the command (docs/pool.md, "Value learners").
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np
import torch

from lh_bench.agents.r2d2.pair_actor import PairActor, frozen_copy, load_trainable
from lh_bench.agents.r2d2.selfplay import EVAL_SEED0, evaluate_selfplay
from lh_bench.agents.r2d2.value_recipe import AnchoredUpdater, own_td

from .evaluate import play_policy_games
from .noop_settings import NOOP_SEED0, SP_TOLERANCE, TD_FLAT, NoopSettings

__all__ = ["NoopSettings", "measure", "measure_before", "run_noop", "score_with"]


def score_with(agent, partner, games: int) -> dict:
    """Greedy score of ``agent`` with ``partner`` on deals ``EVAL_SEED0``.. (``agent`` in seat ``g % 2``)."""
    deals = np.arange(EVAL_SEED0, EVAL_SEED0 + games, dtype=np.uint64)
    s = play_policy_games(agent, partner, deals, np.arange(games) % 2, names=("learner", "frozen")).astype(float)
    return {"mean": float(s.mean()), "sem": float(s.std() / np.sqrt(len(s)))}


def measure(agent, partner, eval_games: int, td_games: int, with_partner: bool = True) -> dict:
    """Self-play, score with ``partner`` (skipped, = self-play, unless ``with_partner``) and own TD per step."""
    sp = evaluate_selfplay(agent, eval_games)
    xp = score_with(agent, partner, eval_games) if with_partner else sp
    td = own_td(agent, td_games)
    agent.set_mode("train")
    return {
        "sp": sp["mean"],
        "sp_sem": sp["sem"],
        "xp": xp["mean"],
        "xp_sem": xp["sem"],
        "td_per_step": td["td_per_step"],
        "td_per_seq": td["td_per_seq"],
    }


def measure_before(weights: str | Path, sha256: str | None, s: NoopSettings) -> dict:
    """:func:`measure` of the untrained learner (its score with its frozen copy is its self-play)."""
    t0 = time.perf_counter()
    base = load_trainable(weights, sha256, method="iql", other_play=False, aux_weight=0.0)
    out = measure(base, None, s.eval_games, s.td_games, with_partner=False)
    out["s"] = time.perf_counter() - t0
    return out


def run_noop(
    weights: str | Path,
    sha256: str | None,
    s: NoopSettings,
    before: dict | None = None,
    log: Callable[[str], None] = print,
) -> dict:
    """One no-op run (module docstring); ``before`` (from :func:`measure_before`) is measured when not given."""
    torch.set_num_threads(1)
    if before is None:
        before = measure_before(weights, sha256, s)
    t0 = time.perf_counter()
    agent = load_trainable(
        weights, sha256, seed=s.seed, method="iql", other_play=False, aux_weight=0.0, lr=s.lr, batch_size=s.batch,
        target_sync=s.target_sync, replay_capacity=s.replay, burn_in=s.burn_in, bc_updates=0,
    )  # fmt: skip
    partner = frozen_copy(weights, sha256)
    agent.set_lr(s.lr)
    for net in (agent.online, agent.target):  # updates and the learner's own moves in training
        net.set_training_precision(s.precision)
        net.set_inference_precision(s.precision)
    actor = PairActor(agent, partner, s.games, (s.seed << 8) + NOOP_SEED0, regime=s.regime,
                      partner_explore=s.partner_explore)  # fmt: skip
    agent.ensure_replay(1)
    while len(agent.replay) < s.burn_in:
        actor.run(s.act_steps)
    warm_s = time.perf_counter() - t0
    steps_pu: list[float] = []
    curve: list[dict] = []
    upd = AnchoredUpdater(agent, None, 0.0)  # without an anchor: the plain R2D2 update, with its TD per step
    t1 = time.perf_counter()
    for u in range(s.updates):
        actor.run(s.act_steps)
        steps_pu.append(upd.update(0.0)["td_per_step"])
        if s.curve_every and (u + 1) % s.curve_every == 0 and u + 1 < s.updates:
            sp = evaluate_selfplay(agent, s.curve_games, seed0=EVAL_SEED0 + 100_000)
            curve.append({"update": u + 1, "sp_val": sp["mean"], "td_recent": float(np.mean(steps_pu[-100:])),
                          "s": time.perf_counter() - t1})  # fmt: skip
            log(f"  lr {s.lr:g} regime {s.regime} update {u + 1}: sp_val {sp['mean']:.2f} td/step "
                f"{curve[-1]['td_recent']:.4f} ({curve[-1]['s']:.0f}s)")  # fmt: skip
    train_s = time.perf_counter() - t1
    upd.close()
    for net in (agent.online, agent.target):  # measured as every learner is evaluated
        net.set_inference_precision("fp32")
    after = measure(agent, partner, s.eval_games, s.td_games) if s.updates > 0 else dict(before)
    n = max(1, min(200, len(steps_pu) // 2))
    sp_change = after["sp"] - before["sp"]
    td_ratio = after["td_per_step"] / max(1e-12, before["td_per_step"])
    return {
        "learner": str(weights),
        "settings": asdict(s),
        "before": before,
        "after": after,
        "sp_change": sp_change,
        "own_td_ratio": td_ratio,
        "train_td_first200": float(np.mean(steps_pu[:n])) if steps_pu else None,
        "train_td_last200": float(np.mean(steps_pu[-n:])) if steps_pu else None,
        "env_steps": actor.stats.env_steps,
        "train_games_score": actor.stats.mean_recent(),
        "warmup_s": warm_s,
        "train_s": train_s,
        "wall_s": time.perf_counter() - t0,
        "curve": curve,
        "sp_kept": bool(sp_change >= -SP_TOLERANCE),
        "td_flat_or_falling": bool(td_ratio <= TD_FLAT),
        "passed": bool(sp_change >= -SP_TOLERANCE and td_ratio <= TD_FLAT),
    }
