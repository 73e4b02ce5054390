"""Compiled kernels called without Numba's per-call type dispatch: what makes one game at a time fast.

Calling a Numba dispatcher costs 6-8 us when an argument is the :class:`~lh_bench.suite.state.GameState`
namedtuple (the dispatcher computes a type fingerprint of each of its ~30 arrays); the compiled function
itself (``Dispatcher.compile(signature)`` returns its CPython entry point) unboxes the same arguments in about
1 us. :func:`entry_point` resolves the entry point once per kernel and argument types.

The entry point does not check its arguments: every call must pass objects of exactly the types it was resolved
for. The engine only passes its own arrays and outputs it has checked (:func:`is_c_array`).
"""

from __future__ import annotations

import numpy as np
from numba import typeof
from numba.core.typing.typeof import Purpose

from .state import GameState

_ENTRIES: dict[tuple, object] = {}
_STATE_TYPES: dict[tuple, object] = {}


def _state_type(s: GameState):
    """Numba's type of a state tuple; typeof of the namedtuple takes ~0.8 ms, so it is memoised by the fields'
    dtypes and dimensions (the only things it depends on for the C-contiguous arrays of ``allocate_state``)."""
    key = tuple((a.dtype.num, a.ndim, a.flags.c_contiguous, a.flags.writeable) for a in s)
    t = _STATE_TYPES.get(key)
    if t is None:
        t = _STATE_TYPES[key] = typeof(s, Purpose.argument)
    return t


def arg_type(a):
    return _state_type(a) if isinstance(a, GameState) else typeof(a, Purpose.argument)


def entry_point(dispatcher, *args):
    """The compiled entry point of ``dispatcher`` for the Numba types of ``args`` (compiled, or loaded from the
    on-disk cache, on the first request in the process)."""
    sig = tuple(arg_type(a) for a in args)
    key = (dispatcher, sig)
    ep = _ENTRIES.get(key)
    if ep is None:
        ep = _ENTRIES[key] = dispatcher.compile(sig)
    return ep


def is_c_array(a, dtype, shape) -> bool:
    """Whether ``a`` is a writable, aligned, C-contiguous ndarray of ``dtype`` and ``shape`` (the type the
    engine's entry points were resolved for)."""
    return (
        type(a) is np.ndarray
        and a.dtype == dtype
        and a.shape == shape
        and a.flags.c_contiguous
        and a.flags.writeable
        and a.flags.aligned
    )
