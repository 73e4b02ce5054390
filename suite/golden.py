"""Golden games: games played by HLE 0.0.4, stored as digests, and their replay in our engine without HLE.

:mod:`lh_bench.suite.verify` compares the Numba engine with DeepMind's Hanabi Learning Environment (HLE) in
lock-step, but only where HLE is installed. This module records what HLE does once, in a small committed file, so
that the engine can be checked against it on every machine:

* :func:`generate` plays games in HLE (:mod:`lh_bench.suite.hle_oracle`: our deck order, explicit chance deals). The
  moves are chosen by the verifier's scripted policies (``random``, ``no_misplay``, ``greedy``;
  :func:`lh_bench.suite.verify.choose_moves`) looking at HLE's state and HLE's legal moves, so short games, bomb-outs,
  deck-outs and 25s all occur. At every state, the initial and the terminal one included, it stores a 64-bit digest
  of every seat's canonical encoding and of the legal mask (:func:`state_digests`), plus a few plain fields for the
  error messages.
* :func:`replay_engine` deals the stored decks in :class:`~lh_bench.suite.engine.HanabiEngine`, plays the stored
  moves in one batch per player count and compares, at every state, the same digest computed from
  ``engine.encode_hle()`` and ``engine.legal_mask()``, the seat on turn, the score and the status, and at the end the
  final score and status. It does not need HLE.

The committed file ``tests/data/golden_games.npz`` was made with::

    python -m lh_bench.suite.golden --out tests/data/golden_games.npz

(seed 0, 250 games for each of 2, 3, 4 and 5 players, policies round-robin). The generator is deterministic for its
seed: the deck of game ``k`` of player count ``P`` and the seed of its policy's random stream come from
``numpy.random.default_rng([seed, P, k])`` (:func:`plan_games`), and each game's moves depend on its own deck and
stream only, so any game can be regenerated alone (the ``oracle`` test in ``tests/test_golden_games.py`` does so).

The digest of one state (:data:`DIGEST_SPEC`): the bytes of ``enc`` (uint8[P, hle_dim], row p = seat p's canonical
encoding, values 0/1) followed by the bytes of ``legal`` (uint8[P, num_moves]), hashed with SHA-256; the first 8
bytes of the hash, read as a little-endian uint64, are the digest. ``legal[p, u]`` is 1 iff the game is not over,
``p`` is the seat on turn and ``u`` is in HLE's ``LegalMoves(p)``. At a terminal state the whole of ``legal`` is
zero: HLE's ``LegalMoves`` does not look at the end of the game (it still lists what the rules would allow the seat
on turn), while our engine offers every seat only the no-op once a game is over, so neither list is meaningful
there; the stored digest follows our engine's convention, ``legal_mask()[:, :, :num_moves]`` of a finished game, and
the seat on turn, score and status are compared as plain fields instead. For error messages the file also keeps
16-bit digests of each encoding section (all seats together) and the legal uids of the seat on turn as a bit set, so
a failure can say which section or which moves differ.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import shlex
import sys
import time
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np

from .engine import HanabiEngine
from .rules import COPIES_PER_RANK, NUM_CARD_TYPES, RUNNING, STATUS_NAMES, GameConfig, move_name
from .state import allocate_state, copy_state
from .verify import EDGE_CASES, POLICIES, choose_moves, count_move_edges, count_state_edges

FORMAT = "lh-bench golden games"
FORMAT_VERSION = 1
DEFAULT_SEED = 0
DEFAULT_GAMES_PER_PLAYERS = 250
DEFAULT_PLAYERS = (2, 3, 4, 5)
DEFAULT_OUT = "tests/data/golden_games.npz"
SECTIONS = ("hands", "board", "discards", "last_action", "knowledge")

DIGEST_SPEC = {
    "algorithm": "sha256",
    "bytes": 8,
    "byteorder": "little",
    "message": "enc.tobytes() + legal.tobytes()",
    "enc": "uint8[P, hle_dim]: row p is seat p's HLE canonical (card-knowledge) encoding, values 0/1",
    "legal": (
        "uint8[P, num_moves]: legal[p, u] = 1 iff the game is not over, p is the seat on turn and u is in HLE's "
        "LegalMoves(p); all zero at a terminal state (HLE still lists moves there, our engine offers only the "
        "no-op; the replay uses engine.legal_mask()[:, :, :num_moves])"
    ),
    "value": "first 8 bytes of the SHA-256 of the message, read as a little-endian uint64",
}
SECTION_DIGEST_SPEC = {
    "algorithm": "sha256",
    "bytes": 2,
    "byteorder": "little",
    "sections": list(SECTIONS),
    "message": "enc[:, a:b].tobytes() for each section [a, b) of GameConfig.hle_sizes, all seats (row-major)",
    "use": "error messages only (names the differing sections); the check itself is the 64-bit digest",
}

# name: (dtype, per-what, description); the loader checks every one
ARRAYS = {
    "players": ("int8", "game", "player count (2..5)"),
    "policy": ("int8", "game", "index into header['policies'] of the policy that chose the moves"),
    "policy_seed": ("uint64", "game", "initial SplitMix64 state of that policy's random stream"),
    "decks": ("int8", "game x 50", "card ids (colour*5 + rank) in deal order"),
    "move_offsets": ("int64", "game + 1", "moves of game g are moves[move_offsets[g]:move_offsets[g+1]]"),
    "moves": ("int8", "move", "HLE move uids played, in order"),
    "state_offsets": ("int64", "game + 1", "states of game g (initial..terminal) are [state_offsets[g]:...[g+1]]"),
    "digests": ("uint64", "state", "digest of every seat's encoding and the legal mask (header['digest'])"),
    "section_digests": ("uint16", "state x 5", "16-bit digest per encoding section (header['section_digest'])"),
    "legal_bits": ("uint64", "state", "bit u set iff uid u is legal for the seat on turn (0 at terminal states)"),
    "state_cur": ("int8", "state", "HLE's seat on turn"),
    "state_score": ("int8", "state", "HLE's score"),
    "state_status": ("int8", "state", "HLE's end-of-game status in lh-bench codes (header['status_codes'])"),
    "scores": ("int8", "game", "final score"),
    "statuses": ("int8", "game", "final status in lh-bench codes"),
}


class GoldenFormatError(ValueError):
    """The golden-games file is not in the format this module reads."""


# ---------------------------------------------------------------------------------------------------- digests
def state_digests(enc: np.ndarray, legal: np.ndarray) -> np.ndarray:
    """uint64[N]: the digest of each of N states (see :data:`DIGEST_SPEC`).

    ``enc``: uint8[N, P, hle_dim] encodings of every seat; ``legal``: uint8[N, P, num_moves] legal masks."""
    enc = np.asarray(enc)
    legal = np.asarray(legal)
    if enc.dtype != np.uint8 or legal.dtype != np.uint8 or enc.ndim != 3 or legal.ndim != 3:
        raise ValueError(f"enc, legal must be uint8[N, P, *], got {enc.dtype}{enc.shape}, {legal.dtype}{legal.shape}")
    if enc.shape[:2] != legal.shape[:2]:
        raise ValueError(f"enc {enc.shape} and legal {legal.shape} disagree on states and seats")
    n = enc.shape[0]
    buf = np.concatenate((enc.reshape(n, -1), legal.reshape(n, -1)), axis=1)
    return _row_hashes(buf, 8).view("<u8")[:, 0]


def section_digests(enc: np.ndarray, config: GameConfig) -> np.ndarray:
    """uint16[N, 5]: a 16-bit digest of each encoding section of each state (see :data:`SECTION_DIGEST_SPEC`)."""
    enc = np.asarray(enc)
    n = enc.shape[0]
    out = np.empty((n, len(SECTIONS)), dtype="<u2")
    a = 0
    for k, name in enumerate(SECTIONS):
        b = a + config.hle_sizes[name]
        out[:, k] = _row_hashes(enc[:, :, a:b].reshape(n, -1), 2).view("<u2")[:, 0]
        a = b
    return out


def legal_bit_sets(legal_cur: np.ndarray) -> np.ndarray:
    """uint64[N]: bit u set iff ``legal_cur[n, u]`` (uint8[N, num_moves], num_moves <= 64)."""
    m = legal_cur.shape[1]
    weights = np.left_shift(np.uint64(1), np.arange(m, dtype=np.uint64))
    return (legal_cur.astype(np.uint64) * weights).sum(axis=1, dtype=np.uint64)


def _row_hashes(rows: np.ndarray, nbytes: int) -> np.ndarray:
    """uint8[N, nbytes]: the first ``nbytes`` of the SHA-256 of each row's bytes (one hashlib call per row)."""
    rows = np.ascontiguousarray(rows, dtype=np.uint8)
    n, width = rows.shape
    view = memoryview(rows.reshape(-1))
    out = b"".join(hashlib.sha256(view[i * width : (i + 1) * width]).digest()[:nbytes] for i in range(n))
    return np.frombuffer(out, dtype=np.uint8).reshape(n, nbytes).copy()


