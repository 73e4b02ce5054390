"""Differential oracle: DeepMind's Hanabi Learning Environment (HLE 0.0.4) replaying a given deck and moves.

HLE has no pre-shuffled deck; each deal samples a card type from its own generator. To replay *our* deck order we
feed HLE explicit chance moves: a raw ``HanabiMove{int32 type = kDeal (5); int8 card_index = -1, target_offset = -1,
color, rank}`` passed to ``StateApplyMove`` while HLE's current player is the chance player (-1). HLE deals it to
``PlayerToDeal()`` (the lowest seat with a short hand), which is the same seat our engine refills. This relies on
HLE 0.0.4's C++ ABI on x86-64; :class:`HleOracle` checks the raw move with ``MoveType``/``MoveColor``/``MoveRank``
before using it.

HLE is imported lazily (:func:`load_pyhanabi`); if it is missing, :class:`HleUnavailableError` says how to install it.

Usage::

    oracle = HleOracle(GameConfig(players=3))
    game = oracle.new_game(deck)          # deck: int8[50] card ids (colour*5 + rank) in deal order
    game.legal_moves()                    # int64[n] sorted move uids of the seat on turn
    game.encode_all(out)                  # out: uint8[P, hle_dim], row p = seat p's canonical encoding
    game.apply(uid)                       # the move, then every chance deal it calls for
    game.score(), game.is_terminal(), game.status(), game.cur_player()
    game.close()

Important: HLE ``abort()``s the process on an illegal move, so :meth:`HleGame.apply` refuses (``ValueError``) any uid
not in :meth:`HleGame.legal_moves` and any move on a finished game.
"""

from __future__ import annotations

import numpy as np

from .rules import COMPLETED_FIREWORKS, NUM_CARD_TYPES, OUT_OF_CARDS, OUT_OF_LIFE_TOKENS, RUNNING, GameConfig

INSTALL_HINT = "CMAKE_POLICY_VERSION_MINIMUM=3.5 pip install hanabi-learning-environment==0.0.4"
CHANCE_PLAYER_ID = -1
K_DEAL = 5  # HanabiMove::kDeal
OBS_CARD_KNOWLEDGE = 1  # HanabiGame::kCardKnowledge

# HLE's EndOfGameType (NOT_FINISHED, OUT_OF_LIFE_TOKENS, OUT_OF_CARDS, COMPLETED_FIREWORKS) -> rules.* codes
HLE_STATUS_TO_OURS = (RUNNING, OUT_OF_LIFE_TOKENS, OUT_OF_CARDS, COMPLETED_FIREWORKS)


class HleUnavailableError(ImportError):
    """HLE (``hanabi_learning_environment``) is not installed or its C library did not load."""


_PYHANABI = None


def load_pyhanabi():
    """Import ``hanabi_learning_environment.pyhanabi`` (once) and check that its cffi library is loaded."""
    global _PYHANABI
    if _PYHANABI is not None:
        return _PYHANABI
    try:
        from hanabi_learning_environment import pyhanabi
    except ImportError as exc:
        raise HleUnavailableError(
            f"the HLE oracle needs hanabi-learning-environment 0.0.4 ({exc}); install it with: {INSTALL_HINT}"
        ) from exc
    if not (pyhanabi.cdef_loaded() and pyhanabi.lib_loaded()):
        raise HleUnavailableError(
            "hanabi_learning_environment is installed but its C library (libpyhanabi.so / pyhanabi.h) did not load; "
            f"reinstall it with: {INSTALL_HINT}"
        )
    _PYHANABI = pyhanabi
    return pyhanabi


def hle_available() -> bool:
    """Whether the HLE oracle can be used."""
    try:
        load_pyhanabi()
    except HleUnavailableError:
        return False
    return True


