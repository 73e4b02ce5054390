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

Priorities (docs/paper-protocol.md): a sequence's priority is ``eta * max_t |td_t| + (1 - eta) * mean_t |td_t|``,
stored as ``p ** alpha`` in a sum tree; sampling is stratified (one uniform draw in each of B equal segments of
the total); importance weights ``(size * P(i)) ** -beta`` divided by their batch maximum. A new item enters
with the largest priority seen so far. When full, the oldest item is overwritten (FIFO ring).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from lh_bench.suite.encode_hle import hle_offsets
from lh_bench.suite.encode_sad import sad_offsets
from lh_bench.suite.packing import pack_row, packed_len, sad_from_hle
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
@njit(cache=True, _nrt=False)
def _tree_set_leaf(tree, leaf0, idx, value):
    """Set leaf ``idx`` to ``value`` and recompute its ancestors."""
    i = leaf0 + idx
    tree[i] = value
    i //= 2
    while i >= 1:
        tree[i] = tree[2 * i] + tree[2 * i + 1]
        i //= 2


@njit(cache=True)
def _tree_set(tree, leaf0, idx, values):
    """Set leaves ``idx`` (int64[K]) to ``values`` (float64[K]) and recompute their ancestors."""
    for k in range(idx.shape[0]):
        _tree_set_leaf(tree, leaf0, idx[k], values[k])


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


_FLAT_FIELDS = ("obs", "legal", "action", "reward", "greedy", "aux")  # the order of flat_fields()


def flat_fields(data: dict[str, np.ndarray]) -> tuple[np.ndarray, ...]:
    """Views [N, bytes per item] of a layout's field arrays in the order of ``_FLAT_FIELDS``; a field that is not
    in ``data`` is an empty uint8[N, 0]."""
    n = data["obs"].shape[0]
    empty = np.zeros((n, 0), np.uint8)
    return tuple(data[k].reshape(n, -1) if k in data else empty for k in _FLAT_FIELDS)


@njit(cache=True, _nrt=False, nogil=True)
def _push_rows(s0, s1, s2, s3, s4, s5, d0, d1, d2, d3, d4, d5, rows, n, start, lens, seq_len, tree, leaf0, prio):
    """``add_rows`` of ``rows[:n]`` in one call: item i = ``src[rows[i]]`` of every field (``s*``, ``d*`` the
    :func:`flat_fields` of the source and of the replay) goes to slot ``(start + i) % N`` with length
    ``lens[rows[i]]`` and priority ``prio`` (its sum-tree leaf and ancestors updated)."""
    N = d0.shape[0]
    for i in range(n):
        r = rows[i]
        slot = (start + i) % N
        for src, dst in ((s0, d0), (s1, d1), (s4, d4), (s5, d5)):
            a, b = src[r], dst[slot]
            for j in range(a.shape[0]):
                b[j] = a[j]
        for src, dst in ((s2, d2), (s3, d3)):  # int8 fields
            a, b = src[r], dst[slot]
            for j in range(a.shape[0]):
                b[j] = a[j]
        seq_len[slot] = lens[r]
        _tree_set_leaf(tree, leaf0, slot, prio)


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
        self._flat = flat_fields(self.data)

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

    def add_rows(self, src: dict[str, np.ndarray], rows: np.ndarray, seq_len: np.ndarray) -> np.ndarray:
        """``add({k: v[rows] for k, v in src.items()}, seq_len)`` without the intermediate copies: items
        ``rows`` (distinct int64[K]) of ``src`` (fields [R, ...] as in the layout, e.g. an episode builder's
        buffers); returns their slots."""
        k = int(rows.shape[0])
        if k == 0:
            return np.zeros(0, dtype=np.int64)
        if k > self.capacity:
            return self.add({n: a[rows] for n, a in src.items()}, seq_len)
        slots = (self.pos + np.arange(k)) % self.capacity
        lens = np.zeros(src["obs"].shape[0], dtype=np.int64)
        lens[rows] = seq_len
        self.push_rows(flat_fields({n: src[n] for n in self.data}), np.asarray(rows, dtype=np.int64), k, lens)
        return slots

    def push_rows(self, src_flat: tuple[np.ndarray, ...], rows: np.ndarray, n: int, lens: np.ndarray) -> None:
        """:meth:`add_rows` in one kernel, for a caller that keeps its :func:`flat_fields` (the episode builder):
        items ``rows[:n]`` of ``src_flat`` (same fields as this replay), lengths ``lens[rows]`` (int64 per source
        row); ``n`` <= capacity."""
        _push_rows(*src_flat, *self._flat, rows, n, self.pos, lens, self.seq_len, self.tree, self.leaf0,
                   float(self.max_priority**self.alpha))  # fmt: skip
        self.pos = int((self.pos + n) % self.capacity)
        self.size = min(self.capacity, self.size + n)
        self.added += n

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

    def decode(self, slots: np.ndarray, device="cpu") -> dict:
        """The float batch of items ``slots`` (K), time-major, trimmed to the longest sampled sequence:

        ``x`` float32[T, K*S, D], ``legal`` float32[T, K*S, A], ``action`` int64[T, K*S], ``reward``
        float32[T, K], ``seq_len`` int64[K], ``aux`` float32[T, K*S, hand*3] (AUX only). Rows are
        item-major: row ``k*S + s`` is seat s of item k."""
        import torch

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
        import torch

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
@njit(cache=True, _nrt=False)
def _put_row(src, dst):
    """``dst`` uint8[K] <- ``src``: a copy when ``src`` is K bytes already packed, else ``src`` uint8[D] of 0/1
    (D > K) packed (:func:`lh_bench.suite.packing.pack_row`)."""
    K = dst.shape[0]
    if src.shape[0] == K:
        for k in range(K):
            dst[k] = src[k]
    else:
        pack_row(src, dst)


