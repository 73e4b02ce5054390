"""Episodic memory of the memory-based baselines (ER, A-GEM): one frozen replay per finished task.

At the end of task k the learner's prioritized task replay
(:class:`~lh_bench.agents.r2d2.sequence_replay.SequenceReplay`) is
*sliced* to its newest ``size`` sequences (the original's ``slice``; the paper's scripts keep the whole buffer,
``size`` = the buffer) and stored as memory k. How a memory is sampled (``priority``):

- ``"td"`` (the paper's default, the "surprise" strategy of Isele & Cosgun 2018): the task replay's TD
  priorities at the end of the task, ``p ** alpha`` with alpha 0.9, refreshed from the TD errors whenever the
  memory's sequences are replayed;
- ``"fifo"``: alpha = 0, i.e. uniform sampling (what the paper's FIFO variant does); IS weights are all 1;
- ``"reward"``: priority from the absolute rewards of the sequence, ``eta * max_t |r_t| + (1 - eta) *
  mean_t |r_t| + 0.01`` (the TD aggregation applied to |r| instead of |td|; the small constant keeps
  sequences without any reward reachable), alpha 0.9, never refreshed.

:meth:`EpisodicMemory.split` shares a batch of n sequences equally among the m memories as the paper's
``make_batch_ER`` does: ``n // m`` each and one more for the first ``n % m`` memories (every memory at least
0). Within a memory sampling is prioritized and stratified; each memory normalises its IS weights by its own
maximum.
"""

from __future__ import annotations

import numpy as np

from .r2d2.sequence_replay import SequenceReplay

PRIORITY_MODES = ("td", "fifo", "reward")
REWARD_PRIORITY_FLOOR = 0.01


def newest_slots(replay: SequenceReplay, n: int) -> np.ndarray:
    """Slots int64[min(n, size)] of the replay's newest items, oldest first (the ring's write order)."""
    k = min(int(n), len(replay))
    if k <= 0:
        return np.zeros(0, dtype=np.int64)
    return (replay.pos - k + np.arange(k)) % replay.capacity


def set_leaves(replay: SequenceReplay, leaves: np.ndarray) -> None:
    """Set the sum tree's leaves ``0..len(leaves)-1`` (float64, already ``p ** alpha``) and rebuild every inner
    node; the other leaves become 0."""
    tree, leaf0 = replay.tree, replay.leaf0
    tree[...] = 0.0
    tree[leaf0 : leaf0 + len(leaves)] = leaves
    width = leaf0
    while width > 1:
        half = width // 2
        tree[half:width] = tree[width : 2 * width : 2] + tree[width + 1 : 2 * width : 2]
        width = half


def reward_priority(reward: np.ndarray, seq_len: np.ndarray, eta: float = 0.9) -> np.ndarray:
    """float64[K]: ``eta * max_t |r_t| + (1 - eta) * mean_t |r_t| + floor`` of int8 rewards [K, T] over each
    item's first ``seq_len`` steps."""
    r = np.abs(np.asarray(reward, dtype=np.float64))
    T = r.shape[1]
    mask = np.arange(T)[None, :] < np.asarray(seq_len)[:, None]
    r = r * mask
    mean = r.sum(axis=1) / np.maximum(np.asarray(seq_len, dtype=np.float64), 1.0)
    return eta * r.max(axis=1) + (1.0 - eta) * mean + REWARD_PRIORITY_FLOOR


