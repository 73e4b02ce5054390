"""The batched Hanabi engine: a thin Python object over the Numba kernels.

Typical loop (B games, P seats, A = num_moves + 1 actions including the no-op)::

    eng = HanabiEngine(GameConfig(players=2), batch=4096)
    eng.reset(seeds)                      # seeds: int[B]; same seed, same deck
    obs = eng.encode_hle()                # uint8[B, P, 658]
    mask = eng.legal_mask()               # uint8[B, P, A]
    reward, done = eng.step(actions)      # actions: int[B, P]; seats not on turn play the no-op

Nothing Python-level runs per game: each call is one kernel over the whole batch.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .encode_hle import encode_hle_game, encode_hle_parallel, encode_hle_serial
from .rules import COPIES_PER_RANK, STATUS_NAMES, GameConfig, move_name
from .state import GameState, allocate_state, copy_state

PARALLEL_MIN_BATCH = 256


class EngineInputError(ValueError):
    """Bad input to the engine (wrong shape, dtype, out-of-range or illegal action); state is unchanged."""


def as_seed_array(seeds, batch: int) -> np.ndarray:
    """``seeds`` (an int, or a sequence of B ints >= 0) as uint64[B]; an int s gives s, s+1, ..."""
    if np.isscalar(seeds):
        if not isinstance(seeds, (int, np.integer)) or seeds < 0:
            raise EngineInputError(f"seed must be a non-negative integer, got {seeds!r}")
        return np.arange(int(seeds), int(seeds) + batch, dtype=np.uint64)
    arr = np.asarray(seeds)
    if arr.shape != (batch,):
        raise EngineInputError(f"seeds must have shape ({batch},), got {arr.shape}")
    if arr.dtype.kind not in "iu":
        raise EngineInputError(f"seeds must be integers, got dtype {arr.dtype}")
    if arr.dtype.kind == "i" and (arr < 0).any():
        raise EngineInputError("seeds must be non-negative")
    return arr.astype(np.uint64)


class HanabiEngine:
    """B Hanabi games advanced in lock-step.

    Attributes:
        config: the :class:`GameConfig`.
        batch: B.
        state: the :class:`GameState` struct of arrays (read it, don't write it).
    """

    def __init__(self, config: GameConfig | None = None, batch: int = 1, parallel: bool | None = None):
        self.config = config or GameConfig()
        self.batch = int(batch)
        self.state: GameState = allocate_state(self.batch)
        self.cfg = self.config.kernel_args()
        self.parallel = self.batch >= PARALLEL_MIN_BATCH if parallel is None else bool(parallel)
        self._mask = np.zeros((self.batch, self.config.players, self.config.num_actions), dtype=np.uint8)
        self._was_reset = False

    # ------------------------------------------------------------------ reset
    def reset(self, seeds, where=None) -> None:
        """Deal new games. ``seeds``: int or int[B]. ``where``: optional bool[B]; only those games are reset."""
        seeds = as_seed_array(seeds, self.batch)
        if where is None:
            which = np.ones(self.batch, dtype=np.bool_)
        else:
            which = np.asarray(where, dtype=np.bool_)
            if which.shape != (self.batch,):
                raise EngineInputError(f"where must have shape ({self.batch},), got {which.shape}")
            if not self._was_reset and not which.all():
                raise EngineInputError("the first reset must reset every game")
        kernels.reset_games(self.state, seeds, which, self.cfg)
        self._was_reset = True

    def reset_decks(self, decks) -> None:
        """Deal new games from given deck orders: ``decks`` int[B, 50] card ids (colour*5 + rank), each a
        permutation of the full deck. Used by tests, the HLE oracle and golden trajectories."""
        d = np.asarray(decks)
        if d.shape != (self.batch, 50) or d.dtype.kind not in "iu":
            raise EngineInputError(f"decks must be integers of shape ({self.batch}, 50), got {d.dtype}{d.shape}")
        full = np.array(COPIES_PER_RANK * 5)
        for g in range(self.batch):
            if (d[g] < 0).any() or (d[g] > 24).any() or not np.array_equal(np.bincount(d[g], minlength=25), full):
                raise EngineInputError(f"decks[{g}] is not a permutation of the 50-card deck")
        self.state.deck[...] = d
        for g in range(self.batch):
            kernels.deal_game(self.state, g, self.cfg)
        self._was_reset = True

    def require_reset(self) -> None:
        """Raise :class:`EngineInputError` unless the games have been dealt (every query and step needs it)."""
        if not self._was_reset:
            raise EngineInputError("call reset(seeds) before using the engine")

    # ------------------------------------------------------------------ queries
    @property
    def status(self) -> np.ndarray:
        """int8[B]: 0 running, else a terminal status code (see rules.STATUS_NAMES)."""
        return self.state.status

    @property
    def done(self) -> np.ndarray:
        """bool[B]: game finished."""
        return self.state.status != 0

    @property
    def score(self) -> np.ndarray:
        """int8[B]: current score."""
        return self.state.score

    @property
    def cur_player(self) -> np.ndarray:
        """int8[B]: seat on turn."""
        return self.state.cur

    def legal_mask(self, out: np.ndarray | None = None) -> np.ndarray:
        """uint8[B, P, A]: 1 where the action is legal (only the no-op for seats not on turn)."""
        self.require_reset()
        out = self._mask if out is None else out
        kernels.legal_masks(self.state, self.cfg, out)
        return out

    def encode_hle(self, out: np.ndarray | None = None) -> np.ndarray:
        """uint8[B, P, hle_dim]: HLE's canonical encoding for every seat (seat p's view in ``out[:, p]``)."""
        self.require_reset()
        if out is None:
            out = np.empty((self.batch, self.config.players, self.config.hle_dim), dtype=np.uint8)
        elif out.shape != (self.batch, self.config.players, self.config.hle_dim) or out.dtype != np.uint8:
            raise EngineInputError(
                f"out must be uint8{(self.batch, self.config.players, self.config.hle_dim)}, got {out.dtype}{out.shape}"
            )
        (encode_hle_parallel if self.parallel else encode_hle_serial)(self.state, self.cfg, out)
        return out

    def encode_hle_seat(self, game: int, seat: int) -> np.ndarray:
        """uint8[hle_dim] for one game and seat (convenience; not for hot loops)."""
        self.require_reset()
        out = np.empty(self.config.hle_dim, dtype=np.uint8)
        encode_hle_game(self.state, int(game), int(seat), self.cfg, out)
        return out

    # ------------------------------------------------------------------ step
    def check_actions(self, actions) -> np.ndarray:
        """``actions`` int[B, P] as int64 if :meth:`step` would accept them, else :class:`EngineInputError` naming
        the first bad game and seat (the state is not touched either way)."""
        a = np.asarray(actions)
        shape = (self.batch, self.config.players)
        if a.shape != shape:
            raise EngineInputError(f"actions must have shape {shape} (games, seats), got {a.shape}")
        if a.dtype.kind not in "iu":
            raise EngineInputError(f"actions must be integers, got dtype {a.dtype}")
        a = np.ascontiguousarray(a, dtype=np.int64)
        code, g, p = kernels.validate_actions(self.state, a, self.cfg)
        if code != kernels.ERR_NONE:
            act = int(a[g, p])
            noop = self.config.noop
            if code == kernels.ERR_RANGE:
                why = f"action {act} is outside 0..{noop}"
            elif code == kernels.ERR_ILLEGAL:
                name = move_name(self.config, act)
                why = f"action {act} ({name}) is illegal for the seat on turn"
            elif self.state.status[g] != 0:
                why = f"the game is over, so every seat must play the no-op {noop}; got {act}"
            else:
                why = f"seat {p} is not on turn (seat {int(self.state.cur[g])} is) and must play the no-op {noop}"
            raise EngineInputError(f"step: game {g} seat {p}: {why}")
        return a

    def step(self, actions) -> tuple[np.ndarray, np.ndarray]:
        """Advance every running game by one move.

        ``actions``: int[B, P]; the seat on turn gives a legal move uid, every other seat the no-op. Finished
        games must get the no-op from every seat and stay as they are. Returns (reward float32[B], done bool[B]).
        Bad input raises :class:`EngineInputError` and leaves the state untouched.
        """
        self.require_reset()
        a = self.check_actions(actions)
        (kernels.step_parallel if self.parallel else kernels.step_serial)(self.state, a, self.cfg)
        return self.state.reward, self.done

    def step_current(self, moves) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`step` with one move per game for the seat on turn (int[B]); finished games ignore theirs."""
        self.require_reset()
        m = np.asarray(moves)
        if m.shape != (self.batch,) or m.dtype.kind not in "iu":
            raise EngineInputError(f"moves must be integers of shape ({self.batch},), got {m.dtype}{m.shape}")
        full = np.full((self.batch, self.config.players), self.config.noop, dtype=np.int64)
        running = self.state.status == 0
        full[np.flatnonzero(running), self.state.cur[running]] = m[running]
        return self.step(full)

    # ------------------------------------------------------------------ misc
    def snapshot(self) -> GameState:
        """A deep copy of the state."""
        return copy_state(self.state)

    def restore(self, snap: GameState) -> None:
        """Overwrite the state with a snapshot taken from an engine of the same batch size."""
        for dst, src in zip(self.state, snap):
            dst[...] = src
        self._was_reset = True

    def status_name(self, game: int) -> str:
        return STATUS_NAMES[int(self.state.status[game])]

    def render(self, game: int = 0) -> str:
        """Plain-text picture of one game (see :mod:`lh_bench.suite.render`)."""
        from .render import render_game

        return render_game(self.state, game, self.config)
