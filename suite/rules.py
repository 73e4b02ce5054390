"""Game configuration and the constants derived from it (HLE's rules, 5 colours x 5 ranks).

Everything here is plain Python: the numbers are computed once per :class:`GameConfig` and handed to the
Numba kernels as integers.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

NUM_COLORS = 5
NUM_RANKS = 5
NUM_CARD_TYPES = NUM_COLORS * NUM_RANKS  # card id = colour * 5 + rank (rank 0 is the card "1")
DECK_SIZE = 50
COPIES_PER_RANK = (3, 2, 2, 2, 1)
COLOR_CHARS = "RYGWB"
MAX_SCORE = 25

# Game status codes (GameState.status)
RUNNING = 0
OUT_OF_LIFE_TOKENS = 1
COMPLETED_FIREWORKS = 2
OUT_OF_CARDS = 3
TRUNCATED = 4
STATUS_NAMES = ("running", "out_of_life_tokens", "completed_fireworks", "out_of_cards", "truncated")

# Move types in the order of HLE's canonical last-action section (not the uid order)
MOVE_PLAY = 0
MOVE_DISCARD = 1
MOVE_REVEAL_COLOR = 2
MOVE_REVEAL_RANK = 3


@dataclass(frozen=True)
class GameConfig:
    """Rules of one Hanabi variant.

    Attributes:
        players: 2..5.
        hand_size: 5 for 2-3 players and 4 for 4-5 players unless given.
        max_info_tokens, max_life_tokens: HLE's 8 and 3.
        bomb_score: ``"zero"`` (HLE: the score is 0 once all lives are lost) or ``"keep"``.
        max_moves: truncate a game after this many player moves (0 = never).
    """

    players: int = 2
    hand_size: int = 0
    max_info_tokens: int = 8
    max_life_tokens: int = 3
    bomb_score: str = "zero"
    max_moves: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.players, int) or not 2 <= self.players <= 5:
            raise ValueError(f"players must be an integer in 2..5, got {self.players!r}")
        hand = self.hand_size or (5 if self.players <= 3 else 4)
        if not 1 <= hand <= 5:
            raise ValueError(f"hand_size must be in 1..5, got {self.hand_size!r}")
        if self.players * hand > DECK_SIZE:
            raise ValueError("players * hand_size exceeds the deck")
        if not 1 <= self.max_info_tokens <= 8 or not 1 <= self.max_life_tokens <= 3:
            raise ValueError("max_info_tokens must be in 1..8 and max_life_tokens in 1..3")
        if self.bomb_score not in ("zero", "keep"):
            raise ValueError(f"bomb_score must be 'zero' or 'keep', got {self.bomb_score!r}")
        if self.max_moves < 0:
            raise ValueError("max_moves must be >= 0")
        object.__setattr__(self, "hand_size", hand)

    # ----- move ids (HLE's uid layout) -----
    @property
    def num_moves(self) -> int:
        """Number of HLE move uids: discards, plays, colour hints, rank hints."""
        p, h = self.players, self.hand_size
        return 2 * h + (p - 1) * NUM_COLORS + (p - 1) * NUM_RANKS

    @property
    def noop(self) -> int:
        """The no-op action id every seat that is not on turn must play."""
        return self.num_moves

    @property
    def num_actions(self) -> int:
        """Moves plus the no-op."""
        return self.num_moves + 1

    # ----- encoding sizes -----
    @property
    def hle_sizes(self) -> dict[str, int]:
        """Section lengths of HLE's canonical (kCardKnowledge) encoding."""
        p, h, c, r = self.players, self.hand_size, NUM_COLORS, NUM_RANKS
        return {
            "hands": (p - 1) * h * c * r + p,
            "board": (DECK_SIZE - p * h) + c * r + self.max_info_tokens + self.max_life_tokens,
            "discards": DECK_SIZE,
            "last_action": p + 4 + p + c + r + h + h + c * r + 2,
            "knowledge": p * h * (c * r + c + r),
        }

    @property
    def hle_dim(self) -> int:
        """Length of the canonical encoding (658 for 2 players)."""
        return sum(self.hle_sizes.values())

    @property
    def sad_dim(self) -> int:
        """Length of the Lifelong-Hanabi/SAD layout without the greedy-action section (783 for 2 players)."""
        return self.hle_dim + self.hand_size * NUM_CARD_TYPES

    @property
    def last_action_dim(self) -> int:
        return self.hle_sizes["last_action"]

    def kernel_args(self) -> tuple[int, int, int, int, int, int]:
        """(players, hand_size, max_info, max_life, bomb_zero, max_moves) as the kernels take them."""
        return (
            self.players,
            self.hand_size,
            self.max_info_tokens,
            self.max_life_tokens,
            1 if self.bomb_score == "zero" else 0,
            self.max_moves,
        )

    def to_dict(self) -> dict:
        return asdict(self)


def card_name(card: int) -> str:
    """'R1'.. 'B5' for a card id, '??' for -1."""
    if card < 0:
        return "??"
    return f"{COLOR_CHARS[card // NUM_RANKS]}{card % NUM_RANKS + 1}"


def move_name(cfg: GameConfig, uid: int) -> str:
    """Human-readable name of a move uid, e.g. 'play 2', 'discard 0', 'hint +1 R', 'hint +1 3', 'noop'."""
    p, h = cfg.players, cfg.hand_size
    if uid == cfg.noop:
        return "noop"
    if not 0 <= uid < cfg.num_moves:
        raise ValueError(f"move uid {uid} out of range 0..{cfg.noop}")
    if uid < h:
        return f"discard {uid}"
    if uid < 2 * h:
        return f"play {uid - h}"
    u = uid - 2 * h
    if u < (p - 1) * NUM_COLORS:
        return f"hint +{u // NUM_COLORS + 1} {COLOR_CHARS[u % NUM_COLORS]}"
    u -= (p - 1) * NUM_COLORS
    return f"hint +{u // NUM_RANKS + 1} {u % NUM_RANKS + 1}"
