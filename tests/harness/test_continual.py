"""The continual harness in-process: evaluation, results, metrics, determinism, checkpoints, the reference learner."""

from __future__ import annotations

import copy
import math

import jsonschema
import numpy as np
import pytest
import yaml
from cl_helpers import LEARNER, write_task

from lh_bench.agents.linear_q import LinearQLearner
from lh_bench.harness.continual import ContinualHarness, RunSettings
from lh_bench.harness.evaluate import eval_deals, evaluate_pair
from lh_bench.harness.play import AgentError, guarded_call, play_games
from lh_bench.harness.pool import load_agent
from lh_bench.harness.run_dir import (
    RunDir,
    RunDirError,
    load_checkpoint,
    save_checkpoint,
    validate_results,
)
from lh_bench.harness.task_spec import load_task
from lh_bench.suite import GameConfig, HanabiEngine


def run_harness(tmp_path, name="run", seed=3, keep="all", **task_kw):
    task = write_task(tmp_path / f"{name}.yaml", **task_kw)
    spec = load_task(task, known_agents=lambda a: True)
    rd = RunDir(tmp_path / name)
    rd.create(spec.resolved(), {"test": True})
    settings = RunSettings(spec=spec, budget=spec.budget("smoke"), agent=LEARNER, seeds=[seed], keep_checkpoints=keep)
    return ContinualHarness(settings, rd).run(), rd


@pytest.fixture(scope="module")
def base_run(tmp_path_factory):
    return run_harness(tmp_path_factory.mktemp("cl"))


# ------------------------------------------------------------------------------------------ evaluation
def test_evaluate_pair_matches_the_numba_game_loop():
    """Deterministic convention agents: evaluate_pair's per-game scores equal rule_games' all-Numba loop."""
    from lh_bench.agents.rule_games import play_rule_pair
    from lh_bench.agents.rule_pool import get_rule_agent

    a, b = load_agent("col-new-01"), load_agent("col-new-02")
    res = evaluate_pair(a, b, 64, seed=5, batch=24)  # chunks of 24, 24, 16
    deals, seat = eval_deals(64, 5)
    ref = play_rule_pair(get_rule_agent("col-new-01"), get_rule_agent("col-new-02"), deals, seat.astype(np.int8))
    np.testing.assert_array_equal(res["scores"], ref)
    assert res["mean"] == pytest.approx(ref.mean())
    assert res["sem"] == pytest.approx(ref.std() / 8)
    assert res["perfect_rate"] == pytest.approx((ref == 25).mean())
    assert set(seat.tolist()) == {0, 1}
    d2, s2 = eval_deals(64, 5)
    assert np.array_equal(d2, deals) and np.array_equal(s2, seat)
    assert not np.array_equal(eval_deals(64, 6)[0], deals)


@pytest.mark.parametrize(
    "cls, reason",
    [
        ("RaisesAgent", "act raised RuntimeError: boom | second line"),
        ("IllegalAgent", "illegal action"),
        ("WrongShapeAgent", "act returned shape (8, 1), expected (8,)"),
        ("NaNAgent", "game 7: act returned NaN (1 of 8 games)"),
        ("FloatAgent", "act returned dtype float32, expected integers"),
    ],
)
def test_evaluate_pair_names_the_bad_agent_game_and_step(cls, reason):
    import bad_agents

    bad, good = getattr(bad_agents, cls)(), load_agent("piers")
    with pytest.raises(AgentError) as err:
        evaluate_pair(good, bad, 8, seed=1, names=("piers", "badguy"), where="evaluation")
    msg = str(err.value)
    assert "\n" not in msg
    assert msg.startswith("agent badguy: evaluation, step ")
    assert reason in msg


def test_guarded_call_timeout_cannot_be_swallowed():
    import time

    def stubborn():
        try:
            time.sleep(30)
        except Exception:  # a policy catching everything still cannot swallow the timeout
            return 0
        return 1

    t0 = time.monotonic()
    with pytest.raises(AgentError, match="act did not return within 0.3 s"):
        guarded_call("sleepy", "step 0", "act", stubborn, timeout=0.3)
    assert time.monotonic() - t0 < 10
    assert guarded_call("ok", "x", "act", lambda v: v + 1, 1, timeout=5) == 2


