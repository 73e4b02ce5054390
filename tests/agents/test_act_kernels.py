"""The self-play act loop's fused kernels equal the separate functions they replace, exactly.

agents/r2d2/act_kernels.py (observe, advance), agents/r2d2/epsilon_greedy.py, the episode builder's begin/end halves and
its packing, suite.packing.pack_row: each is compared with the plain NumPy / engine-API computation on real
game states (2-5 players, Other-Play permutations, SAD greedy sections, truncation, finished games).
"""

from __future__ import annotations

import numpy as np
import pytest
from engine_helpers import random_actions

from lh_bench.agents.r2d2 import act_kernels as ak
from lh_bench.agents.r2d2.epsilon_greedy import epsilon_greedy
from lh_bench.agents.r2d2.sequence_replay import EpisodeBuilder, ItemLayout, SequenceReplay
from lh_bench.suite import GameConfig, HanabiEngine, observe, packing
from lh_bench.suite import other_play as op
from lh_bench.suite.jit import num_chunks
from lh_bench.suite.rules import RUNNING, TRUNCATED


def _observe_buffers(cfg: GameConfig, B: int, sad: bool):
    P, D, A, la = cfg.players, cfg.hle_dim, cfg.num_actions, cfg.last_action_dim
    W = cfg.sad_dim + (la if sad else 0)
    n = num_chunks(B)
    return dict(
        true_legal=np.zeros((B, P, A), np.uint8),
        scratch=np.zeros((n, P, D), np.uint8),
        packed=np.zeros((B * P, packing.packed_len(D)), np.uint8),
        legal=np.zeros((B, P, A), np.uint8),
        x=np.zeros((B * P, W), np.float32),
        legal_f=np.zeros((B * P, A), np.float32),
        counts=np.zeros((n, packing.NUM_CARD_IDS), np.int32),
    )


def _run_observe(eng, perms, greedy_rows, buf, parallel: bool):
    use_perm = perms is not None
    pa = perms if use_perm else np.zeros((0, eng.config.players, 5), np.int8)
    if parallel:
        ak.observe_packed_parallel(
            eng.state, eng.cfg, pa, use_perm, buf["true_legal"], buf["scratch"], buf["packed"], buf["legal"],
            greedy_rows, buf["x"], buf["legal_f"], buf["counts"],
        )  # fmt: skip
    else:
        ak.observe_packed_serial(
            eng.state, eng.cfg, pa, use_perm, buf["true_legal"], buf["scratch"][0], buf["packed"], buf["legal"],
            greedy_rows, buf["x"], buf["legal_f"], buf["counts"][0],
        )  # fmt: skip


@pytest.mark.parametrize("players", [2, 3, 5])
@pytest.mark.parametrize("sad", [False, True])
def test_observe_packed_equals_encode_legal_sad_pack(players, sad):
    cfg = GameConfig(players=players)
    B, P, la = 24, players, cfg.last_action_dim
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(np.arange(B, dtype=np.uint64) + 11 * players)
    perms = op.sample_perms(np.arange(B) + 3, P)
    rng = np.random.default_rng(players)
    steps = 0
    kept = {0: _observe_buffers(cfg, B, sad), 1: _observe_buffers(cfg, B, sad)}  # reused every step
    while not eng.done.all() and steps < 120:
        gb = (rng.random((B * P, la)) < 0.1).astype(np.uint8) if sad else np.zeros((B * P, 0), np.uint8)
        for perm in (None, perms):
            want_bits = observe.encode_hle(eng, perm=perm).reshape(B * P, -1)
            want_legal = observe.legal_mask(eng, perm=perm)
            want_x = packing.sad_from_hle(want_bits, cfg, gb if sad else None)
            for parallel in (False, True):
                buf = kept[int(parallel)] if perm is None else _observe_buffers(cfg, B, sad)
                _run_observe(eng, perm, gb, buf, parallel)
                np.testing.assert_array_equal(buf["packed"], np.packbits(want_bits, axis=-1))
                np.testing.assert_array_equal(buf["legal"], want_legal)
                np.testing.assert_array_equal(buf["legal_f"], want_legal.reshape(B * P, -1).astype(np.float32))
                np.testing.assert_array_equal(buf["x"].view(np.uint32), want_x.view(np.uint32))
        eng.step(random_actions(eng, rng))
        steps += 1


