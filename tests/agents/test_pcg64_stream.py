"""agents/pcg64_stream.py: the exploration kernel reproduces NumPy's PCG64 stream exactly.

``explore_actions`` must give the actions of ``epsilon_greedy`` on ``rng.random(N * (A + 1))`` and leave the
generator in the state that draw leaves it in, for any state, row count, epsilons and legal masks, through
both the in-place view of the generator's memory and the copy-through-``state`` fallback.
"""

from __future__ import annotations

import copy
import pickle

import numpy as np
import pytest

from lh_bench.agents.r2d2.epsilon_greedy import epsilon_greedy
from lh_bench.agents.r2d2.pcg64_stream import PCG64Words


def _case(trial: int, N: int, A: int = 21):
    g = np.random.default_rng(trial + 1000)
    legal = (g.random((N, A)) < 0.4).astype(np.float32)
    legal[:, A - 1] = 1
    greedy = g.integers(0, A, N).astype(np.int64)
    eps = g.random(N) * (0.05 if trial % 3 == 0 else 1.0)
    return greedy, eps, legal


def _reference(rng, greedy, eps, legal):
    N, A = legal.shape
    r = rng.random(N * (A + 1))
    out = np.empty(N, np.int64)
    epsilon_greedy(greedy, r[:N], r[N:].reshape(N, A), legal, eps, out)
    return out, r[:N]


@pytest.mark.parametrize("native", [True, False])
def test_explore_actions_equal_numpy_draw_and_leave_the_same_state(native):
    checked_explore = 0
    for trial in range(60):
        N = int(np.random.default_rng(trial).integers(1, 300))
        greedy, eps, legal = _case(trial, N)
        a, b = np.random.default_rng([trial, 7]), np.random.default_rng([trial, 7])
        a.random(trial)
        b.random(trial)  # both start mid-stream, from an arbitrary state
        want, want_u = _reference(a, greedy, eps, legal)
        words = PCG64Words(b)
        assert words.native  # CPython/NumPy on x86-64 and arm64 keep a native 128-bit state
        if not native:
            words.native, words.words = False, np.zeros(4, np.uint64)
        u, out = np.empty(N), np.empty(N, np.int64)
        words.draw(greedy, eps, legal, u, out)
        np.testing.assert_array_equal(out, want)
        np.testing.assert_array_equal(u, want_u)
        assert a.bit_generator.state == b.bit_generator.state
        assert a.random() == b.random()
        checked_explore += int((want_u < eps).sum())
    assert checked_explore > 100  # exploring rows (the noise path) were exercised, not just greedy copies


def test_uint8_legal_masks():
    greedy, eps, legal = _case(5, 64)
    a, b = np.random.default_rng(3), np.random.default_rng(3)
    want, _ = _reference(a, greedy, eps, legal.astype(np.uint8))
    out = np.empty(64, np.int64)
    PCG64Words(b).draw(greedy, eps, legal.astype(np.uint8), np.empty(64), out)
    np.testing.assert_array_equal(out, want)
    assert a.random() == b.random()


def test_copies_follow_their_own_generator():
    rng = np.random.default_rng(11)
    words = PCG64Words(rng)
    for twin in (copy.deepcopy(words), pickle.loads(pickle.dumps(words))):
        assert twin.rng is not rng
        greedy, eps, legal = _case(2, 32)
        ref = copy.deepcopy(twin.rng)
        want, _ = _reference(ref, greedy, eps, legal)
        out = np.empty(32, np.int64)
        twin.draw(greedy, eps, legal, np.empty(32), out)
        np.testing.assert_array_equal(out, want)
        assert twin.rng.random() == ref.random()
    assert rng.bit_generator.state == np.random.default_rng(11).bit_generator.state  # the original untouched


def test_other_bit_generators_are_refused():
    with pytest.raises(TypeError, match="PCG64"):
        PCG64Words(np.random.Generator(np.random.MT19937(0)))
