"""The settings and pass criteria of the no-op task (:mod:`lh_bench.harness.noop_task`), importable without torch
(the command-line parser reads the defaults)."""

from __future__ import annotations

from dataclasses import dataclass

SP_TOLERANCE = 1.0  # points of self-play the learner may lose
TD_FLAT = 1.10  # own-games TD loss per step after / before at most this: "flat or falling"
NOOP_SEED0 = 11 << 40  # training deals of the no-op task (far from training, evaluation and TD deals)


@dataclass(frozen=True)
class NoopSettings:
    lr: float = 6.25e-5
    updates: int = 2000
    regime: str = "a"
    batch: int = 32
    target_sync: int = 200
    replay: int = 4096
    burn_in: int = 1000
    games: int = 32  # games played in parallel
    act_steps: int = 6  # engine steps before each update (32 x 6 ~ 2.7 games)
    partner_explore: bool = False
    eval_games: int = 2000
    td_games: int = 1000
    curve_every: int = 500
    curve_games: int = 200
    seed: int = 1
    precision: str = "fp32"  # the learner's training and acting precision (R2D2Net); its measurements stay fp32
