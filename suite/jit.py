"""The Numba decorators every engine kernel uses.

``kernel`` compiles without Numba's reference-counting runtime (``_nrt=False``). Per-game functions take the
whole :class:`GameState` namedtuple; with the runtime on, every call would increment and decrement the
reference count of each of its ~30 arrays (atomic operations), which made a legal-move query 30x slower than
the work itself. Kernels compiled this way must not allocate arrays: callers pass preallocated outputs.
``batch_kernel`` is for the ``prange`` drivers, which need the runtime for their thread pool. Their loop body
must not slice arrays (a slice made with the runtime on updates the parent's reference count atomically from
every thread: cache-line ping-pong that made the parallel encoder 3x slower than the serial one). So each
parallel driver hands whole arrays and a range of games to a ``kernel`` that loops over that range.
"""

from numba import njit

kernel = njit(cache=True, _nrt=False)
batch_kernel = njit(cache=True, parallel=True)


MAX_CHUNKS = 256


@kernel
def num_chunks(batch):
    """How many ranges of games a parallel driver splits a batch into: enough for any thread count (a
    compile-time constant, since a function that asks Numba for its thread count cannot be cached)."""
    return max(1, min(batch, MAX_CHUNKS))
