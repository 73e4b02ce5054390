"""Named, hand-checkable rule tests of the engine (HLE's rules, docs/rules-and-encodings.md#rules)."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import card, engine_with_deck, move, uid_color, uid_play, uid_rank

from lh_bench.suite import EngineInputError, GameConfig, HanabiEngine
from lh_bench.suite.rules import COMPLETED_FIREWORKS, OUT_OF_CARDS, OUT_OF_LIFE_TOKENS, TRUNCATED

CFG = GameConfig()
# seat 0 gets the first five cards, seat 1 the next five, then the draw pile
HANDS = ["R1", "Y1", "G1", "W1", "B1", "R2", "Y2", "G2", "W2", "B2"]


def test_config_sizes_match_hle_formulae():
    assert (CFG.num_moves, CFG.noop, CFG.hle_dim, CFG.sad_dim) == (20, 20, 658, 783)
    c3 = GameConfig(players=3)
    assert c3.hand_size == 5 and c3.num_moves == 30
    # hands 2*5*25+3, board 35+25+8+3, discards 50, last action 3+4+3+5+5+5+5+25+2, knowledge 3*5*35
    assert c3.hle_dim == 253 + 71 + 50 + 57 + 525
    c4 = GameConfig(players=4)
    assert c4.hand_size == 4 and c4.num_moves == 8 + 15 + 15
    with pytest.raises(ValueError):
        GameConfig(players=6)
    with pytest.raises(ValueError):
        GameConfig(bomb_score="half")


def test_same_seed_same_deck_and_deck_is_complete():
    a, b = HanabiEngine(batch=3), HanabiEngine(batch=3)
    a.reset([7, 8, 9])
    b.reset([7, 8, 9])
    assert np.array_equal(a.state.deck, b.state.deck)
    assert not np.array_equal(a.state.deck[0], a.state.deck[1])
    for g in range(3):
        assert np.array_equal(np.bincount(a.state.deck[g], minlength=25), [3, 2, 2, 2, 1] * 5)


def test_initial_deal_order_and_tokens():
    eng = engine_with_deck(HANDS)
    s = eng.state
    assert [card(n) for n in HANDS[:5]] == list(s.hand[0, 0])
    assert [card(n) for n in HANDS[5:]] == list(s.hand[0, 1])
    assert (s.info[0], s.life[0], s.cur[0], s.deck_pos[0]) == (8, 3, 0, 10)
    mask = eng.legal_mask()[0]
    assert not mask[0, :5].any(), "discarding at 8 information tokens is illegal"
    assert mask[0, 5:10].all(), "every play is legal"
    assert list(mask[1]) == [0] * 20 + [1], "seat 1 may only play the no-op"


def test_successful_play_draws_to_the_end_and_shifts_knowledge():
    eng = engine_with_deck(HANDS + ["R3"])
    move(eng, uid_rank(CFG, 1, 2))  # seat 0 tells seat 1 about its 2s: every card of seat 1 is a 2
    move(eng, uid_play(CFG, 0))  # seat 1 plays R2 from slot 0 -> misplay (red is at 0)
    s = eng.state
    assert s.life[0] == 2 and s.discards[0, card("R2")] == 1
    assert s.hand[0, 1, 4] == card("R3"), "the new card goes to the end of the hand"
    assert s.hand[0, 1, 0] == card("Y2"), "the later cards shift left"
    assert s.rank_hint[0, 1, 0] == 1 and s.rank_hint[0, 1, 4] == -1, "knowledge moves with the card"
    move(eng, uid_play(CFG, 0))  # seat 0 plays R1
    assert s.fireworks[0, 0] == 1 and s.score[0] == 1 and eng.state.reward[0] == 1


def test_hint_sets_positive_and_negative_knowledge_and_reveal_mask():
    eng = engine_with_deck(["R1", "Y1", "G1", "W1", "B1", "R2", "R3", "G2", "W2", "R4"])
    move(eng, uid_color(CFG, 1, "R"))
    s = eng.state
    assert s.info[0] == 7
    assert s.la_reveal[0] == 0b10011, "slots 0, 1 and 4 of seat 1 are red"
    assert list(s.col_hint[0, 1]) == [0, 0, -1, -1, 0]
    assert s.col_plaus[0, 1, 2] == 0b11110, "a non-red card learns it is not red"
    assert s.col_plaus[0, 1, 0] == 0b00001


def test_empty_hints_are_illegal_and_hints_need_tokens():
    eng = engine_with_deck(["R1", "Y1", "G1", "W1", "B1", "R2", "R3", "G2", "W2", "R4"])
    mask = eng.legal_mask()[0, 0]
    assert mask[uid_color(CFG, 1, "R")] and not mask[uid_color(CFG, 1, "Y")], "seat 1 holds no yellow"
    assert not mask[uid_rank(CFG, 1, 1)] and not mask[uid_rank(CFG, 1, 5)]
    for _ in range(8):  # spend every token on hints back and forth
        legal = np.flatnonzero(eng.legal_mask()[0, eng.state.cur[0], 10:20]) + 10
        move(eng, int(legal[0]))
    assert eng.state.info[0] == 0
    assert not eng.legal_mask()[0, eng.state.cur[0], 10:20].any()


def test_three_misplays_score_zero_or_keep():
    # seat 0: R2 Y1 G1 W1 B1, seat 1: R3 Y2 G2 W2 B2, then R4 G4 Y4 are drawn
    names = ["R2", "Y1", "G1", "W1", "B1", "R3", "Y2", "G2", "W2", "B2", "R4", "G4", "Y4"]
    for bomb, expected in (("zero", 0), ("keep", 2)):
        eng = engine_with_deck(names, bomb_score=bomb)
        move(eng, uid_play(CFG, 1))  # seat 0: Y1 scores, draws R4
        move(eng, uid_play(CFG, 0))  # seat 1: R3 misplayed, draws G4
        move(eng, uid_play(CFG, 0))  # seat 0: R2 misplayed, draws Y4 -> G1 W1 B1 R4 Y4
        reward, done = move(eng, uid_play(CFG, 0))  # seat 1: Y2 scores
        assert not done[0] and eng.state.score[0] == 2 and eng.state.life[0] == 1
        reward, done = move(eng, uid_play(CFG, 4))  # seat 0: Y4 misplayed, the last life
        s = eng.state
        assert done[0] and s.status[0] == OUT_OF_LIFE_TOKENS and s.life[0] == 0
        assert s.score[0] == expected and reward[0] == expected - 2


def test_bomb_out_reward_is_minus_the_score():
    eng = engine_with_deck(["R1", "R3", "R4", "G3", "G4", "Y1", "Y3", "Y4", "B3", "B4"])
    move(eng, uid_play(CFG, 0))  # R1 +1
    move(eng, uid_play(CFG, 0))  # Y1 +1
    move(eng, uid_play(CFG, 0))  # R3 misplay
    move(eng, uid_play(CFG, 0))  # Y3 misplay
    assert eng.state.score[0] == 2
    reward, done = move(eng, uid_play(CFG, 0))  # R4 misplay, third life
    assert done[0] and reward[0] == -2 and eng.state.score[0] == 0


def test_deck_out_gives_each_player_one_more_turn():
    eng = HanabiEngine(batch=1)
    eng.reset(5)
    s = eng.state
    while s.deck_pos[0] < 50:  # discard/play until the last card is drawn
        mask = eng.legal_mask()[0, s.cur[0]]
        move(eng, 0 if mask[0] else int(np.flatnonzero(mask[10:20])[0]) + 10)
        assert s.life[0] > 0 or eng.done[0]
        if eng.done[0]:
            pytest.skip("game ended before the deck ran out")
    last_drawer = (int(s.cur[0]) + 1) % 2
    assert s.turns_left[0] == 2 and s.status[0] == 0
    moves_left = 0
    while not eng.done[0]:
        hint = np.flatnonzero(eng.legal_mask()[0, s.cur[0], 10:20])
        move(eng, int(hint[0]) + 10 if len(hint) else 0)
        moves_left += 1
    assert moves_left == 2 and s.status[0] == OUT_OF_CARDS
    assert s.la_player[0] == last_drawer, "the player who drew the last card moves last"
    assert s.hand_len[0, last_drawer] == 5


def test_completing_a_colour_at_8_tokens_gives_no_token():
    eng = engine_with_deck(["R1", "R2", "R3", "R4", "R5", "Y1", "G1", "W1", "B1", "Y2"])
    for _ in range(4):  # seat 0 plays R1..R4 from slot 0, seat 1 plays Y1 G1 W1 B1; nobody hints
        move(eng, uid_play(CFG, 0))
        move(eng, uid_play(CFG, 0))
    s = eng.state
    assert s.fireworks[0, 0] == 4 and s.info[0] == 8
    move(eng, uid_play(CFG, 0))  # R5 completes red at 8 tokens
    assert s.fireworks[0, 0] == 5 and s.info[0] == 8 and s.la_scored[0] == 1 and s.la_info[0] == 0


def test_completing_a_colour_below_8_tokens_regains_one():
    eng = engine_with_deck(["R1", "R2", "R3", "R4", "R5", "Y1", "G1", "W1", "B1", "Y2"])
    move(eng, uid_color(CFG, 1, "Y"))  # 7 tokens left
    for _ in range(5):  # seat 1 plays Y1 G1 W1 B1 Y2, seat 0 plays R1 R2 R3 R4
        move(eng, uid_play(CFG, 0))
        if eng.state.fireworks[0, 0] < 4:
            move(eng, uid_play(CFG, 0))
    s = eng.state
    assert s.cur[0] == 0 and s.fireworks[0, 0] == 4 and s.info[0] == 7
    move(eng, uid_play(CFG, 0))  # R5
    assert s.fireworks[0, 0] == 5 and s.info[0] == 8 and s.la_info[0] == 1


def test_truncation_after_max_moves():
    eng = engine_with_deck(HANDS, max_moves=3)
    for _ in range(3):
        move(eng, int(np.flatnonzero(eng.legal_mask()[0, eng.state.cur[0], 10:20])[0]) + 10)
    assert eng.state.status[0] == TRUNCATED and eng.done[0]


def test_perfect_game_ends_with_completed_fireworks():
    # seat 0 holds nothing useful; seat 1 is fed the deck in playing order
    order = [f"{c}{r}" for r in range(1, 6) for c in "RYGWB"]
    eng = engine_with_deck(["R1", "Y1", "G1", "W1", "B1", "R2", "Y2", "G2", "W2", "B2"] + order[10:])
    s = eng.state
    while not eng.done[0]:
        mask = eng.legal_mask()[0, s.cur[0]]
        hand = s.hand[0, s.cur[0], : s.hand_len[0, s.cur[0]]]
        playable = [i for i, k in enumerate(hand) if s.fireworks[0, k // 5] == k % 5]
        if playable:
            move(eng, uid_play(CFG, playable[0]))
        elif mask[0]:
            move(eng, 0)
        else:
            move(eng, int(np.flatnonzero(mask[10:20])[0]) + 10)
    assert s.status[0] == COMPLETED_FIREWORKS and s.score[0] == 25


def test_finished_games_accept_only_noops_and_stay_put():
    eng = engine_with_deck(["R3", "R4", "G3", "G4", "B3", "Y3", "Y4", "B4", "W3", "W4"])
    for _ in range(3):
        move(eng, uid_play(CFG, 0))
    assert eng.done[0]
    snap = eng.snapshot()
    eng.step(np.array([[20, 20]]))
    assert all(np.array_equal(a, b) for a, b in zip(snap[:-11], eng.state[:-11]))
    with pytest.raises(EngineInputError, match="game is over"):
        eng.step(np.array([[5, 20]]))


@pytest.mark.parametrize(
    "actions, message",
    [
        (np.array([[5, 20, 20]]), r"shape \(1, 2\)"),
        (np.array([[5.0, 20.0]]), "must be integers"),
        (np.array([[21, 20]]), "outside 0..20"),
        (np.array([[-1, 20]]), "outside 0..20"),
        (np.array([[0, 20]]), r"game 0 seat 0: action 0 \(discard 0\) is illegal"),
        (np.array([[20, 20]]), "illegal for the seat on turn"),
        (np.array([[5, 5]]), "seat 1 is not on turn"),
        (np.array([[11, 20]]), r"hint \+1 Y"),
    ],
)
def test_bad_actions_raise_and_leave_state_untouched(actions, message):
    eng = engine_with_deck(["R1", "Y1", "G1", "W1", "B1", "R2", "R3", "G2", "W2", "R4"])
    before = eng.snapshot()
    with pytest.raises(EngineInputError, match=message):
        eng.step(actions)
    assert all(np.array_equal(a, b) for a, b in zip(before, eng.state))
    eng.step(np.array([[5, 20]]))  # still usable
    assert eng.state.fireworks[0, 0] == 1


def test_use_before_reset_and_bad_seeds_are_clear_errors():
    eng = HanabiEngine(batch=2)
    with pytest.raises(EngineInputError, match="reset"):
        eng.legal_mask()
    with pytest.raises(EngineInputError, match="shape"):
        eng.reset([1, 2, 3])
    with pytest.raises(EngineInputError, match="non-negative"):
        eng.reset([-1, 2])
    with pytest.raises(EngineInputError, match="permutation"):
        eng.reset_decks(np.zeros((2, 50), dtype=np.int64))


def test_render_shows_hands_tokens_and_last_move():
    eng = engine_with_deck(["R1", "Y1", "G1", "W1", "B1", "R2", "R3", "G2", "W2", "R4"])
    move(eng, uid_color(CFG, 1, "R"))
    text = eng.render(0)
    assert "info 7/8" in text and "seat 1: R2[R|12345*c]" in text
    assert "last move: seat 0 told seat 1 R (slots [0, 1, 4])" in text


@pytest.mark.parametrize("players", [2, 3, 4, 5])
def test_parallel_and_serial_drivers_agree(players):
    cfg = GameConfig(players=players)
    a, b = HanabiEngine(cfg, batch=64, parallel=False), HanabiEngine(cfg, batch=64, parallel=True)
    a.reset(11)
    b.reset(11)
    rng = np.random.default_rng(0)
    for _ in range(200):
        mask = a.legal_mask()
        scores = rng.random(mask.shape) * mask
        acts = scores.argmax(-1)
        a.step(acts)
        b.step(acts)
        assert np.array_equal(a.encode_hle(), b.encode_hle())
        if a.done.all():
            break
    assert all(np.array_equal(x, y) for x, y in zip(a.state, b.state))
