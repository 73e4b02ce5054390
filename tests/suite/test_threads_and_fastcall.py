"""Entry-point calls, the per-step API and the timed serial / parallel choice give the numbers of the plain
dispatcher calls; the choice follows the timings it is given."""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite import thread_choice as tc
from lh_bench.suite.engine import EngineInputError
from lh_bench.suite.random_play import random_play_parallel, random_play_serial


def _choices(costs, n=300):
    """The drivers a ThreadChoice picks when serial costs ``costs(i)[0]`` and parallel ``costs(i)[1]``."""
    c = tc.ThreadChoice(threads=lambda: 2)
    seq = []
    for i in range(n):
        p = c.pick()
        seq.append(p)
        c.record(p, costs(i)[int(p)])
    return np.array(seq)


def test_choice_keeps_the_faster_driver_and_follows_a_change_of_load():
    par_fast = _choices(lambda i: (3.0, 1.0))
    assert par_fast[20:].mean() > 0.9 and not par_fast[20:].all()  # mostly parallel, probes serial now and then
    ser_fast = _choices(lambda i: (1.0, 3.0))
    assert ser_fast[20:].mean() < 0.1
    change = _choices(lambda i: (1.0, 3.0) if i < 150 else (3.0, 1.0))
    assert change[100:150].mean() < 0.1 and change[200:].mean() > 0.9


def test_choice_modes_and_one_thread():
    c = tc.ThreadChoice(threads=lambda: 1)
    assert not any(c.pick() for _ in range(10))
    old = tc.set_mode("parallel")
    try:
        assert tc.ThreadChoice(threads=lambda: 1).pick()
    finally:
        tc.set_mode(old)
    with pytest.raises(ValueError):
        tc.set_mode("fast")


@pytest.mark.parametrize("parallel", [None, True, False])
def test_engine_threading_does_not_change_games(parallel):
    ref = HanabiEngine(GameConfig(), batch=300, parallel=False)
    eng = HanabiEngine(GameConfig(), batch=300, parallel=parallel)
    rng = np.random.default_rng(0)
    for e in (ref, eng):
        e.reset(7)
    for _ in range(40):
        assert np.array_equal(ref.encode_hle(), eng.encode_hle())
        assert np.array_equal(ref.encode_hle_current(), eng.encode_hle_current())
        mask = ref.legal_mask()
        assert np.array_equal(mask, eng.legal_mask())
        cur = ref.cur_player.astype(np.int64)
        legal = mask[np.arange(300), cur]
        moves = np.array([rng.choice(np.flatnonzero(row)) for row in legal], dtype=np.int64)
        r1, d1 = ref.step_current(moves)
        r2, d2 = eng.step_current(moves)
        assert np.array_equal(r1, r2) and np.array_equal(d1, d2)
    assert all(np.array_equal(a, b) for a, b in zip(ref.state, eng.state))


def test_per_step_api_matches_the_full_encoding_and_step():
    eng = HanabiEngine(GameConfig(), batch=3)
    twin = HanabiEngine(GameConfig(), batch=3)
    eng.reset(11)
    twin.reset(11)
    rng = np.random.default_rng(1)
    for _ in range(60):
        cur = eng.cur_player.astype(np.int64)
        assert np.array_equal(eng.encode_hle_current(), twin.encode_hle()[np.arange(3), cur])
        assert np.array_equal(eng.encode_hle_seat(1, 0), twin.encode_hle()[1, 0])
        mask = eng.legal_mask()[np.arange(3), cur]
        moves = np.array([rng.choice(np.flatnonzero(m)) for m in mask], dtype=np.int64)
        full = np.full((3, 2), twin.config.noop, dtype=np.int64)
        run = twin.state.status == 0
        full[np.flatnonzero(run), cur[run]] = moves[run]
        eng.step_current(moves.astype(np.int32))  # any integer dtype
        twin.step(full)
        assert all(np.array_equal(a, b) for a, b in zip(eng.state, twin.state))
        if eng.done.all():
            eng.reset(12)
            twin.reset(12)


def test_per_step_api_rejects_bad_input_before_changing_anything():
    eng = HanabiEngine(GameConfig(), batch=2)
    eng.reset(0)
    snap = eng.snapshot()
    with pytest.raises(EngineInputError, match="outside 0..20"):
        eng.step_current(np.array([5, 99]))
    with pytest.raises(EngineInputError, match=r"game 0 seat 0: action 20 .* illegal"):
        eng.step_current(np.array([20, 5]))
    with pytest.raises(EngineInputError, match="shape"):
        eng.step_current(np.array([1, 2, 3]))
    assert all(np.array_equal(a, b) for a, b in zip(eng.state, snap))
    with pytest.raises(EngineInputError, match="C-contiguous"):
        eng.encode_hle(np.zeros((2, 2, 658 * 2), np.uint8)[:, :, ::2])
    with pytest.raises(EngineInputError, match="C-contiguous"):
        eng.encode_hle_current(np.zeros((2, 659), np.uint8))
    out = np.zeros((2, 2, 21 * 2), np.uint8)[:, :, ::2]  # a strided mask output still works (dispatcher path)
    assert np.array_equal(eng.legal_mask(out), eng.legal_mask())


def test_random_play_serial_and_parallel_agree():
    outs = []
    for fn in (random_play_serial, random_play_parallel):
        eng = HanabiEngine(GameConfig(), batch=512)
        eng.reset(3)
        obs = np.zeros((512, 2, 658), np.uint8)
        rng = np.arange(1, 513, dtype=np.uint64)
        seeds = np.arange(512, 1024, dtype=np.uint64)
        fn(eng.state, eng.cfg, rng, seeds, 30, True, obs)
        outs.append((obs, eng.snapshot()))
    assert np.array_equal(outs[0][0], outs[1][0])
    assert all(np.array_equal(a, b) for a, b in zip(outs[0][1], outs[1][1]))
