"""Lock-step differential check of the Numba engine against HLE (:mod:`lh_bench.suite.hle_oracle`).

:func:`verify_engine` plays ``games`` games, split evenly over the requested player counts (one batched
:class:`HanabiEngine` per count) and over scripted policies. HLE replays each game from the same deck (explicit deals)
and the same move uids. At EVERY state, the initial and the terminal one included, it compares:

* the canonical encoding of every observer (``uint8[P, hle_dim]``, bit-exact);
* the legal move set of the seat on turn, at non-terminal states. At a terminal state HLE's ``LegalMoves`` ignores
  the end of the game (it still lists the moves the rules allow), while our engine offers every seat only the no-op,
  so there the sets are not compared with HLE; instead our mask must be no-op-only for every seat. At every
  non-terminal state our mask must also give the seats not on turn only the no-op and the seat on turn no no-op;
* score, terminal flag, end-of-game status (HLE's codes mapped to ours) and the seat on turn.

A game stops being compared (and HLE stops being driven, so it cannot ``abort()`` on a move it considers illegal) at
its first mismatch; ``mismatches`` counts mismatching states, hence at most one per game. The run is deterministic
for a given ``seed``: decks and policy randomness come from ``numpy.random.default_rng([seed, players])``.

Policies (all peek at true cards where stated; they are test drivers, not agents):

* ``random``: uniform over legal moves (short games, bomb-outs, misplays).
* ``no_misplay``: uniform over legal moves minus plays of unplayable cards (peeks); games run to deck-out.
* ``greedy``: plays a playable card if it has one (peeks), else hints at random with probability 0.55 (always at max
  tokens), else discards a dead card, else a non-critical one, else any. Long games, 25s, 5s played at 8 tokens.

Edge cases (docs/rules-and-encodings.md#what-is-compared, and a few more) are counted; see :data:`EDGE_CASES`.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .engine import HanabiEngine
from .hle_oracle import HleOracle
from .kernels import splitmix64
from .render import render_game
from .rules import (
    COLOR_CHARS,
    COMPLETED_FIREWORKS,
    DECK_SIZE,
    MOVE_DISCARD,
    MOVE_PLAY,
    MOVE_REVEAL_COLOR,
    MOVE_REVEAL_RANK,
    OUT_OF_CARDS,
    OUT_OF_LIFE_TOKENS,
    STATUS_NAMES,
    GameConfig,
    card_name,
    move_name,
)
from .state import GameState, copy_state

POLICIES = ("random", "no_misplay", "greedy")
GREEDY_HINT_PROB = 0.55

EDGE_CASES = {
    "short_hand": "a state where some hand holds fewer than hand_size cards (deck ran out)",
    "discard_illegal": "a running state back at max info tokens after >= 1 move, where discards are illegal",
    "hint_illegal": "a running state at 0 info tokens, where hints are illegal",
    "five_at_max_info": "a 5 completing its stack at max info tokens: no token regained, last-action bit unset",
    "five_regain": "a 5 completing its stack below max info tokens: one token regained",
    "misplay": "a failed play: a life lost and the card added to the discard pile",
    "final_round": "a move made once the deck is empty (the final round of one turn per player)",
    "out_of_cards": "a game ended because the final round was over",
    "bomb_zero": "a game ended on the last life with fireworks > 0, so the score dropped to 0",
    "completed": "a game ended with all 25 cards played",
    "draw_at_end": "a game-ending play (bomb or 25th card) that still drew a replacement card",
    "terminal_self_view": "a terminal state compared from the last actor's own seat (last action by 'me')",
    "knowledge_shift": "a card left a hand from below a card carrying hint knowledge, which shifted down",
    "reveal_known": "a hint matching a card whose hinted value was already revealed (reveal bit set again)",
}


# ---------------------------------------------------------------------------------------------------- policies
@njit(cache=True)
def _rand_below(rng, g, n):
    x, z = splitmix64(rng[g])
    rng[g] = x
    return np.int64(z % np.uint64(n))


@njit(cache=True)
def _pick_flag(rng, g, flags, n_true):
    """Index of a uniformly chosen true entry of ``flags`` (``n_true`` of them, > 0)."""
    k = _rand_below(rng, g, n_true)
    for i in range(flags.shape[0]):
        if flags[i]:
            if k == 0:
                return i
            k -= 1
    return -1


@njit(cache=True)
def choose_moves(s, cfg, masks, policy, rng, out):
    """One move uid per game into ``out`` (int64[B]) for the seat on turn; finished games get the no-op.

    ``masks``: uint8[B, P, A] legal masks; ``policy``: int8[B] index into :data:`POLICIES`; ``rng``: uint64[B]
    SplitMix64 states (advanced in place)."""
    P, H, max_info = cfg[0], cfg[1], cfg[2]
    M = 2 * H + 10 * (P - 1)
    flags = np.zeros(M, dtype=np.bool_)
    for g in range(s.deck.shape[0]):
        if s.status[g] != 0:
            out[g] = M
            continue
        cur = s.cur[g]
        pol = policy[g]
        n = 0
        for a in range(M):
            flags[a] = masks[g, cur, a] != 0
            if flags[a]:
                n += 1
        if pol == 1:  # no misplays: drop plays of unplayable cards
            for i in range(s.hand_len[g, cur]):
                card = s.hand[g, cur, i]
                if flags[H + i] and s.fireworks[g, card // 5] != card % 5:
                    flags[H + i] = False
                    n -= 1
            if n == 0:
                for a in range(M):
                    flags[a] = masks[g, cur, a] != 0
                    n += flags[a]
        elif pol == 2:  # greedy
            choice = -1
            n_play = 0
            for a in range(M):
                flags[a] = False
            for i in range(s.hand_len[g, cur]):
                card = s.hand[g, cur, i]
                if s.fireworks[g, card // 5] == card % 5:
                    flags[H + i] = True
                    n_play += 1
            if n_play > 0:
                choice = _pick_flag(rng, g, flags, n_play)
            else:
                n_hint = 0
                for a in range(2 * H, M):
                    flags[a] = masks[g, cur, a] != 0
                    n_hint += flags[a]
                at_max = s.info[g] >= max_info
                if n_hint > 0 and (at_max or _rand_below(rng, g, 1000) < np.int64(GREEDY_HINT_PROB * 1000)):
                    choice = _pick_flag(rng, g, flags, n_hint)
                elif s.info[g] < max_info:
                    for a in range(M):
                        flags[a] = False
                    for level in range(3):  # 0 dead, 1 non-critical, 2 any
                        n_d = 0
                        for i in range(s.hand_len[g, cur]):
                            card = s.hand[g, cur, i]
                            c = card // 5
                            r = card % 5
                            copies = 3 if r == 0 else (1 if r == 4 else 2)
                            ok = level == 2
                            if level == 0:
                                ok = r < s.fireworks[g, c]
                            elif level == 1:
                                ok = s.discards[g, card] + 1 < copies
                            flags[i] = ok
                            n_d += ok
                        if n_d > 0:
                            choice = _pick_flag(rng, g, flags, n_d)
                            break
            if choice >= 0:
                out[g] = choice
                continue
            for a in range(M):
                flags[a] = masks[g, cur, a] != 0
            n = 0
            for a in range(M):
                n += flags[a]
        out[g] = _pick_flag(rng, g, flags, n)


# ---------------------------------------------------------------------------------------------------- bit names
def describe_hle_bit(config: GameConfig, bit: int) -> str:
    """Human-readable meaning of bit ``bit`` of the canonical encoding, e.g. ``'knowledge: seat +1 slot 2 plausible
    R3'`` (seats are relative to the observer)."""
    P, H = config.players, config.hand_size
    sizes = config.hle_sizes
    b = int(bit)
    if not 0 <= b < config.hle_dim:
        raise ValueError(f"bit {bit} outside 0..{config.hle_dim - 1}")
    if b < sizes["hands"]:
        if b < (P - 1) * H * 25:
            rel, rest = divmod(b, H * 25)
            slot, card = divmod(rest, 25)
            return f"hands: seat +{rel + 1} slot {slot} is {card_name(card)}"
        return f"hands: seat +{b - (P - 1) * H * 25} holds fewer than {H} cards"
    b -= sizes["hands"]
    if b < sizes["board"]:
        n_deck = DECK_SIZE - P * H
        if b < n_deck:
            return f"board: deck size > {b}"
        b -= n_deck
        if b < 25:
            return f"board: fireworks {COLOR_CHARS[b // 5]} top card {b % 5 + 1}"
        b -= 25
        if b < config.max_info_tokens:
            return f"board: info tokens > {b}"
        return f"board: life tokens > {b - config.max_info_tokens}"
    b -= sizes["board"]
    if b < sizes["discards"]:
        c, k = divmod(b, 10)
        starts = (0, 3, 5, 7, 9)
        r = max(i for i in range(5) if starts[i] <= k)
        return f"discards: {COLOR_CHARS[c]}{r + 1} discarded > {k - starts[r]}"
    b -= sizes["discards"]
    if b < sizes["last_action"]:
        parts = [
            ("actor seat +", P),
            ("move type ", 4),
            ("hint target seat +", P),
            ("hinted colour ", 5),
            ("hinted rank ", 5),
            ("reveal outcome slot ", H),
            ("played/discarded slot ", H),
            ("played/discarded card ", 25),
            ("play scored", 1),
            ("play regained an info token", 1),
        ]
        for name, size in parts:
            if b < size:
                if name == "move type ":
                    return "last action: move type " + ("play", "discard", "reveal colour", "reveal rank")[b]
                if name == "hinted colour ":
                    return f"last action: hinted colour {COLOR_CHARS[b]}"
                if name == "hinted rank ":
                    return f"last action: hinted rank {b + 1}"
                if name == "played/discarded card ":
                    return f"last action: played/discarded card {card_name(b)}"
                return "last action: " + name + (str(b) if size > 1 else "")
            b -= size
    b -= sizes["last_action"]
    rel, rest = divmod(b, H * 35)
    slot, k = divmod(rest, 35)
    where = f"knowledge: seat +{rel} slot {slot}"
    if k < 25:
        return f"{where} plausible {card_name(k)}"
    if k < 30:
        return f"{where} colour revealed {COLOR_CHARS[k - 25]}"
    return f"{where} rank revealed {k - 29}"