def slice_replay(
    replay: SequenceReplay, size: int, priority: str = "td", seed: int = 0, alpha: float | None = None
) -> SequenceReplay:
    """A new replay of capacity ``min(size, len(replay))`` (at least 1) holding the newest sequences of
    ``replay`` in write order, prioritised as ``priority`` says (see the module docstring)."""
    if priority not in PRIORITY_MODES:
        raise ValueError(f"priority must be one of {PRIORITY_MODES}, got {priority!r}")
    slots = newest_slots(replay, size)
    k = len(slots)
    a = replay.alpha if alpha is None else float(alpha)
    if priority == "fifo":
        a = 0.0
    mem = SequenceReplay(replay.layout, max(1, k), alpha=a, beta=replay.beta, seed=seed)
    if k == 0:
        return mem
    for name, arr in mem.data.items():
        arr[:k] = replay.data[name][slots]
    mem.seq_len[:k] = replay.seq_len[slots]
    mem.size, mem.pos, mem.added = k, k % mem.capacity, k
    if priority == "td":
        leaves = replay.tree[replay.leaf0 + slots].astype(np.float64)
        if a != replay.alpha:  # re-express p ** alpha_old as p ** alpha_new
            leaves = np.power(np.maximum(leaves, 1e-300), a / replay.alpha)
        mem.max_priority = replay.max_priority
    elif priority == "fifo":
        leaves = np.ones(k, dtype=np.float64)
        mem.max_priority = 1.0
    else:
        p = reward_priority(mem.data["reward"][:k], mem.seq_len[:k])
        leaves = np.power(p, a)
        mem.max_priority = float(p.max())
    set_leaves(mem, leaves)
    return mem


class EpisodicMemory:
    """The memories of the finished tasks (see the module docstring). ``memories[k]`` is task k's replay."""

    def __init__(self, size: int, priority: str = "td", seed: int = 0):
        if priority not in PRIORITY_MODES:
            raise ValueError(f"priority must be one of {PRIORITY_MODES}, got {priority!r}")
        if size < 1:
            raise ValueError("episodic memory size must be >= 1")
        self.size, self.priority, self.seed = int(size), priority, int(seed)
        self.memories: list[SequenceReplay] = []

    def __len__(self) -> int:
        return len(self.memories)

    @property
    def refresh(self) -> bool:
        """Whether sampled sequences get new priorities from their TD errors (only the ``td`` mode)."""
        return self.priority == "td"

    def add_task(self, replay: SequenceReplay) -> SequenceReplay:
        """Store the newest ``size`` sequences of a finished task's replay as the next memory."""
        mem = slice_replay(replay, self.size, self.priority, seed=self.seed * 1009 + len(self.memories) + 1)
        self.memories.append(mem)
        return mem

    def split(self, n: int) -> list[int]:
        """Sequences per memory for a batch of ``n``: ``n // m`` each, one more for the first ``n % m``."""
        m = len(self.memories)
        if m == 0:
            return []
        base, extra = divmod(int(n), m)
        return [base + (1 if i < extra else 0) for i in range(m)]

    def sample(self, n: int) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """``[(memory index, slots int64[c], IS weights float32[c])]`` for the memories with c > 0 sequences."""
        out = []
        for i, c in enumerate(self.split(n)):
            if c > 0:
                slots, w = self.memories[i].sample(c)
                out.append((i, slots, w))
        return out

    def update_priority(self, index: int, slots: np.ndarray, priority: np.ndarray) -> None:
        if self.refresh:
            self.memories[index].update_priority(slots, priority)

    @property
    def nbytes(self) -> int:
        return int(sum(m.nbytes for m in self.memories))

    # ----- exact save / restore
    def state_dict(self) -> dict:
        return {
            "size": self.size,
            "priority": self.priority,
            "seed": self.seed,
            "memories": [{"alpha": m.alpha, "beta": m.beta, **m.state_dict()} for m in self.memories],
        }

    def load_state_dict(self, d: dict, layout) -> None:
        """Restore from :meth:`state_dict`; ``layout`` is the learner's :class:`~.replay.ItemLayout`."""
        if int(d["size"]) != self.size or str(d["priority"]) != self.priority:
            raise ValueError("episodic memory state_dict was saved with another size or priority mode")
        self.memories = []
        for m in d["memories"]:
            mem = SequenceReplay(layout, int(m["capacity"]), alpha=float(m["alpha"]), beta=float(m["beta"]))
            mem.load_state_dict(m)
            self.memories.append(mem)