# ---------------------------------------------------------------------------------------------------- generation
def plan_games(seed: int, players: int, games, policies=POLICIES) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(decks int8[n, 50], policy codes int8[n], policy seeds uint64[n]) of games ``games`` (indices k, or a count
    n for 0..n-1) of player count ``players``.

    Game k's generator is ``numpy.random.default_rng([seed, players, k])``: one permutation of the sorted 50-card
    deck, then one policy seed ``integers(0, 2**63, dtype=uint64)``; it plays ``policies[k % len(policies)]``. So
    every game can be planned (and played) on its own."""
    ks = np.arange(games) if np.isscalar(games) else np.asarray(games, dtype=np.int64)
    full = np.repeat(np.arange(NUM_CARD_TYPES), np.tile(COPIES_PER_RANK, 5)).astype(np.int8)
    decks = np.zeros((len(ks), 50), dtype=np.int8)
    seeds = np.zeros(len(ks), dtype=np.uint64)
    for i, k in enumerate(ks):
        rng = np.random.default_rng([int(seed), int(players), int(k)])
        decks[i] = rng.permutation(full)
        seeds[i] = rng.integers(0, 2**63, dtype=np.uint64)
    codes = np.array([POLICIES.index(p) for p in policies], dtype=np.int8)[ks % len(policies)]
    return decks, codes, seeds


@dataclass
class PlayedGames:
    """Games of one player count played by HLE (what :func:`play_hle` returns); ``moves[g]`` and the per-state
    lists of game ``g`` run from its initial to its terminal state."""

    config: GameConfig
    moves: list[list[int]]
    digests: list[list[int]]
    section_digests: list[list[np.ndarray]]
    legal_bits: list[list[int]]
    cur: list[list[int]]
    score: list[list[int]]
    status: list[list[int]]


def play_hle(config: GameConfig, decks: np.ndarray, policy_codes: np.ndarray, policy_seeds: np.ndarray) -> PlayedGames:
    """Play one game per deck in HLE, moves chosen by :func:`~lh_bench.suite.verify.choose_moves` from HLE's state
    and legal moves, and record every state's digests and plain fields from HLE. Needs HLE installed."""
    from .hle_oracle import HleOracle

    B = len(decks)
    P, M, A = config.players, config.num_moves, config.num_actions
    oracle = HleOracle(config)
    games = [oracle.new_game(d) for d in decks]
    view = allocate_state(B)  # the policy's input, filled from HLE
    view.status[:] = RUNNING
    masks = np.zeros((B, P, A), dtype=np.uint8)
    rng = np.asarray(policy_seeds, dtype=np.uint64).copy()
    codes = np.asarray(policy_codes, dtype=np.int8)
    chosen = np.zeros(B, dtype=np.int64)
    lists: list[np.ndarray | None] = [None] * B
    rec = PlayedGames(config, *([[] for _ in range(B)] for _ in range(7)))
    enc = np.zeros((B, P, config.hle_dim), dtype=np.uint8)
    legal = np.zeros((B, P, M), dtype=np.uint8)

    def observe(idx: np.ndarray) -> None:
        for g in idx:
            h = games[g]
            h.encode_all(enc[g])
            legal[g] = 0
            masks[g] = 0
            status, cur = h.status(), h.cur_player()
            if status == RUNNING:
                lst = h.legal_moves()
                legal[g, cur, lst] = 1
                masks[g, cur, lst] = 1
                lists[g] = lst
                view.hand[g] = -1
                for p, hand in enumerate(h.hands()):
                    view.hand[g, p, : len(hand)] = hand
                    view.hand_len[g, p] = len(hand)
                view.fireworks[g] = h.fireworks()
                view.discards[g] = h.discard_counts()
                view.info[g] = h.info_tokens()
            view.status[g], view.cur[g] = status, cur
            rec.cur[g].append(cur)
            rec.score[g].append(h.score())
            rec.status[g].append(status)
        dig = state_digests(enc[idx], legal[idx])
        sec = section_digests(enc[idx], config)
        bits = legal_bit_sets(legal[idx, view.cur[idx].astype(np.int64)])
        for row, g in enumerate(idx):
            rec.digests[g].append(int(dig[row]))
            rec.section_digests[g].append(sec[row])
            rec.legal_bits[g].append(int(bits[row]))

    observe(np.arange(B))
    while True:
        idx = np.flatnonzero(view.status == RUNNING)
        if len(idx) == 0:
            break
        choose_moves(view, config.kernel_args(), masks, codes, rng, chosen)
        for g in idx:
            games[g].apply(int(chosen[g]), legal=lists[g])
            rec.moves[g].append(int(chosen[g]))
        observe(idx)
        for g in idx:
            if view.status[g] != RUNNING:
                games[g].close()
    oracle.close()
    return rec


