"""The continual protocol's options: the partner seat's experience for the learner, partners that explore."""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.harness.exploration import PAPER_EPSILONS, ExploringPartner
from lh_bench.harness.play import play_games
from lh_bench.harness.pool import load_agent
from lh_bench.suite import GameConfig, HanabiEngine


class _SpyLearner:
    """Records what ``observe`` and ``observe_partner`` receive; plays like its inner rule agent."""

    def __init__(self, encoding="hle"):
        self.inner = load_agent("piers")
        self.encoding = encoding
        self.own, self.partner = [], []

    def reset(self, batch_size, seed):
        self.inner.reset(batch_size, seed)

    def act(self, obs, legal, first):
        return self.inner.act(obs, legal, first)

    def observe(self, obs, legal, action, reward, done, first):
        self.own.append((obs.copy(), legal.copy(), np.asarray(action).copy(), reward.copy(), done.copy()))

    def observe_partner(self, obs, legal, action, reward, done, first):
        self.partner.append((obs.copy(), legal.copy(), np.asarray(action).copy(), reward.copy(), done.copy()))


def _play(learner, partner_experience, B=6, seed=4):
    eng = HanabiEngine(GameConfig(), batch=B)
    rng = np.random.default_rng(seed)
    deals = rng.integers(0, 2**62, size=B).astype(np.uint64)
    seat0 = np.arange(B) % 2
    recorded = []

    class Rec:
        def before_step(self, engine, actions, running):
            recorded.append((engine.encode_hle().copy(), engine.legal_mask().copy(), actions.copy()))

    play_games(eng, (learner, load_agent("iggi")), ("spy", "iggi"), deals, seat0, [1, 2], learner_role=0,
               partner_experience=partner_experience, hooks=[Rec()])  # fmt: skip
    return recorded, seat0


def test_the_partner_seat_reaches_observe_partner_in_the_learners_encoding():
    spy = _SpyLearner()
    recorded, seat0 = _play(spy, partner_experience=True)
    assert len(spy.partner) == len(spy.own) == len(recorded)
    rows = np.arange(len(seat0))
    for (enc, mask, actions), own, part in zip(recorded, spy.own, spy.partner):
        np.testing.assert_array_equal(own[0], enc[rows, seat0])
        np.testing.assert_array_equal(part[0], enc[rows, 1 - seat0])  # the partner's own view
        np.testing.assert_array_equal(part[1], mask[rows, 1 - seat0])
        np.testing.assert_array_equal(part[2], actions[rows, 1 - seat0])  # the partner's move
        np.testing.assert_array_equal(part[3], own[3])
        np.testing.assert_array_equal(part[4], own[4])


class _NoHook(_SpyLearner):
    observe_partner = None  # a learner that ignores the partner's experience


def test_without_the_option_or_the_hook_nothing_changes():
    spy = _SpyLearner()
    _play(spy, partner_experience=False)
    assert spy.partner == [] and spy.own
    plain, no_hook = _SpyLearner(), _NoHook()
    _play(no_hook, partner_experience=True)
    _play(plain, partner_experience=True)
    assert [o[2].tolist() for o in no_hook.own] == [o[2].tolist() for o in plain.own]


def test_an_r2d2_learner_stores_both_seats_sequences():
    from lh_bench.agents.baselines import Naive
    from lh_bench.harness.task_spec import DEFAULT_BUDGETS

    B = 6
    for with_partner, per_game in ((False, 1), (True, 2)):
        learner = Naive(seed=1, budget=DEFAULT_BUDGETS["smoke"], budget_name="smoke", encoding="sad")
        learner.begin_task(0, "iggi")
        learner.set_mode("train")
        _play(learner, partner_experience=with_partner, B=B)
        assert len(learner.replay) == per_game * B


class _Constant:
    encoding = "hle"

    def reset(self, batch_size, seed):
        pass

    def act(self, obs, legal, first):
        return np.where(legal[:, :-1].any(axis=1), legal[:, :-1].argmax(axis=1), legal.shape[1] - 1)


def test_exploring_partner_is_reproducible_legal_and_explores_at_the_papers_rate():
    rng = np.random.default_rng(0)
    B, A = 4000, 21
    legal = np.zeros((B, A), np.uint8)
    legal[:, :10] = rng.random((B, 10)) < 0.6
    legal[np.arange(B), rng.integers(0, 10, B)] = 1
    legal[B // 2 :] = 0
    legal[B // 2 :, -1] = 1  # half the rows: not on turn, only the no-op
    first = np.ones(B, bool)
    runs = []
    for _ in range(2):
        p = ExploringPartner(_Constant())
        p.reset(B, 7)
        runs.append([p.act(None, legal, first if t == 0 else ~first) for t in range(30)])
    for a, b in zip(*runs):
        np.testing.assert_array_equal(a, b)
    greedy = _Constant().act(None, legal, first)
    changed = np.mean([(a != greedy)[: B // 2].mean() for a in runs[0]])
    assert 0.2 * PAPER_EPSILONS.mean() < changed < 1.5 * PAPER_EPSILONS.mean()  # random moves may equal greedy
    for a in runs[0]:
        assert (legal[np.arange(B), a] == 1).all() and (a[B // 2 :] == A - 1).all()
    assert PAPER_EPSILONS.shape == (80,) and PAPER_EPSILONS.max() == pytest.approx(0.1)


class _PartnerCounting:
    """A LinearQLearner that counts the partner-seat steps it is shown."""

    @staticmethod
    def make():
        from lh_bench.agents.linear_q import LinearQLearner

        class Counting(LinearQLearner):
            partner_steps = 0

            def observe_partner(self, obs, legal, action, reward, done, first):
                type(self).partner_steps += 1

        return Counting


@pytest.mark.parametrize("budget_protocol, shown", [(None, True), ({"partner_experience": False}, False)])
def test_the_budgets_protocol_decides_what_the_run_does_and_records(tmp_path, budget_protocol, shown):
    from cl_helpers import write_task

    from lh_bench.harness.continual import ContinualHarness, RunSettings
    from lh_bench.harness.run_dir import RunDir
    from lh_bench.harness.task_spec import load_task

    smoke = {"epochs_per_task": 1, **({"protocol": budget_protocol} if budget_protocol else {})}
    spec = load_task(write_task(tmp_path / "t.yaml", partners=("piers",), smoke=smoke), known_agents=lambda a: True)
    rd = RunDir(tmp_path / "run")
    rd.create(spec.resolved(), {"test": True})
    learner = _PartnerCounting.make()
    agent = "lh_bench.agents.linear_q:LinearQLearner"
    settings = RunSettings(spec=spec, budget=spec.budget("smoke"), agent=agent, seeds=[3])
    results = ContinualHarness(settings, rd, make_learner=lambda seed: learner(seed=seed)).run()
    assert (learner.partner_steps > 0) == shown
    assert results["protocol"] == {"partner_experience": shown, "partner_exploration": True}