# ------------------------------------------------------------------------------------------ results
def test_results_hold_matrices_and_metrics(base_run):
    results, rd = base_run
    validate_results(rd.read_results())
    assert rd.read_results() == results
    assert results["status"] == "complete"
    assert results["eval_agents"] == ["piers", "iggi", "initial_self"]
    (seed,) = results["per_seed"]
    ck = seed["checkpoints"]
    assert [(c["task"], c["epoch"], c["end_of_task"]) for c in ck] == [
        (0, 1, False), (0, 2, True), (1, 1, False), (1, 2, True),
    ]  # fmt: skip
    zs, fs = np.array(seed["zero_shot"]["mean"]), np.array(seed["few_shot"]["mean"])
    assert zs.shape == fs.shape == (4, 3)
    games = results["eval"]["games"]
    np.testing.assert_allclose(zs * games, np.round(zs * games))  # means of integer scores over 16 games
    m = seed["zero_shot"]["metrics"]
    task = [c["task"] for c in ck]
    np.testing.assert_allclose(m["current"], [zs[c, task[c]] / 25 for c in range(4)])
    np.testing.assert_allclose(m["A"][2:], [zs[c, :2].mean() / 25 for c in (2, 3)])
    np.testing.assert_allclose(m["FT"][:2], [zs[c, 1:].mean() / 25 for c in (0, 1)])
    np.testing.assert_allclose(m["FT"][2:], zs[2:, 2] / 25)  # last task: the initial self only
    assert m["F"][:2] == [None, None]
    assert m["F"][2] == pytest.approx((zs[:2, 0].max() - zs[2, 0]) / 25)
    assert m["F_end_of_task"][3] == pytest.approx((zs[1, 0] - zs[3, 0]) / 25)
    # held-out (GIS) before training and at the end of each task
    ho = seed["held_out"]
    assert len(ho["before"]["mean"]) == 1 and [r["task"] for r in ho["end_of_task"]] == [0, 1]
    mh = [ho["before"]["mean"][0]] + [r["mean"][0] for r in ho["end_of_task"]]
    assert seed["gis"]["held_out_mean"] == mh
    np.testing.assert_allclose(seed["gis"]["intended"], (np.array(mh[1:]) - mh[0]) / 25)
    assert len(seed["gis"]["full_convolution"]) == 3
    # the initial learner with its frozen copy is the SP before training; Inter-CP is the held-out mean
    cp = seed["learner_cp"]
    assert cp["before"]["sp"] == pytest.approx(seed["before"]["mean"][2] / 25)
    assert cp["before"]["inter_cp"] == pytest.approx(mh[0] / 25)
    assert cp["after"]["inter_cp"] == pytest.approx(mh[2] / 25)
    assert cp["after"]["sp"] is not None
    # adaptation: the end-of-task zero-shot score with each partner against its start and its self-play
    ad = seed["adaptation"]
    assert ad["before"] == seed["before"]["mean"][:2] and ad["end_of_task"] == [zs[1, 0], zs[3, 1]]
    assert len(ad["partner_sp"]) == 2 and all(v > 5 for v in ad["partner_sp"])  # piers and iggi play well
    for k in range(2):
        gap = ad["partner_sp"][k] - ad["before"][k]
        want = (ad["end_of_task"][k] - ad["before"][k]) / gap if gap >= 0.5 else None
        assert ad["per_task"][k] == (pytest.approx(want) if want is not None else None)
    sp_b, sp_a = seed["learner_cp"]["before"]["sp"], seed["learner_cp"]["after"]["sp"]
    assert ad["sp_retention"] == (pytest.approx(sp_a / sp_b) if sp_b else None)  # undefined for SP 0
    fin = results["aggregate"]["final"]
    assert fin["sp_retention"]["values"] == [ad["sp_retention"]]
    assert fin["zero_shot.A"]["mean"] == pytest.approx(m["A"][-1])
    assert fin["zero_shot.A"]["ci_low"] == fin["zero_shot.A"]["ci_high"] == fin["zero_shot.A"]["mean"]  # one seed


