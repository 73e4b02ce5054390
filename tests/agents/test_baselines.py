"""The lifelong-learning baselines (lh_bench.agents.baselines): hand-checked A-GEM / EWC arithmetic, ER batch
composition, episodic-memory slicing, state_dict round trips (the learner checker), the multi-task harness path
and every baseline end to end through ``lh-bench run`` on the smoke budget."""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml

from lh_bench.agents.cl_config import BASELINE_NAMES, CLConfig, resolved_sizes
from lh_bench.agents.cl_memory import EpisodicMemory, newest_slots, reward_priority, slice_replay
from lh_bench.agents.linear_q import LinearQLearner
from lh_bench.agents.r2d2.config import make_config
from lh_bench.agents.r2d2.sequence_replay import SequenceReplay
from lh_bench.cli import main
from lh_bench.errors import LhBenchError
from lh_bench.harness.conformance import check_learner
from lh_bench.harness.continual import ContinualHarness, RunSettings, initial_learner
from lh_bench.harness.results import SeedState
from lh_bench.harness.run_dir import RunDir, validate_results
from lh_bench.harness.task_spec import load_task
from lh_bench.suite import GameConfig

BUDGET = {  # a tiny budget for learners built directly (burn-in 8 sequences, batch 8)
    "epochs_per_task": 2, "updates_per_epoch": 3, "batch_size": 8, "replay_buffer_size": 64, "burn_in": 8,
    "episodic_memory_size": 16, "num_envs": 8, "runs": 1, "eval_every": 1, "eval_games": 16,
    "few_shot_updates": 2, "few_shot_buffer_size": 16, "few_shot_burn_in": 8,
}  # fmt: skip
SMOKE = {**BUDGET, "updates_per_epoch": 3}


def make(cls=None, seed=0, **kw):
    from lh_bench.agents import baselines as bl

    return (cls or bl.ER)(seed=seed, budget=BUDGET, budget_name="smoke", **kw)


# ------------------------------------------------------------------------------------------ A-GEM
def test_agem_projection_of_hand_checked_vectors():
    import torch

    from lh_bench.agents.cl_math import agem_project

    g, ref = torch.tensor([1.0, -2.0]), torch.tensor([1.0, 1.0])
    out, projected = agem_project(g, ref)  # g.ref = -1 < 0: g - (-1 / 2) ref = [1.5, -1.5]
    assert projected
    torch.testing.assert_close(out, torch.tensor([1.5, -1.5]))
    assert float(torch.dot(out, ref)) == pytest.approx(0.0)
    out, projected = agem_project(torch.tensor([1.0, 2.0]), ref)  # no conflict: unchanged
    assert not projected and out.tolist() == [1.0, 2.0]
    out, projected = agem_project(torch.tensor([3.0, 0.0, -4.0]), torch.tensor([0.0, 2.0, 1.0]))
    # g.ref = -4, ref.ref = 5: g + 0.8 ref = [3, 1.6, -3.2]
    assert projected
    torch.testing.assert_close(out, torch.tensor([3.0, 1.6, -3.2]))
    out, projected = agem_project(torch.tensor([1.0, -1.0]), torch.zeros(2))
    assert not projected and out.tolist() == [1.0, -1.0]


def test_flat_grad_round_trip_keeps_unused_parameters_without_grad():
    import torch

    from lh_bench.agents.cl_math import flat_grad, set_flat_grad

    a, b, c = (torch.nn.Parameter(torch.zeros(s)) for s in ((2, 2), (3,), (1,)))
    a.grad, b.grad = torch.arange(4.0).view(2, 2), torch.tensor([5.0, 6.0, 7.0])
    flat = flat_grad([a, b, c])
    assert flat.tolist() == [0, 1, 2, 3, 5, 6, 7, 0]
    set_flat_grad([a, b, c], flat * 2)
    assert a.grad.view(-1).tolist() == [0, 2, 4, 6] and b.grad.tolist() == [10, 12, 14] and c.grad is None