def generate(
    seed: int = DEFAULT_SEED,
    games_per_players: int = DEFAULT_GAMES_PER_PLAYERS,
    players=DEFAULT_PLAYERS,
    policies=POLICIES,
    command: str = "",
) -> tuple[dict[str, np.ndarray], dict]:
    """Play the golden games in HLE: (arrays as in :data:`ARRAYS`, header). Needs HLE installed."""
    from .hle_oracle import load_pyhanabi

    load_pyhanabi()
    players = tuple(int(p) for p in players)
    policies = tuple(policies)
    parts: dict[str, list] = {k: [] for k in ARRAYS}
    for P in players:
        decks, codes, seeds = plan_games(seed, P, games_per_players, policies)
        rec = play_hle(GameConfig(players=P), decks, codes, seeds)
        parts["players"].append(np.full(len(decks), P, dtype=np.int8))
        parts["policy"].append(codes)
        parts["policy_seed"].append(seeds)
        parts["decks"].append(decks)
        for g in range(len(decks)):
            parts["moves"].append(np.array(rec.moves[g], dtype=np.int8))
            parts["digests"].append(np.array(rec.digests[g], dtype=np.uint64))
            parts["section_digests"].append(np.array(rec.section_digests[g], dtype=np.uint16))
            parts["legal_bits"].append(np.array(rec.legal_bits[g], dtype=np.uint64))
            parts["state_cur"].append(np.array(rec.cur[g], dtype=np.int8))
            parts["state_score"].append(np.array(rec.score[g], dtype=np.int8))
            parts["state_status"].append(np.array(rec.status[g], dtype=np.int8))
    arrays = {
        "players": np.concatenate(parts["players"]),
        "policy": np.concatenate(parts["policy"]).astype(np.int8),
        "policy_seed": np.concatenate(parts["policy_seed"]).astype(np.uint64),
        "decks": np.concatenate(parts["decks"]).astype(np.int8),
    }
    n_moves = np.array([len(m) for m in parts["moves"]], dtype=np.int64)
    arrays["move_offsets"] = np.concatenate(([0], np.cumsum(n_moves))).astype(np.int64)
    arrays["moves"] = np.concatenate(parts["moves"]).astype(np.int8)
    arrays["state_offsets"] = arrays["move_offsets"] + np.arange(len(n_moves) + 1, dtype=np.int64)
    for k in ("digests", "section_digests", "legal_bits", "state_cur", "state_score", "state_status"):
        arrays[k] = np.concatenate(parts[k]).astype(ARRAYS[k][0])
    last = arrays["state_offsets"][1:] - 1
    arrays["scores"] = arrays["state_score"][last].copy()
    arrays["statuses"] = arrays["state_status"][last].copy()
    header = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "source": "HLE (hanabi-learning-environment) replaying each deck with explicit chance deals",
        "hle_version": metadata.version("hanabi-learning-environment"),
        "numpy_version": np.__version__,
        "seed": int(seed),
        "games_per_players": int(games_per_players),
        "players": list(players),
        "policies": list(POLICIES),
        "policies_used": list(policies),
        "command": command,
        "plan": (
            "game k of player count P: rng = numpy.random.default_rng([seed, P, k]); deck = rng.permutation() of the "
            "sorted 50-card deck (card ids colour*5 + rank); policy seed = rng.integers(0, 2**63, dtype=uint64); "
            "policy = policies_used[k % len(policies_used)]; games are stored by P, then k"
        ),
        "rules": {
            "colors": 5,
            "ranks": 5,
            "hand_size": "5 for 2-3 players, 4 for 4-5",
            "max_info_tokens": 8,
            "max_life_tokens": 3,
            "bomb_score": "zero",
            "max_moves": 0,
        },
        "status_codes": dict(enumerate(STATUS_NAMES[:4])),
        "digest": DIGEST_SPEC,
        "section_digest": SECTION_DIGEST_SPEC,
        "arrays": {k: {"dtype": d, "per": per, "doc": doc} for k, (d, per, doc) in ARRAYS.items()},
        "games": len(n_moves),
        "states": len(arrays["digests"]),
    }
    return arrays, header


