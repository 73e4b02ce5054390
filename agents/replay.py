"""Prioritized sequence replay in compact form, and the per-row episode builder that feeds it.

One *item* is one whole episode of ``S`` seats (S = 1 for IQL: one seat's sequence; S = P for VDN: all seats of
one game), padded to ``T = seq_len`` steps. Per step and seat it stores (2 players, bytes):

=============  ==============================  =====
field          form                            bytes
=============  ==============================  =====
obs            packed HLE canonical bits       83
greedy         packed SAD greedy section       7 (SAD agents only)
legal          packed legal mask (21 bits)     3
action         int8 move uid                   1
aux            packed own-hand trinary (15)    2 (AUX agents only)
=============  ==============================  =====

plus per step ``reward`` int8 (team reward, shared by the item's seats) and per item ``seq_len`` int16 and a
sum-tree leaf (float64, twice with the inner nodes). The float observation the network reads (the 783-float
sad layout, 838 with the greedy section) is rebuilt exactly on every sampled batch with
:func:`lh_bench.suite.packing.sad_from_hle`. :func:`replay_bytes` gives the totals (``lh-bench bench train``
prints them): the paper's 32,768 sequences of 80 steps take 255 MB for a SAD+AUX agent.

Priorities (original-code.md 1.5): a sequence's priority is ``eta * max_t |td_t| + (1 - eta) * mean_t |td_t|``,
stored as ``p ** alpha`` in a sum tree; sampling is stratified (one uniform draw in each of B equal segments of
the total); importance weights ``(size * P(i)) ** -beta`` divided by their batch maximum. A new item enters
with the largest priority seen so far. When full, the oldest item is overwritten (FIFO ring).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import torch
from numba import njit

from lh_bench.suite.encode_hle import hle_offsets
from lh_bench.suite.encode_sad import sad_offsets
from lh_bench.suite.packing import packed_len, sad_from_hle
from lh_bench.suite.rules import GameConfig


# ---------------------------------------------------------------------------------------------- layout
@dataclass(frozen=True)
class ItemLayout:
    """Shape of one replay item: ``seats`` S, ``seq_len`` T and which optional fields are stored."""

    seq_len: int
    seats: int
    sad: bool
    aux: bool
    game: GameConfig

    @property
    def fields(self) -> dict[str, tuple[tuple[int, ...], np.dtype]]:
        """name -> (shape per item, dtype)."""
        T, S, g = self.seq_len, self.seats, self.game
        f = {
            "obs": ((T, S, packed_len(g.hle_dim)), np.uint8),
            "legal": ((T, S, packed_len(g.num_actions)), np.uint8),
            "action": ((T, S), np.int8),
            "reward": ((T,), np.int8),
        }
        if self.sad:
            f["greedy"] = ((T, S, packed_len(g.last_action_dim)), np.uint8)
        if self.aux:
            f["aux"] = ((T, S, packed_len(g.hand_size * 3)), np.uint8)
        return f

    def item_bytes(self) -> int:
        """Bytes per stored item: the fields, seq_len (2) and the sum tree (16 per leaf, inner nodes included)."""
        n = sum(int(np.prod(shape)) * np.dtype(dt).itemsize for shape, dt in self.fields.values())
        return n + 2 + 16

    def allocate(self, n: int) -> dict[str, np.ndarray]:
        return {k: np.zeros((n, *shape), dtype=dt) for k, (shape, dt) in self.fields.items()}


def replay_bytes(
    capacity: int, seq_len: int = 80, seats: int = 1, sad: bool = True, aux: bool = True, game: GameConfig | None = None
) -> dict[str, float]:
    """Memory of a full replay of ``capacity`` items: bytes per item, per stored step and seat, and in total."""
    lay = ItemLayout(seq_len, seats, sad, aux, game or GameConfig())
    per_item = lay.item_bytes()
    return {
        "capacity": capacity,
        "seq_len": seq_len,
        "seats": seats,
        "bytes_per_item": per_item,
        "bytes_per_step_seat": per_item / (seq_len * seats),
        "total_bytes": per_item * capacity,
        "total_mib": per_item * capacity / 2**20,
    }


# ---------------------------------------------------------------------------------------------- sum tree
@njit(cache=True)
def _tree_set(tree, leaf0, idx, values):
    """Set leaves ``idx`` (int64[K]) to ``values`` (float64[K]) and recompute their ancestors."""
    for k in range(idx.shape[0]):
        i = leaf0 + idx[k]
        tree[i] = values[k]
        i //= 2
        while i >= 1:
            tree[i] = tree[2 * i] + tree[2 * i + 1]
            i //= 2


@njit(cache=True)
def _tree_find(tree, leaf0, size, u, out):
    """Leaf index of each prefix-sum value ``u`` (float64[K]) -> ``out`` int64[K] (always < size)."""
    for k in range(u.shape[0]):
        x = u[k]
        i = 1
        while i < leaf0:
            left = 2 * i
            if x < tree[left] or tree[left + 1] <= 0.0:
                i = left
            else:
                x -= tree[left]
                i = left + 1
        j = i - leaf0
        if j >= size:
            j = size - 1
        out[k] = j


# ---------------------------------------------------------------------------------------------- replay
class SequenceReplay:
    """Prioritized replay of ``capacity`` items of one :class:`ItemLayout` (see the module docstring)."""

    def __init__(self, layout: ItemLayout, capacity: int, alpha: float = 0.9, beta: float = 0.6, seed: int = 0):
        if capacity < 1:
            raise ValueError("capacity must be >= 1")
        self.layout, self.capacity, self.alpha, self.beta = layout, int(capacity), float(alpha), float(beta)
        self.data = layout.allocate(self.capacity)
        self.seq_len = np.zeros(self.capacity, dtype=np.int16)
        self.leaf0 = 1 << int(np.ceil(np.log2(max(2, self.capacity))))
        self.tree = np.zeros(2 * self.leaf0, dtype=np.float64)
        self.pos = 0
        self.size = 0
        self.added = 0  # items ever added
        self.max_priority = 1.0
        self.rng = np.random.default_rng(seed)

    def __len__(self) -> int:
        return self.size

    @property
    def nbytes(self) -> int:
        return int(sum(a.nbytes for a in self.data.values()) + self.seq_len.nbytes + self.tree.nbytes)

    def add(self, items: dict[str, np.ndarray], seq_len: np.ndarray) -> np.ndarray:
        """Append K items (each field [K, ...] as in the layout, ``seq_len`` int[K]); returns their slots."""
        k = int(np.asarray(seq_len).shape[0])
        if k == 0:
            return np.zeros(0, dtype=np.int64)
        slots = (self.pos + np.arange(k)) % self.capacity
        if k > self.capacity:  # keep the newest
            items = {n: a[-self.capacity :] for n, a in items.items()}
            seq_len = np.asarray(seq_len)[-self.capacity :]
            slots = slots[-self.capacity :]
        for name, arr in self.data.items():
            arr[slots] = items[name]
        self.seq_len[slots] = seq_len
        prio = np.full(len(slots), self.max_priority**self.alpha, dtype=np.float64)
        _tree_set(self.tree, self.leaf0, slots.astype(np.int64), prio)
        self.pos = int((self.pos + k) % self.capacity)
        self.size = min(self.capacity, self.size + k)
        self.added += k
        return slots

    def sample(self, batch: int) -> tuple[np.ndarray, np.ndarray]:
        """(slots int64[batch], importance weights float32[batch]) by stratified prioritized sampling."""
        if self.size == 0:
            raise ValueError("sample from an empty replay")
        total = self.tree[1]
        seg = total / batch
        u = (np.arange(batch) + self.rng.random(batch)) * seg
        idx = np.empty(batch, dtype=np.int64)
        _tree_find(self.tree, self.leaf0, self.size, u, idx)
        p = self.tree[self.leaf0 + idx] / total
        w = np.power(np.maximum(self.size * p, 1e-12), -self.beta)
        w = (w / w.max()).astype(np.float32)
        return idx, w

    def update_priority(self, slots: np.ndarray, priority: np.ndarray) -> None:
        """New priorities (the aggregated |td| per sequence) for sampled ``slots``."""
        priority = np.asarray(priority, dtype=np.float64)
        if priority.size:
            self.max_priority = max(self.max_priority, float(priority.max()))
        _tree_set(self.tree, self.leaf0, np.asarray(slots, dtype=np.int64), np.power(priority + 1e-8, self.alpha))

    def decode(self, slots: np.ndarray, device: torch.device | str = "cpu") -> dict[str, torch.Tensor]:
        """The float batch of items ``slots`` (K), time-major, trimmed to the longest sampled sequence:

        ``x`` float32[T, K*S, D], ``legal`` float32[T, K*S, A], ``action`` int64[T, K*S], ``reward``
        float32[T, K], ``seq_len`` int64[K], ``aux`` float32[T, K*S, hand*3] (AUX only). Rows are
        item-major: row ``k*S + s`` is seat s of item k."""
        lay, g = self.layout, self.layout.game
        K, S = len(slots), lay.seats
        lens = self.seq_len[slots].astype(np.int64)
        T = int(max(1, lens.max()))
        obs = self.data["obs"][slots, :T].transpose(1, 0, 2, 3).reshape(T * K * S, -1)
        bits = np.unpackbits(obs, axis=-1, count=g.hle_dim)
        greedy = None
        if lay.sad:
            gp = self.data["greedy"][slots, :T].transpose(1, 0, 2, 3).reshape(T * K * S, -1)
            greedy = np.unpackbits(gp, axis=-1, count=g.last_action_dim)
        x = sad_from_hle(bits, g, greedy)
        lp = self.data["legal"][slots, :T].transpose(1, 0, 2, 3).reshape(T * K * S, -1)
        legal = np.unpackbits(lp, axis=-1, count=g.num_actions).astype(np.float32)
        out = {
            "x": torch.from_numpy(x.reshape(T, K * S, -1)),
            "legal": torch.from_numpy(legal.reshape(T, K * S, -1)),
            "action": torch.from_numpy(self.data["action"][slots, :T].transpose(1, 0, 2).reshape(T, K * S)).long(),
            "reward": torch.from_numpy(self.data["reward"][slots, :T].T.astype(np.float32)),
            "seq_len": torch.from_numpy(lens),
        }
        if lay.aux:
            ap = self.data["aux"][slots, :T].transpose(1, 0, 2, 3).reshape(T * K * S, -1)
            aux = np.unpackbits(ap, axis=-1, count=g.hand_size * 3).astype(np.float32)
            out["aux"] = torch.from_numpy(aux.reshape(T, K * S, -1))
        return {k: v.to(device) for k, v in out.items()}

    # ----- exact save / restore
    def state_dict(self) -> dict:
        return {
            "capacity": self.capacity,
            "data": {k: torch.from_numpy(v[: self.size].copy()) for k, v in self.data.items()},
            "seq_len": torch.from_numpy(self.seq_len[: self.size].copy()),
            "tree": torch.from_numpy(self.tree.copy()),
            "pos": self.pos,
            "size": self.size,
            "added": self.added,
            "max_priority": self.max_priority,
            "rng": _rng_state(self.rng),
        }

    def load_state_dict(self, d: dict) -> None:
        if int(d["capacity"]) != self.capacity:
            raise ValueError(f"replay capacity {d['capacity']} != {self.capacity}")
        self.size, self.pos, self.added = int(d["size"]), int(d["pos"]), int(d["added"])
        for k, v in self.data.items():
            v[...] = 0
            v[: self.size] = d["data"][k].numpy()
        self.seq_len[...] = 0
        self.seq_len[: self.size] = d["seq_len"].numpy()
        self.tree[...] = d["tree"].numpy()
        self.max_priority = float(d["max_priority"])
        _set_rng_state(self.rng, d["rng"])


def _rng_state(rng: np.random.Generator) -> dict:
    st = rng.bit_generator.state
    return {
        "bit_generator": st["bit_generator"],
        "state": str(st["state"]["state"]),
        "inc": str(st["state"]["inc"]),
        "has_uint32": int(st["has_uint32"]),
        "uinteger": int(st["uinteger"]),
    }


def _set_rng_state(rng: np.random.Generator, d: dict) -> None:
    rng.bit_generator.state = {
        "bit_generator": d["bit_generator"],
        "state": {"state": int(d["state"]), "inc": int(d["inc"])},
        "has_uint32": int(d["has_uint32"]),
        "uinteger": int(d["uinteger"]),
    }


rng_state = _rng_state
set_rng_state = _set_rng_state


# ---------------------------------------------------------------------------------------------- episodes
class EpisodeBuilder:
    """Collects ``rows`` concurrent episodes step by step and pushes each finished one into a replay.

    ``add`` takes one step of every row: packed fields shaped [R, S, bytes], ``action`` int[R, S], ``reward``
    [R], ``first``/``done`` bool[R]. A row becomes active on ``first`` (any unfinished episode of that row is
    dropped) and inactive after ``done``; steps of inactive rows are ignored. An episode that reaches
    ``seq_len`` steps without ``done`` is stored as it is (ending there)."""

    def __init__(self, layout: ItemLayout, rows: int):
        self.layout, self.rows = layout, int(rows)
        self.buf = layout.allocate(self.rows)
        self.pos = np.zeros(self.rows, dtype=np.int64)
        self.active = np.zeros(self.rows, dtype=np.bool_)
        self.finished = 0

    def add(self, step: dict[str, np.ndarray], first: np.ndarray, done: np.ndarray, replay: SequenceReplay) -> int:
        """Record one step; returns the number of episodes pushed into ``replay``."""
        first = np.asarray(first, dtype=np.bool_)
        done = np.asarray(done, dtype=np.bool_)
        if first.any():
            f = np.flatnonzero(first)
            for arr in self.buf.values():
                arr[f] = 0
            self.pos[f] = 0
            self.active[f] = True
        rows = np.flatnonzero(self.active)
        if rows.size == 0:
            return 0
        t = self.pos[rows]
        for name, arr in self.buf.items():
            arr[rows, t] = step[name][rows]
        self.pos[rows] += 1
        end = rows[done[rows] | (self.pos[rows] >= self.layout.seq_len)]
        if end.size == 0:
            return 0
        replay.add({k: v[end] for k, v in self.buf.items()}, self.pos[end].astype(np.int16))
        self.active[end] = False
        self.finished += int(end.size)
        return int(end.size)

    def state_dict(self) -> dict:
        return {
            "buf": {k: torch.from_numpy(v.copy()) for k, v in self.buf.items()},
            "pos": torch.from_numpy(self.pos.copy()),
            "active": torch.from_numpy(self.active.copy()),
            "finished": self.finished,
        }

    def load_state_dict(self, d: dict) -> None:
        for k, v in self.buf.items():
            v[...] = d["buf"][k].numpy()
        self.pos[...] = d["pos"].numpy()
        self.active[...] = d["active"].numpy()
        self.finished = int(d["finished"])


# ---------------------------------------------------------------------------------------------- sad -> bits
@njit(cache=True)
def _hle_from_sad(sad, cfg, out):
    P, H = cfg[0], cfg[1]
    hboard, _, _, hknow, _ = hle_offsets(cfg)
    sboard, sknow, _, _ = sad_offsets(cfg)
    own = H * 25
    for n in range(sad.shape[0]):
        x = sad[n]
        o = out[n]
        for i in range(hboard):
            o[i] = 1 if x[own + i] > 0.5 else 0
        for i in range(hknow - hboard):
            o[hboard + i] = 1 if x[sboard + i] > 0.5 else 0
        for k in range(P * H):
            for i in range(25):
                o[hknow + k * 35 + i] = 1 if x[sknow + k * 35 + i] > 0.0 else 0
            for i in range(25, 35):
                o[hknow + k * 35 + i] = 1 if x[sknow + k * 35 + i] > 0.5 else 0


def hle_bits_from_sad(sad: np.ndarray, game: GameConfig) -> np.ndarray:
    """Canonical bits uint8[N, hle_dim] whose :func:`sad_from_hle` is exactly ``sad`` (float32[N, >= sad_dim]).

    The plausibility bits come back as ``V0 belief > 0``: a plausible card with no copy left has belief 0 and
    reads as implausible, which changes neither the belief totals nor any value, so the round trip is exact.
    Used by :meth:`R2D2Agent.observe`, which receives the float observations of the Policy protocol."""
    sad = np.ascontiguousarray(sad, dtype=np.float32)
    out = np.empty((sad.shape[0], game.hle_dim), dtype=np.uint8)
    _hle_from_sad(sad, game.kernel_args(), out)
    return out