def test_agem_learner_steps_along_the_projected_gradient(monkeypatch):
    """The gradient A-GEM leaves for the optimiser is the projection of the current gradient, and it does not
    conflict with the reference gradient of the memory batch."""
    import torch

    from lh_bench.agents import baselines as bl
    from lh_bench.agents.cl_math import agem_project, flat_grad

    agent = make(bl.AGEM, seed=3)
    _fill(agent, seq_len=6, items=16)
    agent.end_task(0, "a")
    agent.begin_task(1, "b")
    _fill(agent, seq_len=9, items=16)
    seen = {}

    def spy(g, g_ref):
        out = agem_project(g, g_ref)
        seen.update(g=g.clone(), g_ref=g_ref.clone(), out=out[0].clone(), projected=out[1])
        return out

    monkeypatch.setattr(bl, "agem_project", spy)
    slots, w = agent.replay.sample(agent.batch_size_now())
    agent.optim.zero_grad(set_to_none=True)
    agent._gradient(agent.replay.decode(slots), torch.from_numpy(w))
    left = flat_grad(list(agent.online.parameters()))
    torch.testing.assert_close(left, seen["out"])
    assert float(torch.dot(left, seen["g_ref"])) >= -1e-5 * float(left.norm() * seen["g_ref"].norm())
    if not seen["projected"]:
        torch.testing.assert_close(left, seen["g"])


# ------------------------------------------------------------------------------------------ EWC
def test_ewc_penalty_of_hand_checked_values():
    import torch

    from lh_bench.agents.cl_math import ewc_penalty, fisher_from_grads, online_fisher, quadratic_penalty

    w = torch.nn.Parameter(torch.tensor([1.0, 2.0]))
    params = {"w": w}
    f1, s1 = {"w": torch.tensor([0.5, 2.0])}, {"w": torch.tensor([0.0, 1.0])}
    assert quadratic_penalty(params, f1, s1).item() == pytest.approx(0.5 * (0.5 * 1 + 2.0 * 1))  # 1.25
    f2, s2 = {"w": torch.tensor([1.0, 1.0])}, {"w": torch.tensor([1.0, 1.0])}
    pen = ewc_penalty(params, [(f1, s1), (f2, s2)])  # offline: 1.25 + 0.5 * (0 + 1)
    assert pen.item() == pytest.approx(1.75)
    pen.backward()  # d/dw = sum_k F_k (w - w*_k) = [0.5, 2] + [0, 1]
    assert w.grad.tolist() == pytest.approx([0.5, 3.0])
    assert ewc_penalty(params, [(f1, s1)], scale=3.0).item() == pytest.approx(3.75)
    assert fisher_from_grads({"w": torch.tensor([2.0, -4.0])}, 4)["w"].tolist() == [1.0, 4.0]
    run = online_fisher({"w": torch.tensor([1.0, 2.0])}, {"w": torch.tensor([4.0, 0.0])}, 0.5)
    assert run["w"].tolist() == [3.0, 2.0]
    assert online_fisher({"w": torch.tensor([1.0])}, None, 0.5)["w"].tolist() == [1.0]


def _fisher_of_next_batch(agent):
    """The paper's Fisher computed here: the batch end_task will sample (a copy of the replay, same RNG state),
    the gradient of its IS-weighted mean loss, squared, / batch size (no optimiser step: weights unchanged)."""
    import torch

    bs = agent.batch_size_now()
    twin = copy.deepcopy(agent.replay)
    slots, w = twin.sample(bs)
    agent.optim.zero_grad(set_to_none=True)
    loss, _, _ = agent.loss(twin.decode(slots), torch.from_numpy(w))
    loss.backward()
    out = {n: (p.grad.detach() ** 2 / bs if p.grad is not None else torch.zeros_like(p))
           for n, p in agent.online.named_parameters()}  # fmt: skip
    agent.optim.zero_grad(set_to_none=True)
    return out


