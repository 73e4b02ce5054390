"""Compact replay form: bit packing, sad_from_hle == encode_sad exactly, bytes per stored step."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import random_actions

from lh_bench.suite import GameConfig, HanabiEngine, observe, packing
from lh_bench.suite import other_play as op


def test_pack_round_trip():
    rng = np.random.default_rng(0)
    for d in (1, 7, 8, 9, 55, 658, 783):
        bits = (rng.random((13, d)) < 0.3).astype(np.uint8)
        packed = packing.pack_hle(bits)
        assert packed.dtype == np.uint8 and packed.shape == (13, (d + 7) // 8)
        np.testing.assert_array_equal(packing.unpack_hle(packed, d), bits)
    # bit order: bit i is bit 7 - i % 8 of byte i // 8
    bits = np.zeros((1, 658), np.uint8)
    bits[0, [0, 9, 657]] = 1
    packed = packing.pack_hle(bits)
    assert packed.shape == (1, 83)
    assert packed[0, 0] == 0x80 and packed[0, 1] == 0x40 and packed[0, 82] == 1 << (7 - 657 % 8)
    out = np.empty((1, 658), np.uint8)
    packing.unpack_hle(packed, GameConfig(players=2), out=out)
    np.testing.assert_array_equal(out, bits)
    with pytest.raises(ValueError):
        packing.unpack_hle(packed[:, :82], 658)


@pytest.mark.parametrize("players", [2, 3, 4, 5])
def test_sad_from_hle_equals_encode_sad(players):
    cfg = GameConfig(players=players)
    B, P = 32, players
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(players * 77)
    perms = op.sample_perms(np.arange(B) + 5, P)
    rng = np.random.default_rng(players)
    rows = short = 0
    while True:
        greedy = np.where(eng.done, -1, random_actions(eng, rng)[np.arange(B), eng.state.cur.astype(np.intp)])
        for perm in (None, perms):
            hle = observe.encode_hle(eng, perm=perm).reshape(B * P, cfg.hle_dim)
            packed = packing.pack_hle(hle)
            bits = packing.unpack_hle(packed, cfg)
            want = observe.encode_sad(eng, greedy=greedy, perm=perm).reshape(B * P, -1)
            gbits = observe.greedy_section(eng, greedy, perm=perm).reshape(B * P, -1).astype(np.uint8)
            np.testing.assert_array_equal(packing.sad_from_hle(bits, cfg), want[:, : cfg.sad_dim])
            np.testing.assert_array_equal(packing.sad_from_hle(bits, cfg, greedy_bits=gbits), want)
            np.testing.assert_array_equal(packing.sad_from_hle(bits, cfg, gbits, parallel=True), want)
        rows += B * P
        short += int((eng.state.hand_len[:, :P] < cfg.hand_size).sum())
        if eng.done.all():
            break
        eng.step(random_actions(eng, rng))
    assert rows > 1000 and short > 0


def test_replay_step_bytes():
    cfg = GameConfig(players=2)
    layout = packing.replay_step_bytes(cfg)
    assert layout["obs"] == 83 and layout["total"] <= 100
    assert layout["total"] == sum(v for k, v in layout.items() if k != "total")
    # store one real step of a real game and count the bytes of what was stored
    B = 4
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(3)
    rng = np.random.default_rng(3)
    for _ in range(6):
        eng.step(random_actions(eng, rng))
    acts = random_actions(eng, rng)
    greedy = acts[np.arange(B), eng.state.cur.astype(np.intp)]
    obs = eng.encode_hle().copy()
    mask = eng.legal_mask().copy()
    gsec = observe.greedy_section(eng, greedy).astype(np.uint8)
    tri = observe.own_hand_trinary(eng)
    reward, _ = eng.step(acts)
    stored = {
        "obs": packing.pack_hle(obs),
        "greedy_section": packing.pack_hle(gsec),
        "legal_mask": packing.pack_hle(mask),
        "action": acts.astype(np.int8),
        "reward": np.repeat(reward.astype(np.int8)[:, None], 2, axis=1),
        "aux_target": packing.pack_hle(tri),
    }
    per_step_seat = {k: v.nbytes // (B * 2) for k, v in stored.items()}
    assert per_step_seat == {k: v for k, v in layout.items() if k != "total"}
    # every field comes back exactly
    np.testing.assert_array_equal(packing.unpack_hle(stored["obs"], cfg.hle_dim), obs)
    np.testing.assert_array_equal(packing.unpack_hle(stored["greedy_section"], cfg.last_action_dim), gsec)
    np.testing.assert_array_equal(packing.unpack_hle(stored["legal_mask"], cfg.num_actions), mask)
    np.testing.assert_array_equal(packing.unpack_hle(stored["aux_target"], 15), tri)
    np.testing.assert_array_equal(stored["action"], acts)
    np.testing.assert_array_equal(stored["reward"][:, 0], reward)
    assert packing.replay_step_bytes(cfg, sad=False, aux=False)["total"] == 83 + 3 + 1 + 1


def test_sad_from_hle_rejects_bad_input():
    cfg = GameConfig(players=2)
    with pytest.raises(ValueError):
        packing.sad_from_hle(np.zeros((3, 657), np.uint8), cfg)
    with pytest.raises(ValueError):
        packing.sad_from_hle(np.zeros((3, 658), np.float32), cfg)
    with pytest.raises(ValueError):
        packing.sad_from_hle(np.zeros((3, 658), np.uint8), cfg, greedy_bits=np.zeros((3, 54), np.uint8))
