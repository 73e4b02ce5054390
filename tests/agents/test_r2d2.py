"""R2D2 agents: network shapes, replay, loss, protocols, save/load, determinism and a small learning check."""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.agents.r2d2.config import TYPES, R2D2Config, make_config, parse_method
from lh_bench.agents.r2d2.sequence_replay import (
    EpisodeBuilder,
    ItemLayout,
    SequenceReplay,
    hle_bits_from_sad,
    replay_bytes,
)
from lh_bench.errors import LhBenchError
from lh_bench.harness.learner import Learner
from lh_bench.harness.protocol import GreedyPolicy, Policy
from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.observe import encode_sad

GAME = GameConfig()


def smoke(**kw) -> R2D2Config:
    base = dict(type=1)
    base.update(kw)
    return make_config("smoke", **base)


# ---------------------------------------------------------------------------------------------- network
# parameter counts of the paper's Types (docs/paper-protocol.md#network-and-architecture-types), in=783 / 838
PAPER_PARAMS = {
    1: (736_549, 750_629),
    2: (1_328_677, 1_342_757),
    3: (4_622_885, 4_651_045),
    4: (999_717, 1_013_797),
    5: (2_258_981, 2_287_141),
}


@pytest.mark.parametrize("t", sorted(TYPES))
def test_type_parameter_counts_match_the_paper(t):
    from lh_bench.agents.r2d2.net import R2D2Net, num_params

    cfg = R2D2Config(type=t)
    assert num_params(R2D2Net.from_config(cfg, 783)) == PAPER_PARAMS[t][0]
    assert num_params(R2D2Net.from_config(cfg, 838)) == PAPER_PARAMS[t][1]


@pytest.mark.parametrize("rnn", ["lstm", "gru"])
def test_duel_head_and_greedy_respect_the_legal_mask(rnn):
    import torch

    from lh_bench.agents.r2d2.net import R2D2Net

    torch.manual_seed(0)
    net = R2D2Net(783, 21, hidden=16, num_ff=2, num_rnn=2, rnn=rnn)
    x = torch.rand(3, 4, 783)
    legal = (torch.rand(3, 4, 21) < 0.3).float()
    legal[..., 20] = 1.0
    q, o, hn = net(x, legal)
    assert q.shape == (3, 4, 21) and o.shape == (3, 4, 16) and hn.shape == (net.state_slots, 2, 4, 16)
    v = net.fc_v(o)
    a = net.fc_a(o) * legal
    torch.testing.assert_close(q, v + a - a.sum(-1, keepdim=True) / 21)  # mean over all 21, illegal as 0
    greedy, _ = net.act(x[0], legal[0], net.initial_state(4))
    assert bool(legal[0].gather(1, greedy[:, None]).all())
    # act with the step-by-step state equals the unrolled forward
    h = net.initial_state(4)
    for t in range(3):
        g, h = net.act(x[t], legal[t], h)
        masked = net.fc_a(o[t]) - (1 - legal[t]) * 1e9
        assert torch.equal(g, masked.argmax(-1))


@pytest.mark.parametrize("rnn", ["lstm", "gru"])
def test_bf16_precision_is_close_and_each_mode_is_set_apart(rnn):
    import torch

    from lh_bench.agents.r2d2.net import R2D2Net

    torch.manual_seed(0)
    net = R2D2Net(783, 21, hidden=32, num_ff=1, num_rnn=1, rnn=rnn)
    x, legal = torch.rand(4, 6, 783), torch.ones(4, 6, 21)
    with torch.no_grad():
        q32, o32, h32 = net(x, legal)
    q_ref, o_ref, _ = net(x, legal)
    with pytest.raises(ValueError, match="precision must be one of fp32, bf16"):
        net.set_inference_precision("fp16")
    net.set_inference_precision("bf16")
    with torch.no_grad():
        q16, o16, h16 = net(x, legal)
    assert o16.dtype == h16.dtype == q16.dtype == torch.float32 and h16.shape == h32.shape
    assert not torch.equal(o16, o32)  # bf16 really ran
    torch.testing.assert_close(o16, o32, atol=0.05, rtol=0.05)
    q_grad, o_grad, _ = net(x, legal)  # autograd on: float32 whatever the inference precision
    assert torch.equal(o_grad, o_ref) and torch.equal(q_grad, q_ref)
    net.set_training_precision("bf16")
    q_b, o_b, _ = net(x, legal)
    assert q_b.dtype == torch.float32 and not torch.equal(o_b, o_ref)
    torch.testing.assert_close(o_b, o_ref, atol=0.05, rtol=0.05)
    q_b.sum().backward()
    assert all(p.grad is not None and p.grad.dtype == torch.float32 for p in net.rnn.parameters())