def _largest(fisher):
    """(name, flat index, value) of the largest Fisher entry."""
    name = max(fisher, key=lambda n: float(fisher[n].max()))
    i = int(fisher[name].argmax())
    return name, i, float(fisher[name].view(-1)[i])


@pytest.mark.parametrize("online", [False, True])
def test_ewc_stores_the_paper_fisher_and_penalises_moves_away_from_the_anchor(online):
    import torch

    from lh_bench.agents import baselines as bl

    agent = make(bl.EWC, seed=4, ewc_online=online, fisher_source="task_replay")
    _fill(agent, seq_len=7, items=12)
    want = _fisher_of_next_batch(agent)
    agent.end_task(0, "a")
    assert len(agent.fishers) == 1 and agent.tasks_done == 1
    for n, f in want.items():
        torch.testing.assert_close(agent.fishers[0][n], f)
    assert agent.penalty().item() == 0.0  # at the anchor
    params = dict(agent.online.named_parameters())
    name, i, f = _largest(want)
    assert f > 0
    with torch.no_grad():
        params[name].view(-1)[i] += 0.1
    assert agent.penalty().item() == pytest.approx(0.5 * f * 0.1**2, rel=1e-4)  # 1/2 F (0.1)^2
    with torch.no_grad():
        params[name].view(-1)[i] -= 0.1
    # second task: offline keeps two terms; online one running term scaled by gamma x tasks (the paper's code)
    agent.begin_task(1, "b")
    _fill(agent, seq_len=5, items=12)
    f2 = _fisher_of_next_batch(agent)
    agent.end_task(1, "b")
    assert len(agent.fishers) == (1 if online else 2)
    if online:
        for n in want:
            torch.testing.assert_close(agent.fishers[0][n], f2[n] + want[n])  # gamma 1
        name, i, f = _largest(agent.fishers[0])
        with torch.no_grad():
            params[name].view(-1)[i] += 0.2
        assert agent.penalty().item() == pytest.approx(2 * 0.5 * f * 0.2**2, rel=1e-4)  # x tasks_done = 2
    else:
        torch.testing.assert_close(agent.fishers[1][name], f2[name])
        assert agent.penalty().item() > 0  # the first anchor is no longer where the parameters are


def test_ewc_default_fisher_is_that_of_the_tasks_last_training_minibatch():
    """fisher_source="last_batch" (the paper's code): end_task squares the loss gradient of the last update's
    minibatch / batch size; a task without an update adds no Fisher term."""
    import torch

    from lh_bench.agents import baselines as bl

    agent = make(bl.EWC, seed=5)
    assert agent.cl.fisher_source == "last_batch"
    _fill(agent, seq_len=7, items=12)
    agent.end_task(0, "a")
    assert agent.fishers == [] and agent.tasks_done == 0  # no update yet
    agent.update()
    want = _fisher_of_next_batch(agent)  # the batch the next update samples, on the weights it sees
    agent.update()
    agent.end_task(1, "b")
    assert len(agent.fishers) == 1 and agent.tasks_done == 1
    for n, f in want.items():
        torch.testing.assert_close(agent.fishers[0][n], f)


# ------------------------------------------------------------------------------------------ ER and memory
def _items(layout, n, seq_len, reward=0):
    items = layout.allocate(n)
    items["reward"][:, 0] = reward
    items["legal"][...] = 0
    return items, np.full(n, seq_len, dtype=np.int16)


def _fill(agent, seq_len, items):
    """Put ``items`` synthetic sequences of length ``seq_len`` (all-zero observations) into the task replay."""
    rep = agent.ensure_replay(1)
    it, lens = _items(rep.layout, items, seq_len)
    rep.add(it, lens)


def test_memory_split_is_equal_with_the_remainder_to_the_first_tasks():
    mem = EpisodicMemory(8)
    assert mem.split(32) == []
    mem.memories = [None] * 3
    assert mem.split(32) == [11, 11, 10]
    mem.memories = [None] * 5
    assert mem.split(32) == [7, 7, 6, 6, 6]
    mem.memories = [None] * 40
    assert mem.split(32) == [1] * 32 + [0] * 8