def test_results_schema_is_strict(base_run):
    results, _ = base_run
    broken = copy.deepcopy(results)
    del broken["per_seed"][0]["zero_shot"]["metrics"]["F"]
    with pytest.raises(jsonschema.ValidationError):
        validate_results(broken)
    broken = copy.deepcopy(results)
    broken["per_seed"][0]["checkpoints"][0]["epoch"] = 0
    with pytest.raises(jsonschema.ValidationError):
        validate_results(broken)


def test_same_seed_same_results_other_seed_differs(tmp_path, base_run):
    again, _ = run_harness(tmp_path, "again")
    assert again == base_run[0]
    other, _ = run_harness(tmp_path, "other", seed=4)
    assert other["per_seed"][0]["train"] != again["per_seed"][0]["train"]


def test_checkpoints_reproduce_the_recorded_scores(base_run):
    """Independent re-evaluation of saved states gives the recorded zero-shot scores."""
    results, rd = base_run
    seed = results["per_seed"][0]
    spec = yaml.safe_load(rd.spec_path.read_text())
    games, eval_seed = results["eval"]["games"], results["eval"]["seed"]
    budget = spec["budgets"]["smoke"]

    def restored(path):
        lq = LinearQLearner(seed=3, budget=budget)
        lq.load_state_dict(load_checkpoint(path)["learner"])
        return lq

    initial = restored(rd.checkpoint_path(3, None))
    assert np.abs(initial.W).sum() == 0  # the untrained learner
    learner = restored(rd.checkpoint_path(3, 3))
    res = evaluate_pair(learner, load_agent("iggi"), games, eval_seed)
    assert res["mean"] == seed["zero_shot"]["mean"][2][1]
    res = evaluate_pair(learner, initial, games, eval_seed)
    assert res["mean"] == seed["zero_shot"]["mean"][2][2]
    ck = load_checkpoint(rd.checkpoint_path(3, 3))
    assert ck["harness"]["next_task"] == 1 and ck["harness"]["next_epoch"] == 1
    assert ck["events_offset"] <= rd.events.offset()


def test_few_shot_copies_leave_the_learner_untouched(tmp_path, base_run):
    """Few-shot copies are trained and discarded: without few-shot, the zero-shot results are the same."""
    task = write_task(tmp_path / "nofs.yaml")
    data = yaml.safe_load(task.read_text())
    data["evaluation"]["few_shot"]["enabled"] = False
    task.write_text(yaml.safe_dump(data))
    spec = load_task(task, known_agents=lambda a: True)
    rd = RunDir(tmp_path / "nofs")
    rd.create(spec.resolved(), {})
    res = ContinualHarness(RunSettings(spec, spec.budget("smoke"), LEARNER, [3]), rd).run()
    validate_results(rd.read_results())
    a, b = res["per_seed"][0], base_run[0]["per_seed"][0]
    assert a["few_shot"] is None
    assert a["zero_shot"] == b["zero_shot"] and a["held_out"] == b["held_out"] and a["train"] == b["train"]
    assert b["few_shot"]["mean"] != b["zero_shot"]["mean"]  # the few-shot copies did train


def test_keep_task_ends_prunes_checkpoints(tmp_path):
    _, rd = run_harness(tmp_path, keep="task_ends")
    names = sorted(p.name for p in rd.seed_dir(3).iterdir())
    assert names == ["ckpt_000000.pt", "ckpt_000002.pt", "ckpt_000004.pt", "initial.pt"]


