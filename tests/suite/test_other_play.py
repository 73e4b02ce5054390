"""Other-Play colour permutations: sampling, identity, masks/actions round trip, relabelled-game equivalence."""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import random_actions

from lh_bench.suite import EngineInputError, GameConfig, HanabiEngine, kernels, observe
from lh_bench.suite import other_play as op


def test_sample_perms():
    B, P = 3000, 3
    a = op.sample_perms(np.arange(B), P)
    assert a.dtype == np.int8 and a.shape == (B, P, 5)
    np.testing.assert_array_equal(a, op.sample_perms(np.arange(B), P))  # deterministic
    assert (np.sort(a, axis=-1) == np.arange(5)).all()
    ident = (a == np.arange(5)).all(-1)
    assert ident.any(axis=1).all()  # some seat keeps the identity in every game
    fixed_counts = np.bincount(np.argmax(ident, axis=1), minlength=P)
    assert fixed_counts.min() > B / P * 0.8  # the fixed seat is spread over all seats
    non_fixed = a[~ident]
    distinct = {tuple(r) for r in non_fixed}
    assert len(distinct) >= 115  # essentially all 120 permutations occur
    b = op.sample_perms(np.arange(B) + 1, P)
    assert (a != b).any()
    # only the chosen games are redrawn
    out = a.copy()
    which = np.zeros(B, bool)
    which[::2] = True
    op.sample_perms(np.arange(B) + 1, P, out=out, which=which)
    np.testing.assert_array_equal(out[which], b[which])
    np.testing.assert_array_equal(out[~which], a[~which])


def test_invert_and_relabel():
    perms = op.sample_perms(np.arange(50), 2)
    inv = op.invert_perms(perms)
    for g in range(50):
        for p in range(2):
            for c in range(5):
                assert inv[g, p, perms[g, p, c]] == c
    deck = np.arange(25, dtype=np.int8)
    perm = np.array([2, 0, 1, 4, 3])
    rel = op.relabel_deck(deck, perm)
    assert rel[0] == 2 * 5 + 0 and rel[7] == 0 * 5 + 2 and rel[24] == 3 * 5 + 4


def test_permute_blocks_inplace():
    rng = np.random.default_rng(0)
    for _ in range(50):
        perm = rng.permutation(5).astype(np.int8)
        block = int(rng.integers(1, 4))
        v = rng.random(2 + 5 * block + 3).astype(np.float32)
        want = v.copy()
        for c in range(5):
            want[2 + perm[c] * block : 2 + (perm[c] + 1) * block] = v[2 + c * block : 2 + (c + 1) * block]
        got = v.copy()
        op.permute_blocks_inplace(got, 2, block, perm)
        np.testing.assert_array_equal(got, want)


def _play(eng, rng, steps):
    for _ in range(steps):
        if eng.done.all():
            break
        eng.step(random_actions(eng, rng))


def test_identity_perm_equals_plain():
    cfg = GameConfig(players=3)
    eng = HanabiEngine(cfg, batch=16)
    eng.reset(5)
    rng = np.random.default_rng(5)
    ident = op.identity_perms(16, 3)
    for _ in range(20):
        greedy = np.where(eng.done, -1, random_actions(eng, rng)[np.arange(16), eng.state.cur.astype(np.intp)])
        np.testing.assert_array_equal(observe.encode_hle(eng, perm=ident), eng.encode_hle())
        np.testing.assert_array_equal(
            observe.encode_sad(eng, greedy=greedy, perm=ident), observe.encode_sad(eng, greedy=greedy)
        )
        np.testing.assert_array_equal(observe.legal_mask(eng, perm=ident), eng.legal_mask())
        np.testing.assert_array_equal(observe.to_true_moves(eng, greedy, ident), greedy)
        _play(eng, rng, 1)