def test_parse_method_and_names():
    assert parse_method("sad") == {"method": "vdn", "sad": True, "other_play": False, "aux_weight": 0.0}
    assert parse_method("iql+op")["other_play"] and parse_method("iql+aux")["aux_weight"] == 0.25
    assert make_config("smoke", **parse_method("sad+aux+op")).method_name == "sad_aux_op"
    with pytest.raises(ValueError):
        parse_method("iql+vdn")
    with pytest.raises(ValueError):
        parse_method("ppo")


def test_epsilon_list_matches_the_formula():
    eps = R2D2Config().explore_eps()
    assert len(eps) == 80 and eps[0] == pytest.approx(0.1) and eps[-1] == 0.0
    # eps_i = 0.1^(1 + 7 i / 79); below 1e-6 -> 0, which happens for 1 + 7i/79 > 6, i.e. i >= 57: 23 zeros
    assert sum(e == 0 for e in eps) == 23
    assert eps[10] == pytest.approx(0.1 ** (1 + 70 / 79))
    assert np.mean(eps) == pytest.approx(0.00677, abs=5e-5)


# ---------------------------------------------------------------------------------------------- replay
def test_replay_bytes_paper_buffer_fits_well_under_a_gib():
    r = replay_bytes(32_768, 80, 1, sad=True, aux=True)
    # per step and seat: 83 obs + 7 greedy + 3 legal + 1 action + 2 aux + 1 reward = 97; per item +2 +16
    assert r["bytes_per_item"] == 80 * 97 + 18
    assert r["total_bytes"] < 300 * 2**20
    lay = ItemLayout(80, 1, True, True, GAME)
    rep = SequenceReplay(lay, 64)
    assert rep.nbytes <= 64 * lay.item_bytes()


def _random_episode_rows(rng, rows, T):
    eng = HanabiEngine(GAME, rows)
    eng.reset(rng.integers(0, 2**40, size=rows))
    obs, legal, acts = [], [], []
    while not eng.done.all() and len(obs) < T:
        m = eng.legal_mask().copy()
        a = (rng.random(m.shape) * m).argmax(-1)
        obs.append(eng.encode_hle().copy())
        legal.append(m)
        acts.append(a)
        eng.step(a)
    return obs, legal, acts


def test_sad_round_trip_through_packed_bits_is_exact():
    eng = HanabiEngine(GAME, 32)
    eng.reset(7)
    rng = np.random.default_rng(0)
    for _ in range(12):
        x = encode_sad(eng).reshape(64, -1)
        bits = hle_bits_from_sad(x, GAME)
        from lh_bench.suite.packing import sad_from_hle

        np.testing.assert_array_equal(sad_from_hle(bits, GAME), x)
        m = eng.legal_mask()
        eng.step((rng.random(m.shape) * m).argmax(-1))


def test_prioritized_sampling_follows_priorities_and_is_weights():
    lay = ItemLayout(4, 1, False, False, GAME)
    rep = SequenceReplay(lay, 8, alpha=1.0, beta=1.0, seed=0)
    items = lay.allocate(4)
    rep.add(items, np.full(4, 3, np.int16))
    rep.update_priority(np.arange(4), np.array([1.0, 1.0, 1.0, 7.0]))
    idx, w = rep.sample(2000)
    freq = np.bincount(idx, minlength=4) / 2000
    assert freq[3] == pytest.approx(0.7, abs=0.03) and freq[0] == pytest.approx(0.1, abs=0.03)
    # w_i = (N P(i))^-beta / max: item 3 has P=0.7 -> (4*0.7)^-1 / (4*0.1)^-1 = 1/7
    assert w[idx == 3].max() == pytest.approx(1 / 7, rel=1e-5) and w.max() == pytest.approx(1.0)
    # FIFO: 8 more items overwrite everything
    rep.add(lay.allocate(8), np.full(8, 2, np.int16))
    assert len(rep) == 8 and rep.added == 12 and (rep.seq_len == 2).all()


