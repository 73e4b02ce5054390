"""The engine against golden games recorded from HLE 0.0.4 (tests/data/golden_games.npz, suite/golden.py).

Everything here except the last test runs without HLE: the file holds each game's deck and moves and, for every
state, a digest of HLE's encodings of every seat and of the legal mask; the replay recomputes the digests from our
engine. Regenerate the file with ``python -m lh_bench.suite.golden --out tests/data/golden_games.npz``.
"""

from __future__ import annotations

import hashlib
import json
import sys
from pathlib import Path

import numpy as np
import pytest

from lh_bench.suite import golden as gm
from lh_bench.suite import hle_oracle
from lh_bench.suite.golden import (
    ARRAYS,
    DIGEST_SPEC,
    SECTIONS,
    GoldenFormatError,
    GoldenGames,
    load_golden,
    replay_engine,
    state_digests,
)
from lh_bench.suite.rules import COMPLETED_FIREWORKS, OUT_OF_CARDS, OUT_OF_LIFE_TOKENS, GameConfig
from lh_bench.suite.verify import POLICIES

GOLDEN_PATH = Path(__file__).resolve().parents[1] / "data" / "golden_games.npz"


@pytest.fixture(scope="module")
def golden() -> GoldenGames:
    return load_golden(GOLDEN_PATH)


@pytest.fixture(scope="module")
def replay(golden):
    return replay_engine(golden)


def _subset(golden: GoldenGames, players: int, n: int) -> np.ndarray:
    return np.flatnonzero(golden.players == players)[:n]


# ------------------------------------------------------------------------------------------- the replay
def test_engine_matches_every_golden_state(golden, replay):
    assert replay.ok, replay.report()
    assert replay.games == golden.num_games
    assert replay.states == len(golden.digests)  # every state of every game was compared, terminal ones included
    for P, d in replay.per_players.items():
        sel = golden.players == P
        assert d["games"] == sel.sum()
        assert d["states"] == int(golden.n_moves()[sel].sum() + sel.sum())


def test_golden_games_cover_every_edge_case(replay):
    missing = [k for k, v in replay.edge_cases.items() if v == 0]
    assert not missing, f"edge cases never reached by the golden games: {missing} ({replay.edge_cases})"


def test_file_mixes_players_policies_and_endings(golden):
    assert golden.num_games >= 1000
    n_moves = golden.n_moves()
    for P in (2, 3, 4, 5):
        sel = golden.players == P
        assert sel.sum() >= 250
        assert set(golden.policy[sel].tolist()) == set(range(len(POLICIES)))
        statuses = set(golden.statuses[sel].tolist())
        assert statuses == {OUT_OF_LIFE_TOKENS, OUT_OF_CARDS, COMPLETED_FIREWORKS}, statuses
        assert 0 in golden.scores[sel] and 25 in golden.scores[sel]
        assert n_moves[sel].min() < 15 and n_moves[sel].max() > 60  # short and long games
    assert (golden.state_status[golden.state_offsets[1:] - 1] != 0).all()  # each game ends on a terminal state
    assert (golden.state_status[np.setdiff1d(np.arange(len(golden.digests)), golden.state_offsets[1:] - 1)] == 0).all()
    assert len(np.unique(golden.digests)) > 0.99 * len(golden.digests)  # digests are not constant


# ------------------------------------------------------------------------------------------- the file's format
def test_header_is_what_the_loader_expects(golden):
    h = golden.header
    assert h["format"] == gm.FORMAT and h["format_version"] == gm.FORMAT_VERSION == 1
    assert h["hle_version"] == "0.0.4"
    assert h["seed"] == gm.DEFAULT_SEED and h["games_per_players"] == gm.DEFAULT_GAMES_PER_PLAYERS
    assert h["players"] == [2, 3, 4, 5] and h["policies"] == list(POLICIES)
    assert h["command"] == "python -m lh_bench.suite.golden --out tests/data/golden_games.npz"
    assert h["command"] in gm.__doc__
    assert h["digest"] == DIGEST_SPEC and h["section_digest"]["sections"] == list(SECTIONS)
    assert set(h["arrays"]) == set(ARRAYS)
    assert (h["games"], h["states"]) == (golden.num_games, len(golden.digests))
    assert {int(k): v for k, v in h["status_codes"].items()} == {
        0: "running",
        1: "out_of_life_tokens",
        2: "completed_fireworks",
        3: "out_of_cards",
    }
    assert GOLDEN_PATH.stat().st_size < 5_000_000
    with np.load(GOLDEN_PATH, allow_pickle=False) as z:  # plain arrays only, no pickles
        assert set(z.files) == set(ARRAYS) | {"header"}