# ------------------------------------------------------------------------------------------ checkpoint files
def test_checkpoint_round_trip_is_exact(tmp_path):
    payload = {
        "a": np.arange(12, dtype=np.uint16).reshape(3, 4),
        "b": [np.float32(1.5), np.int64(7), np.bool_(True), (np.zeros(0, dtype=np.int8), "x", None)],
        "c": {"big": 2**100, "f": np.array([np.nan, -0.0, 1e300]), "u": np.array([2**64 - 1], dtype=np.uint64)},
        "bits": np.array([[True, False]]),
    }
    path = tmp_path / "c.pt"
    save_checkpoint(path, payload)
    back = load_checkpoint(path)
    assert back["a"].dtype == np.uint16 and np.array_equal(back["a"], payload["a"])
    assert back["b"][:3] == [1.5, 7, True] and back["b"][3][0].dtype == np.int8 and back["b"][3][1:] == ("x", None)
    assert back["c"]["big"] == 2**100
    np.testing.assert_array_equal(back["c"]["f"], payload["c"]["f"])
    assert back["c"]["u"][0] == 2**64 - 1 and back["bits"].dtype == np.bool_
    path.write_bytes(path.read_bytes()[:100])  # a truncated file is reported, not half-read
    with pytest.raises(RunDirError, match="cannot read the checkpoint"):
        load_checkpoint(path)


# ------------------------------------------------------------------------------------------ the reference learner
def _train_batches(learner, partner_policy, seeds, B=16):
    eng = HanabiEngine(GameConfig(), batch=B)
    out = []
    for s in seeds:
        rng = np.random.default_rng(s)
        deals, seat = rng.integers(0, 2**62, B), rng.integers(0, 2, B)
        learner.set_mode("train")
        out.append(play_games(eng, (learner, partner_policy), ("L", "P"), deals, seat, [s, s + 1], learner_role=0))
        out.append(learner.train(10)["loss"])
    return out


def test_linear_q_state_dict_round_trip_is_exact(tmp_path):
    piers = load_agent("piers")
    lq = LinearQLearner(seed=1, budget={"batch_size": 16, "replay_buffer_size": 20})
    lq.begin_task(0, "piers")
    _train_batches(lq, piers, [1, 2])
    save_checkpoint(tmp_path / "lq.pt", {"learner": lq.state_dict()})
    twin = LinearQLearner(seed=99)  # different construction seed: everything must come from the state
    twin.load_state_dict(load_checkpoint(tmp_path / "lq.pt")["learner"])
    a, b = _train_batches(lq, piers, [3, 4]), _train_batches(twin, piers, [3, 4])
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    np.testing.assert_array_equal(lq.W, twin.W)
    assert lq.size == twin.size > 0 and lq.updates == twin.updates == 40


def test_linear_q_learns_against_piers(tmp_path):
    """Within a small smoke budget the reference learner goes from ~0 points to a clearly better score."""
    smoke = {"epochs_per_task": 6, "updates_per_epoch": 80, "batch_size": 64, "replay_buffer_size": 200,
             "num_envs": 32, "eval_every": 3, "eval_games": 100}  # fmt: skip
    task = write_task(tmp_path / "learn.yaml", partners=("piers",), held_out=(), smoke=smoke)
    data = yaml.safe_load(task.read_text())
    data["evaluation"]["few_shot"]["enabled"] = False
    task.write_text(yaml.safe_dump(data))
    spec = load_task(task, known_agents=lambda a: True)
    rd = RunDir(tmp_path / "learn")
    rd.create(spec.resolved(), {})
    res = ContinualHarness(RunSettings(spec, spec.budget("smoke"), LEARNER, [0]), rd).run()
    seed = res["per_seed"][0]
    before = seed["before"]["mean"][0]
    after, sem = seed["zero_shot"]["mean"][-1][0], seed["zero_shot"]["sem"][-1][0]
    assert before < 1.0
    assert after > before + 3.0 and after - before > 4 * max(sem, 0.1)
    assert not math.isnan(seed["final"]["zero_shot.current"])