def test_episode_builder_and_decode_round_trip():
    rng = np.random.default_rng(3)
    T = 80
    lay = ItemLayout(T, 1, False, False, GAME)
    rep = SequenceReplay(lay, 64)
    b = EpisodeBuilder(lay, 2)
    eng = HanabiEngine(GAME, 2)
    eng.reset([5, 9])
    first = np.ones(2, bool)
    seen = {0: [], 1: []}
    while not eng.done.all():
        bits = eng.encode_hle()
        m = eng.legal_mask().copy()
        a = (rng.random(m.shape) * m).argmax(-1)
        x = encode_sad(eng)
        for g in range(2):
            if eng.status[g] == 0:  # finished rows are inactive in the builder
                seen[g].append((x[g, 0].copy(), m[g, 0].copy(), int(a[g, 0])))
        r, d = eng.step(a)
        step = {
            "obs": np.packbits(bits[:, :1], axis=-1),
            "legal": np.packbits(m[:, :1], axis=-1),
            "action": a[:, :1].astype(np.int8),
            "reward": np.rint(r).astype(np.int8),
        }
        b.add(step, first, d.copy(), rep)
        first[:] = False
    assert len(rep) == 2
    batch = rep.decode(np.array([0, 1]))
    assert sorted(batch["seq_len"].tolist()) == sorted(len(v) for v in seen.values())
    for k in range(2):
        # items are stored in the order the games ended
        g = 0 if len(seen[0]) == int(batch["seq_len"][k]) else 1
        n = len(seen[g])
        for t in range(n):
            np.testing.assert_array_equal(batch["x"][t, k].numpy(), seen[g][t][0])
            np.testing.assert_array_equal(batch["legal"][t, k].numpy(), seen[g][t][1])
            assert int(batch["action"][t, k]) == seen[g][t][2]


def test_n_step_double_q_target_by_hand():
    """One item, 5 steps, gamma 0.5, n 2: the loss equals a hand computation from the nets' own Q values."""
    import torch

    from lh_bench.agents.r2d2.agent import R2D2Agent

    cfg = smoke(multi_step=2, gamma=0.5, hidden=8)
    agent = R2D2Agent(cfg, device="cpu", seed=1)
    torch.manual_seed(0)
    T, A = 5, 21
    x = torch.rand(T, 1, agent.in_dim)
    legal = torch.ones(T, 1, A)
    action = torch.randint(0, A, (T, 1))
    reward = torch.tensor([[1.0], [0.0], [2.0], [0.0], [3.0]])
    for p in agent.target.parameters():
        p.data.add_(0.1)
    batch = {"x": x, "legal": legal, "action": action, "reward": reward, "seq_len": torch.tensor([4])}
    loss, prio, _ = agent.loss(batch, torch.ones(1))
    with torch.no_grad():
        q = agent.online(x, legal)[0][:, 0]
        tq = agent.target(x, legal)[0][:, 0]
    err = []
    for t in range(4):  # seq_len 4: step 4 is padding
        ret = sum(0.5**k * float(reward[t + k, 0]) for k in range(2) if t + k < 4)
        boot = 0.25 * float(tq[t + 2, q[t + 2].argmax()]) if t + 2 < 4 else 0.0
        err.append(ret + boot - float(q[t, action[t, 0]]))
    err = np.array(err)
    huber = np.where(np.abs(err) < 1, 0.5 * err**2, np.abs(err) - 0.5).sum()
    assert float(loss.detach()) == pytest.approx(huber, rel=1e-5)
    assert prio[0] == pytest.approx(0.9 * np.abs(err).max() + 0.1 * np.abs(err).sum() / 4, rel=1e-5)