# ---------------------------------------------------------------------------------------------------- results
@dataclass
class Mismatch:
    """The first difference found in one game.

    ``step``: player moves made when the state was reached (0 = initial state); ``move``: the uid that led to it
    (None at step 0); ``fields``: every field that differed (``encoding``, ``legal_moves``, ``noop``, ``score``,
    ``terminal``, ``status``, ``cur_player``); ``details``: one line per field."""

    players: int
    game: int
    step: int
    move: int | None
    move_name: str | None
    policy: str
    fields: list[str]
    details: list[str]
    observer: int | None = None
    bit: int | None = None
    section: str | None = None
    render_before: str | None = None
    render_after: str = ""
    hle_text: str = ""

    def report(self) -> str:
        """Multi-line description: where, the move, what differed, and our state before and after the move."""
        head = f"first mismatch: {self.players}p game {self.game} ({self.policy}), step {self.step}"
        lines = [head]
        if self.move is not None:
            lines.append(f"move: {self.move} ({self.move_name})")
        lines.append("differs: " + ", ".join(self.fields))
        lines += ["  " + d for d in self.details]
        if self.render_before is not None:
            lines += ["state before the move (our engine):", self.render_before]
        lines += ["state after (our engine):", self.render_after]
        if self.hle_text:
            lines += ["state after (HLE):", self.hle_text]
        return "\n".join(lines)