@pytest.mark.parametrize("perm_on", [False, True])
def test_observe_bits_equals_engine_api(perm_on):
    cfg = GameConfig(players=3)
    B = 16
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(5)
    perms = op.sample_perms(np.arange(B) + 1, 3) if perm_on else None
    pa = perms if perm_on else np.zeros((0, 3, 5), np.int8)
    rng = np.random.default_rng(1)
    for _ in range(30):
        for fn in (ak.observe_bits_serial, ak.observe_bits_parallel):
            bits = np.zeros((B, 3, cfg.hle_dim), np.uint8)
            legal = np.zeros((B, 3, cfg.num_actions), np.uint8)
            fn(eng.state, eng.cfg, pa, perm_on, np.zeros((B, 3, cfg.num_actions), np.uint8), bits, legal)
            np.testing.assert_array_equal(bits, observe.encode_hle(eng, perm=perms))
            np.testing.assert_array_equal(legal, observe.legal_mask(eng, perm=perms))
        eng.step(random_actions(eng, rng))


@pytest.mark.parametrize("perm_on", [False, True])
@pytest.mark.parametrize("parallel", [False, True])
def test_advance_equals_step_greedy_section_and_rewards(perm_on, parallel):
    """Against the engine API: greedy_section before the move, step, rint rewards, -score on truncation."""
    cfg = GameConfig(players=2, max_moves=30)  # short cap: truncations happen
    B, P = 32, 2
    a, b = HanabiEngine(cfg, batch=B), HanabiEngine(cfg, batch=B)
    a.reset(9)
    b.reset(9)
    perms = op.sample_perms(np.arange(B) + 2, P) if perm_on else None
    pa = perms if perm_on else np.zeros((0, P, 5), np.int8)
    live = np.ones(B, np.bool_)
    live[::5] = False
    rng = np.random.default_rng(2)
    la = cfg.last_action_dim
    seen_trunc = False
    for _ in range(40):
        true_actions = random_actions(a, rng)
        # each row's "greedy" move: the seat on turn's true action, mapped into its colour space under OP
        cur = a.state.cur.astype(np.int64)
        g_true = true_actions[np.arange(B), cur]
        g_rows = np.full((B, P), cfg.noop, np.int64)
        if perm_on:
            g_seen = np.empty(B, np.int64)
            op.moves_to_perm(g_true, cur, perms, a.cfg, g_seen)
            g_rows[np.arange(B), cur] = g_seen
        else:
            g_rows[np.arange(B), cur] = g_true
        # reference
        running = b.status == RUNNING
        want_g = np.where(running, g_true, -1)
        want_next = (observe.greedy_section(b, want_g, perm=perms) > 0.5).astype(np.uint8)
        before = b.score.astype(np.int16)
        r, d = b.step(true_actions)
        want_r = np.rint(r).astype(np.int16)
        trunc = b.status == TRUNCATED
        want_r[trunc] = -before[trunc]
        want_done = d & live
        # kernel
        out = dict(
            greedy_true=np.zeros(B, np.int64),
            next_greedy=np.zeros((B, P, la), np.uint8),
            running=np.zeros(B, np.bool_),
            reward=np.zeros(B, np.int16),
            done=np.zeros(B, np.bool_),
        )
        fn = ak.advance_parallel if parallel else ak.advance_serial
        code, _, _, n_run = fn(
            a.state, a.cfg, pa, perm_on, np.ascontiguousarray(true_actions, np.int64), g_rows.reshape(-1), True,
            out["greedy_true"], out["next_greedy"], True, live, out["running"], out["reward"], out["done"],
        )  # fmt: skip
        assert code == 0
        np.testing.assert_array_equal(out["greedy_true"], want_g)
        np.testing.assert_array_equal(out["next_greedy"], want_next)
        np.testing.assert_array_equal(out["reward"], want_r)
        np.testing.assert_array_equal(out["done"], want_done)
        assert n_run == int((running & live).sum())
        for x, y in zip(a.state, b.state):
            np.testing.assert_array_equal(x, y)
        seen_trunc |= bool(trunc.any())
        again = a.done
        if again.any():
            seeds = np.where(again, rng.integers(0, 1 << 30, B), 0).astype(np.uint64)
            a.reset(seeds, where=again)
            b.reset(seeds, where=again)
    assert seen_trunc


