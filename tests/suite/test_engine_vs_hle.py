"""Differential tests: the Numba engine against HLE 0.0.4 in lock-step (suite/hle_oracle.py, suite/verify.py)."""

from __future__ import annotations

import functools
import sys

import numpy as np
import pytest

pytest.importorskip("hanabi_learning_environment.pyhanabi")

from lh_bench.cli import main  # noqa: E402
from lh_bench.suite import HanabiEngine, hle_oracle  # noqa: E402
from lh_bench.suite.hle_oracle import INSTALL_HINT, HleOracle, HleUnavailableError  # noqa: E402
from lh_bench.suite.rules import MOVE_PLAY, OUT_OF_LIFE_TOKENS, GameConfig  # noqa: E402
from lh_bench.suite.verify import EDGE_CASES, POLICIES, describe_hle_bit, verify_engine  # noqa: E402

pytestmark = pytest.mark.oracle

if not hle_oracle.hle_available():
    pytest.skip("HLE is importable but its C library did not load", allow_module_level=True)


@pytest.fixture(scope="module")
def big_run():
    return verify_engine(2000, seed=0)


# ------------------------------------------------------------------------------------------- the 2,000-game check
def test_2000_games_match_hle_at_every_state(big_run):
    r = big_run
    assert r.first_mismatch is None, r.first_mismatch.report()
    assert r.mismatches == 0
    assert r.games == 2000
    assert sorted(r.per_players) == [2, 3, 4, 5]
    assert all(d["games"] == 500 for d in r.per_players.values())
    # every game contributes its initial and terminal state, and every observer is compared at every state
    assert r.states >= 2 * r.games
    assert r.observations == sum(p * d["states"] for p, d in r.per_players.items())
    assert sum(d["games"] for d in r.per_policy.values()) == 2000  # every game was followed to its end


def test_2000_games_cover_every_edge_case(big_run):
    missing = big_run.missing_edge_cases()
    assert not missing, f"edge cases never reached: {missing} ({big_run.edge_cases})"
    assert set(big_run.edge_cases) == set(EDGE_CASES)
    # one terminal state per game, each compared from the last actor's own seat too
    assert big_run.edge_cases["terminal_self_view"] == 2000


def test_policies_behave_as_described(big_run):
    pol = big_run.per_policy
    assert set(pol) == set(POLICIES)
    assert pol["random"]["mean_score"] < 1.0  # random legal play bombs out (score 0)
    assert pol["no_misplay"]["mean_score"] > 3.0
    assert pol["greedy"]["mean_score"] > 20.0  # long, perfect-ish games


def test_deterministic_for_a_seed():
    a = verify_engine(24, seed=5).to_dict()
    b = verify_engine(24, seed=5).to_dict()
    a.pop("seconds")
    b.pop("seconds")
    assert a == b


# ------------------------------------------------------------------------------------------- the check can fail
def test_a_flipped_encoding_bit_is_reported():
    target_bit = 308 + 175 + 35 * 2 + 27  # knowledge, partner (seat +1), slot 2, colour-revealed G

    def flip(step, enc, config):
        if step == 2:
            enc[0, 1, target_bit] ^= 1

    r = verify_engine(6, players=2, seed=1, tamper_encoding=flip)
    assert r.mismatches == 1
    m = r.first_mismatch
    assert (m.players, m.game, m.step, m.observer, m.bit) == (2, 0, 2, 1, target_bit)
    assert m.fields == ["encoding"]
    assert m.section == "knowledge: seat +1 slot 2 colour revealed G"
    assert m.move is not None and "seat 0:" in m.render_after and "Life tokens" in m.hle_text
    assert r.per_policy and sum(d["games"] for d in r.per_policy.values()) == 5  # the other games still ran clean


def test_a_wrong_rule_failed_play_not_discarded_is_reported():
    def lose_misplays(step, prev, s, config):
        if prev is None:
            return
        moved = np.flatnonzero(s.moves != prev.moves)
        for g in moved:
            if s.la_type[g] == MOVE_PLAY and not s.la_scored[g]:
                s.discards[g, s.la_card[g]] -= 1

    r = verify_engine(12, players=3, seed=2, policies=("random",), tamper_state=lose_misplays)
    clean = verify_engine(12, players=3, seed=2, policies=("random",))
    assert clean.mismatches == 0 and clean.edge_cases["misplay"] > 0
    assert r.mismatches == 12  # every random game misplays
    m = r.first_mismatch
    assert m.fields == ["encoding"]
    assert m.section.startswith("discards: ")
    assert m.move_name.startswith("play ")


def test_a_wrong_rule_bomb_keeps_points_is_reported():
    def keep_points(step, prev, s, config):
        bombed = (s.status == OUT_OF_LIFE_TOKENS) & (s.score == 0)
        s.score[bombed] = s.fireworks[bombed].sum(axis=1)

    r = verify_engine(30, players=2, seed=3, policies=("random",), tamper_state=keep_points)
    clean = verify_engine(30, players=2, seed=3, policies=("random",))
    assert clean.mismatches == 0
    assert clean.edge_cases["bomb_zero"] > 0
    assert r.mismatches == clean.edge_cases["bomb_zero"]  # exactly the bomb-outs with fireworks > 0
    assert r.first_mismatch.fields == ["score"]