@dataclass
class VerifyResult:
    """Outcome of :func:`verify_engine`."""

    games: int
    players: tuple[int, ...]
    policies: tuple[str, ...]
    seed: int
    states: int = 0
    observations: int = 0
    mismatches: int = 0
    first_mismatch: Mismatch | None = None
    edge_cases: dict[str, int] = field(default_factory=lambda: dict.fromkeys(EDGE_CASES, 0))
    per_players: dict[int, dict[str, int]] = field(default_factory=dict)
    per_policy: dict[str, dict[str, float]] = field(default_factory=dict)
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.mismatches == 0

    @property
    def states_per_s(self) -> float:
        return self.states / self.seconds if self.seconds > 0 else 0.0

    def missing_edge_cases(self) -> list[str]:
        return [k for k, v in self.edge_cases.items() if v == 0]

    def summary_line(self) -> str:
        """One line: verdict, games per player count, states, mismatches, edge-case counts, speed."""
        per = " ".join(f"{p}p:{d['games']}" for p, d in sorted(self.per_players.items()))
        edges = " ".join(f"{k}={v}" for k, v in self.edge_cases.items())
        verdict = "OK" if self.ok else "FAIL"
        return (
            f"verify engine {verdict}: games={self.games} ({per}) states={self.states} "
            f"observations={self.observations} mismatches={self.mismatches} | {edges} | "
            f"{self.seconds:.1f}s, {self.states_per_s:.0f} states/s"
        )

    def to_dict(self) -> dict:
        return {
            "games": self.games,
            "players": list(self.players),
            "policies": list(self.policies),
            "seed": self.seed,
            "states": self.states,
            "observations": self.observations,
            "mismatches": self.mismatches,
            "first_mismatch": None if self.first_mismatch is None else self.first_mismatch.__dict__,
            "edge_cases": dict(self.edge_cases),
            "per_players": {str(k): v for k, v in self.per_players.items()},
            "per_policy": self.per_policy,
            "seconds": self.seconds,
        }