def test_advance_rejects_a_bad_action_and_changes_nothing():
    cfg = GameConfig(players=2)
    eng = HanabiEngine(cfg, batch=4)
    eng.reset(1)
    snap = eng.snapshot()
    acts = np.full((4, 2), cfg.noop, np.int64)  # the seat on turn may not pass
    code, g, p, n_run = ak.advance_serial(
        eng.state, eng.cfg, np.zeros((0, 2, 5), np.int8), False, acts, np.zeros(8, np.int64), False,
        np.zeros(4, np.int64), np.zeros((4, 2, 0), np.uint8), True, np.ones(4, np.bool_), np.zeros(4, np.bool_),
        np.zeros(4, np.int16), np.zeros(4, np.bool_),
    )  # fmt: skip
    assert code != 0 and n_run == -1 and (g, p) == (0, int(eng.state.cur[0]))
    for x, y in zip(eng.state, snap):
        np.testing.assert_array_equal(x, y)


def test_epsilon_greedy_equals_numpy_expression():
    rng = np.random.default_rng(3)
    N, A = 300, 21
    legal = (rng.random((N, A)) < 0.4).astype(np.uint8)
    legal[np.arange(N), rng.integers(0, A, N)] = 1
    greedy = rng.integers(0, A, N).astype(np.int64)
    eps = rng.random(N) * 0.5
    u, noise = rng.random(N), rng.random((N, A))
    want = np.where(u < eps, (noise * legal).argmax(axis=1), greedy)
    for lg in (legal, legal.astype(np.float32)):
        out = np.empty(N, np.int64)
        epsilon_greedy(greedy, u, noise, lg, eps, out)
        np.testing.assert_array_equal(out, want)


