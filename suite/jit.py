"""The Numba decorators every engine kernel uses.

``kernel`` compiles without Numba's reference-counting runtime (``_nrt=False``). Per-game functions take the
whole :class:`GameState` namedtuple; with the runtime on, every call would increment and decrement the
reference count of each of its ~30 arrays (atomic operations), which made a legal-move query 30x slower than
the work itself. Kernels compiled this way must not allocate arrays: callers pass preallocated outputs.
``batch_kernel`` is for the ``prange`` drivers, which need the runtime for their thread pool.
"""

from numba import njit

kernel = njit(cache=True, _nrt=False)
batch_kernel = njit(cache=True, parallel=True)