class HleOracle:
    """One HLE ``HanabiGame`` (rules of ``config``) from which replay games are created.

    Only HLE's own rules can be replayed: ``bomb_score="zero"`` and ``max_moves=0``.
    """

    def __init__(self, config: GameConfig):
        if config.bomb_score != "zero" or config.max_moves != 0:
            raise ValueError("HLE only implements bomb_score='zero' and no max_moves truncation")
        pyhanabi = load_pyhanabi()
        self.config = config
        self.ffi = pyhanabi.ffi
        self.lib = pyhanabi.lib
        self.players = config.players
        self.dim = config.hle_dim
        params = {
            "players": config.players,
            "colors": 5,
            "ranks": 5,
            "hand_size": config.hand_size,
            "max_information_tokens": config.max_info_tokens,
            "max_life_tokens": config.max_life_tokens,
            "observation_type": OBS_CARD_KNOWLEDGE,
            "seed": 0,  # never used: every deal is explicit
        }
        self._game_obj = pyhanabi.HanabiGame(params)  # keeps the C++ game alive
        self._game = self._game_obj.c_game
        self._encoder_obj = pyhanabi.ObservationEncoder(self._game_obj, pyhanabi.ObservationEncoderType.CANONICAL)
        self._encoder = self._encoder_obj._encoder
        lib = self.lib
        if lib.MaxMoves(self._game) != config.num_moves:
            raise RuntimeError(f"HLE has {lib.MaxMoves(self._game)} move uids, we expect {config.num_moves}")
        if lib.HandSize(self._game) != config.hand_size:
            raise RuntimeError("HLE picked another hand size")
        shape = self._encoder_obj.shape()
        if shape != [self.dim]:
            raise RuntimeError(f"HLE canonical encoding has shape {shape}, we expect [{self.dim}]")
        # One HanabiMove per uid (GetMoveByUid allocates; kept for the oracle's lifetime).
        self._moves = []
        for uid in range(config.num_moves):
            m = self.ffi.new("pyhanabi_move_t*")
            lib.GetMoveByUid(self._game, uid, m)
            if lib.GetMoveUid(self._game, m) != uid:
                raise RuntimeError(f"HLE move uid round trip failed for {uid}")
            self._moves.append(m)
        # One raw kDeal move per card type (the 8-byte HanabiMove layout, see module docstring).
        self._deal_raw = []
        self._deals = []
        for card in range(NUM_CARD_TYPES):
            raw = self.ffi.new("int8_t[8]")
            raw[0:8] = [K_DEAL, 0, 0, 0, -1, -1, card // 5, card % 5]
            m = self.ffi.new("pyhanabi_move_t*")
            m.move = self.ffi.cast("void*", raw)
            if (lib.MoveType(m), lib.MoveColor(m), lib.MoveRank(m)) != (K_DEAL, card // 5, card % 5):
                raise RuntimeError(
                    "HLE's HanabiMove layout differs from {int32 type; int8 index, offset, colour, rank}"
                )
            self._deal_raw.append(raw)
            self._deals.append(m)

    def new_game(self, deck) -> HleGame:
        """A new HLE state dealing the cards of ``deck`` (int[50] card ids) in order; the initial deal is done."""
        return HleGame(self, deck)

    def close(self) -> None:
        """Free the per-uid moves (the game and encoder are freed by pyhanabi's wrappers)."""
        for m in self._moves:
            if m.move != self.ffi.NULL:
                self.lib.DeleteMove(m)
        self._moves = []

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown
            pass


class HleGame:
    """One HLE game replaying a fixed deck; every chance deal is made automatically after each move."""

    def __init__(self, oracle: HleOracle, deck):
        deck = np.asarray(deck)
        if deck.shape != (50,):
            raise ValueError(f"deck must have shape (50,), got {deck.shape}")
        counts = np.bincount(deck.astype(np.int64), minlength=NUM_CARD_TYPES)
        expected = np.tile([3, 2, 2, 2, 1], 5)
        if deck.min() < 0 or len(counts) != NUM_CARD_TYPES or not (counts == expected).all():
            raise ValueError("deck must be a permutation of the 50 Hanabi cards")
        self.oracle = oracle
        self.deck = [int(c) for c in deck]
        self.dealt = 0
        self.moves = 0
        self._lib = oracle.lib
        self._state = oracle.ffi.new("pyhanabi_state_t*")
        self._lib.NewState(oracle._game, self._state)
        self._obs = oracle.ffi.new("pyhanabi_observation_t*")
        self._move = oracle.ffi.new("pyhanabi_move_t*")
        self._deal_pending()

    # ------------------------------------------------------------------ dynamics
    def _deal_pending(self) -> None:
        lib, st, deals = self._lib, self._state, self.oracle._deals
        while lib.StateCurPlayer(st) == CHANCE_PLAYER_ID:
            lib.StateApplyMove(st, deals[self.deck[self.dealt]])
            self.dealt += 1

    def apply(self, uid: int, legal: np.ndarray | None = None) -> None:
        """Apply move ``uid`` for the seat on turn, then deal the replacement card if HLE asks for one.

        ``legal``: this state's :meth:`legal_moves`, if the caller already has it (saves recomputing it)."""
        uid = int(uid)
        if self.is_terminal():
            raise ValueError("the HLE game is over")
        if legal is None:
            legal = self.legal_moves()
        if uid not in legal:
            raise ValueError(f"move uid {uid} is illegal in HLE's state (HLE would abort)")
        self._lib.StateApplyMove(self._state, self.oracle._moves[uid])
        self.moves += 1
        self._deal_pending()

    # ------------------------------------------------------------------ queries
    def legal_moves(self) -> np.ndarray:
        """int64[n]: uids of HLE's ``LegalMoves(cur_player)``, sorted (HLE lists them in uid order).

        HLE does not look at the end of the game here, so at a terminal state this is still the list of moves the
        rules would allow the seat on turn."""
        lib, game, m = self._lib, self.oracle._game, self._move
        mlist = lib.StateLegalMoves(self._state)
        try:
            n = lib.NumMoves(mlist)
            out = np.empty(n, dtype=np.int64)
            for i in range(n):
                lib.GetMove(mlist, i, m)
                out[i] = lib.GetMoveUid(game, m)
                lib.DeleteMove(m)
        finally:
            lib.DeleteMoveList(mlist)
        out.sort()
        return out

    def encode(self, observer: int, out: np.ndarray | None = None) -> np.ndarray:
        """uint8[hle_dim]: HLE's canonical encoding for seat ``observer``.

        The C string ``"0,1,0,..."`` is read with numpy (every other byte minus ``'0'``), not split in Python."""
        lib, ffi, dim, obs = self._lib, self.oracle.ffi, self.oracle.dim, self._obs
        if out is None:
            out = np.empty(dim, dtype=np.uint8)
        lib.NewObservation(self._state, int(observer), obs)
        try:
            s = lib.EncodeObservation(self.oracle._encoder, obs)
            try:
                if s[2 * dim - 1] != b"\0":  # "b,b,...,b" has exactly 2*dim - 1 characters
                    raise RuntimeError("HLE's encoding string is not the expected 0/1 list of hle_dim entries")
                raw = np.frombuffer(ffi.buffer(s, 2 * dim - 1), dtype=np.uint8)
                np.subtract(raw[::2], 48, out=out)
            finally:
                lib.DeleteString(s)
        finally:
            lib.DeleteObservation(obs)
        return out

    def encode_all(self, out: np.ndarray | None = None) -> np.ndarray:
        """uint8[P, hle_dim]: the encoding of every observer (row p = seat p)."""
        if out is None:
            out = np.empty((self.oracle.players, self.oracle.dim), dtype=np.uint8)
        for p in range(self.oracle.players):
            self.encode(p, out[p])
        return out

    def cur_player(self) -> int:
        """Seat on turn (never the chance player: deals are made eagerly)."""
        return int(self._lib.StateCurPlayer(self._state))

    def score(self) -> int:
        """HLE's ``Score()``: 0 once all lives are lost, else the sum of the fireworks."""
        return int(self._lib.StateScore(self._state))

    def hle_status(self) -> int:
        """HLE's raw ``EndOfGameStatus``: 0 not finished, 1 out of lives, 2 out of cards, 3 completed fireworks."""
        return int(self._lib.StateEndOfGameStatus(self._state))

    def status(self) -> int:
        """End-of-game status in our codes (rules.RUNNING, OUT_OF_LIFE_TOKENS, COMPLETED_FIREWORKS, OUT_OF_CARDS)."""
        return HLE_STATUS_TO_OURS[self.hle_status()]

    def is_terminal(self) -> bool:
        return self.hle_status() != 0

    def info_tokens(self) -> int:
        return int(self._lib.StateInformationTokens(self._state))

    def life_tokens(self) -> int:
        return int(self._lib.StateLifeTokens(self._state))

    def deck_size(self) -> int:
        return int(self._lib.StateDeckSize(self._state))

    def fireworks(self) -> list[int]:
        return [int(self._lib.StateFireworks(self._state, c)) for c in range(5)]

    def hands(self) -> list[list[int]]:
        """True cards of every seat (card ids, slot 0 oldest)."""
        lib, card = self._lib, self.oracle.ffi.new("pyhanabi_card_t*")
        out = []
        for p in range(self.oracle.players):
            row = []
            for i in range(lib.StateGetHandSize(self._state, p)):
                lib.StateGetHandCard(self._state, p, i, card)
                row.append(card.color * 5 + card.rank)
            out.append(row)
        return out

    def discard_counts(self) -> np.ndarray:
        """int8[25]: copies of each card type (colour*5 + rank) in the discard pile."""
        lib, card = self._lib, self.oracle.ffi.new("pyhanabi_card_t*")
        out = np.zeros(NUM_CARD_TYPES, dtype=np.int8)
        for i in range(lib.StateDiscardPileSize(self._state)):
            lib.StateGetDiscard(self._state, i, card)
            out[card.color * 5 + card.rank] += 1
        return out

    def to_string(self) -> str:
        """HLE's own text dump of the state."""
        s = self._lib.StateToString(self._state)
        try:
            return self.oracle.ffi.string(s).decode("ascii")
        finally:
            self._lib.DeleteString(s)

    def close(self) -> None:
        """Free the C++ state."""
        if self._state is not None and self._state.state != self.oracle.ffi.NULL:
            self._lib.DeleteState(self._state)
        self._state = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # interpreter shutdown
            pass