def test_pack_row_equals_packbits():
    rng = np.random.default_rng(4)
    for d in (1, 7, 8, 9, 15, 21, 55, 658):
        bits = (rng.random(d) < 0.5).astype(np.uint8)
        out = np.full((d + 7) // 8, 0xFF, np.uint8)
        packing.pack_row(bits, out)
        np.testing.assert_array_equal(out, np.packbits(bits))


class _ReferenceBuilder:
    """The episode builder as it was written in NumPy before the kernels (the specification)."""

    def __init__(self, layout, rows):
        self.buf = layout.allocate(rows)
        self.pos = np.zeros(rows, np.int64)
        self.active = np.zeros(rows, np.bool_)
        self.T = layout.seq_len
        self.pushed = []

    def add(self, step, first, done):
        if first.any():
            f = np.flatnonzero(first)
            for arr in self.buf.values():
                arr[f] = 0
            self.pos[f] = 0
            self.active[f] = True
        rows = np.flatnonzero(self.active)
        if rows.size == 0:
            return
        t = self.pos[rows]
        for name, arr in self.buf.items():
            arr[rows, t] = step[name][rows]
        self.pos[rows] += 1
        end = rows[done[rows] | (self.pos[rows] >= self.T)]
        for r in end:
            self.pushed.append(({k: v[r].copy() for k, v in self.buf.items()}, int(self.pos[r])))
        self.active[end] = False


@pytest.mark.parametrize("seats,rpg", [(1, 1), (1, 2), (2, 1)])
@pytest.mark.parametrize("packed_input", [False, True])
def test_episode_builder_begin_end_equals_reference(seats, rpg, packed_input):
    """Unpacked bits (packed by the builder) or packed bytes, IQL rows (rpg seats per game) or VDN items."""
    game = GameConfig(players=2)
    T, G = 6, 5
    R = G * rpg
    lay = ItemLayout(T, seats, sad=True, aux=True, game=game)
    ref = _ReferenceBuilder(lay, R)
    b = EpisodeBuilder(lay, R)
    rep = SequenceReplay(lay, 1000)
    rng = np.random.default_rng(seats * 10 + rpg)
    dims = {"obs": game.hle_dim, "legal": game.num_actions, "greedy": game.last_action_dim, "aux": 15}
    for t in range(60):
        bits = {k: (rng.random((R, seats, d)) < 0.3).astype(np.uint8) for k, d in dims.items()}
        packed = {k: np.packbits(v, axis=-1) for k, v in bits.items()}
        action = rng.integers(0, 21, (R, seats))
        reward = rng.integers(-3, 2, G).astype(np.int16)
        first = rng.random(G) < (1.0 if t == 0 else 0.15)
        done = rng.random(G) < 0.2
        src = packed if packed_input else bits
        step = dict(src, action=action, reward=reward)
        b.add(step, first, done, rep, rows_per_game=rpg)
        ref_step = dict(packed, action=action.astype(np.int8), reward=np.repeat(reward.astype(np.int8), rpg))
        ref.add(ref_step, np.repeat(first, rpg), np.repeat(done, rpg))
    assert rep.size == len(ref.pushed) > 10
    for i, (item, n) in enumerate(ref.pushed):
        assert rep.seq_len[i] == n
        for k, v in item.items():
            np.testing.assert_array_equal(rep.data[k][i], v, err_msg=k)
    for k in b.buf:
        np.testing.assert_array_equal(b.buf[k], ref.buf[k])
    np.testing.assert_array_equal(b.pos, ref.pos)
    np.testing.assert_array_equal(b.active, ref.active)


@pytest.mark.parametrize("players", [2, 3, 4, 5])
def test_legal_masks_equal_is_legal_for_every_move(players):
    """``legal_mask_game`` reads each hint target's hand once; it must agree with ``is_legal`` move by move."""
    from lh_bench.suite.kernels import is_legal

    cfg = GameConfig(players=players)
    B = 16
    eng = HanabiEngine(cfg, batch=B)
    eng.reset(players)
    rng = np.random.default_rng(players)
    steps = 0
    while not eng.done.all():
        m = eng.legal_mask()
        for g in range(B):
            for p in range(players):
                for a in range(cfg.num_actions):
                    if eng.status[g] != RUNNING or p != eng.cur_player[g]:
                        want = int(a == cfg.noop)
                    else:
                        want = 0 if a == cfg.noop else int(is_legal(eng.state, g, a, eng.cfg))
                    assert m[g, p, a] == want, (g, p, a)
        eng.step(random_actions(eng, rng))
        steps += 1
    assert steps > 40


@pytest.mark.parametrize("max_games", [None, 30])
def test_finish_games_equals_stats_and_resets_in_game_order(max_games):
    """finish_games: final scores (0 when truncated), seeds handed out in game order up to max_games, live,
    first and the zeroed SAD sections, and the new deals equal engine.reset on the same seeds."""
    cfg = GameConfig(players=2, max_moves=30)
    B, la = 16, cfg.last_action_dim
    eng, twin = HanabiEngine(cfg, batch=B), HanabiEngine(cfg, batch=B)
    for e in (eng, twin):
        e.reset(np.arange(B, dtype=np.uint64) + 5)
    rng = np.random.default_rng(0)
    live, first = np.ones(B, np.bool_), np.zeros(B, np.bool_)
    again, seeds, final = np.zeros(B, np.bool_), np.zeros(B, np.uint64), np.zeros(B, np.float64)
    greedy = np.ones((B, 2, la), np.uint8)
    next_seed, started, ended = 1000, B, 0
    for _ in range(200):
        a = random_actions(eng, rng)
        eng.step(a)
        twin.step(a)
        done = (eng.status != RUNNING) & live
        want_final = np.where(eng.status[done] == TRUNCATED, 0, eng.score[done]).astype(np.float64)
        idx = np.flatnonzero(done)
        left = len(idx) if max_games is None else max(0, min(len(idx), max_games - started))
        want_again = np.zeros(B, np.bool_)
        want_again[idx[:left]] = True
        want_seeds = np.arange(next_seed, next_seed + left, dtype=np.uint64)
        want_live = live.copy()
        want_live[idx[left:]] = False
        greedy[:] = 1
        n_done, n_again, total, next_seed2, started2 = ak.finish_games(
            eng.state, eng.cfg, done, live, first, again, seeds, final, greedy, next_seed,
            started, -1 if max_games is None else max_games,
        )  # fmt: skip
        assert (n_done, n_again, total) == (len(idx), left, int(want_final.sum()))
        np.testing.assert_array_equal(final[:n_done], want_final)
        np.testing.assert_array_equal(again, want_again)
        np.testing.assert_array_equal(first, want_again)
        np.testing.assert_array_equal(seeds[want_again], want_seeds)
        np.testing.assert_array_equal(live, want_live)
        assert (greedy[want_again] == 0).all() and (greedy[~want_again] == 1).all()
        assert (next_seed2, started2) == (next_seed + left, started + left)
        if left:
            s = np.zeros(B, np.uint64)
            s[want_again] = want_seeds
            twin.reset(s, where=want_again)
        for name in eng.state._fields:
            np.testing.assert_array_equal(getattr(eng.state, name), getattr(twin.state, name), err_msg=name)
        next_seed, started, ended = next_seed2, started2, ended + n_done
        if not live.any():
            break
    assert ended > B  # games ended and were dealt again (and, with max_games, some left the batch)


def test_zero_rows_equals_index_fill():
    import torch

    from lh_bench.agents.r2d2.epsilon_greedy import zero_rows

    hid = torch.randn(2, 3, 10, 8)
    first = np.zeros(10, np.bool_)
    first[[0, 4, 9]] = True
    want = hid.clone().index_fill_(2, torch.from_numpy(np.flatnonzero(first)), 0.0)
    zero_rows(hid.numpy(), first)
    assert torch.equal(hid, want)


@pytest.mark.parametrize("sad,aux", [(False, False), (True, True)])
def test_push_rows_and_add_rows_equal_add_across_the_ring_end(sad, aux):
    """SequenceReplay.push_rows (the episode builder's one-kernel push) and add_rows leave data, lengths, sum
    tree and counters exactly as the plain NumPy add of the same items, also when the slots wrap around the end
    of the ring."""
    from lh_bench.agents.r2d2.sequence_replay import flat_fields

    lay = ItemLayout(seq_len=6, seats=2, sad=sad, aux=aux, game=GameConfig(players=2))
    rng = np.random.default_rng(4)
    src = lay.allocate(10)
    for v in src.values():
        v[...] = rng.integers(-100, 100, v.shape).astype(v.dtype)
    pos = rng.integers(1, 7, 10).astype(np.int64)
    ref, a, b = (SequenceReplay(lay, 7, seed=1) for _ in range(3))
    for step, rows in enumerate([[3, 0, 9], [1, 2, 4, 5], [8, 6, 7, 0, 2]]):  # 3 + 4 + 5 > 7: wraps twice
        rows = np.asarray(rows, np.int64)
        want = ref.add({k: v[rows] for k, v in src.items()}, pos[rows].astype(np.int16))
        np.testing.assert_array_equal(a.add_rows(src, rows, pos[rows].astype(np.int16)), want)
        b.push_rows(flat_fields(src), np.concatenate([rows, [99, 99]]), len(rows), pos)  # rows past n ignored
        for r in (ref, a, b):
            r.max_priority = 1.5 + step  # new items get the running maximum priority
        for got in (a, b):
            for k in ref.data:
                np.testing.assert_array_equal(got.data[k], ref.data[k], err_msg=k)
            np.testing.assert_array_equal(got.seq_len, ref.seq_len)
            np.testing.assert_array_equal(got.tree, ref.tree)
            assert (got.pos, got.size, got.added) == (ref.pos, ref.size, ref.added)
