"""The Lifelong-Hanabi/SAD 783/838 layout, the SAD greedy section and the AUX trinary target."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import card, engine_with_deck, random_actions

from lh_bench.suite import EngineInputError, GameConfig, HanabiEngine, observe
from lh_bench.suite.encode_hle import hle_offsets
from lh_bench.suite.encode_sad import sad_offsets

FULL = np.array([3, 2, 2, 2, 1] * 5)  # copies per card id c*5+r, written out independently of the code


def play_states(players: int, batch: int, seed: int):
    """Yield (engine, rng) at every state of ``batch`` games played to the end with random legal moves."""
    eng = HanabiEngine(GameConfig(players=players), batch=batch)
    eng.reset(seed * 1000)
    rng = np.random.default_rng(seed)
    while True:
        yield eng, rng
        if eng.done.all():
            return
        eng.step(random_actions(eng, rng))


def v0_expected(s, g: int, p: int, j: int) -> np.ndarray:
    """V0 belief of seat p's slot j from the state, in NumPy (independent of the kernel)."""
    played = np.zeros(25, dtype=np.int64)
    for c in range(5):
        played[c * 5 : c * 5 + s.fireworks[g, c]] = 1
    count = (FULL - s.discards[g] - played).astype(np.float32)
    cp = (int(s.col_plaus[g, p, j]) >> np.arange(5)) & 1
    rp = (int(s.rank_plaus[g, p, j]) >> np.arange(5)) & 1
    plaus = np.outer(cp, rp).reshape(25).astype(np.float32)
    return (plaus * count) / np.float32((plaus * count).sum())


def test_dims():
    cfg = GameConfig(players=2)
    assert cfg.sad_dim == 783 and cfg.sad_dim + cfg.last_action_dim == 838
    for P in range(2, 6):
        cfg = GameConfig(players=P)
        H = cfg.hand_size
        board, knowledge, total, with_greedy = sad_offsets(cfg.kernel_args())
        assert board == P * H * 25 + P
        assert knowledge == board + cfg.hle_sizes["board"] + 50 + cfg.last_action_dim
        assert total == cfg.sad_dim == knowledge + P * H * 35
        assert with_greedy == total + cfg.last_action_dim


