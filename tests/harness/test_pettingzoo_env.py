"""The PettingZoo adapters: PettingZoo's own API and seed tests, plus checks against the engine."""

import numpy as np
import pytest

pytest.importorskip("pettingzoo")
pytest.importorskip("gymnasium")

from pettingzoo.test import api_test, parallel_api_test, parallel_seed_test, seed_test  # noqa: E402

from lh_bench.harness.envs import pettingzoo_env as pz  # noqa: E402
from lh_bench.suite import GameConfig, HanabiEngine  # noqa: E402
from lh_bench.suite.engine import EngineInputError  # noqa: E402

pytestmark = pytest.mark.filterwarnings("ignore::UserWarning")  # PettingZoo warns about dict observations


def test_pettingzoo_api_test():
    api_test(pz.env(), num_cycles=300)
    api_test(pz.raw_env(render_mode="ansi"), num_cycles=300)


def test_pettingzoo_seed_test():
    seed_test(pz.env, num_cycles=300)


def test_pettingzoo_parallel_api_and_seed_tests():
    parallel_api_test(pz.parallel_env(), num_cycles=300)
    # PettingZoo's parallel seed test samples actions without the mask, so illegal ones are replaced
    parallel_seed_test(lambda: pz.parallel_env(illegal_action="random"), num_cycles=300)


def _first_legal(mask):
    return int(np.flatnonzero(mask)[0])


def test_aec_game_matches_the_engine_move_for_move():
    """Play one AEC game with a fixed rule (first legal move) and replay it on a bare engine with the same deal."""
    env = pz.raw_env()
    env.reset(seed=11)
    ref = HanabiEngine(GameConfig(), batch=1)
    ref.restore(env.engine.snapshot())  # same deal
    total, moves = 0.0, 0
    for agent in env.agent_iter():
        obs, reward, term, trunc, info = env.last()
        if term or trunc:
            env.step(None)
            continue
        seat = int(agent.split("_")[1])
        assert seat == int(ref.cur_player[0])
        np.testing.assert_array_equal(obs["observation"], ref.encode_hle()[0, seat])
        np.testing.assert_array_equal(obs["action_mask"], ref.legal_mask()[0, seat, :20])
        a = _first_legal(obs["action_mask"])
        env.step(a)
        r, _ = ref.step_current(np.array([a]))
        assert env.rewards[agent] == float(r[0])
        total += float(r[0])
        moves += 1
    assert moves == int(ref.state.moves[0]) and ref.done[0]
    final = int(ref.score[0])
    assert total == final  # the cooperative rewards sum to the final score (0 after a bomb)


def test_aec_seeding_and_deal_sequence():
    a, b = pz.raw_env(), pz.raw_env()
    a.reset(seed=5)
    b.reset(seed=5)
    np.testing.assert_array_equal(a.engine.state.deck, b.engine.state.deck)
    a.reset()
    b.reset()  # unseeded resets continue the seeded sequence
    np.testing.assert_array_equal(a.engine.state.deck, b.engine.state.deck)
    c = pz.raw_env()
    c.reset(seed=6)
    assert not np.array_equal(a.engine.state.deck, c.engine.state.deck)


def test_illegal_actions_raise_or_are_replaced():
    env = pz.raw_env()
    env.reset(seed=0)
    obs, *_ = env.last()
    illegal = int(np.flatnonzero(obs["action_mask"] == 0)[0])  # discards are illegal with 8 info tokens
    with pytest.raises(EngineInputError):
        env.step(illegal)
    assert int(env.engine.state.moves[0]) == 0  # nothing changed
    loose = pz.raw_env(illegal_action="random")
    loose.reset(seed=0)
    loose.step(illegal)
    assert int(loose.engine.state.moves[0]) == 1 and loose.infos["player_0"]["illegal_action"]


def test_parallel_env_noop_for_the_seat_not_on_turn_and_render():
    env = pz.parallel_env(render_mode="ansi")
    obs, infos = env.reset(seed=2)
    noop = GameConfig().noop
    assert obs["player_1"]["action_mask"].tolist() == [0] * noop + [1]
    assert obs["player_0"]["action_mask"][noop] == 0 and obs["player_0"]["action_mask"].sum() > 0
    assert "seat 0 on turn" in env.render()
    with pytest.raises(EngineInputError):
        env.step({"player_0": _first_legal(obs["player_0"]["action_mask"]), "player_1": 0})
    steps = 0
    while env.agents:
        acts = {a: _first_legal(obs[a]["action_mask"]) for a in env.agents}
        obs, rew, term, trunc, infos = env.step(acts)
        steps += 1
    assert all(term.values()) and set(infos["player_0"]) >= {"score", "status"}
    assert steps == int(env.engine.state.moves[0])


# ------------------------------------------------------------------------------------------ pool partners
def _play_one(env, seed, policy=None):
    """One game with the caller's single agent; ``policy`` (hle) or uniformly random legal moves. Returns
    (sum of the agent's rewards, final score, agents seen on turn, partner moves)."""
    env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    if policy is not None:
        policy.reset(1, seed)
    total, seen, partner_moves, first = 0.0, set(), 0, True
    while True:
        obs, reward, term, trunc, info = env.last()
        total += reward
        partner_moves += info.get("partner_moves", 0)
        if term or trunc:
            return total, info["score"], seen, partner_moves
        seen.add(env.agent_selection)
        if policy is None:
            move = int(rng.choice(np.flatnonzero(obs["action_mask"])))
        else:
            legal = np.zeros((1, obs["action_mask"].size + 1), np.uint8)
            legal[0, :-1] = obs["action_mask"]
            move = int(policy.act(obs["observation"][None], legal, np.array([first]))[0])
            first = False
        env.step(move)


def test_a_pool_partner_plays_its_seat_inside_the_env():
    from lh_bench.harness.pool import load_agent

    api_test(pz.env(partners={"player_1": "iggi"}), num_cycles=100)
    e = pz.raw_env(partners={"player_1": "iggi"})
    assert e.possible_agents == ["player_0"]
    results = [_play_one(e, seed, load_agent("iggi")) for seed in range(20)]
    for total, score, seen, partner_moves in results:
        assert total == score and seen == {"player_0"} and partner_moves > 0
    assert np.mean([score for _, score, _, _ in results]) > 12  # iggi with iggi (self-play 17.2), not random play
    # a learned partner in seat 0 (it moves first in every game, inside reset), a random caller
    e = pz.raw_env(partners={"player_0": "r2d2-iql-value-t1-s1"})
    total, score, seen, _ = _play_one(e, 3)
    assert e.possible_agents == ["player_1"] and seen == {"player_1"} and total == score


def test_bad_partner_seats_are_refused():
    with pytest.raises(ValueError, match="unknown agent 'player_7'"):
        pz.raw_env(partners={"player_7": "iggi"})
    with pytest.raises(ValueError, match="every seat is a partner"):
        pz.raw_env(partners={"player_0": "iggi", "player_1": "piers"})
