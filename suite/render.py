"""Plain-text rendering of one game, for debugging and docs."""

from __future__ import annotations

from .rules import COLOR_CHARS, DECK_SIZE, STATUS_NAMES, GameConfig, card_name
from .state import GameState


def _knowledge(col_plaus: int, rank_plaus: int, col_hint: int, rank_hint: int) -> str:
    cols = "".join(COLOR_CHARS[c] for c in range(5) if (col_plaus >> c) & 1)
    ranks = "".join(str(r + 1) for r in range(5) if (rank_plaus >> r) & 1)
    hinted = ("c" if col_hint >= 0 else "") + ("r" if rank_hint >= 0 else "")
    return f"{cols}|{ranks}{'*' + hinted if hinted else ''}"


def render_game(s: GameState, g: int, cfg: GameConfig) -> str:
    """Multi-line text: tokens, fireworks, discards, each hand with its card knowledge, and the last move."""
    lines = []
    status = STATUS_NAMES[int(s.status[g])]
    lines.append(
        f"game {g}: move {int(s.moves[g])}, seat {int(s.cur[g])} on turn, status {status}, score {int(s.score[g])}"
    )
    lines.append(
        f"info {int(s.info[g])}/{cfg.max_info_tokens}  life {int(s.life[g])}/{cfg.max_life_tokens}  "
        f"deck {DECK_SIZE - int(s.deck_pos[g])}"
    )
    lines.append("fireworks " + " ".join(f"{COLOR_CHARS[c]}{int(s.fireworks[g, c])}" for c in range(5)))
    disc = [f"{card_name(k)}x{int(s.discards[g, k])}" for k in range(25) if s.discards[g, k] > 0]
    lines.append("discards  " + (" ".join(disc) if disc else "-"))
    for p in range(cfg.players):
        cards = []
        for i in range(int(s.hand_len[g, p])):
            k = _knowledge(
                int(s.col_plaus[g, p, i]),
                int(s.rank_plaus[g, p, i]),
                int(s.col_hint[g, p, i]),
                int(s.rank_hint[g, p, i]),
            )
            cards.append(f"{card_name(int(s.hand[g, p, i]))}[{k}]")
        marker = ">" if p == s.cur[g] and s.status[g] == 0 else " "
        lines.append(f"{marker}seat {p}: " + "  ".join(cards))
    if s.la_player[g] >= 0:
        t = int(s.la_type[g])
        who = f"seat {int(s.la_player[g])}"
        if t == 0:
            ok = "scored" if s.la_scored[g] else "misplayed"
            last = f"{who} played slot {int(s.la_index[g])} {card_name(int(s.la_card[g]))} ({ok})"
        elif t == 1:
            last = f"{who} discarded slot {int(s.la_index[g])} {card_name(int(s.la_card[g]))}"
        else:
            target = (int(s.la_player[g]) + int(s.la_target[g])) % cfg.players
            val = COLOR_CHARS[int(s.la_color[g])] if t == 2 else str(int(s.la_rank[g]) + 1)
            slots = [i for i in range(5) if (int(s.la_reveal[g]) >> i) & 1]
            last = f"{who} told seat {target} {val} (slots {slots})"
        lines.append("last move: " + last)
    return "\n".join(lines)
