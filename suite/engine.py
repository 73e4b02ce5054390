"""The batched Hanabi engine: a thin Python object over the Numba kernels.

Typical loop (B games, P seats, A = num_moves + 1 actions including the no-op)::

    eng = HanabiEngine(GameConfig(players=2), batch=4096)
    eng.reset(seeds)                      # seeds: int[B]; same seed, same deck
    obs = eng.encode_hle()                # uint8[B, P, 658]
    mask = eng.legal_mask()               # uint8[B, P, A]
    reward, done = eng.step(actions)      # actions: int[B, P]; seats not on turn play the no-op

Nothing Python-level runs per game: each call is one kernel over the whole batch. The kernels are called
through their compiled entry points (:mod:`lh_bench.suite.fastcall`: about 1 us per call instead of 7 us through
Numba's dispatcher), so one game at a time is fast too; for B >= 256 each call site picks the serial or the
parallel driver by timing both (:mod:`lh_bench.suite.thread_choice`), so a loaded machine never makes the
parallel path slower than the serial one.
"""

from __future__ import annotations

import numpy as np

from . import kernels
from .encode_hle import (
    encode_hle_current_parallel,
    encode_hle_current_serial,
    encode_hle_game,
    encode_hle_parallel,
    encode_hle_serial,
)
from .fastcall import entry_point, is_c_array
from .rules import COPIES_PER_RANK, STATUS_NAMES, GameConfig, move_name
from .state import GameState, allocate_state, copy_state
from .thread_choice import ThreadChoice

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
    return np.ascontiguousarray(arr, dtype=np.uint64)