def save(path, arrays: dict[str, np.ndarray], header: dict) -> None:
    """Write ``arrays`` and the JSON ``header`` (key ``header``, a unicode scalar) to one compressed ``.npz``."""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:
        np.savez_compressed(f, header=np.array(json.dumps(header, indent=1, sort_keys=True)), **arrays)


# ---------------------------------------------------------------------------------------------------- loading
@dataclass
class GoldenGames:
    """A loaded golden-games file: the JSON ``header`` and the arrays of :data:`ARRAYS` (attribute per array)."""

    header: dict
    arrays: dict[str, np.ndarray]

    def __getattr__(self, name):
        arrays = self.__dict__.get("arrays", {})
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    @property
    def num_games(self) -> int:
        return len(self.arrays["players"])

    def n_moves(self) -> np.ndarray:
        return np.diff(self.arrays["move_offsets"])

    def policy_name(self, g: int) -> str:
        return self.header["policies"][int(self.arrays["policy"][g])]


def load_golden(path) -> GoldenGames:
    """Read and check a file written by :func:`save` (no pickles); raises :class:`GoldenFormatError`."""
    with np.load(path, allow_pickle=False) as z:
        if "header" not in z.files:
            raise GoldenFormatError(f"{path}: no header")
        header = json.loads(str(z["header"]))
        arrays = {k: z[k] for k in z.files if k != "header"}
    if header.get("format") != FORMAT or header.get("format_version") != FORMAT_VERSION:
        raise GoldenFormatError(
            f"{path}: format {header.get('format')!r} version {header.get('format_version')!r}, "
            f"expected {FORMAT!r} version {FORMAT_VERSION}"
        )
    if header.get("digest") != DIGEST_SPEC or header.get("section_digest") != SECTION_DIGEST_SPEC:
        raise GoldenFormatError(f"{path}: the digests were made another way than this module computes them")
    missing = sorted(set(ARRAYS) - set(arrays))
    extra = sorted(set(arrays) - set(ARRAYS))
    if missing or extra:
        raise GoldenFormatError(f"{path}: arrays missing {missing}, unexpected {extra}")
    for k, (dtype, _, _) in ARRAYS.items():
        if arrays[k].dtype != np.dtype(dtype):
            raise GoldenFormatError(f"{path}: {k} has dtype {arrays[k].dtype}, expected {dtype}")
    G = len(arrays["players"])
    mo, so = arrays["move_offsets"], arrays["state_offsets"]
    n_states = len(arrays["digests"])
    shapes = {
        "policy": (G,), "policy_seed": (G,), "decks": (G, 50), "move_offsets": (G + 1,), "state_offsets": (G + 1,),
        "scores": (G,), "statuses": (G,), "moves": (int(mo[-1]) if len(mo) else 0,), "digests": (n_states,),
        "section_digests": (n_states, len(SECTIONS)), "legal_bits": (n_states,), "state_cur": (n_states,),
        "state_score": (n_states,), "state_status": (n_states,),
    }  # fmt: skip
    for k, shape in shapes.items():
        if arrays[k].shape != shape:
            raise GoldenFormatError(f"{path}: {k} has shape {arrays[k].shape}, expected {shape}")
    if mo[0] != 0 or (np.diff(mo) < 1).any() or not np.array_equal(so, mo + np.arange(G + 1)) or so[-1] != n_states:
        raise GoldenFormatError(f"{path}: move/state offsets are inconsistent (every game has moves + 1 states)")
    if G != header.get("games") or n_states != header.get("states"):
        raise GoldenFormatError(f"{path}: header says {header.get('games')} games / {header.get('states')} states")
    return GoldenGames(header, arrays)