def test_er_batch_holds_the_current_batch_and_an_equal_share_of_every_past_task(monkeypatch):
    """Past task i's sequences have length 10 + i, the current task's 5: the joint batch has 8 current
    sequences and 8 from the memories, split 3/3/2 over three past tasks."""
    from lh_bench.agents import baselines as bl

    agent = make(bl.ER, seed=1)
    lay = agent.layout(1)
    for i in range(3):
        rep = SequenceReplay(lay, 32)
        rep.add(*_items(lay, 20, 10 + i))
        agent.memory.add_task(rep)
    agent.begin_task(3, "d")
    _fill(agent, seq_len=5, items=20)
    seen = {}
    real = agent.loss

    def spy(batch, weights):
        seen["seq_len"] = batch["seq_len"].tolist()
        seen["weights"] = weights.shape[0]
        return real(batch, weights)

    monkeypatch.setattr(agent, "loss", spy)
    stats = agent.update()
    lens = seen["seq_len"]
    assert seen["weights"] == len(lens) == 16 and stats["memory_items"] == 8
    assert lens[:8] == [5] * 8
    assert sorted(lens[8:]) == [10, 10, 10, 11, 11, 11, 12, 12]


def test_slicing_keeps_the_newest_sequences_and_the_priority_mode():
    from lh_bench.agents import baselines as bl

    agent = make(bl.ER)
    lay = agent.layout(1)
    rep = SequenceReplay(lay, 8, alpha=0.9)
    for k in range(12):  # wraps: the newest 8 have seq_len 5..12
        rep.add(*_items(lay, 1, k + 1, reward=k % 3))
    assert rep.seq_len[newest_slots(rep, 5)].tolist() == [8, 9, 10, 11, 12]
    rep.update_priority(newest_slots(rep, 3), np.array([2.0, 3.0, 4.0]))
    td = slice_replay(rep, 3, "td")
    assert td.seq_len[:3].tolist() == [10, 11, 12] and len(td) == 3
    np.testing.assert_allclose(td.tree[td.leaf0 : td.leaf0 + 3], np.power([2.0, 3.0, 4.0], 0.9), rtol=1e-6)
    assert td.tree[1] == pytest.approx(td.tree[td.leaf0 : td.leaf0 + 3].sum())
    fifo = slice_replay(rep, 4, "fifo")
    assert fifo.alpha == 0.0 and fifo.tree[1] == pytest.approx(4.0)
    slots, w = fifo.sample(4)
    assert sorted(slots.tolist()) == [0, 1, 2, 3] and np.all(w == 1.0)  # stratified uniform: one per segment
    rew = slice_replay(rep, 3, "reward")
    r = rew.data["reward"][:3, 0].astype(float)  # k = 9, 10, 11 -> rewards 0, 1, 2 at step 0
    lens = rew.seq_len[:3].astype(float)
    want = 0.9 * r + 0.1 * r / lens + 0.01
    np.testing.assert_allclose(reward_priority(rew.data["reward"][:3], rew.seq_len[:3]), want)
    np.testing.assert_allclose(rew.tree[rew.leaf0 : rew.leaf0 + 3], np.power(want, 0.9), rtol=1e-6)