# ---------------------------------------------------------------------------------------------------- driver
TamperState = Callable[[int, GameState | None, GameState, GameConfig], None]
TamperEncoding = Callable[[int, np.ndarray, GameConfig], None]


def _normalise_players(players) -> tuple[int, ...]:
    if players is None:
        return (2, 3, 4, 5)
    if isinstance(players, (int, np.integer)):
        players = (int(players),)
    out = tuple(int(p) for p in players)
    if not out or any(not 2 <= p <= 5 for p in out):
        raise ValueError(f"players must be in 2..5, got {players!r}")
    return out


def verify_engine(
    games: int,
    players: int | Sequence[int] | None = None,
    seed: int = 0,
    policies: Sequence[str] = POLICIES,
    *,
    tamper_state: TamperState | None = None,
    tamper_encoding: TamperEncoding | None = None,
) -> VerifyResult:
    """Play ``games`` games in lock-step in our engine and in HLE and compare every state (see module docstring).

    ``players``: None (2..5), one count or a sequence; games are split evenly over them (earlier counts get the
    remainder) and, within a count, round-robin over ``policies`` (names from :data:`POLICIES`).
    ``tamper_state(step, prev, state, config)`` / ``tamper_encoding(step, enc, config)``: test hooks that may
    corrupt our state right after a step (``prev`` is None at step 0) or our ``uint8[B, P, dim]`` encodings before
    the comparison, to show that the comparison catches differences.
    Raises ``HleUnavailableError`` if HLE is not installed and ``ValueError`` on bad arguments."""
    games = int(games)
    if games < 1:
        raise ValueError(f"games must be >= 1, got {games}")
    player_counts = _normalise_players(players)
    policies = tuple(policies)
    unknown = [p for p in policies if p not in POLICIES]
    if not policies or unknown:
        raise ValueError(f"unknown policies {unknown}; choose from {POLICIES}")
    res = VerifyResult(games=games, players=player_counts, policies=policies, seed=int(seed))
    for name in policies:
        res.per_policy[name] = {"games": 0, "states": 0, "score_sum": 0.0}
    t0 = time.perf_counter()
    base, extra = divmod(games, len(player_counts))
    for k, P in enumerate(player_counts):
        n = base + (1 if k < extra else 0)
        if n > 0:
            _verify_players(res, P, n, int(seed), policies, tamper_state, tamper_encoding)
    res.seconds = time.perf_counter() - t0
    for d in res.per_policy.values():
        d["mean_score"] = d.pop("score_sum") / d["games"] if d["games"] else 0.0
    return res


