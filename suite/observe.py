"""Engine-level conveniences: the sad layout, the SAD greedy section, the AUX target and Other-Play views.

Each function takes a :class:`~lh_bench.suite.engine.HanabiEngine`, checks its arguments (raising
:class:`~lh_bench.suite.engine.EngineInputError` before anything is written) and runs the serial or the
``prange`` kernel as the engine's threading says (``engine.run_batch``, ``engine.parallel``). ``perm`` is an
Other-Play permutation array int8[B, P, 5]
(see :mod:`lh_bench.suite.other_play`); ``None`` means the identity.

Greedy moves are true-colour move uids of the seat on turn, int[B], -1 for "none" (zeros). Under Other-Play
map the agent's greedy choice back first with :func:`to_true_moves`. To reproduce the fork's SAD timing (the
section of observation t+1 holds the greedy move chosen at t), fill the greedy columns *before* stepping and
the rest after::

    obs = np.empty((B, P, cfg.sad_dim + cfg.last_action_dim), np.float32)
    greedy_section(eng, greedy_true, out=obs[:, :, cfg.sad_dim:], perm=perm)   # from s_t
    eng.step(actions_true)
    encode_sad(eng, out=obs[:, :, : cfg.sad_dim], perm=perm)                  # s_{t+1}
"""

from __future__ import annotations

import numpy as np

from . import encode_sad as _es
from . import other_play as _op
from .engine import EngineInputError, HanabiEngine
from .jit import kernel
from .kernels import is_legal
from .rules import RUNNING


def _check_out(out, shape, dtypes, name: str):
    if out.shape != shape or out.dtype not in dtypes:
        want = "/".join(np.dtype(d).name for d in dtypes)
        raise EngineInputError(f"{name}: out must be {want}{shape}, got {out.dtype}{out.shape}")
    return out


def _perms(engine: HanabiEngine, perm):
    if perm is None:
        return None
    try:
        _op.check_perms(perm, engine.batch, engine.config.players)
    except ValueError as e:
        raise EngineInputError(str(e)) from None
    return perm


@kernel
def _first_bad_greedy(s, greedy, cfg):
    P, H = cfg[0], cfg[1]
    noop = 2 * H + 10 * (P - 1)
    for g in range(greedy.shape[0]):
        m = greedy[g]
        if m < -1 or m >= noop + 1:
            return g
        if m >= 0 and m < noop and s.status[g] == RUNNING and not is_legal(s, g, m, cfg):
            return g
    return -1


def _greedy(engine: HanabiEngine, greedy) -> np.ndarray:
    """int64[B] greedy moves; -1 or the no-op mean none. Illegal moves of running games are rejected."""
    if greedy is None:
        return np.full(engine.batch, -1, dtype=np.int64)
    g = np.asarray(greedy)
    if g.shape != (engine.batch,) or g.dtype.kind not in "iu":
        raise EngineInputError(f"greedy must be integers of shape ({engine.batch},), got {g.dtype}{g.shape}")
    g = np.ascontiguousarray(g, dtype=np.int64)
    bad = _first_bad_greedy(engine.state, g, engine.cfg)
    if bad >= 0:
        raise EngineInputError(f"greedy: game {bad}: move {int(g[bad])} is not a legal move of the seat on turn")
    return np.where(g == engine.config.noop, -1, g)


def encode_sad(engine: HanabiEngine, out=None, greedy=None, perm=None) -> np.ndarray:
    """float32[B, P, sad_dim] (783 for 2 players), or [B, P, sad_dim + last_action_dim] (838) when ``greedy``
    is given or ``out`` has that width (the greedy section is then computed from the current state; zeros
    where ``greedy`` is -1 or None)."""
    engine.require_reset()
    cfg = engine.config
    B, P = engine.batch, cfg.players
    if out is None:
        width = cfg.sad_dim + (cfg.last_action_dim if greedy is not None else 0)
        out = np.empty((B, P, width), dtype=np.float32)
    elif out.shape[-1:] == (cfg.sad_dim + cfg.last_action_dim,):
        _check_out(out, (B, P, cfg.sad_dim + cfg.last_action_dim), (np.float32,), "encode_sad")
    else:
        _check_out(out, (B, P, cfg.sad_dim), (np.float32,), "encode_sad")
        if greedy is not None:
            raise EngineInputError("encode_sad: greedy given but out has no greedy section")
    g = _greedy(engine, greedy)
    perms = _perms(engine, perm)
    if perms is None:
        engine.run_batch("sad", _es.encode_sad_serial, _es.encode_sad_parallel, engine.state, engine.cfg, g, out)
    else:
        fn = _op.encode_sad_perm_parallel if engine.parallel else _op.encode_sad_perm_serial
        fn(engine.state, engine.cfg, perms, g, out)
    return out