# ------------------------------------------------------------------------------------------ config, optimiser
def test_paper_values_and_the_learning_rate_schedule():
    import torch

    from lh_bench.agents import baselines as bl

    cl = CLConfig()
    assert (cl.optimizer, cl.lr, cl.adam_eps, cl.sgd_momentum, cl.grad_clip) == ("adam", 6.25e-5, 1.5e-5, 0.8, 5.0)
    assert (cl.ewc_lambda, cl.ewc_gamma, cl.target_sync, cl.dropout) == (50000.0, 1.0, 2500, 0.0)
    assert [cl.task_lr(k) for k in range(5)] == [6.25e-5] * 5  # the scripts never pass --decay_lr
    decay = cl.replace(decay_lr=True)  # docs/paper-protocol.md: 0.02, 0.004, 8e-4, 1.6e-4, 6.25e-5
    assert [decay.task_lr(k) for k in range(5)] == pytest.approx([0.02, 0.004, 8e-4, 1.6e-4, 6.25e-5])
    paper = {"epochs_per_task": 500, "updates_per_epoch": 200, "batch_size": 32, "replay_buffer_size": 32768,
             "burn_in": 10000, "episodic_memory_size": 32768, "few_shot_buffer_size": 10000,
             "few_shot_burn_in": 1000}  # fmt: skip
    mtl = resolved_sizes(CLConfig(method="mtl"), paper, n_partners=5)  # one task buffer per partner
    assert (mtl["batch_size"], mtl["replay_capacity"]) == (128, 163_840)
    agent = bl.ER(seed=0, budget=paper, budget_name="paper")
    assert agent.config.type == 2 and agent.config.hidden == 256 and agent.config.lr == 6.25e-5
    assert (agent.config.batch_size, agent.config.replay_capacity, agent.config.burn_in) == (32, 32768, 10000)
    assert isinstance(agent.optim, torch.optim.Adam)


def test_stable_regime_uses_sgd_with_decay_and_dropout_only_in_updates():
    import torch

    from lh_bench.agents import baselines as bl

    agent = make(bl.StableNaive, seed=2)
    assert isinstance(agent.optim, torch.optim.SGD) and agent.optim.defaults["momentum"] == 0.8
    agent.begin_task(1, "b")
    assert agent.optim.param_groups[0]["lr"] == pytest.approx(0.004)
    x = torch.rand(7, agent.in_dim)
    plain = agent.online.net(x)
    assert torch.equal(agent.online.net(x), plain)  # acting: no dropout
    agent._dropout_on = True
    dropped = agent.online.net(x)
    agent._dropout_on = False
    zero = (dropped == 0) & (plain != 0)
    assert 0 < int(zero.sum()) < plain.numel()
    kept = dropped != 0
    torch.testing.assert_close(dropped[kept], plain[kept] / 0.75)


# ------------------------------------------------------------------------------------------ initial weights
def test_learner_starts_from_a_weights_file_and_refuses_a_wrong_sha(tmp_path):
    import torch

    from lh_bench.agents import baselines as bl
    from lh_bench.agents.r2d2.agent import R2D2Agent, save_weights

    src = R2D2Agent(make_config("smoke", type=1, hidden=24), device="cpu", seed=9)
    sha = save_weights(src, tmp_path / "learner.pt")
    agent = make(bl.Naive, initial={"id": None, "weights": str(tmp_path / "learner.pt"), "sha256": sha})
    assert agent.init_info["source"] == "weights" and agent.config.hidden == 24
    for k, v in src.online.state_dict().items():
        assert torch.equal(agent.online.state_dict()[k], v) and torch.equal(agent.target.state_dict()[k], v)
    with pytest.raises(LhBenchError, match="sha256 mismatch"):
        make(bl.Naive, initial={"id": None, "weights": str(tmp_path / "learner.pt"), "sha256": "0" * 64})
    fresh = make(bl.Naive, initial=initial_learner("piers"))
    assert fresh.init_info["source"] == "fresh" and "not a learned network" in fresh.init_info["reason"]
    pooled = make(bl.Naive, initial=initial_learner("r2d2-iql-t1-s1"))
    assert pooled.init_info["source"] == "pool" and pooled.init_info["learner"] == "r2d2-iql-t1-s1"


# ------------------------------------------------------------------------------------------ learner checker
def _factory(cls, **kw):
    return lambda seed: cls(seed=seed, budget=BUDGET, budget_name="smoke", **kw)