# ---------------------------------------------------------------------------------------------- protocols
def test_policy_and_learner_protocol_conformance():
    from lh_bench.agents.r2d2.agent import R2D2Agent
    from lh_bench.harness.conformance import check_policy

    for method in ("iql", "sad"):
        cfg = smoke(**parse_method(method))
        agent = R2D2Agent(cfg, device="cpu", seed=0)
        assert isinstance(agent, Policy) and isinstance(agent, Learner)
        assert agent.encoding == ("sad_greedy" if cfg.sad else "sad")
        if cfg.sad:
            assert isinstance(agent, GreedyPolicy)
        report = check_policy(lambda cfg=cfg: R2D2Agent(cfg, device="cpu", seed=0), games=4, episodes=1)
        assert report.passed, report.table()


def test_learner_observe_and_train_through_the_protocol():
    from lh_bench.agents.r2d2.agent import R2D2Agent

    cfg = smoke(burn_in=4, batch_size=4)
    agent = R2D2Agent(cfg, device="cpu", seed=0)
    agent.begin_task(0, "partner")
    B = 4
    eng = HanabiEngine(GAME, B)
    eng.reset(100)
    agent.reset(B, 0)
    first = np.ones(B, bool)
    rng = np.random.default_rng(0)
    while not eng.done.all():
        obs = encode_sad(eng)[:, 0]
        legal = eng.legal_mask()
        a0 = agent.act(obs, legal[:, 0].copy(), first)
        a = np.stack([a0, (rng.random((B, 21)) * legal[:, 1]).argmax(-1)], axis=1)
        r, d = eng.step(a)
        agent.observe(obs, legal[:, 0], a0, r.copy(), d.copy(), first)
        first[:] = False
    assert len(agent.replay) == B
    stats = agent.train(2)
    assert stats["updates"] == 2 and np.isfinite(stats["loss"])
    agent.end_task(0, "partner")


# ---------------------------------------------------------------------------------------------- save / load
def test_save_load_round_trip_and_sha256_refusal(tmp_path):
    import torch

    from lh_bench.agents.r2d2.agent import R2D2Agent, load_r2d2_policy, save_weights, sha256_file
    from lh_bench.agents.r2d2.selfplay import evaluate_selfplay

    cfg = smoke(**parse_method("iql+aux"))
    agent = R2D2Agent(cfg, device="cpu", seed=3)
    path = tmp_path / "a.pt"
    sha = save_weights(agent, path)
    assert sha == sha256_file(path)
    d = torch.load(path, weights_only=True)
    assert set(d) == {"format", "config", "game", "net"}
    pol = load_r2d2_policy(path, sha)
    assert pol.mode == "eval" and pol.config == cfg.replace(torch_threads=0)
    a = evaluate_selfplay(agent, 8)
    b = evaluate_selfplay(pol, 8)
    np.testing.assert_array_equal(a["scores"], b["scores"])
    for k, v in agent.online.state_dict().items():
        assert torch.equal(v, pol.online.state_dict()[k])
    with pytest.raises(LhBenchError, match="sha256 mismatch"):
        load_r2d2_policy(path, "0" * 64)
    raw = bytearray(path.read_bytes())
    raw[-20] ^= 0xFF
    path.write_bytes(bytes(raw))
    with pytest.raises(LhBenchError, match="sha256 mismatch"):
        load_r2d2_policy(path, sha)


def _weights(agent):
    import torch

    return torch.cat([p.detach().flatten() for p in agent.online.parameters()])


