"""Helpers for engine tests: decks built card by card, and name-based moves."""

from __future__ import annotations

import numpy as np

from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.rules import COLOR_CHARS, COPIES_PER_RANK


def card(name: str) -> int:
    """'R1' -> 0, 'B5' -> 24."""
    return COLOR_CHARS.index(name[0]) * 5 + int(name[1]) - 1


def deck_starting_with(names: list[str]) -> np.ndarray:
    """A full 50-card deck (int8[50]) whose first cards are ``names`` (dealt in that order), the rest sorted."""
    counts = list(COPIES_PER_RANK * 5)
    head = []
    for n in names:
        k = card(n)
        assert counts[k] > 0, f"no copy of {n} left"
        counts[k] -= 1
        head.append(k)
    tail = [k for k in range(25) for _ in range(counts[k])]
    return np.array(head + tail, dtype=np.int8)


def engine_with_deck(names: list[str], **cfg) -> HanabiEngine:
    eng = HanabiEngine(GameConfig(**cfg), batch=1)
    eng.reset_decks(deck_starting_with(names)[None, :])
    return eng


def move(eng: HanabiEngine, uid: int):
    """Make move ``uid`` for the seat on turn in game 0 (others play the no-op)."""
    return eng.step_current(np.array([uid]))


def uid_play(cfg: GameConfig, i: int) -> int:
    return cfg.hand_size + i


def uid_discard(cfg: GameConfig, i: int) -> int:
    return i


def uid_color(cfg: GameConfig, offset: int, color: str) -> int:
    return 2 * cfg.hand_size + (offset - 1) * 5 + COLOR_CHARS.index(color)


def uid_rank(cfg: GameConfig, offset: int, rank: int) -> int:
    return 2 * cfg.hand_size + (cfg.players - 1) * 5 + (offset - 1) * 5 + rank - 1


def random_actions(eng: HanabiEngine, rng: np.random.Generator) -> np.ndarray:
    """Random legal actions int[B, P] (true colours); misplays are rare so that games run long (deck-outs, short
    hands)."""
    s, H, B = eng.state, eng.config.hand_size, eng.batch
    mask = eng.legal_mask()
    w = mask * rng.random(mask.shape)
    g = np.arange(B)
    cur = s.cur.astype(np.intp)
    hand = s.hand[g, cur, :H].astype(np.intp)
    fw = s.fireworks[g[:, None], np.clip(hand // 5, 0, 4)]
    w[g, cur, H : 2 * H] *= np.where((hand >= 0) & (hand % 5 == fw), 1.0, 0.03)
    return np.argmax(w, axis=-1)