class _RandomObs:
    """A random-legal policy that checks the observations it is fed."""

    def __init__(self, encoding, dim, dtype):
        self.encoding, self.dim, self.dtype = encoding, dim, dtype
        self.greedy_seen = 0.0

    def reset(self, batch_size, seed):
        self.rng = np.random.default_rng(seed)

    def act(self, obs, legal, first):
        assert obs.shape == (legal.shape[0], self.dim) and obs.dtype == self.dtype
        if self.encoding == "sad_greedy":
            tail = obs[:, 783:]
            assert not tail[first].any()  # no greedy move before a game's first step
            self.greedy_seen += float(tail.sum())
        self.last = (self.rng.random(legal.shape) * legal).argmax(axis=1)
        return self.last

    def greedy_action(self):
        return self.last


@pytest.mark.parametrize("encoding, dim, dtype", [("hle", 658, np.uint8), ("sad", 783, np.float32),
                                                  ("sad_greedy", 838, np.float32)])  # fmt: skip
def test_each_policy_gets_its_own_encoding(encoding, dim, dtype):
    pol = _RandomObs(encoding, dim, dtype)
    res = evaluate_pair(pol, load_agent("piers"), 8, seed=2)
    assert res["scores"].shape == (8,)
    if encoding == "sad_greedy":
        assert pol.greedy_seen > 0


def test_run_summary_shows_each_partner_before_and_after(base_run):
    from lh_bench.commands.run import partner_lines

    results, _ = base_run
    lines = partner_lines(results)
    (seed,) = results["per_seed"]
    assert lines[0].split() == ["partner", "before", "end", "of", "task", "after", "all", "partner", "SP"]
    for k, (pid, line) in enumerate(zip(results["partners"], lines[1:], strict=True)):
        before, end, after, sp = (float(v) for v in line.split()[1:])
        assert line.split()[0] == pid
        assert before == pytest.approx(seed["before"]["mean"][k], abs=0.0051)
        assert after == pytest.approx(seed["zero_shot"]["mean"][-1][k], abs=0.0051)
        assert end == pytest.approx(seed["adaptation"]["end_of_task"][k], abs=0.0051)
        assert sp == pytest.approx(seed["adaptation"]["partner_sp"][k], abs=0.0051)


# ------------------------------------------------------------------------------------------ constructing a learner
class _KwargsLearner(LinearQLearner):
    """Records the keywords the harness offers (``**kwargs``: it gets them all)."""

    seen: dict = {}

    def __init__(self, **kwargs):
        type(self).seen = dict(kwargs)
        super().__init__(seed=kwargs["seed"], budget=kwargs["budget"], config=kwargs["config"])


def test_the_factory_offers_exactly_the_documented_keywords(tmp_path):
    from lh_bench.harness.continual import learner_factory, learner_start
    from lh_bench.harness.learner import CONSTRUCTOR_KEYWORDS

    spec = load_task(write_task(tmp_path / "t.yaml"), known_agents=lambda a: True)
    make = learner_factory(f"{__file__}:_KwargsLearner", spec, spec.budget("smoke"), "cpu")
    learner = make(5)
    seen = type(learner).seen  # the class of the file's own module, imported by the factory
    assert sorted(seen) == sorted(CONSTRUCTOR_KEYWORDS)
    assert seen["seed"] == 5 and seen["encoding"] == "hle"
    assert make.takes_initial is True  # **kwargs takes it
    rec = learner_start(learner, make.takes_initial, spec.learner.id, "sad")
    assert rec["class"] == "_KwargsLearner" and rec["initial"] == "not reported" and not rec["initial_loaded"]
    assert "'hle', not the task's 'sad'" in rec["encoding_note"]
    lq = learner_factory(LEARNER, spec, spec.budget("smoke"), "cpu")
    assert lq.takes_initial is False  # LinearQLearner(seed, budget, config, ...)
    rec = learner_start(lq(1), lq.takes_initial, "legal-random", "hle")
    assert rec["initial"] == "ignored" and "'legal-random'" in rec["note"] and "encoding_note" not in rec