def test_determinism_and_exact_resume(tmp_path):
    import torch

    from lh_bench.agents.r2d2.agent import R2D2Agent
    from lh_bench.agents.r2d2.selfplay import train_selfplay

    cfg = smoke(**parse_method("vdn+op"), total_updates=6, burn_in=8, batch_size=4)
    r1 = train_selfplay(cfg, seed=5, device="cpu", log=lambda m: None, eval_games=8)
    r2 = train_selfplay(cfg, seed=5, device="cpu", log=lambda m: None, eval_games=8)
    assert torch.equal(_weights(r1.agent), _weights(r2.agent))
    np.testing.assert_array_equal(r1.self_play["scores"], r2.self_play["scores"])
    r3 = train_selfplay(cfg, seed=6, device="cpu", log=lambda m: None, eval_games=8)
    assert not torch.equal(_weights(r1.agent), _weights(r3.agent))
    # resume: a state_dict written mid-training and read back continues identically
    agent = r1.agent
    torch.save(agent.state_dict(), tmp_path / "s.pt")
    other = R2D2Agent(cfg, device="cpu", seed=99)
    other.load_state_dict(torch.load(tmp_path / "s.pt", weights_only=True))
    for _ in range(2):
        agent.update()
        other.update()
    assert torch.equal(_weights(agent), _weights(other))


# ---------------------------------------------------------------------------------------------- learning
@pytest.mark.slow
def test_selfplay_rl_beats_the_untrained_network_clearly():
    """A tiny R2D2 (Type-1 shape at hidden 64) trained by IQL self-play for 1000 updates (~0.5 M env steps,
    well under a minute on 2 cores) scores clearly above the same network before training on the same 200
    deals. Under bomb 0 the untrained network, like uniform-random legal play, loses all lives and scores 0.
    The trained score depends on the CPU's float kernels (0.90 +- 0.08 and 0.96 +- 0.06 for seeds 0 and 1 on the
    2026-12-23 CI machine, above 1.5 on earlier ones), so the floor is 0.5 and "clearly" is 10 s.e.m."""
    from lh_bench.agents.r2d2.agent import R2D2Agent
    from lh_bench.agents.r2d2.selfplay import evaluate_selfplay, train_selfplay

    kw = dict(type=1, hidden=64, num_games=64, batch_size=32, replay_capacity=1024, burn_in=64, lr=1e-3)
    kw.update(total_updates=1000, eval_every=1000, eval_games=50, target_sync=50, act_steps_per_round=8)
    cfg = smoke(**kw)
    before = evaluate_selfplay(R2D2Agent(cfg, device="cpu", seed=0), 200)
    res = train_selfplay(cfg, seed=0, device="cpu", log=lambda m: None, eval_games=200)
    assert before["mean"] < 0.3, before["mean"]
    assert res.self_play["mean"] >= 0.5, res.self_play["mean"]
    assert res.self_play["mean"] - before["mean"] > 10 * res.self_play["sem"]


def test_behaviour_cloning_learns_the_teachers_moves():
    """300 warm-start updates on iggi's games lift the agreement with iggi's moves on held-out games from the
    untrained network's level to well above it (the imitation half of ``--init bc:AGENT``)."""
    from lh_bench.agents.r2d2.selfplay import train_selfplay

    cfg = smoke(hidden=64, bc_games=256, bc_updates=300, bc_lr=3e-3, bc_lr_final=3e-4, bc_loss="ce")
    cfg = cfg.replace(bc_td_weight=0.25, batch_size=16, bc_batch_size=16, bc_num_games=64, bc_act_steps=4)
    res = train_selfplay(cfg.replace(bc_updates=1), seed=0, init="bc:iggi", device="cpu", log=lambda m: None)
    before = res.history[0]["log"][-1]["val_agreement"]
    res = train_selfplay(cfg.replace(total_updates=0), seed=0, init="bc:iggi", device="cpu", log=lambda m: None)
    after = res.history[0]["log"][-1]["val_agreement"]
    assert before < 0.3 and after > before + 0.2, (before, after)


def test_selfplay_actor_stores_whole_episodes():
    import torch

    from lh_bench.agents.r2d2.agent import R2D2Agent
    from lh_bench.agents.r2d2.selfplay import SelfPlayActor

    cfg = smoke(**parse_method("sad+aux"))
    agent = R2D2Agent(cfg, device="cpu", seed=0)
    actor = SelfPlayActor(agent, 4, seed_base=1 << 40)
    agent.ensure_replay(seats=2, rows=4)
    while len(agent.replay) < 4:
        actor.run(8)
    lens = agent.replay.seq_len[: len(agent.replay)]
    assert (lens > 0).all() and (lens <= cfg.seq_len).all()
    batch = agent.replay.decode(np.arange(len(agent.replay)))
    assert batch["x"].shape[-1] == 838 and batch["aux"].shape[-1] == 15
    # each seat acted exactly on alternate steps: the no-op is the only legal move of the seat not on turn
    noop_only = batch["legal"][..., :20].sum(-1) == 0
    T = batch["legal"].shape[0]
    t = torch.arange(T)[:, None]
    valid = t < batch["seq_len"].repeat_interleave(2)[None]
    assert bool((noop_only[:, 0::2] == (t % 2 == 1))[valid[:, 0::2]].all())


