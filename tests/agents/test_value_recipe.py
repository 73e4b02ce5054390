"""The value recipe (lh_bench.agents.r2d2.value_recipe): anchor schedule, anchored updates, TD loss per step, and
an end-to-end smoke run through ``lh-bench pool train`` settings (IQL and VDN)."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import torch

from lh_bench.agents.r2d2.agent import R2D2Agent
from lh_bench.agents.r2d2.config import make_config
from lh_bench.agents.r2d2.selfplay import SelfPlayActor
from lh_bench.agents.r2d2.value_recipe import AnchoredUpdater, anchor_weight, own_td, td_per_step, train_value_learner
from lh_bench.agents.rule_pool import get_rule_agent


def smoke(**kw):
    return make_config("smoke", **{"type": 1, **kw})


def test_presets_and_anchor_schedule():
    cfg = make_config("cpu_value")
    assert cfg.recipe == "value" and cfg.hidden == 256 and cfg.bc_loss == "ce"
    assert anchor_weight(cfg, 0) == pytest.approx(cfg.rl_anchor_weight)
    assert anchor_weight(cfg, cfg.rl_anchor_updates - 1) == pytest.approx(cfg.rl_anchor_final)
    assert anchor_weight(cfg, cfg.rl_anchor_updates) == 0.0
    decay = cfg.replace(rl_anchor_weight=1.0, rl_anchor_final=0.0, rl_anchor_updates=5)
    assert [anchor_weight(decay, u) for u in range(6)] == pytest.approx([1.0, 0.75, 0.5, 0.25, 0.0, 0.0])
    assert anchor_weight(make_config("cpu_pool"), 0) == 0.0
    with pytest.raises(ValueError):
        smoke(recipe="nope")


def _teacher_replay(agent: R2D2Agent, games: int = 64):
    agent.ensure_replay(1, capacity=games * 2)
    act = SelfPlayActor(agent, games, 1 << 40, teacher=get_rule_agent("iggi"), explore=False, max_games=games)
    while not act.done_all:
        act.run(64)


def test_anchored_updates_pull_the_greedy_moves_towards_the_anchor():
    """A fresh network trained with a heavy anchor weight towards another network's greedy moves agrees with
    it much more than before; with weight 0 the update is the plain R2D2 update."""
    cfg = smoke(hidden=32, batch_size=16, lr=3e-3, target_sync=10)
    torch.manual_seed(0)
    agent = R2D2Agent(cfg, device="cpu", seed=0)
    anchor = copy.deepcopy(R2D2Agent(cfg, device="cpu", seed=5).online)
    _teacher_replay(agent)
    up = AnchoredUpdater(agent, anchor, margin=0.8)
    first = up.update(5.0)
    for _ in range(60):
        last = up.update(5.0)
    assert last["anchor_agreement"] > first["anchor_agreement"] + 0.3, (first, last)
    plain = up.update(0.0)
    assert "anchor_loss" not in plain and np.isfinite(plain["td_per_step"])
    up.close()
    assert not agent.online._forward_hooks


def test_td_per_step_is_the_per_sequence_loss_over_the_steps():
    cfg = smoke(hidden=32)
    agent = R2D2Agent(cfg, device="cpu", seed=0)
    _teacher_replay(agent, 16)
    r = td_per_step(agent, agent.replay)
    steps = float(agent.replay.seq_len[: len(agent.replay)].sum())
    assert r["td_per_step"] == pytest.approx(r["td_per_seq"] * len(agent.replay) / steps, rel=1e-5)
    before = copy.deepcopy(agent.target.state_dict())
    td_per_step(agent, agent.replay)
    for k, v in agent.target.state_dict().items():
        assert torch.equal(v, before[k])  # the target net is restored
    assert own_td(agent, 8)["td_per_step"] >= 0


@pytest.mark.parametrize("method", ["iql", "vdn"])
def test_value_recipe_runs_end_to_end(method):
    cfg = smoke(method=method, hidden=32, recipe="value", bc_updates=5, bc_games=32, bc_num_games=16,
                total_updates=12, eval_every=6, rl_anchor_weight=1.0, rl_anchor_updates=6, lr=1e-3)  # fmt: skip
    res = train_value_learner(cfg, seed=0, init="bc:iggi", device="cpu", log=lambda m: None, eval_games=16)
    assert res.bc_updates == 5 and res.updates == 12
    rl = [h for h in res.history if h.get("phase") == "rl"]
    assert [h["updates"] for h in rl] == [6, 12]
    assert "anchor_agreement" in rl[0] and "anchor_agreement" not in rl[1]
    assert all(np.isfinite(h["own_td_per_step"]) for h in rl)
    assert res.history[0]["phase"] == "bc" and np.isfinite(res.history[0]["td_per_step"])