def _verify_players(res, P, B, seed, policies, tamper_state, tamper_encoding) -> None:
    config = GameConfig(players=P)
    M, D = config.num_moves, config.hle_dim
    rng = np.random.default_rng([seed, P])
    deck_seeds = rng.integers(0, 2**63, size=B, dtype=np.uint64)
    policy_rng = rng.integers(0, 2**63, size=B, dtype=np.uint64)
    policy_ids = (np.arange(B) % len(policies)).astype(np.int8)
    policy_codes = np.array([POLICIES.index(p) for p in policies], dtype=np.int8)[policy_ids]

    eng = HanabiEngine(config, B, parallel=False)
    eng.reset(deck_seeds)
    oracle = HleOracle(config)
    hle = [oracle.new_game(eng.state.deck[g]) for g in range(B)]
    hle_enc = np.zeros((B, P, D), dtype=np.uint8)
    hle_legal = np.zeros((B, M), dtype=np.uint8)
    hle_lists: list[np.ndarray | None] = [None] * B
    hle_score = np.zeros(B, dtype=np.int64)
    hle_status = np.zeros(B, dtype=np.int64)
    hle_cur = np.zeros(B, dtype=np.int64)
    diverged = np.zeros(B, dtype=np.bool_)
    moves = np.zeros(B, dtype=np.int64)
    res.per_players[P] = {"games": B, "states": 0}

    def compare(step: int, idx: np.ndarray, prev: GameState | None) -> None:
        s = eng.state
        if tamper_state is not None:
            tamper_state(step, prev, s, config)
        enc = eng.encode_hle()
        if tamper_encoding is not None:
            tamper_encoding(step, enc, config)
        mask = eng.legal_mask()
        for g in idx:
            h = hle[g]
            h.encode_all(hle_enc[g])
            hle_score[g] = h.score()
            hle_status[g] = h.hle_status()
            hle_cur[g] = h.cur_player()
            hle_legal[g] = 0
            if hle_status[g] == 0:
                lst = h.legal_moves()
                hle_legal[g, lst] = 1
                hle_lists[g] = lst
        hs = np.array([0, OUT_OF_LIFE_TOKENS, OUT_OF_CARDS, COMPLETED_FIREWORKS])[hle_status[idx]]
        ours_term = s.status[idx] != 0
        hle_term = hs != 0
        enc_bad = (enc[idx] != hle_enc[idx]).any(axis=(1, 2))
        cur = s.cur[idx].astype(np.int64)
        own = mask[idx, cur, :M]
        legal_bad = ~ours_term & ~hle_term & (own != hle_legal[idx]).any(axis=1)
        noop = np.zeros((len(idx), P, config.num_actions), dtype=np.uint8)
        noop[:, :, M] = 1
        expect = noop.copy()
        run_rows = np.flatnonzero(~ours_term)
        expect[run_rows, cur[run_rows], M] = 0
        expect[run_rows, cur[run_rows], :M] = own[run_rows]
        noop_bad = (mask[idx] != expect).any(axis=(1, 2))
        score_bad = s.score[idx] != hle_score[idx]
        term_bad = ours_term != hle_term
        status_bad = s.status[idx] != hs
        cur_bad = cur != hle_cur[idx]
        bad = enc_bad | legal_bad | noop_bad | score_bad | term_bad | status_bad | cur_bad
        n_states = len(idx)
        res.states += n_states
        res.observations += n_states * P
        res.per_players[P]["states"] += n_states
        for k, name in enumerate(policies):
            res.per_policy[name]["states"] += int((policy_ids[idx] == k).sum())
        count_state_edges(res, config, s, idx, step)
        if prev is not None:
            count_move_edges(res, config, prev, s, idx)
        for row in np.flatnonzero(bad):
            g = int(idx[row])
            diverged[g] = True
            res.mismatches += 1
            if res.first_mismatch is None:
                res.first_mismatch = _describe(
                    config, g, step, prev, s, enc, mask, hle[g], hle_enc[g], hle_legal[g], policies[policy_ids[g]],
                    int(moves[g]) if prev is not None else None,
                    dict(
                        encoding=enc_bad[row], legal_moves=legal_bad[row], noop=noop_bad[row],
                        score=score_bad[row], terminal=term_bad[row], status=status_bad[row], cur_player=cur_bad[row],
                    ),
                    int(hle_score[g]), int(hs[row]), int(hle_cur[g]),
                )  # fmt: skip
        for row in np.flatnonzero(ours_term | bad):
            g = int(idx[row])
            if not bad[row]:
                name = policies[policy_ids[g]]
                res.per_policy[name]["games"] += 1
                res.per_policy[name]["score_sum"] += float(s.score[g])
            hle[g].close()

    compare(0, np.arange(B), None)
    masks = eng.legal_mask()
    step = 0
    while True:
        live = (eng.state.status == 0) & ~diverged
        idx = np.flatnonzero(live)
        if len(idx) == 0:
            break
        step += 1
        choose_moves(eng.state, eng.cfg, masks, policy_codes, policy_rng, moves)
        prev = copy_state(eng.state)
        eng.step_current(moves)
        for g in idx:
            hle[g].apply(int(moves[g]), legal=hle_lists[g])
        compare(step, idx, prev)
        masks = eng.legal_mask()
    oracle.close()