# ---------------------------------------------------------------------------------------------- commands
def test_pool_train_command_writes_weights_and_manifest(tmp_path):
    import yaml

    from lh_bench.agents.r2d2.agent import load_r2d2_policy, sha256_file
    from lh_bench.agents.r2d2.selfplay import evaluate_selfplay
    from lh_bench.commands.pool_train import main

    out = tmp_path / "w"
    argv = ["--method", "iql+aux", "--budget", "smoke", "--seed", "2", "--out", str(out), "--quiet", "--td-games", "8"]
    assert main(argv + ["--init", "bc:iggi", "--set", "bc_updates=2", "--set", "total_updates=2"]) == 0
    entry = yaml.safe_load((out / "learned.yaml").read_text())["agents"][0]
    assert entry["id"] == "r2d2-iql-aux-t1-s2" and entry["method"] == "IQL+AUX" and entry["kind"] == "learned"
    assert entry["sha256"] == sha256_file(out / "r2d2-iql-aux-t1-s2.pt")
    assert entry["config"]["aux_weight"] == 0.25 and entry["updates"] == 2 and entry["bc_updates"] == 2
    assert "--set bc_updates=2" in entry["command"] and entry["own_td_games"] == 8 and entry["own_td_per_step"] >= 0
    pol = load_r2d2_policy(out / "r2d2-iql-aux-t1-s2.pt", entry["sha256"])
    # the manifest's self-play is the loaded policy's greedy score on the same fixed deals
    sp = evaluate_selfplay(pol, entry["config"]["eval_games"])
    assert sp["mean"] == pytest.approx(entry["self_play_greedy"], abs=1e-4)
    # a SAD agent warm-started from it (the greedy-action columns start at zero)
    assert (
        main(
            [
                "--method",
                "sad",
                "--budget",
                "smoke",
                "--out",
                str(out),
                "--quiet",
                "--init",
                "r2d2:r2d2-iql-aux-t1-s2",
                "--set",
                "total_updates=1",
                "--td-games",
                "8",
            ]
        )
        == 0
    )
    assert main(argv + ["--init", "bc:no-such-agent"]) == 2
    assert main(argv + ["--method", "ppo"]) == 2


def test_bench_train_measures_overhead_and_replay_bytes():
    from lh_bench.agents.r2d2.bench import measure

    r = measure(type_=1, games=8, steps=4, updates=2, batch=4, device="cpu")
    assert r["env_steps_per_s"] > 0 and r["updates_per_s"] > 0 and r["net_s_per_step"] > 0
    assert r["replay"]["iql_32768_sad_aux"]["total_mib"] < 300
    assert 1 <= r["batch_steps_mean"] <= 80


def test_bench_train_with_trained_weights_times_full_length_sequences():
    from lh_bench.agents.r2d2.bench import measure
    from lh_bench.harness.pool.manifest import POOL_DIR

    weights = str(POOL_DIR / "pool_weights" / "r2d2-iql-value-h128-s1.pt")
    r = measure(games=32, steps=4, updates=2, batch=4, device="cpu", weights=weights)
    assert r["weights"] == weights and "128" in r["architecture"] and r["updates_per_s"] > 0
    # a trained learner's self-play lasts tens of moves; an untrained network's bombs out within a few
    fresh = measure(games=32, steps=4, updates=2, batch=4, device="cpu", hidden=128)
    assert r["batch_steps_mean"] > 50 > 35 > fresh["batch_steps_mean"]  # T: the longest sequence of a batch