@pytest.mark.parametrize("name", ["Naive", "ER", "ERFIFO", "ERReward", "AGEM", "EWC", "EWCOnline", "MTL", "StableER"])
def test_state_dict_round_trip_and_determinism(name):
    from lh_bench.agents import baselines as bl

    report = check_learner(_factory(bl.BASELINES[name]), games=8, seed=1, updates=2, name=name)
    assert report.passed, report.table()
    assert [c.status for c in report.checks] == ["pass"] * len(report.checks)


def test_a_state_restores_into_other_few_shot_settings_only():
    from lh_bench.agents import baselines as bl

    sd = _factory(bl.Naive)(1).state_dict()
    other_rate = _factory(bl.Naive, few_shot_lr=6.25e-5, few_shot_target_sync=2)(2)
    other_rate.load_state_dict(sd)  # few-shot-only fields: restored, the new values kept
    assert other_rate.cl.few_shot_lr == 6.25e-5 and other_rate.cl.few_shot_target_sync == 2
    with pytest.raises(ValueError, match="other settings or sizes"):
        _factory(bl.Naive, lr=6.25e-5)(2).load_state_dict(sd)


def test_a_few_shot_copy_starts_a_fresh_optimiser_or_keeps_the_learners():
    import torch

    from lh_bench.agents import baselines as bl

    learner = _factory(bl.Naive)(1)
    for p in learner.online.parameters():
        p.grad = torch.ones_like(p)
    learner.optim.step()  # some Adam state to keep
    sd = learner.state_dict()
    fresh, kept = (
        _factory(bl.Naive, few_shot_lr=1e-5)(2),
        _factory(bl.Naive, few_shot_lr=1e-5, few_shot_optimizer="kept")(2),
    )
    for copy_ in (fresh, kept):
        copy_.load_state_dict(sd)
        copy_.begin_few_shot("x")
        assert [g["lr"] for g in copy_.optim.param_groups] == [1e-5]
    assert len(fresh.optim.state) == 0
    first = next(iter(kept.online.parameters()))
    assert torch.equal(
        kept.optim.state[first]["exp_avg"], learner.optim.state[next(iter(learner.online.parameters()))]["exp_avg"]
    )
    with pytest.raises(ValueError, match="few_shot_optimizer"):
        _factory(bl.Naive, few_shot_optimizer="sgd")(1)


def _incomplete_state_learner(kind: str) -> type:
    """A baseline whose state_dict misses something: its episodic memory, or its target-sync clock."""
    from lh_bench.agents import baselines as bl

    class _ForgetfulER(bl.ER):
        """Loses its episodic memory in state_dict: a restored copy no longer replays the past."""

        def _method_state(self):
            return {"memory": EpisodicMemory(self.sizes["memory_size"], self.cl.memory_priority).state_dict()}

    class _DroppedCounter(bl.Naive):
        """Forgets its target-sync clock in state_dict."""

        def load_state_dict(self, d):
            super().load_state_dict(d)
            self.task_updates = 0

    return {"forgetful_memory": _ForgetfulER, "dropped_counter": _DroppedCounter}[kind]


@pytest.mark.parametrize("kind, check", [("forgetful_memory", "same_update"), ("dropped_counter", "restore")])
def test_learner_checker_catches_incomplete_state(kind, check):
    report = check_learner(_factory(_incomplete_state_learner(kind)), games=8, seed=1, updates=2)
    assert not report.passed
    assert report.result(check).status == "FAIL", report.table()