def count_state_edges(res, config, s, idx, step) -> None:
    """Add the state-level edge cases (:data:`EDGE_CASES`) of games ``idx`` of state ``s`` at ``step`` to
    ``res.edge_cases``."""
    e = res.edge_cases
    P, H, max_info = config.players, config.hand_size, config.max_info_tokens
    running = s.status[idx] == 0
    e["short_hand"] += int((s.hand_len[idx, :P] < H).any(axis=1).sum())
    if step > 0:
        e["discard_illegal"] += int((running & (s.info[idx] == max_info)).sum())
    e["hint_illegal"] += int((running & (s.info[idx] == 0)).sum())
    term = ~running
    st = s.status[idx]
    fw = s.fireworks[idx].sum(axis=1)
    e["out_of_cards"] += int((st == OUT_OF_CARDS).sum())
    e["bomb_zero"] += int(((st == OUT_OF_LIFE_TOKENS) & (fw > 0)).sum())
    e["completed"] += int((st == COMPLETED_FIREWORKS).sum())
    e["terminal_self_view"] += int((term & (s.la_player[idx] >= 0)).sum())


def count_move_edges(res, config, prev, s, idx) -> None:
    """Add the edge cases of the move that led from state ``prev`` to ``s`` in games ``idx`` to
    ``res.edge_cases``."""
    e = res.edge_cases
    P, max_info = config.players, config.max_info_tokens
    t = s.la_type[idx]
    scored = s.la_scored[idx] != 0
    card = s.la_card[idx].astype(np.int64)
    is_play = t == MOVE_PLAY
    five = is_play & scored & (card % 5 == 4)
    e["five_at_max_info"] += int((five & (prev.info[idx] == max_info)).sum())
    e["five_regain"] += int((five & (prev.info[idx] < max_info)).sum())
    e["misplay"] += int((is_play & ~scored).sum())
    e["final_round"] += int((prev.deck_pos[idx] >= DECK_SIZE).sum())
    leaves = is_play | (t == MOVE_DISCARD)
    e["draw_at_end"] += int((leaves & (s.status[idx] != 0) & (prev.deck_pos[idx] < DECK_SIZE)).sum())
    actor = prev.cur[idx].astype(np.int64)
    slot = np.arange(5)
    li = s.la_index[idx].astype(np.int64)
    plen = prev.hand_len[idx, actor].astype(np.int64)
    above = (slot[None, :] > li[:, None]) & (slot[None, :] < plen[:, None])
    known = (prev.col_plaus[idx, actor] != 31) | (prev.rank_plaus[idx, actor] != 31)
    e["knowledge_shift"] += int((leaves & (above & known).any(axis=1)).sum())
    target = (actor + s.la_target[idx].astype(np.int64)) % P
    matched = ((s.la_reveal[idx].astype(np.int64)[:, None] >> slot[None, :]) & 1) != 0
    col_known = prev.col_hint[idx, target] == s.la_color[idx][:, None]
    rank_known = prev.rank_hint[idx, target] == s.la_rank[idx][:, None]
    again = ((t == MOVE_REVEAL_COLOR)[:, None] & col_known) | ((t == MOVE_REVEAL_RANK)[:, None] & rank_known)
    e["reveal_known"] += int((matched & again).any(axis=1).sum())


