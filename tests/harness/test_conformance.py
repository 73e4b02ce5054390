"""The conformance checker: the example agent passes; each bad agent fails exactly its check, in one line."""

import json
import sys
import types

import bad_agents
import numpy as np
import pytest
from paths import EXAMPLES, HELPERS

from lh_bench import cli
from lh_bench.harness.agent_loading import load_policy
from lh_bench.harness.conformance import CHECK_NAMES, check_policy

BAD = HELPERS / "bad_agents.py"
EXAMPLE = EXAMPLES / "random_agent.py"


def _check(spec, games=4, seed=3):
    return check_policy(lambda: load_policy(spec), games=games, seed=seed, name=spec)


def test_example_random_agent_passes_everything():
    rep = _check(f"{EXAMPLE}:RandomAgent", games=6)
    assert rep.passed, rep.table()
    assert [c.name for c in rep.checks] == list(CHECK_NAMES)
    st = {c.name: c.status for c in rep.checks}
    assert st["greedy"] == "skip" and st["speed"] == "info"
    assert all(s == "pass" for n, s in st.items() if n not in ("greedy", "speed"))
    assert rep.actions_per_s > 0
    # restarts really happened mid-batch (rows re-dealt at different steps)
    assert "0 steps with first" not in rep.result("first").detail


@pytest.mark.parametrize("cls", sorted(bad_agents.EXPECTED_FAILURE))
def test_bad_agent_fails_exactly_its_check(cls):
    rep = _check(f"{BAD}:{cls}")
    failed = [c.name for c in rep.checks if c.status == "FAIL"]
    assert failed == [bad_agents.EXPECTED_FAILURE[cls]], rep.table()
    (fail,) = rep.failures
    line = fail.line()
    assert "\n" not in line
    assert line.startswith(fail.check + ": ") and "step " in line and "game " in line
    assert fail.step is not None and fail.game


def test_failure_locations_are_exact():
    rep = _check(f"{BAD}:NaNAgent", games=5)
    f = rep.failures[0]
    assert (f.check, f.scenario, f.step, f.game, f.seat) == ("nan", "self-play", 0, "4", 0)
    rep = _check(f"{BAD}:NotNoopAgent")
    f = rep.failures[0]
    # seat 0 moves first, so at step 0 seat 1 is the first seat that must answer with the no-op
    assert (f.check, f.step, f.seat) == ("noop", 0, 1)


def test_same_seed_same_report_and_different_seed_different_games():
    spec = f"{EXAMPLE}:RandomAgent"
    a, b, c = _check(spec, seed=11), _check(spec, seed=11), _check(spec, seed=12)
    steps = [r.result("legal").detail for r in (a, b, c)]
    assert steps[0] == steps[1]
    assert a.result("first").detail == b.result("first").detail
    assert (steps[0], a.result("first").detail) != (steps[2], c.result("first").detail)


def test_cli_exit_codes_and_json(capsys):
    assert cli.main(["check", "agent", f"{EXAMPLE}:RandomAgent", "--games", "3"]) == 0
    out = capsys.readouterr().out
    assert "all checks passed" in out and "determinism" in out
    assert cli.main(["check", "agent", f"{BAD}:IllegalAgent", "--games", "3", "--json"]) == 1
    doc = json.loads(capsys.readouterr().out)
    assert doc["passed"] is False
    legal = next(c for c in doc["checks"] if c["name"] == "legal")
    assert legal["status"] == "FAIL" and legal["failure"]["step"] == 0
    assert cli.main(["check", "agent", f"{BAD}:NoActAgent"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "missing act" in err[0]
    assert cli.main(["check", "agent", f"{EXAMPLE}:RandomAgent", "--games", "0"]) == 2


class _SadAgent:
    """Checks what it is given: float32[B, 783|838]; the greedy section is zero exactly at a game's first step."""

    def __init__(self, encoding):
        self.encoding = encoding
        self.seen_nonzero_tail = False

    def reset(self, batch_size, seed):
        self.rng = np.random.default_rng(seed)
        self.last = None

    def act(self, obs, legal, first):
        dim = 783 if self.encoding == "sad" else 838
        assert obs.dtype == np.float32 and obs.shape == (legal.shape[0], dim), (obs.dtype, obs.shape)
        if self.encoding == "sad_greedy":
            tail = obs[:, 783:]
            assert not tail[first].any()
            self.seen_nonzero_tail |= bool(tail[~first].any())
        self.last = (self.rng.random(legal.shape) * legal).argmax(axis=1)
        return self.last

    def greedy_action(self):
        return self.last


def _fake_observe(calls):
    """A stand-in for lh_bench.suite.observe: base section = 1s, greedy section = one-hot of (greedy % 55)."""

    def encode_sad(engine, out=None, greedy=None, perm=None):
        B, P = engine.batch, engine.config.players
        base = np.ones((B, P, 783), dtype=np.float32)
        calls.append(greedy is not None)
        if greedy is None:
            return base
        tail = np.zeros((B, P, 55), dtype=np.float32)
        for g, a in enumerate(greedy):
            if a >= 0:
                tail[g, :, a % 55] = 1
        return np.concatenate([base, tail], axis=2)

    mod = types.ModuleType("lh_bench.suite.observe")
    mod.encode_sad = encode_sad
    return mod


@pytest.mark.parametrize("encoding", ["sad", "sad_greedy"])
def test_sad_encodings_are_plumbed_through_observe(monkeypatch, encoding):
    calls = []
    monkeypatch.setitem(sys.modules, "lh_bench.suite.observe", _fake_observe(calls))
    agents = []

    def factory():
        agents.append(_SadAgent(encoding))
        return agents[-1]

    rep = check_policy(factory, games=4, seed=1, name=encoding)
    assert rep.passed, rep.table()
    assert rep.result("encoding").detail.startswith(f"{encoding}: float32[B, {783 if encoding == 'sad' else 838}]")
    if encoding == "sad_greedy":
        assert any(calls) and rep.result("greedy").status == "pass"
        assert all(a.seen_nonzero_tail for a in agents)
    else:
        assert not any(calls)


def test_missing_sad_encoder_is_a_clear_encoding_failure(monkeypatch):
    monkeypatch.setitem(sys.modules, "lh_bench.suite.observe", None)  # makes the import fail
    rep = check_policy(lambda: _SadAgent("sad"), games=2, seed=0)
    enc = rep.result("encoding")
    assert enc.status == "FAIL" and "lh_bench.suite.observe" in enc.detail and "\n" not in enc.detail
    assert all(c.status in ("skip", "info") for c in rep.checks if c.name != "encoding")


@pytest.mark.parametrize("encoding", ["sad", "sad_greedy"])
def test_sad_encodings_with_the_real_encoder(encoding):
    pytest.importorskip("lh_bench.suite.observe")
    agents = []

    def factory():
        agents.append(_SadAgent(encoding))
        return agents[-1]

    rep = check_policy(factory, games=3, seed=2, name=encoding)
    assert rep.passed, rep.table()
    if encoding == "sad_greedy":
        assert all(a.seen_nonzero_tail for a in agents)


class _IllegalGreedy(_SadAgent):
    def greedy_action(self):
        return np.full_like(self.last, 20)  # the no-op is never a move


def test_illegal_greedy_action_fails_the_greedy_check(monkeypatch):
    monkeypatch.setitem(sys.modules, "lh_bench.suite.observe", _fake_observe([]))
    rep = check_policy(lambda: _IllegalGreedy("sad_greedy"), games=2, seed=0)
    assert [c.name for c in rep.checks if c.status == "FAIL"] == ["greedy"]
    assert "not a legal move" in rep.failures[0].reason
