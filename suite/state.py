"""Struct-of-arrays state of B Hanabi games.

Every field is a NumPy array whose first axis is the game index ``g`` (0..B-1). Card ids are
``colour * 5 + rank`` (int8, -1 = no card). Seats are absolute player indices 0..P-1. Hands always have 5
slots; slots at and beyond ``hand_len`` are empty (-1). Slot 0 is the oldest card.

The tuple is a ``namedtuple`` so that Numba kernels receive it as one argument and read ``s.info[g]``.
"""

from __future__ import annotations

from collections import namedtuple

import numpy as np

MAX_PLAYERS = 5
MAX_HAND = 5

FIELDS = {
    # name: (shape suffix, dtype, doc)
    "deck": ((50,), np.int8, "card ids in the order they are dealt"),
    "deck_pos": ((), np.int16, "number of cards already dealt from deck"),
    "hand": ((MAX_PLAYERS, MAX_HAND), np.int8, "true card in each slot, -1 if empty"),
    "hand_len": ((MAX_PLAYERS,), np.int8, "cards in each hand"),
    "col_plaus": ((MAX_PLAYERS, MAX_HAND), np.uint8, "bitmask of colours still plausible for the slot"),
    "rank_plaus": ((MAX_PLAYERS, MAX_HAND), np.uint8, "bitmask of ranks still plausible for the slot"),
    "col_hint": ((MAX_PLAYERS, MAX_HAND), np.int8, "colour revealed by a positive hint, -1 if none"),
    "rank_hint": ((MAX_PLAYERS, MAX_HAND), np.int8, "rank revealed by a positive hint, -1 if none"),
    "fireworks": ((5,), np.int8, "cards played per colour (0..5)"),
    "discards": ((25,), np.int8, "copies of each card type in the discard pile"),
    "info": ((), np.int8, "information tokens"),
    "life": ((), np.int8, "life tokens"),
    "cur": ((), np.int8, "seat on turn"),
    "turns_left": ((), np.int8, "HLE's turns_to_play: counts down once the deck is empty"),
    "status": ((), np.int8, "rules.RUNNING or a terminal status code"),
    "moves": ((), np.int16, "player moves made"),
    "score": ((), np.int8, "current score (0 after a bomb-out when bomb_score is zero)"),
    "reward": ((), np.float32, "score difference produced by the last step"),
    "la_player": ((), np.int8, "last move: absolute seat of the actor, -1 if no move yet"),
    "la_type": ((), np.int8, "last move type in canonical order: play, discard, colour, rank"),
    "la_target": ((), np.int8, "last move: hint target offset (1..P-1)"),
    "la_color": ((), np.int8, "last move: hinted colour"),
    "la_rank": ((), np.int8, "last move: hinted rank"),
    "la_reveal": ((), np.uint8, "last move: bitmask of target slots that matched the hint"),
    "la_index": ((), np.int8, "last move: slot played or discarded"),
    "la_card": ((), np.int8, "last move: card id played or discarded"),
    "la_scored": ((), np.int8, "last move: the play succeeded"),
    "la_info": ((), np.int8, "last move: the play regained an information token"),
}

GameState = namedtuple("GameState", list(FIELDS))


def allocate_state(batch: int) -> GameState:
    """Zeroed state arrays for ``batch`` games (call ``reset`` before use)."""
    if batch < 1:
        raise ValueError(f"batch must be >= 1, got {batch}")
    return GameState(*(np.zeros((batch, *shape), dtype=dt) for shape, dt, _ in FIELDS.values()))


def copy_state(s: GameState) -> GameState:
    """A deep copy of every array."""
    return GameState(*(a.copy() for a in s))


def take_games(s: GameState, index) -> GameState:
    """The sub-batch of games ``index`` (copied)."""
    return GameState(*(a[index].copy() for a in s))


def state_bytes(s: GameState) -> int:
    """Memory held by the state arrays, in bytes."""
    return int(sum(a.nbytes for a in s))