@njit(cache=True, _nrt=False)
def _builder_begin(
    b_obs, b_legal, b_action, b_reward, b_greedy, b_aux, pos, active, obs, legal, greedy, aux, first, rpg
):
    """First half of a step (see :meth:`EpisodeBuilder.begin`): rows of games with ``first`` start afresh
    (buffers zeroed, position 0, active); every active row gets the step's observation fields at its position.
    ``b_*`` are the builder's buffers [R, T, ...] (``b_greedy``/``b_aux`` with a last axis of 0 when not
    stored), ``pos`` int64[R], ``active`` bool[R], ``rpg`` rows per game."""
    S = b_obs.shape[2]
    for r in range(b_obs.shape[0]):
        if first[r // rpg]:
            b_obs[r] = 0
            b_legal[r] = 0
            b_action[r] = 0
            b_reward[r] = 0
            b_greedy[r] = 0
            b_aux[r] = 0
            pos[r] = 0
            active[r] = True
        if not active[r]:
            continue
        t = pos[r]
        for s in range(S):
            _put_row(obs[r, s], b_obs[r, t, s])
            _put_row(legal[r, s], b_legal[r, t, s])
            if b_greedy.shape[3] > 0:
                _put_row(greedy[r, s], b_greedy[r, t, s])
            if b_aux.shape[3] > 0:
                _put_row(aux[r, s], b_aux[r, t, s])


@njit(cache=True, _nrt=False)
def _builder_end(b_action, b_reward, pos, active, action, reward, done, rpg, ended):
    """Second half (see :meth:`EpisodeBuilder.end`): actions and rewards of the active rows, positions advanced;
    rows that end are listed in ``ended`` (increasing) and marked inactive; returns how many."""
    T, S = b_action.shape[1], b_action.shape[2]
    n_end = 0
    for r in range(b_action.shape[0]):
        if not active[r]:
            continue
        g = r // rpg
        t = pos[r]
        for s in range(S):
            b_action[r, t, s] = action[r, s]
        b_reward[r, t] = reward[g]
        pos[r] = t + 1
        if done[g] or t + 1 >= T:
            ended[n_end] = r
            n_end += 1
            active[r] = False
    return n_end


class EpisodeBuilder:
    """Collects ``rows`` concurrent episodes step by step and pushes each finished one into a replay.

    ``add`` takes one step of every row: fields shaped [R, S, bytes] packed or [R, S, bits] unpacked (0/1),
    ``action`` int[R, S], and per group of ``rows_per_game`` consecutive rows (one game) ``reward`` int[G],
    ``first``/``done`` bool[G] (G = R / rows_per_game). A row becomes active on ``first`` (any unfinished
    episode of that row is dropped, its buffers zeroed) and inactive after ``done``; steps of inactive rows are
    ignored. An episode that reaches ``seq_len`` steps without ``done`` is stored as it is (ending there)."""

    def __init__(self, layout: ItemLayout, rows: int):
        self.layout, self.rows = layout, int(rows)
        self.buf = layout.allocate(self.rows)
        self.pos = np.zeros(self.rows, dtype=np.int64)
        self.active = np.zeros(self.rows, dtype=np.bool_)
        self.finished = 0
        self._ended = np.zeros(self.rows, dtype=np.int64)
        T, S = layout.seq_len, layout.seats
        self._none = np.zeros((self.rows, T, S, 0), np.uint8)  # stands in for a field that is not stored
        self._none_src = np.zeros((self.rows, S, 0), np.uint8)
        self._flat = flat_fields(self.buf)

    def begin(self, step: dict[str, np.ndarray], first: np.ndarray, rows_per_game: int = 1) -> None:
        """First half of :meth:`add`: the observation fields (``obs``, ``legal``, optional ``greedy``, ``aux``)
        and ``first``. Called right after the observation is built (its bits are still in cache)."""
        b = self.buf
        _builder_begin(
            b["obs"],
            b["legal"],
            b["action"],
            b["reward"],
            b.get("greedy", self._none),
            b.get("aux", self._none),
            self.pos,
            self.active,
            step["obs"],
            step["legal"],
            step.get("greedy", self._none_src),
            step.get("aux", self._none_src),
            np.asarray(first, dtype=np.bool_),
            int(rows_per_game),
        )

    def end(self, action, reward, done, replay: SequenceReplay, rows_per_game: int = 1) -> int:
        """Second half of :meth:`add`: ``action`` int[R, S], ``reward`` int[G], ``done`` bool[G]; pushes the
        episodes that end into ``replay`` and returns their number."""
        b = self.buf
        n = _builder_end(
            b["action"],
            b["reward"],
            self.pos,
            self.active,
            action,
            reward,
            np.asarray(done, dtype=np.bool_),
            int(rows_per_game),
            self._ended,
        )
        if n == 0:
            return 0
        if n <= replay.capacity and (replay.layout is self.layout or replay.layout == self.layout):
            replay.push_rows(self._flat, self._ended, n, self.pos)
        else:
            end = self._ended[:n].copy()
            replay.add_rows(b, end, self.pos[end])
        self.finished += n
        return n

    def add(
        self,
        step: dict[str, np.ndarray],
        first: np.ndarray,
        done: np.ndarray,
        replay: SequenceReplay,
        rows_per_game: int = 1,
    ) -> int:
        """Record one step (:meth:`begin` then :meth:`end`); returns the number of episodes pushed."""
        self.begin(step, first, rows_per_game)
        return self.end(step["action"], step["reward"], done, replay, rows_per_game)

    def state_dict(self) -> dict:
        import torch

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