# ---------------------------------------------------------------------------------------------------- replay
@dataclass
class GoldenMismatch:
    """The first state of one stored game where our engine differs from what HLE recorded.

    ``game``: index in the file; ``step``: player moves made (0 = initial state); ``move``: the uid that led to
    the state (None at step 0); ``fields``: what differed (``digest``, ``encoding``, ``legal_moves``, ``cur_player``,
    ``score``, ``status``, ``illegal_move``, ``final``); ``details``: one line per finding."""

    game: int
    players: int
    policy: str
    step: int
    move: int | None
    fields: list[str]
    details: list[str]
    render: str = ""

    def report(self) -> str:
        head = f"golden game {self.game} ({self.players} players, {self.policy}), step {self.step}"
        if self.move is not None:
            head += f" after move {self.move} ({move_name(GameConfig(players=self.players), self.move)})"
        lines = [head, "differs: " + ", ".join(self.fields)] + ["  " + d for d in self.details]
        if self.render:
            lines += ["our engine's state:", self.render]
        return "\n".join(lines)


@dataclass
class ReplayResult:
    """Outcome of :func:`replay_engine`; ``edge_cases`` counts the verifier's edge cases
    (:data:`lh_bench.suite.verify.EDGE_CASES`) over the states compared."""

    games: int = 0
    states: int = 0
    per_players: dict[int, dict[str, int]] = field(default_factory=dict)
    mismatches: list[GoldenMismatch] = field(default_factory=list)
    edge_cases: dict[str, int] = field(default_factory=lambda: dict.fromkeys(EDGE_CASES, 0))
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return not self.mismatches

    def report(self, limit: int = 5) -> str:
        lines = [f"{len(self.mismatches)} of {self.games} golden games differ from our engine"]
        for m in self.mismatches[:limit]:
            lines += ["", m.report()]
        if len(self.mismatches) > limit:
            lines.append(f"... and {len(self.mismatches) - limit} more")
        return "\n".join(lines)