def _rewrite(tmp_path, golden: GoldenGames, header=None, **arrays) -> Path:
    out = dict(golden.arrays)
    for k, v in arrays.items():
        if v is None:
            del out[k]
        else:
            out[k] = v
    path = tmp_path / "golden.npz"
    np.savez(path, header=np.array(json.dumps(golden.header if header is None else header)), **out)
    return path


def test_loader_rejects_other_formats(tmp_path, golden):
    load_golden(_rewrite(tmp_path, golden))  # an unchanged copy loads
    with pytest.raises(GoldenFormatError, match="version"):
        load_golden(_rewrite(tmp_path, golden, header={**golden.header, "format_version": 2}))
    with pytest.raises(GoldenFormatError, match="digests were made another way"):
        load_golden(_rewrite(tmp_path, golden, header={**golden.header, "digest": {**DIGEST_SPEC, "bytes": 4}}))
    with pytest.raises(GoldenFormatError, match="missing"):
        load_golden(_rewrite(tmp_path, golden, legal_bits=None))
    with pytest.raises(GoldenFormatError, match="dtype"):
        load_golden(_rewrite(tmp_path, golden, moves=golden.moves.astype(np.int16)))
    bad = golden.state_offsets.copy()
    bad[1] += 1
    with pytest.raises(GoldenFormatError, match="offsets"):
        load_golden(_rewrite(tmp_path, golden, state_offsets=bad))


# ------------------------------------------------------------------------------------------- the check can fail
def test_digest_follows_its_spec_and_sees_one_bit():
    config = GameConfig(players=3)
    rng = np.random.default_rng(0)
    enc = rng.integers(0, 2, size=(4, 3, config.hle_dim), dtype=np.uint8)
    legal = np.zeros((4, 3, config.num_moves), dtype=np.uint8)
    legal[:, 1, ::3] = 1
    d = state_digests(enc, legal)
    assert d.dtype == np.uint64 and d.shape == (4,)
    for i in range(4):  # the spec, written out with hashlib
        h = hashlib.sha256(enc[i].tobytes() + legal[i].tobytes()).digest()
        assert int(d[i]) == int.from_bytes(h[:8], "little")
    for arr, where in ((enc, (2, 0, 0)), (enc, (2, 2, config.hle_dim - 1)), (enc, (2, 1, 400)), (legal, (2, 0, 5))):
        arr[where] ^= 1
        flipped = state_digests(enc, legal)
        arr[where] ^= 1
        assert flipped[2] != d[2], where
        assert (np.delete(flipped, 2) == np.delete(d, 2)).all()
    # one digest per state, over all seats: swapping two seats' rows changes it
    assert state_digests(enc[:, ::-1].copy(), legal)[0] != d[0]


def test_replay_reports_a_flipped_encoding_bit(golden):
    idx = _subset(golden, 3, 6)
    config = GameConfig(players=3)
    bit = config.hle_sizes["hands"] + config.hle_sizes["board"] + config.hle_sizes["discards"] + 3  # last action

    def flip(players, step, enc, mask):
        if step == 2:
            enc[4, 2, bit] ^= 1  # the fifth game of the batch, seen by seat 2

    r = replay_engine(golden, games=idx, tamper=flip)
    assert len(r.mismatches) == 1, r.report()
    m = r.mismatches[0]
    assert (m.game, m.players, m.step, m.policy) == (int(idx[4]), 3, 2, golden.policy_name(idx[4]))
    assert m.fields == ["digest", "encoding"]
    assert "last_action" in m.details[1] and "knowledge" not in m.details[1]
    assert m.move == int(golden.moves[golden.move_offsets[idx[4]] + 1])
    text = r.report()
    assert f"golden game {idx[4]} (3 players" in text and "step 2 after move" in text and "seat 0:" in text
    assert r.states == golden.n_moves()[idx].sum() + len(idx) - (golden.n_moves()[idx[4]] - 2)


def test_replay_reports_a_wrong_legal_move(golden):
    idx = _subset(golden, 2, 3)

    def extra_move(players, step, enc, mask):
        if step == 1:
            cur = np.flatnonzero(mask[0, :, :-1].any(axis=1))[0]
            illegal = np.flatnonzero(mask[0, cur, :-1] == 0)[0]
            mask[0, cur, illegal] = 1

    r = replay_engine(golden, games=idx, tamper=extra_move)
    assert [m.game for m in r.mismatches] == [int(idx[0])], r.report()
    m = r.mismatches[0]
    assert m.step == 1 and m.fields == ["digest", "legal_moves"]
    assert "only ours [" in m.details[-1] and "only HLE's []" in m.details[-1]