@pytest.mark.parametrize("players", [2, 3, 4, 5])
def test_sections_match_hle_on_random_states(players):
    cfg = GameConfig(players=players)
    H, P = cfg.hand_size, players
    hb, _, _, hk, _ = hle_offsets(cfg.kernel_args())
    sb, sk, _, _ = sad_offsets(cfg.kernel_args())
    seen_short_hand = seen_hint = 0
    for step, (eng, _) in enumerate(play_states(players, batch=24, seed=players)):
        hle = eng.encode_hle().copy()
        sad = observe.encode_sad(eng)
        tri = observe.own_hand_trinary(eng)
        assert sad.dtype == np.float32 and sad.shape == (eng.batch, P, cfg.sad_dim)
        s = eng.state
        assert (sad[:, :, : H * 25] == 0).all()  # own-hand slot
        np.testing.assert_array_equal(sad[:, :, H * 25 : sb], hle[:, :, :hb])  # other hands + missing bits
        np.testing.assert_array_equal(sad[:, :, sb:sk], hle[:, :, hb:hk])  # board, discards, last action
        kn_s = sad[:, :, sk:].reshape(eng.batch, P, P * H, 35)
        kn_h = hle[:, :, hk:].reshape(eng.batch, P, P * H, 35)
        np.testing.assert_array_equal(kn_s[..., 25:], kn_h[..., 25:])  # hinted bits
        assert (kn_s[..., :25][kn_h[..., :25] == 0] == 0).all()  # belief zero where implausible
        if step % 4 == 0:
            for g in range(eng.batch):
                for o in range(P):
                    for rel in range(P):
                        p = (o + rel) % P
                        for j in range(H):
                            v = kn_s[g, o, rel * H + j, :25]
                            if j < s.hand_len[g, p]:
                                np.testing.assert_array_equal(v, v0_expected(s, g, p, j))
                                assert abs(float(v.sum()) - 1.0) < 1e-5
                            else:
                                assert (kn_s[g, o, rel * H + j] == 0).all()
        # trinary: one-hot on occupied slots, class from the fireworks, zero on empty slots
        t = tri.reshape(eng.batch, P, H, 3)
        occupied = np.arange(H)[None, None, :] < s.hand_len[:, :P, None]
        np.testing.assert_array_equal(t.sum(-1), occupied.astype(np.uint8))
        hand = s.hand[:, :P, :H].astype(np.intp)
        fw = s.fireworks[np.arange(eng.batch)[:, None, None], np.clip(hand // 5, 0, 4)]
        cls = np.where(hand % 5 == fw, 0, np.where(hand % 5 < fw, 1, 2))
        assert (np.argmax(t, -1)[occupied] == cls[occupied]).all()
        seen_short_hand += int((s.hand_len[:, :P] < H).sum())
        seen_hint += int((s.col_hint[:, :P] >= 0).sum())
    assert seen_short_hand > 0 and seen_hint > 0  # the states covered deck-out and hinted cards


def test_trinary_hand_checked():
    front = ["R1", "R2", "Y1", "B5", "G3", "R1", "W1", "W2", "Y2", "B1", "R3"]
    eng = engine_with_deck(front)
    tri = observe.own_hand_trinary(eng)[0]
    P_, D_, L_ = [1, 0, 0], [0, 1, 0], [0, 0, 1]  # playable, dead, later
    assert tri[0].tolist() == P_ + L_ + P_ + L_ + L_
    assert tri[1].tolist() == P_ + P_ + L_ + L_ + P_
    eng.step_current(np.array([5]))  # seat 0 plays R1: red firework 1
    tri = observe.own_hand_trinary(eng, dtype=np.float32)[0]
    assert tri.dtype == np.float32
    assert tri[0].tolist() == P_ + P_ + L_ + L_ + L_  # R2 Y1 B5 G3 R3
    assert tri[1].tolist() == D_ + P_ + L_ + L_ + P_  # R1 now dead


def _la(P: int, H: int, rel: int, mtype: int, target=None, color=None, rank=None, reveal=(), index=None, cardid=None):
    """Hand-written last-action block (HLE field order)."""
    v = np.zeros(2 * P + 4 + 10 + 2 * H + 27, dtype=np.float32)
    v[rel] = 1
    v[P + mtype] = 1
    o = P + 4
    if target is not None:
        v[o + target] = 1
    o += P
    if color is not None:
        v[o + color] = 1
    o += 5
    if rank is not None:
        v[o + rank] = 1
    o += 5
    for i in reveal:
        v[o + i] = 1
    o += H
    if index is not None:
        v[o + index] = 1
    o += H
    if cardid is not None:
        v[o + cardid] = 1
    return v, o + 25  # block and the index of the "scored" bit


def test_greedy_section_hand_checked():
    front = ["R1", "R2", "Y1", "B5", "G3", "R1", "W1", "W2", "Y2", "B1", "R3"]
    eng = engine_with_deck(front)
    P, H = 2, 5

    def sect(move):
        return observe.greedy_section(eng, np.array([move]))[0]

    # play slot 0 (R1): succeeds
    g = sect(H + 0)
    for obs in (0, 1):
        want, sc = _la(P, H, rel=obs, mtype=0, index=0, cardid=card("R1"))
        want[sc] = 1
        np.testing.assert_array_equal(g[obs], want)
    # play slot 1 (R2): fails
    want, _ = _la(P, H, rel=0, mtype=0, index=1, cardid=card("R2"))
    np.testing.assert_array_equal(sect(H + 1)[0], want)
    # colour hint red to seat 1: only slot 0 (R1) matches
    g = sect(2 * H + 0)
    np.testing.assert_array_equal(g[0], _la(P, H, rel=0, mtype=2, target=1, color=0, reveal=[0])[0])
    np.testing.assert_array_equal(g[1], _la(P, H, rel=1, mtype=2, target=0, color=0, reveal=[0])[0])
    # rank hint "1" to seat 1: R1, W1, B1 in slots 0, 1, 4
    g = sect(2 * H + 5 + 0)
    np.testing.assert_array_equal(g[1], _la(P, H, rel=1, mtype=3, target=0, rank=0, reveal=[0, 1, 4])[0])
    # discarding at 8 tokens is illegal and is refused; -1 and the no-op give zeros
    with pytest.raises(EngineInputError):
        sect(0)
    assert (sect(-1) == 0).all() and (sect(eng.config.noop) == 0).all()
    # the 838 layout carries the same block
    full = observe.encode_sad(eng, greedy=np.array([2 * H]))
    assert full.shape == (1, 2, 838)
    np.testing.assert_array_equal(full[0, :, 783:], sect(2 * H))
    np.testing.assert_array_equal(full[0, :, :783], observe.encode_sad(eng)[0])
    # a 5 completing its stack regains a token only below 8 tokens
    eng.state.fireworks[0, 4] = 4
    want, sc = _la(P, H, rel=0, mtype=0, index=3, cardid=card("B5"))
    want[sc] = 1
    np.testing.assert_array_equal(sect(H + 3)[0], want)
    eng.state.info[0] = 5
    want[sc + 1] = 1
    np.testing.assert_array_equal(sect(H + 3)[0], want)
    # discard (legal now): index and card, no scored/info bits
    want, _ = _la(P, H, rel=0, mtype=1, index=2, cardid=card("Y1"))
    np.testing.assert_array_equal(sect(2)[0], want)


@pytest.mark.parametrize("players", [2, 4])
def test_greedy_section_equals_last_action_after_the_move(players):
    """The greedy block computed before a move is the last-action block HLE shows after that move."""
    cfg = GameConfig(players=players)
    _, _, la, _, _ = hle_offsets(cfg.kernel_args())
    n = cfg.last_action_dim
    for eng, rng in play_states(players, batch=32, seed=10 + players):
        if eng.done.all():
            break
        acts = random_actions(eng, rng)
        moves = acts[np.arange(eng.batch), eng.state.cur.astype(np.intp)]
        moves = np.where(eng.done, -1, moves)
        before = observe.greedy_section(eng, moves)
        running = ~eng.done.copy()
        eng.step(acts)
        after = eng.encode_hle()[:, :, la : la + n]
        np.testing.assert_array_equal(before[running], after[running])
        assert (before[~running] == 0).all()


def test_first_state_and_errors():
    eng = HanabiEngine(GameConfig(players=2), batch=3)
    with pytest.raises(EngineInputError):
        observe.encode_sad(eng)
    eng.reset(7)
    out = np.full((3, 2, 838), 9, dtype=np.float32)
    observe.encode_sad(eng, out=out)  # no greedy given: zero section
    assert (out[:, :, 783:] == 0).all()
    # last-action section is zero at the first state
    assert (out[:, :, 252 + 76 + 50 : 252 + 76 + 50 + 55] == 0).all()
    with pytest.raises(EngineInputError):
        observe.encode_sad(eng, out=np.zeros((3, 2, 783), np.float64))
    with pytest.raises(EngineInputError):
        observe.encode_sad(eng, out=np.zeros((3, 2, 783), np.float32), greedy=np.array([5, 5, 5]))
    with pytest.raises(EngineInputError):
        observe.encode_sad(eng, greedy=np.array([5, 5]))
    with pytest.raises(EngineInputError):
        observe.encode_sad(eng, greedy=np.array([5, 99, 5]))


def test_serial_equals_parallel():
    states = play_states(3, batch=16, seed=3)
    for _ in range(12):
        eng, rng = next(states)
    greedy = random_actions(eng, rng)[np.arange(16), eng.state.cur.astype(np.intp)]
    greedy = np.where(eng.done, -1, greedy)
    a = observe.encode_sad(eng, greedy=greedy)
    t = observe.own_hand_trinary(eng)
    eng.parallel = True
    np.testing.assert_array_equal(observe.encode_sad(eng, greedy=greedy), a)
    np.testing.assert_array_equal(observe.own_hand_trinary(eng), t)