def test_check_agent_learner_cli(capsys):
    assert main(["check", "agent", "lh_bench.agents.baselines:AGEM", "--learner", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["passed"] and {c["name"] for c in out["checks"]} >= {"same_actions", "same_update", "determinism"}
    assert main(["check", "agent", "piers", "--learner"]) == 1  # a policy, not a learner
    assert "methods" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------ the harness
def write_spec(path, partners=("piers", "iggi"), held_out=("outer",)):
    spec = {
        "id": "t-baselines",
        "version": 1,
        "encoding": "sad",
        "learner": "van-den-bergh",
        "partners": list(partners),
        "held_out": list(held_out),
        "evaluation": {"eval_every": 1, "games": 16, "few_shot": {"enabled": True, "updates": 2}},
        "seeds": {"train": [3, 4, 5, 6, 7], "eval": 77},
        "budgets": {"smoke": SMOKE},
    }
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


class _MultiTaskSpy(LinearQLearner):
    """Records the batch size of every train-mode reset (one per play_games call)."""

    multi_task = True

    def __init__(self, seed=0, budget=None, config=None):
        super().__init__(seed=seed, budget=budget, config=config)
        self.sizes_seen: list[int] = []

    def reset(self, batch_size, seed):
        super().reset(batch_size, seed)
        if self.mode == "train":
            self.sizes_seen.append(int(batch_size))


def test_multi_task_learners_play_every_partner_in_every_epoch(tmp_path):
    spec = load_task(write_spec(tmp_path / "t.yaml", partners=("piers", "iggi", "outer"), held_out=()),
                     known_agents=lambda a: True)  # fmt: skip
    rd = RunDir(tmp_path / "mt")
    rd.create(spec.resolved(), {})
    h = ContinualHarness(RunSettings(spec, spec.budget("smoke"), "test_baselines:_MultiTaskSpy", [3]), rd)
    spy = _MultiTaskSpy(config=GameConfig(), budget=spec.budget("smoke").as_dict())
    h.learner = spy
    h.seed = 3
    state = SeedState(seed=3)
    h._warm_up(0, "piers", None)
    assert spy.sizes_seen == [8, 8, 8]  # burn_in 8 games with each of the 3 partners
    spy.sizes_seen.clear()
    h._warm_up(1, "iggi", None)
    assert spy.sizes_seen == []  # only once
    h._epoch(state, 1, 0, "iggi", None)
    assert spy.sizes_seen == [3, 3, 2]  # num_envs 8 split over the 3 partners
    assert state.train[-1]["task"] == 1


@pytest.mark.parametrize("name", BASELINE_NAMES)
def test_every_baseline_runs_the_smoke_budget_end_to_end(name, tmp_path, capsys):
    from lh_bench.agents import baselines as bl

    task = write_spec(tmp_path / "task.yaml")
    out = tmp_path / "run"
    args = ["run", str(task), "--agent", f"lh_bench.agents.baselines:{name}", "--budget", "smoke", "--out", str(out)]
    assert main([*args, "--quiet"]) == 0, capsys.readouterr().err
    results = json.loads((out / "results.json").read_text())
    validate_results(results)
    assert results["status"] == "complete" and results["agent"].endswith(f":{name}")
    seed = results["per_seed"][0]
    assert len(seed["zero_shot"]["mean"]) == 4 and len(seed["few_shot"]["mean"]) == 4  # 2 tasks x 2 epochs
    init = json.loads((out / "manifest.json").read_text())["learner_init"]["3"]
    assert init["source"] == "fresh" and init["class"] == name and "not a learned network" in init["reason"]
    events = [json.loads(line) for line in (out / "events.jsonl").read_text().splitlines()]
    train = [e for e in events if e["event"] == "epoch"]
    assert [(e["task"], e["epoch"]) for e in train] == [(0, 1), (0, 2), (1, 1), (1, 2)]
    assert all(e["diagnostics"].get("updates", 0) == 3 for e in train)  # burn-in reached: every epoch trains
    if bl.BASELINES[name].METHOD == "er":
        assert all(e["diagnostics"]["memory_items"] == 8 for e in train if e["task"] == 1)
    if bl.BASELINES[name].METHOD == "agem":
        assert all("projected" in e["diagnostics"] for e in train if e["task"] == 1)
    if bl.BASELINES[name].METHOD == "ewc":
        assert all("ewc_penalty" in e["diagnostics"] for e in train if e["task"] == 1)
    warm = [e["games"] for e in events if e["event"] == "warm_up"]
    assert warm == ([16, 0] if name.startswith("MTL") else [8, 8])