def test_replay_reports_a_changed_deck_and_a_changed_score(golden):
    idx = _subset(golden, 4, 4)
    g = int(idx[1])
    arrays = dict(golden.arrays)
    decks = golden.decks.copy()
    j = int(np.flatnonzero(decks[g] != decks[g, 4])[0])
    decks[g, [4, j]] = decks[g, [j, 4]]  # seat 1's first card is another one
    arrays["decks"] = decks
    r = replay_engine(GoldenGames(golden.header, arrays), games=idx)
    assert [m.game for m in r.mismatches] == [g], r.report()
    assert r.mismatches[0].step == 0 and "hands" in r.mismatches[0].details[1]

    arrays = dict(golden.arrays)
    last = golden.state_offsets[idx[2] + 1] - 1
    for k in ("state_score", "scores"):
        arrays[k] = golden.arrays[k].copy()
    arrays["state_score"][last] += 1
    r = replay_engine(GoldenGames(golden.header, arrays), games=idx)
    (m,) = r.mismatches
    assert (m.game, m.step, m.fields) == (int(idx[2]), golden.n_moves()[idx[2]], ["score"])


def test_replay_does_not_need_hle(golden, monkeypatch):
    monkeypatch.setattr(hle_oracle, "_PYHANABI", None)
    monkeypatch.setitem(sys.modules, "hanabi_learning_environment", None)
    monkeypatch.setitem(sys.modules, "hanabi_learning_environment.pyhanabi", None)
    assert not hle_oracle.hle_available()
    r = replay_engine(load_golden(GOLDEN_PATH), games=_subset(golden, 5, 3))
    assert r.ok and r.games == 3


# ------------------------------------------------------------------------------------------- regeneration (HLE)
PER_GAME = ("players", "policy", "policy_seed", "decks", "scores", "statuses")
PER_STATE = ("digests", "section_digests", "legal_bits", "state_cur", "state_score", "state_status")


def _assert_same_game(fresh: GoldenGames, f: int, golden: GoldenGames, g: int, where: str) -> None:
    for name in PER_GAME:
        assert np.array_equal(fresh.arrays[name][f], golden.arrays[name][g]), f"{where}: {name}"
    mo, fmo = golden.move_offsets, fresh.move_offsets
    assert np.array_equal(fresh.moves[fmo[f] : fmo[f + 1]], golden.moves[mo[g] : mo[g + 1]]), f"{where}: moves"
    so, fso = golden.state_offsets, fresh.state_offsets
    for name in PER_STATE:
        a, b = fresh.arrays[name][fso[f] : fso[f + 1]], golden.arrays[name][so[g] : so[g + 1]]
        assert np.array_equal(a, b), f"{where}: {name}"


def _require_hle():
    pytest.importorskip("hanabi_learning_environment.pyhanabi")
    if not hle_oracle.hle_available():
        pytest.skip("HLE is importable but its C library did not load")


@pytest.mark.oracle
def test_regenerating_the_first_games_reproduces_the_file(golden):
    _require_hle()
    n = 3  # per player count: one game of each policy
    h = golden.header
    arrays, header = gm.generate(h["seed"], n, h["players"], h["policies_used"])
    assert header["hle_version"] == h["hle_version"] and header["digest"] == h["digest"]
    fresh = GoldenGames(header, arrays)
    for k, P in enumerate(h["players"]):
        for i, g in enumerate(_subset(golden, P, n)):
            _assert_same_game(fresh, k * n + i, golden, int(g), f"{P} players, game {g}")


@pytest.mark.oracle
def test_replaying_stored_plans_in_hle_reproduces_the_digests(golden):
    """Games from the middle and the end of each player count, planned and played in HLE one by one."""
    _require_hle()
    h = golden.header
    for P in h["players"]:
        first = int(np.flatnonzero(golden.players == P)[0])
        ks = np.array([100, 101, 102, h["games_per_players"] - 1])
        decks, codes, seeds = gm.plan_games(h["seed"], P, ks, h["policies_used"])
        g = first + ks
        assert np.array_equal(decks, golden.decks[g]) and np.array_equal(seeds, golden.policy_seed[g])
        assert np.array_equal(codes, golden.policy[g])
        rec = gm.play_hle(GameConfig(players=P), decks, codes, seeds)
        for i, gi in enumerate(g):
            where = f"{P} players, game {gi}"
            assert rec.moves[i] == golden.moves[golden.move_offsets[gi] : golden.move_offsets[gi + 1]].tolist(), where
            so = slice(golden.state_offsets[gi], golden.state_offsets[gi + 1])
            assert rec.digests[i] == golden.digests[so].tolist(), where
            assert np.array_equal(np.array(rec.section_digests[i]), golden.section_digests[so]), where
            assert rec.legal_bits[i] == golden.legal_bits[so].tolist(), where
            assert (rec.cur[i], rec.score[i], rec.status[i]) == (
                golden.state_cur[so].tolist(),
                golden.state_score[so].tolist(),
                golden.state_status[so].tolist(),
            ), where