# ------------------------------------------------------------------------------------------- the oracle itself
@pytest.mark.parametrize("players", [2, 3, 4, 5])
def test_oracle_deals_the_given_deck(players):
    config = GameConfig(players=players)
    rng = np.random.default_rng(players)
    deck = rng.permutation(np.repeat(np.arange(25), np.tile([3, 2, 2, 2, 1], 5))).astype(np.int8)
    game = HleOracle(config).new_game(deck)
    H = config.hand_size
    assert game.hands() == [deck[p * H : (p + 1) * H].tolist() for p in range(players)]
    assert game.deck_size() == 50 - players * H
    assert (game.cur_player(), game.score(), game.is_terminal(), game.info_tokens()) == (0, 0, False, 8)
    # legal moves at the start, derived from the deck alone: all plays, no discard at 8 tokens, hints that match
    legal = set(game.legal_moves().tolist())
    expect = set(range(H, 2 * H))
    for off in range(1, players):
        hand = deck[off * H : (off + 1) * H]
        expect |= {2 * H + (off - 1) * 5 + int(c) for c in set(hand // 5)}
        expect |= {2 * H + (players - 1) * 5 + (off - 1) * 5 + int(r) for r in set(hand % 5)}
    assert legal == expect
    enc = game.encode_all()
    assert enc.shape == (players, config.hle_dim) and enc.dtype == np.uint8
    # observer 0 sees seat 1's first card one-hot in bits 0..24
    assert enc[0, :25].tolist() == np.eye(25, dtype=np.uint8)[deck[H]].tolist()
    with pytest.raises(ValueError, match="illegal"):
        game.apply(0)  # discard at 8 tokens: HLE would abort(), the oracle refuses
    game.close()


def test_oracle_matches_engine_after_moves():
    config = GameConfig(players=2)
    eng = HanabiEngine(config, 1)
    eng.reset(11)
    game = HleOracle(config).new_game(eng.state.deck[0])
    for uid in (7, 15 + int(eng.state.hand[0, 1, 0]) % 5, 0, 10 + int(eng.state.hand[0, 0, 0]) // 5):
        if uid not in game.legal_moves():
            continue
        eng.step_current(np.array([uid]))
        game.apply(uid)
        assert (game.encode_all() == eng.encode_hle()[0]).all()
        assert game.hands() == [eng.state.hand[0, p, : eng.state.hand_len[0, p]].tolist() for p in range(2)]


def test_bit_names_follow_the_reference_layout():
    c2 = GameConfig(players=2)
    assert describe_hle_bit(c2, 0) == "hands: seat +1 slot 0 is R1"
    assert describe_hle_bit(c2, 124) == "hands: seat +1 slot 4 is B5"
    assert describe_hle_bit(c2, 125) == "hands: seat +0 holds fewer than 5 cards"
    assert describe_hle_bit(c2, 127) == "board: deck size > 0"
    assert describe_hle_bit(c2, 167) == "board: fireworks R top card 1"
    assert describe_hle_bit(c2, 192) == "board: info tokens > 0"
    assert describe_hle_bit(c2, 202) == "board: life tokens > 2"
    assert describe_hle_bit(c2, 203) == "discards: R1 discarded > 0"
    assert describe_hle_bit(c2, 203 + 10 * 4 + 9) == "discards: B5 discarded > 0"
    assert describe_hle_bit(c2, 253) == "last action: actor seat +0"
    assert describe_hle_bit(c2, 255) == "last action: move type play"
    assert describe_hle_bit(c2, 306) == "last action: play scored"
    assert describe_hle_bit(c2, 307) == "last action: play regained an info token"
    assert describe_hle_bit(c2, 308) == "knowledge: seat +0 slot 0 plausible R1"
    assert describe_hle_bit(c2, 657) == "knowledge: seat +1 slot 4 rank revealed 5"
    c4 = GameConfig(players=4)
    assert describe_hle_bit(c4, c4.hle_dim - 1) == "knowledge: seat +3 slot 3 rank revealed 5"


# ------------------------------------------------------------------------------------------- the CLI
def test_cli_verify_engine_passes(capsys):
    assert main(["verify", "engine", "--games", "8", "--seed", "2"]) == 0
    out = capsys.readouterr().out.strip().splitlines()
    assert len(out) == 1
    assert "games=8" in out[0] and "mismatches=0" in out[0] and "misplay=" in out[0]


def test_cli_verify_engine_reports_the_first_difference(monkeypatch, capsys):
    import lh_bench.suite.verify as cmd

    def flip(step, enc, config):
        if step == 1:  # first life-token bit of every game, seen by seat 0
            life = config.hle_sizes["hands"] + (50 - config.players * config.hand_size) + 25 + config.max_info_tokens
            enc[:, 0, life] ^= 1

    monkeypatch.setattr(cmd, "verify_engine", functools.partial(verify_engine, tamper_encoding=flip))
    assert main(["verify", "engine", "--games", "4", "--players", "3"]) == 1
    out = capsys.readouterr().out
    assert "mismatches=4" in out.splitlines()[0]
    assert "first mismatch: 3p game 0" in out and "step 1" in out
    assert "move: " in out and "seat 0:" in out and "(board: life tokens > 0)" in out


def test_cli_bad_input_exits_2(capsys):
    assert main(["verify", "engine", "--games", "0"]) == 2
    assert main(["verify", "engine", "--players", "6"]) == 2


def test_cli_without_hle_gives_install_command(monkeypatch, capsys):
    monkeypatch.setattr(hle_oracle, "_PYHANABI", None)
    monkeypatch.setitem(sys.modules, "hanabi_learning_environment", None)
    monkeypatch.setitem(sys.modules, "hanabi_learning_environment.pyhanabi", None)
    with pytest.raises(HleUnavailableError, match="CMAKE_POLICY_VERSION_MINIMUM=3.5"):
        hle_oracle.load_pyhanabi()
    assert main(["verify", "engine", "--games", "2"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and INSTALL_HINT in err[0]
