"""Property tests (hypothesis): invariants that hold in every reachable state, for 2-5 players."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.rules import OUT_OF_LIFE_TOKENS


def _play(players: int, seed: int, hint_bias: float, bomb: str, batch: int = 8):
    """Yield the engine after every step of random play (hints favoured by ``hint_bias``)."""
    cfg = GameConfig(players=players, bomb_score=bomb)
    eng = HanabiEngine(cfg, batch=batch)
    eng.reset(seed)
    rng = np.random.default_rng(seed)
    weights = np.ones(cfg.num_actions)
    weights[2 * cfg.hand_size : cfg.num_moves] += hint_bias
    yield eng
    while not eng.done.all():
        mask = eng.legal_mask()
        eng.step((rng.random(mask.shape) * weights * mask).argmax(-1))
        yield eng


def _check_invariants(eng: HanabiEngine) -> None:
    s, cfg = eng.state, eng.config
    P, H = cfg.players, cfg.hand_size
    for g in range(eng.batch):
        in_hands = sum(int(s.hand_len[g, p]) for p in range(P))
        total = (50 - int(s.deck_pos[g])) + in_hands + int(s.discards[g].sum()) + int(s.fireworks[g].sum())
        assert total == 50, "card conservation"
        assert 0 <= s.info[g] <= cfg.max_info_tokens and 0 <= s.life[g] <= cfg.max_life_tokens
        assert (s.fireworks[g] >= 0).all() and (s.fireworks[g] <= 5).all()
        bombed = s.status[g] == OUT_OF_LIFE_TOKENS
        expect = 0 if bombed and cfg.bomb_score == "zero" else int(s.fireworks[g].sum())
        assert s.score[g] == expect
        # multiset of cards: deck tail + hands + discards + played = full deck
        seen = np.bincount(s.deck[g, s.deck_pos[g] :], minlength=25)
        for p in range(P):
            n = int(s.hand_len[g, p])
            assert n <= H and (s.hand[g, p, :n] >= 0).all() and (s.hand[g, p, n:] == -1).all()
            seen += np.bincount(s.hand[g, p, :n], minlength=25)
            for i in range(n):
                c, r = divmod(int(s.hand[g, p, i]), 5)
                assert (s.col_plaus[g, p, i] >> c) & 1 and (s.rank_plaus[g, p, i] >> r) & 1, "true card plausible"
                assert s.col_hint[g, p, i] in (-1, c) and s.rank_hint[g, p, i] in (-1, r), "hints are true"
        seen += s.discards[g]
        for c in range(5):
            seen[c * 5 : c * 5 + s.fireworks[g, c]] += 1
        assert list(seen) == [3, 2, 2, 2, 1] * 5


def _check_encoding_against_state(eng: HanabiEngine) -> None:
    """Sections of the canonical encoding decode back to the state they describe."""
    s, cfg = eng.state, eng.config
    P, H = cfg.players, cfg.hand_size
    sizes = cfg.hle_sizes
    obs = eng.encode_hle()
    board = sizes["hands"]
    k0 = board + sizes["board"] + sizes["discards"] + sizes["last_action"]
    for g in range(eng.batch):
        for me in range(P):
            o = obs[g, me]
            assert o.sum() > 0 and set(np.unique(o)) <= {0, 1}
            for rel in range(1, P):
                p = (me + rel) % P
                block = o[(rel - 1) * H * 25 : rel * H * 25].reshape(H, 25)
                n = int(s.hand_len[g, p])
                assert list(block[:n].argmax(1)) == list(s.hand[g, p, :n]) and block[n:].sum() == 0
            assert o[board : board + 50 - P * H].sum() == 50 - s.deck_pos[g]
            fw = o[board + 50 - P * H : board + 50 - P * H + 25].reshape(5, 5)
            assert [int(f.argmax()) + 1 if f.any() else 0 for f in fw] == list(s.fireworks[g])
            info0 = board + 50 - P * H + 25
            assert o[info0 : info0 + cfg.max_info_tokens].sum() == s.info[g]
            assert o[board + sizes["board"] : board + sizes["board"] + 50].sum() == s.discards[g].sum()
            for rel in range(P):
                p = (me + rel) % P
                for i in range(int(s.hand_len[g, p])):
                    slot = o[k0 + (rel * H + i) * 35 : k0 + (rel * H + i + 1) * 35]
                    assert slot[int(s.hand[g, p, i])] == 1, "the true card is a plausible card"


@settings(max_examples=25, deadline=None)
@given(
    players=st.integers(2, 5),
    seed=st.integers(0, 2**32 - 1),
    hint_bias=st.sampled_from([0.0, 3.0, 20.0]),
    bomb=st.sampled_from(["zero", "keep"]),
)
def test_invariants_hold_in_every_state(players, seed, hint_bias, bomb):
    steps = 0
    for eng in _play(players, seed, hint_bias, bomb):
        _check_invariants(eng)
        if steps % 7 == 0:
            _check_encoding_against_state(eng)
        steps += 1
    assert steps > 1


@settings(max_examples=10, deadline=None)
@given(players=st.integers(2, 5), seed=st.integers(0, 2**32 - 1))
def test_same_seed_same_trajectory(players, seed):
    runs = []
    for _ in range(2):
        obs = [e.encode_hle().copy() for e in _play(players, seed, 1.0, "zero", batch=4)]
        runs.append(np.stack(obs))
    assert np.array_equal(runs[0], runs[1])