def _uids(bits: int, m: int) -> list[int]:
    return [u for u in range(m) if (int(bits) >> u) & 1]


def replay_engine(golden: GoldenGames, games=None, tamper=None) -> ReplayResult:
    """Replay stored games in our engine (one batch per player count) and compare every state (module docstring).

    ``games``: optional indices into the file (default: all). ``tamper(players, step, enc, mask)``: test hook that
    may change our ``uint8[B, P, hle_dim]`` encodings or ``uint8[B, P, A]`` legal masks before they are digested.
    A game is compared up to its first differing state; the result holds one :class:`GoldenMismatch` per such game.
    """
    t0 = time.perf_counter()
    res = ReplayResult()
    chosen = np.arange(golden.num_games) if games is None else np.unique(np.asarray(games, dtype=np.int64))
    for P in sorted(set(golden.players[chosen].tolist())):
        idx = chosen[golden.players[chosen] == P]
        _replay_players(golden, int(P), idx, tamper, res)
    res.mismatches.sort(key=lambda m: m.game)
    res.seconds = time.perf_counter() - t0
    return res


def _replay_players(golden: GoldenGames, P: int, idx: np.ndarray, tamper, res: ReplayResult) -> None:
    config = GameConfig(players=P)
    M = config.num_moves
    B = len(idx)
    eng = HanabiEngine(config, B, parallel=False)
    eng.reset_decks(golden.decks[idx])
    n_moves = golden.n_moves()[idx]
    T = int(n_moves.max())
    starts = golden.move_offsets[idx]
    flat = np.minimum(starts[:, None] + np.arange(T)[None, :], len(golden.moves) - 1)
    moves = np.where(np.arange(T)[None, :] < n_moves[:, None], golden.moves[flat].astype(np.int64), -1)
    s0 = golden.state_offsets[idx]
    followed = np.ones(B, dtype=np.bool_)
    rows = np.arange(B)
    res.games += B
    stats = res.per_players.setdefault(P, {"games": 0, "states": 0})
    stats["games"] += B

    def fail(b: int, step: int, fields: list[str], details: list[str]) -> None:
        g = int(idx[b])
        move = int(moves[b, step - 1]) if step > 0 else None
        render = eng.render(b)
        res.mismatches.append(GoldenMismatch(g, P, golden.policy_name(g), step, move, fields, details, render))
        followed[b] = False

    mask = eng.legal_mask().copy()
    prev = None
    for t in range(T + 1):
        if t > 0:
            prev = copy_state(eng.state)
            live = followed & (t <= n_moves)
            running = eng.state.status == 0
            cur = eng.state.cur.astype(np.int64)
            mv = moves[:, t - 1]
            ok = mask[rows, cur, np.maximum(mv, 0)] == 1
            for b in np.flatnonzero(live & running & ~ok):
                fail(b, t, ["illegal_move"], [f"stored move {int(mv[b])} is illegal for seat {cur[b]} in our engine"])
            fallback = mask[rows, cur, :M].argmax(axis=1)  # any legal move keeps games we no longer follow going
            eng.step_current(np.where(live & running & ok, mv, fallback))
        enc = eng.encode_hle()
        mask = eng.legal_mask().copy()
        if tamper is not None:
            tamper(P, t, enc, mask)
        sel = np.flatnonzero(followed & (t <= n_moves))
        if len(sel) == 0:
            continue
        at = s0[sel] + t
        dig = state_digests(enc[sel], np.ascontiguousarray(mask[sel, :, :M]))
        s = eng.state
        cur_bad = s.cur[sel] != golden.state_cur[at]
        score_bad = s.score[sel] != golden.state_score[at]
        status_bad = s.status[sel] != golden.state_status[at]
        dig_bad = dig != golden.digests[at]
        stats["states"] += len(sel)
        res.states += len(sel)
        count_state_edges(res, config, s, sel, t)  # the verifier's edge-case counters, on the compared states
        if prev is not None:
            count_move_edges(res, config, prev, s, sel)
        for k in np.flatnonzero(dig_bad | cur_bad | score_bad | status_bad):
            b, a = int(sel[k]), int(at[k])
            fields, details = [], []
            if dig_bad[k]:
                fields.append("digest")
                details.append(f"state digest: ours {int(dig[k]):#018x}, HLE's {int(golden.digests[a]):#018x}")
                ours_sec = section_digests(enc[b : b + 1], config)[0]
                diff = [SECTIONS[j] for j in np.flatnonzero(ours_sec != golden.section_digests[a])]
                if diff:
                    fields.append("encoding")
                    details.append("encoding sections that differ (all seats): " + ", ".join(diff))
                ours_bits = int(legal_bit_sets(mask[b : b + 1, int(s.cur[b]), :M])[0])
                if golden.state_status[a] != 0 or s.status[b] != 0:
                    any_legal = mask[b, :, :M].any()
                    if any_legal:
                        fields.append("legal_moves")
                        details.append("our engine offers moves other than the no-op at a terminal state")
                elif ours_bits != int(golden.legal_bits[a]):
                    fields.append("legal_moves")
                    ours, theirs = set(_uids(ours_bits, M)), set(_uids(golden.legal_bits[a], M))
                    only_o = [f"{u} ({move_name(config, u)})" for u in sorted(ours - theirs)]
                    only_h = [f"{u} ({move_name(config, u)})" for u in sorted(theirs - ours)]
                    details.append(f"legal moves of seat {int(s.cur[b])}: only ours {only_o}, only HLE's {only_h}")
            if cur_bad[k]:
                fields.append("cur_player")
                details.append(f"seat on turn: ours {int(s.cur[b])}, HLE's {int(golden.state_cur[a])}")
            if score_bad[k]:
                fields.append("score")
                details.append(f"score: ours {int(s.score[b])}, HLE's {int(golden.state_score[a])}")
            if status_bad[k]:
                fields.append("status")
                details.append(
                    f"status: ours {STATUS_NAMES[int(s.status[b])]}, HLE's {STATUS_NAMES[int(golden.state_status[a])]}"
                )
            fail(b, t, fields, details)
    # final score and status of the games followed to their end
    for b in np.flatnonzero(followed):
        gi = int(idx[b])
        if eng.state.score[b] != golden.scores[gi] or eng.state.status[b] != golden.statuses[gi]:
            ours = f"{int(eng.state.score[b])} ({STATUS_NAMES[int(eng.state.status[b])]})"
            theirs = f"{int(golden.scores[gi])} ({STATUS_NAMES[int(golden.statuses[gi])]})"
            fail(b, int(n_moves[b]), ["final"], [f"final score and status: ours {ours}, HLE's {theirs}"])