def greedy_section(engine: HanabiEngine, greedy, out=None, perm=None) -> np.ndarray:
    """float32[B, P, last_action_dim]: the SAD greedy-action block of ``greedy`` (int[B]) for every observer."""
    engine.require_reset()
    cfg = engine.config
    shape = (engine.batch, cfg.players, cfg.last_action_dim)
    out = np.empty(shape, dtype=np.float32) if out is None else _check_out(out, shape, (np.float32,), "greedy")
    g = _greedy(engine, greedy)
    perms = _perms(engine, perm)
    if perms is None:
        serial, parallel = _es.encode_greedy_serial, _es.encode_greedy_parallel
        engine.run_batch("greedy", serial, parallel, engine.state, engine.cfg, g, out)
    else:
        fn = _op.encode_greedy_perm_parallel if engine.parallel else _op.encode_greedy_perm_serial
        fn(engine.state, engine.cfg, perms, g, out)
    return out


def own_hand_trinary(engine: HanabiEngine, out=None, dtype=np.uint8) -> np.ndarray:
    """AUX target [B, P, H*3] (uint8 by default, or float32): row p is seat p's own hand, slot j one-hot at
    ``3j + (0 playable, 1 dead, 2 later)``; empty slots zero."""
    engine.require_reset()
    cfg = engine.config
    shape = (engine.batch, cfg.players, cfg.hand_size * 3)
    if out is None:
        out = np.empty(shape, dtype=dtype)
    _check_out(out, shape, (np.uint8, np.float32), "own_hand_trinary")
    (_es.own_hand_trinary_parallel if engine.parallel else _es.own_hand_trinary_serial)(engine.state, engine.cfg, out)
    return out


def encode_hle(engine: HanabiEngine, out=None, perm=None) -> np.ndarray:
    """uint8[B, P, hle_dim]: ``engine.encode_hle`` in each seat's Other-Play colour space."""
    perms = _perms(engine, perm)
    if perms is None:
        return engine.encode_hle(out)
    engine.require_reset()
    cfg = engine.config
    shape = (engine.batch, cfg.players, cfg.hle_dim)
    out = np.empty(shape, dtype=np.uint8) if out is None else _check_out(out, shape, (np.uint8,), "encode_hle")
    (_op.encode_hle_perm_parallel if engine.parallel else _op.encode_hle_perm_serial)(
        engine.state, engine.cfg, perms, out
    )
    return out


def legal_mask(engine: HanabiEngine, out=None, perm=None) -> np.ndarray:
    """uint8[B, P, A]: ``engine.legal_mask`` with colour hints moved into each seat's colour space."""
    perms = _perms(engine, perm)
    if perms is None:
        return engine.legal_mask(out).copy() if out is None else engine.legal_mask(out)
    cfg = engine.config
    shape = (engine.batch, cfg.players, cfg.num_actions)
    out = np.empty(shape, dtype=np.uint8) if out is None else _check_out(out, shape, (np.uint8,), "legal_mask")
    true_mask = engine.legal_mask()
    (_op.permute_masks_parallel if engine.parallel else _op.permute_masks_serial)(true_mask, perms, engine.cfg, out)
    return out


def to_true_moves(engine: HanabiEngine, moves, perm) -> np.ndarray:
    """Moves int[B] chosen by the seat on turn in its colour space -> true-colour uids (int64[B]). Negative
    values pass through (so -1 "no greedy move" stays -1)."""
    m = np.asarray(moves)
    if m.shape != (engine.batch,) or m.dtype.kind not in "iu":
        raise EngineInputError(f"moves must be integers of shape ({engine.batch},), got {m.dtype}{m.shape}")
    m = np.ascontiguousarray(m, dtype=np.int64)
    perms = _perms(engine, perm)
    if perms is None:
        return m.copy()
    out = np.empty_like(m)
    _op.moves_to_true(m, engine.state.cur, perms, engine.cfg, out)
    return out


def to_true_actions(engine: HanabiEngine, actions, perm) -> np.ndarray:
    """Actions int[B, P] chosen in each seat's colour space -> true-colour uids (int64[B, P]) for ``step``."""
    a = np.asarray(actions)
    shape = (engine.batch, engine.config.players)
    if a.shape != shape or a.dtype.kind not in "iu":
        raise EngineInputError(f"actions must be integers of shape {shape}, got {a.dtype}{a.shape}")
    a = np.ascontiguousarray(a, dtype=np.int64)
    perms = _perms(engine, perm)
    if perms is None:
        return a.copy()
    out = np.empty_like(a)
    _op.actions_to_true(a, perms, engine.cfg, out)
    return out