def _describe(
    config, g, step, prev, s, enc, mask, h, h_enc, h_legal, policy, move, flags, h_score, h_status, h_cur
) -> Mismatch:
    P, M = config.players, config.num_moves
    fields = [k for k, v in flags.items() if v]
    details = []
    observer = bit = section = None
    if flags["encoding"]:
        diff = np.argwhere(enc[g] != h_enc)
        observer, bit = int(diff[0, 0]), int(diff[0, 1])
        section = describe_hle_bit(config, bit)
        details.append(
            f"encoding: {len(diff)} bit(s) differ; first: observer seat {observer}, bit {bit} ({section}): "
            f"ours {int(enc[g, observer, bit])}, HLE {int(h_enc[observer, bit])}"
        )
    cur = int(s.cur[g])
    if flags["legal_moves"]:
        ours = set(np.flatnonzero(mask[g, cur, :M]).tolist())
        theirs = set(np.flatnonzero(h_legal).tolist())
        only_ours = [f"{u} ({move_name(config, u)})" for u in sorted(ours - theirs)]
        only_hle = [f"{u} ({move_name(config, u)})" for u in sorted(theirs - ours)]
        details.append(f"legal moves of seat {cur}: only ours {only_ours}, only HLE {only_hle}")
    if flags["noop"]:
        details.append("our legal mask breaks the no-op contract (seats not on turn / finished game: only the no-op)")
    if flags["score"]:
        details.append(f"score: ours {int(s.score[g])}, HLE {h_score}")
    if flags["terminal"] or flags["status"]:
        details.append(f"status: ours {STATUS_NAMES[int(s.status[g])]}, HLE {STATUS_NAMES[h_status]}")
    if flags["cur_player"]:
        details.append(f"seat on turn: ours {cur}, HLE {h_cur}")
    return Mismatch(
        players=P,
        game=g,
        step=step,
        move=move,
        move_name=None if move is None else move_name(config, move),
        policy=policy,
        fields=fields,
        details=details,
        observer=observer,
        bit=bit,
        section=section,
        render_before=None if prev is None else render_game(prev, g, config),
        render_after=render_game(s, g, config),
        hle_text=h.to_string(),
    )