# ---------------------------------------------------------------------------------------------------- CLI
def main(argv=None) -> int:
    """``python -m lh_bench.suite.golden --out tests/data/golden_games.npz``: play the golden games in HLE, write
    the file, then replay it in our engine (unless ``--no-check``) and print a summary. Exit 1 on a mismatch."""
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="python -m lh_bench.suite.golden", description=__doc__.splitlines()[0])
    parser.add_argument("--out", default=DEFAULT_OUT, help=f"output .npz (default {DEFAULT_OUT})")
    parser.add_argument("--seed", type=int, default=DEFAULT_SEED, help=f"generator seed (default {DEFAULT_SEED})")
    parser.add_argument(
        "--games-per-players",
        type=int,
        default=DEFAULT_GAMES_PER_PLAYERS,
        help=f"games for each player count (default {DEFAULT_GAMES_PER_PLAYERS})",
    )
    parser.add_argument("--players", type=int, nargs="+", default=list(DEFAULT_PLAYERS), help="player counts")
    parser.add_argument("--no-check", action="store_true", help="do not replay the new file in our engine")
    args = parser.parse_args(argv)
    if args.games_per_players < 1 or any(not 2 <= p <= 5 for p in args.players):
        parser.error("--games-per-players must be >= 1 and --players in 2..5")
    command = " ".join(["python -m lh_bench.suite.golden", *map(shlex.quote, argv)])
    t0 = time.perf_counter()
    arrays, header = generate(args.seed, args.games_per_players, args.players, command=command)
    save(args.out, arrays, header)
    gen_s = time.perf_counter() - t0
    golden = load_golden(args.out)
    size = Path(args.out).stat().st_size
    print(f"wrote {args.out}: {golden.num_games} games, {len(golden.digests)} states, {size} bytes, {gen_s:.1f}s")
    so = golden.state_offsets
    for P in sorted(set(golden.players.tolist())):
        sel = np.flatnonzero(golden.players == P)
        st = golden.statuses[sel]
        counts = " ".join(f"{STATUS_NAMES[c]}={int((st == c).sum())}" for c in (1, 2, 3))
        n_states = int((so[sel + 1] - so[sel]).sum())
        print(f"  {P}p: {len(sel)} games, {n_states} states, mean score {golden.scores[sel].mean():.2f}, {counts}")
    if args.no_check:
        return 0
    r = replay_engine(golden)
    print(f"replay in our engine: {r.games} games, {r.states} states, {len(r.mismatches)} mismatches, {r.seconds:.1f}s")
    if not r.ok:
        print(r.report())
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