class HanabiEngine:
    """B Hanabi games advanced in lock-step.

    Attributes:
        config: the :class:`GameConfig`.
        batch: B.
        state: the :class:`GameState` struct of arrays (read it, don't write it).
        parallel: whether the batch kernels may use Numba's threads: ``None`` (default) lets every call site of
            a batch of at least ``PARALLEL_MIN_BATCH`` games choose by timing (see the module docstring),
            ``False`` always runs serially, ``True`` always in parallel.
    """

    def __init__(self, config: GameConfig | None = None, batch: int = 1, parallel: bool | None = None):
        self.config = config or GameConfig()
        self.batch = int(batch)
        self.state: GameState = allocate_state(self.batch)
        self.cfg = self.config.kernel_args()
        self._force = parallel if parallel is None else bool(parallel)
        self._adapt = parallel is None and self.batch >= PARALLEL_MIN_BATCH
        self._choices: dict[str, ThreadChoice] = {}
        self._eps: dict[object, object] = {}
        self._step_current_ep = None  # step_current's entry point once the engine is known to run serially
        self._mask = np.zeros((self.batch, self.config.players, self.config.num_actions), dtype=np.uint8)
        B, P = self.batch, self.config.players
        self._mask_shape = (B, P, self.config.num_actions)
        self._obs_shape = (B, P, self.config.hle_dim)
        self._cur_shape = (B, self.config.hle_dim)
        self._was_reset = False

    # ------------------------------------------------------------------ threads
    @property
    def parallel(self) -> bool:
        """Whether the next batch call runs the parallel driver: the fixed choice, or for an adapting engine
        the step's current preference (read by callers that pick among their own serial / parallel kernels)."""
        if self._force is not None:
            return self._force
        return self._adapt and self.choice("step").preferred()

    @parallel.setter
    def parallel(self, value: bool | None) -> None:
        self._force = value if value is None else bool(value)
        self._adapt = value is None and self.batch >= PARALLEL_MIN_BATCH
        self._step_current_ep = None

    def choice(self, site: str) -> ThreadChoice:
        """The :class:`ThreadChoice` of call site ``site`` (created on first use)."""
        c = self._choices.get(site)
        if c is None:
            c = self._choices[site] = ThreadChoice()
        return c

    def _ep(self, kernel, *args):
        ep = self._eps.get(kernel)
        if ep is None:
            ep = self._eps[kernel] = entry_point(kernel, *args)
        return ep

    def run_batch(self, site: str, serial, parallel, *args):
        """Run one batch kernel over the engine's games, ``serial(*args)`` or ``parallel(*args)``, as this
        engine's threading says (a fixed choice, or the call site's :class:`ThreadChoice`); for callers with
        their own serial / parallel kernel pairs (the SAD encoders)."""
        if self._adapt:
            return self.choice(site).run(serial, parallel, *args)
        return (parallel if self._force else serial)(*args)

    def _run(self, site: str, serial, parallel, *args):
        """:meth:`run_batch` for the engine's own calls, whose arguments keep their Numba types from call to
        call: a fixed choice goes through the kernel's entry point."""
        if self._adapt:
            return self.choice(site).run(serial, parallel, *args)
        k = parallel if self._force else serial
        return self._ep(k, *args)(*args)

    # ------------------------------------------------------------------ reset
    def reset(self, seeds, where=None) -> None:
        """Deal new games. ``seeds``: int or int[B]. ``where``: optional bool[B]; only those games are reset."""
        seeds = as_seed_array(seeds, self.batch)
        if where is None:
            which = np.ones(self.batch, dtype=np.bool_)
        else:
            which = np.ascontiguousarray(where, dtype=np.bool_)
            if which.shape != (self.batch,):
                raise EngineInputError(f"where must have shape ({self.batch},), got {which.shape}")
            if not self._was_reset and not which.all():
                raise EngineInputError("the first reset must reset every game")
        self._ep(kernels.reset_games, self.state, seeds, which, self.cfg)(self.state, seeds, which, self.cfg)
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
        if not self._was_reset:
            self.require_reset()
        if out is None:
            out = self._mask
        elif not is_c_array(out, np.uint8, self._mask_shape):
            kernels.legal_masks(self.state, self.cfg, out)  # the dispatcher checks what the entry point would not
            return out
        self._ep(kernels.legal_masks, self.state, self.cfg, out)(self.state, self.cfg, out)
        return out

    def encode_hle(self, out: np.ndarray | None = None) -> np.ndarray:
        """uint8[B, P, hle_dim]: HLE's canonical encoding for every seat (seat p's view in ``out[:, p]``)."""
        if not self._was_reset:
            self.require_reset()
        if out is None:
            out = np.empty(self._obs_shape, dtype=np.uint8)
        elif not is_c_array(out, np.uint8, self._obs_shape):
            raise EngineInputError(
                f"out must be a writable C-contiguous uint8{self._obs_shape} array, got {_describe(out)}"
            )
        self._run("encode", encode_hle_serial, encode_hle_parallel, self.state, self.cfg, out)
        return out

    def encode_hle_current(self, out: np.ndarray | None = None) -> np.ndarray:
        """uint8[B, hle_dim]: HLE's canonical encoding of each game for its seat on turn (``cur_player``; in a
        finished game, the seat that would have moved next). The observation a turn-based agent acts on."""
        if not self._was_reset:
            self.require_reset()
        if out is None:
            out = np.empty(self._cur_shape, dtype=np.uint8)
        elif not is_c_array(out, np.uint8, self._cur_shape):
            raise EngineInputError(
                f"out must be a writable C-contiguous uint8{self._cur_shape} array, got {_describe(out)}"
            )
        self._run("encode_current", encode_hle_current_serial, encode_hle_current_parallel, self.state,
                       self.cfg, out)  # fmt: skip
        return out

    def encode_hle_seat(self, game: int, seat: int) -> np.ndarray:
        """uint8[hle_dim] for one game and seat (convenience; not for hot loops)."""
        if not self._was_reset:
            self.require_reset()
        game, seat = int(game), int(seat)
        if not (0 <= game < self.batch and 0 <= seat < self.config.players):
            raise EngineInputError(f"game {game}, seat {seat}: outside {self.batch} games x {self.config.players}")
        out = np.empty(self._cur_shape[1], dtype=np.uint8)
        self._ep(encode_hle_game, self.state, game, seat, self.cfg, out)(self.state, game, seat, self.cfg, out)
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
        code, g, p = self._ep(kernels.validate_actions, self.state, a, self.cfg)(self.state, a, self.cfg)
        if code != kernels.ERR_NONE:
            self._raise_bad_action(code, g, p, int(a[g, p]))
        return a

    def _raise_bad_action(self, code: int, g: int, p: int, act: int) -> None:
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

    def step(self, actions) -> tuple[np.ndarray, np.ndarray]:
        """Advance every running game by one move.

        ``actions``: int[B, P]; the seat on turn gives a legal move uid, every other seat the no-op. Finished
        games must get the no-op from every seat and stay as they are. Returns (reward float32[B], done bool[B]).
        Bad input raises :class:`EngineInputError` and leaves the state untouched.
        """
        self.require_reset()
        a = self.check_actions(actions)
        self._run("step", kernels.step_serial, kernels.step_parallel, self.state, a, self.cfg)
        return self.state.reward, self.state.status != 0

    def step_current(self, moves) -> tuple[np.ndarray, np.ndarray]:
        """Like :meth:`step` with one move per game for the seat on turn (int[B]); finished games ignore theirs.
        Validation and the step are one kernel call."""
        if not self._was_reset:
            self.require_reset()
        m = moves
        if type(m) is not np.ndarray or m.dtype != np.int64 or not m.flags.c_contiguous:
            m = np.asarray(moves)
            if m.shape != (self.batch,) or m.dtype.kind not in "iu":
                raise EngineInputError(f"moves must be integers of shape ({self.batch},), got {m.dtype}{m.shape}")
            m = np.ascontiguousarray(m, dtype=np.int64)
        elif m.shape != (self.batch,):
            raise EngineInputError(f"moves must be integers of shape ({self.batch},), got {m.dtype}{m.shape}")
        s = self.state
        ep = self._step_current_ep
        if ep is not None:
            code, g = ep(s, m, self.cfg)
        elif self._adapt or self._force:
            code, g = self._run("step_current", kernels.step_current_serial, kernels.step_current_parallel, s,
                                     m, self.cfg)  # fmt: skip
        else:  # the serial kernel for good: bound once
            self._step_current_ep = ep = self._ep(kernels.step_current_serial, s, m, self.cfg)
            code, g = ep(s, m, self.cfg)
        if code != kernels.ERR_NONE:
            self._raise_bad_action(code, g, int(s.cur[g]), int(m[g]))
        return s.reward, s.status != 0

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


def _describe(a) -> str:
    if not isinstance(a, np.ndarray):
        return type(a).__name__
    flags = "" if a.flags.c_contiguous and a.flags.writeable else " (not writable C-contiguous)"
    return f"{a.dtype}{a.shape}{flags}"