@pytest.mark.parametrize("players", [2, 4])
def test_mask_and_action_round_trip(players):
    cfg = GameConfig(players=players)
    B = 32
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(11)
    rng = np.random.default_rng(11)
    perms = op.sample_perms(np.arange(B) + 100, players)
    moved = False
    for _ in range(15):
        true_mask = eng.legal_mask().copy()
        pmask = observe.legal_mask(eng, perm=perms)
        assert (pmask.sum(-1) == true_mask.sum(-1)).all()
        # every legal perm-space action maps back to a legal true action, and forth again
        g, p, a = np.nonzero(pmask)
        acts = np.full((B, players), cfg.noop, dtype=np.int64)
        back = np.empty(len(a), dtype=np.int64)
        for k in range(len(a)):
            acts[:] = cfg.noop
            acts[g[k], p[k]] = a[k]
            back[k] = observe.to_true_actions(eng, acts, perms)[g[k], p[k]]
            assert op.move_to_perm(back[k], perms[g[k], p[k]], players, cfg.hand_size) == a[k]
        assert true_mask[g, p, back].all()
        moved |= (pmask != true_mask).any()
        # choose in perm space, map back, step
        choice = np.argmax(pmask * rng.random(pmask.shape), axis=-1)
        eng.step(observe.to_true_actions(eng, choice, perms))
        if eng.done.all():
            break
    assert moved  # the permutation did move colour hints somewhere


@pytest.mark.parametrize("players", [2, 3])
def test_permuted_encoding_equals_relabelled_game(players):
    """Seat q's view under perm[g, q] equals seat q's plain view of game g with deck colours relabelled."""
    cfg = GameConfig(players=players)
    B, H = 24, cfg.hand_size
    seeds = np.arange(B, dtype=np.uint64) + 40
    a = HanabiEngine(cfg, batch=B)
    a.reset(seeds)
    perms = op.sample_perms(seeds, players)
    # half of the games get random permutations on every seat (no identity seat)
    rng_p = np.random.default_rng(99)
    for g in range(B // 2):
        for q in range(players):
            perms[g, q] = rng_p.permutation(5)
    relabelled = []
    for q in range(players):
        e = HanabiEngine(cfg, batch=B)
        e.reset(seeds)
        e.state.deck[:] = op.relabel_deck(a.state.deck, perms[:, q])
        for g in range(B):
            kernels.deal_game(e.state, g, e.cfg)
        relabelled.append(e)
    rng = np.random.default_rng(players)
    steps = 0
    while not a.done.all():
        acts = random_actions(a, rng)
        greedy = np.where(a.done, -1, random_actions(a, rng)[np.arange(B), a.state.cur.astype(np.intp)])
        hle = observe.encode_hle(a, perm=perms)
        sad = observe.encode_sad(a, greedy=greedy, perm=perms)
        gsec = observe.greedy_section(a, greedy, perm=perms)
        mask = observe.legal_mask(a, perm=perms)
        tri = observe.own_hand_trinary(a)
        for q, e in enumerate(relabelled):
            g_q = np.empty(B, dtype=np.int64)
            op.moves_to_perm(greedy, a.state.cur, perms[:, [q] * players], a.cfg, g_q)
            np.testing.assert_array_equal(hle[:, q], e.encode_hle()[:, q])
            np.testing.assert_array_equal(sad[:, q], observe.encode_sad(e, greedy=g_q)[:, q])
            np.testing.assert_array_equal(gsec[:, q], observe.greedy_section(e, g_q)[:, q])
            np.testing.assert_array_equal(mask[:, q], e.legal_mask()[:, q])
            np.testing.assert_array_equal(tri, observe.own_hand_trinary(e))
        # the same moves in every game: colour hints relabelled by that game's perm of seat q
        for q, e in enumerate(relabelled):
            moved = np.empty_like(acts)
            for p in range(players):
                for g in range(B):
                    moved[g, p] = op.move_to_perm(acts[g, p], perms[g, q], players, H)
            e.step(moved)
        a.step(acts)
        steps += 1
    assert steps > 30
    for e in relabelled:
        np.testing.assert_array_equal(e.score, a.score)


def test_bad_perm_rejected():
    eng = HanabiEngine(GameConfig(players=2), batch=4)
    eng.reset(0)
    bad = op.identity_perms(4, 2)
    bad[1, 0, 0] = 1  # not a permutation
    for kw in (bad, op.identity_perms(4, 3), op.identity_perms(4, 2).astype(np.int64)):
        with pytest.raises(EngineInputError):
            observe.encode_sad(eng, perm=kw)
