"""Convention analysis of an agent: its action matrix and a behavioural fingerprint (``lh-bench inspect``).

:func:`inspect_agent` plays ``games`` evaluation games of the agent with a partner (itself by default, i.e.
self-play with a second copy) on the deals and seats of :func:`~lh_bench.harness.evaluate.evaluate_pair` with
the same ``seed``, so its ``mean_score`` is that function's ``mean``. Only the agent's own moves are counted.

**Action matrix** (as SAD's action-matrix plots): ``counts[i, j]`` int64[M, M] (M = 20 move uids for 2 players)
is how often the agent answered the partner's move ``i`` (the move just before the agent's turn) with move ``j``;
``probabilities`` is each row normalised (NaN where the partner never made move ``i``). Labels: ``D0``..``D4``
discard slot, ``P0``..``P4`` play slot (slot 0 = the oldest card), ``R Y G W B`` colour hints and ``1``..``5``
rank hints (to the other player).

**Fingerprint** (fractions are of the agent's moves unless said otherwise):

- ``play_rate``, ``discard_rate``, ``hint_rate``; ``colour_hint_share`` (colour hints / hints);
- ``misplay_rate``: plays that lost a life / plays;
- ``play_after_hint_rate``: of the agent's turns right after the partner hinted it, the share where it played a
  card that hint had just touched; ``play_after_colour_hint_rate`` / ``play_after_rank_hint_rate``: the same
  after colour / rank hints;
- ``newest_touched_share``: of those plays where the hint touched 2+ cards, the share that played the newest
  touched card (1.0 for a "play the newest touched card" convention, 0.0 for "the oldest");
  ``newest_touched_share_by_colour`` / ``_by_rank``: the same share by the hint's colour (R Y G W B) / rank
  (1..5), None where fewer than ``MIN_READING_PLAYS`` such plays were seen (their counts in
  ``plays_after_multi_touch_by_colour`` / ``_by_rank``); ``colour_reading_spread``: max - min of the colour
  shares (0 for a convention that reads every colour the same way, as other-play trains for; 1 for one
  that plays the newest card on one colour's hint and the oldest on another's);
- ``discard_slots`` / ``play_slots``: histograms (fractions) of the slot the agent discarded / played;
- ``mean_score``, ``sem``, ``perfect_rate``, ``bomb_rate`` (games lost on lives), ``mean_moves`` per game.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.rules import COLOR_CHARS, NUM_COLORS, OUT_OF_LIFE_TOKENS

from .evaluate import EVAL_STREAM, eval_deals
from .play import derive_seed, guarded_call, play_games


def move_labels(cfg: GameConfig) -> list[str]:
    """Short labels of the move uids of a 2-player game: D0..D4, P0..P4, R Y G W B, 1..5."""
    h = cfg.hand_size
    return (
        [f"D{i}" for i in range(h)] + [f"P{i}" for i in range(h)] + list(COLOR_CHARS) + [str(r + 1) for r in range(5)]
    )


class _Stats:
    """Accumulates the counts behind the fingerprint over batches of games (agent seat int64[B] per row)."""

    def __init__(self, cfg: GameConfig):
        self.cfg = cfg
        m, h = cfg.num_moves, cfg.hand_size
        self.matrix = np.zeros((m, m), dtype=np.int64)
        self.kind = np.zeros(4, dtype=np.int64)  # play, discard, colour hint, rank hint
        self.misplays = 0
        self.after_hint = np.zeros(2, dtype=np.int64)  # agent turns after a colour / rank hint from the partner
        self.touched_plays = np.zeros(2, dtype=np.int64)  # ... where it played a just-touched card
        self.multi_touched_plays = 0
        self.newest_plays = 0
        # the same two counts by the hint's colour (R..B) then rank (1..5): int64[NUM_COLORS + 5]
        self.multi_by_hint = np.zeros(NUM_COLORS + 5, dtype=np.int64)
        self.newest_by_hint = np.zeros(NUM_COLORS + 5, dtype=np.int64)
        self.discard_slots = np.zeros(h, dtype=np.int64)
        self.play_slots = np.zeros(h, dtype=np.int64)

    def start(self, agent_seat: np.ndarray) -> None:
        self.seat = np.asarray(agent_seat, dtype=np.int64)
        self.last = np.full(self.seat.shape, -1, dtype=np.int64)  # previous move uid in each game
        self.played = np.zeros(self.seat.shape, dtype=np.bool_)  # the agent played at this step

    def before_step(self, engine: HanabiEngine, actions: np.ndarray, running: np.ndarray) -> None:
        s, h = engine.state, self.cfg.hand_size
        rows = np.arange(len(running))
        cur = s.cur.astype(np.int64)
        move = actions[rows, cur]
        mine = running & (cur == self.seat)
        self.played[:] = False
        if not mine.any():
            self.last = np.where(running, move, self.last)
            return
        g = np.flatnonzero(mine)
        m, prev = move[g], self.last[g]
        known = prev >= 0
        np.add.at(self.matrix, (prev[known], m[known]), 1)
        kind = np.where(m < h, 1, np.where(m < 2 * h, 0, np.where(m < 2 * h + NUM_COLORS, 2, 3)))
        self.kind += np.bincount(kind, minlength=4)
        np.add.at(self.discard_slots, m[m < h], 1)
        plays = (m >= h) & (m < 2 * h)
        np.add.at(self.play_slots, m[plays] - h, 1)
        self.played[g[plays]] = True
        # the partner's hint just before (to the agent: 2 players) and which of the agent's slots it touched
        hinted = (s.la_player[g] == 1 - self.seat[g]) & ((s.la_type[g] == 2) | (s.la_type[g] == 3))
        for j in np.flatnonzero(hinted):
            rank_hint = int(s.la_type[g[j]] == 3)
            self.after_hint[rank_hint] += 1
            if not plays[j]:
                continue
            reveal = int(s.la_reveal[g[j]])
            slot = int(m[j]) - h
            if (reveal >> slot) & 1:
                self.touched_plays[rank_hint] += 1
                touched = [i for i in range(h) if (reveal >> i) & 1]
                if len(touched) >= 2:
                    newest = int(slot == max(touched))
                    self.multi_touched_plays += 1
                    self.newest_plays += newest
                    k = int(s.la_rank[g[j]]) + NUM_COLORS if rank_hint else int(s.la_color[g[j]])
                    self.multi_by_hint[k] += 1
                    self.newest_by_hint[k] += newest
        self.last = np.where(running, move, self.last)

    def after_step(self, engine: HanabiEngine, actions: np.ndarray, running: np.ndarray) -> None:
        s = engine.state
        self.misplays += int((self.played & (s.la_type == 0) & (s.la_scored == 0)).sum())


def _ratio(a: float, b: float) -> float | None:
    return float(a) / float(b) if b else None


def inspect_agent(
    agent: Any,
    partner: Any | None = None,
    games: int = 1000,
    seed: int = 0,
    cfg: GameConfig | None = None,
    *,
    names: tuple[str, str] = ("agent", "partner"),
    batch: int = 1024,
) -> dict[str, Any]:
    """Play and analyse; ``agent`` / ``partner`` are policies or agent specs (``partner`` None: a second copy of
    the agent, loaded from the same spec; pass a policy object for a partner when ``agent`` is an object).

    Returns ``{"agent", "partner", "games", "seed", "fingerprint": {...}, "action_matrix": {"labels": [M],
    "counts": int64[M, M], "probabilities": float64[M, M]}, "scores": int64[games]}``.
    """
    from .pool import load_agent

    if games < 1:
        raise ValueError(f"games must be >= 1, got {games}")
    cfg = cfg or GameConfig()
    if cfg.players != 2:
        raise ValueError("inspect analyses 2-player games")
    agent_name, partner_name = names
    if isinstance(agent, str):
        agent_name = agent
        pol_a = load_agent(agent)
    else:
        pol_a = agent
    if partner is None:
        if not isinstance(agent, str):
            raise ValueError("partner=None needs an agent spec (to load a second copy)")
        partner, partner_name = agent, agent
    if isinstance(partner, str):
        partner_name = partner
        pol_b = load_agent(partner)
    else:
        pol_b = partner
    if pol_a is pol_b:
        raise ValueError("agent and partner must be distinct policy objects")
    for pol, name in ((pol_a, agent_name), (pol_b, partner_name)):
        if hasattr(pol, "set_mode"):
            guarded_call(name, "inspect", "set_mode", pol.set_mode, "eval")
    deals, seat_a = eval_deals(games, seed)
    stats = _Stats(cfg)
    scores = np.empty(games, dtype=np.int64)
    bombs = 0
    moves = 0
    size = min(games, int(batch))
    engines: dict[int, HanabiEngine] = {}
    for i, lo in enumerate(range(0, games, size)):
        hi = min(games, lo + size)
        if hi - lo not in engines:
            engines[hi - lo] = HanabiEngine(cfg, batch=hi - lo)
        eng = engines[hi - lo]
        seeds = [derive_seed(EVAL_STREAM, seed, i, 0), derive_seed(EVAL_STREAM, seed, i, 1)]
        stats.start(seat_a[lo:hi])
        scores[lo:hi] = play_games(
            eng, (pol_a, pol_b), (agent_name, partner_name), deals[lo:hi], seat_a[lo:hi], seeds,
            hooks=[stats], where="inspect", game_offset=lo,
        )  # fmt: skip
        bombs += int((eng.status == OUT_OF_LIFE_TOKENS).sum())
        moves += int(eng.state.moves.sum())
    return {
        "agent": agent_name,
        "partner": partner_name,
        "games": games,
        "seed": seed,
        "fingerprint": _fingerprint(stats, scores, bombs, moves),
        "action_matrix": _matrix(stats, cfg),
        "scores": scores,
    }


MIN_READING_PLAYS = 20  # plays behind a per-colour or per-rank newest share; fewer give None


def _spread(shares: list[float | None]) -> float | None:
    """max - min of the shares that are not None (None when fewer than two are)."""
    known = [x for x in shares if x is not None]
    return max(known) - min(known) if len(known) >= 2 else None


def _fingerprint(st: _Stats, scores: np.ndarray, bombs: int, moves: int) -> dict[str, Any]:
    n = int(st.kind.sum())
    shares = [_ratio(a, b) if b >= MIN_READING_PLAYS else None for a, b in zip(st.newest_by_hint, st.multi_by_hint)]
    by_colour, by_rank = shares[:NUM_COLORS], shares[NUM_COLORS:]
    plays, discards, colour, rank = (int(x) for x in st.kind)
    s = scores.astype(np.float64)
    return {
        "agent_moves": n,
        "play_rate": _ratio(plays, n),
        "discard_rate": _ratio(discards, n),
        "hint_rate": _ratio(colour + rank, n),
        "colour_hint_share": _ratio(colour, colour + rank),
        "misplay_rate": _ratio(st.misplays, plays),
        "play_after_hint_rate": _ratio(st.touched_plays.sum(), st.after_hint.sum()),
        "play_after_colour_hint_rate": _ratio(st.touched_plays[0], st.after_hint[0]),
        "play_after_rank_hint_rate": _ratio(st.touched_plays[1], st.after_hint[1]),
        "newest_touched_share": _ratio(st.newest_plays, st.multi_touched_plays),
        "newest_touched_share_by_colour": by_colour,
        "newest_touched_share_by_rank": by_rank,
        "colour_reading_spread": _spread(by_colour),
        "plays_after_multi_touch_by_colour": st.multi_by_hint[:NUM_COLORS].tolist(),
        "plays_after_multi_touch_by_rank": st.multi_by_hint[NUM_COLORS:].tolist(),
        "discard_slots": (st.discard_slots / max(1, discards)).tolist(),
        "play_slots": (st.play_slots / max(1, plays)).tolist(),
        "mean_score": float(s.mean()),
        "sem": float(s.std() / math.sqrt(len(s))),
        "perfect_rate": float((scores == 25).mean()),
        "bomb_rate": bombs / len(scores),
        "mean_moves": moves / len(scores),
    }


def _matrix(st: _Stats, cfg: GameConfig) -> dict[str, Any]:
    counts = st.matrix
    totals = counts.sum(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        probs = np.where(totals > 0, counts / np.maximum(totals, 1), np.nan)
    return {"labels": move_labels(cfg), "counts": counts, "probabilities": probs}


def response_distance(a: dict[str, Any], b: dict[str, Any]) -> float:
    """How differently two agents respond to their partner's moves: the total variation between the rows of their
    action matrices (P(response | partner's last move), float[M, M]), averaged over the partner's moves weighted by
    how often each is seen in both results' games together. 0: the same responses, 1: disjoint ones. Results
    are :func:`inspect_agent`'s (or their ``fingerprint.json``); the sampling noise of two runs of one agent on
    different deals is the scale to read it against (``lh-bench inspect A --compare B``)."""
    ca, cb = (np.asarray(r["action_matrix"]["counts"], dtype=np.float64) for r in (a, b))
    if ca.shape != cb.shape:
        raise ValueError(f"action matrices of different games: {ca.shape} vs {cb.shape}")
    pa, pb = (c / np.maximum(c.sum(axis=1, keepdims=True), 1.0) for c in (ca, cb))
    seen = (ca.sum(axis=1) > 0) & (cb.sum(axis=1) > 0)
    w = (ca.sum(axis=1) + cb.sum(axis=1)) * seen
    if w.sum() == 0:
        return float("nan")
    tv = 0.5 * np.abs(pa - pb).sum(axis=1)
    return float((w * tv).sum() / w.sum())


# ---------------------------------------------------------------------------------------------- output
FINGERPRINT_ROWS = (
    ("mean_score", "mean score", "{:.2f}"),
    ("sem", "s.e.m.", "{:.2f}"),
    ("perfect_rate", "perfect games", "{:.1%}"),
    ("bomb_rate", "games lost on lives", "{:.1%}"),
    ("mean_moves", "moves per game", "{:.1f}"),
    ("agent_moves", "agent moves counted", "{:d}"),
    ("play_rate", "play rate", "{:.1%}"),
    ("discard_rate", "discard rate", "{:.1%}"),
    ("hint_rate", "hint rate", "{:.1%}"),
    ("colour_hint_share", "colour share of hints", "{:.1%}"),
    ("misplay_rate", "misplays per play", "{:.1%}"),
    ("play_after_hint_rate", "plays a just-touched card after a hint", "{:.1%}"),
    ("play_after_colour_hint_rate", "... after a colour hint", "{:.1%}"),
    ("play_after_rank_hint_rate", "... after a rank hint", "{:.1%}"),
    ("newest_touched_share", "of those (2+ touched), newest card", "{:.1%}"),
)


def fingerprint_markdown(result: dict[str, Any]) -> str:
    """The fingerprint as a markdown table (slot histograms as one row each, slot 0 = oldest)."""
    fp = result["fingerprint"]
    lines = [
        f"# {result['agent']} with {result['partner']} ({result['games']} games, seed {result['seed']})",
        "",
        "| metric | value |",
        "|---|---|",
    ]
    for key, label, fmt in FINGERPRINT_ROWS:
        v = fp[key]
        lines.append(f"| {label} | {'-' if v is None else fmt.format(v)} |")
    for key, label in (("discard_slots", "discards by slot 0..4"), ("play_slots", "plays by slot 0..4")):
        lines.append(f"| {label} | {' / '.join(f'{x:.0%}' for x in fp[key])} |")
    for key, label in (
        ("newest_touched_share_by_colour", "newest card by hint colour R/Y/G/W/B"),
        ("newest_touched_share_by_rank", "newest card by hint rank 1..5"),
    ):
        lines.append(f"| {label} | {' / '.join('-' if x is None else f'{x:.0%}' for x in fp[key])} |")
    spread = fp["colour_reading_spread"]
    lines.append(f"| colour reading spread (max - min) | {'-' if spread is None else f'{spread:.2f}'} |")
    return "\n".join(lines) + "\n"


def _jsonable(result: dict[str, Any]) -> dict[str, Any]:
    am = result["action_matrix"]
    probs = [[None if math.isnan(x) else round(float(x), 6) for x in row] for row in am["probabilities"]]
    return {
        "agent": result["agent"],
        "partner": result["partner"],
        "games": result["games"],
        "seed": result["seed"],
        "fingerprint": result["fingerprint"],
        "action_matrix": {"labels": am["labels"], "counts": am["counts"].tolist(), "probabilities": probs},
    }


def plot_action_matrix(result: dict[str, Any], path: str | Path) -> Path:
    """PNG heatmap of the action matrix: rows = the partner's last move, columns = the agent's response."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    am = result["action_matrix"]
    labels = am["labels"]
    probs = np.ma.masked_invalid(am["probabilities"])
    fig, ax = plt.subplots(figsize=(8.5, 7.5), dpi=110)
    cmap = plt.get_cmap("viridis").with_extremes(bad="#dddddd")
    im = ax.imshow(probs, cmap=cmap, vmin=0.0, vmax=1.0)
    ax.set_xticks(range(len(labels)), labels)
    ax.set_yticks(range(len(labels)), labels)
    ax.set_xlabel(f"{result['agent']}'s response (D = discard, P = play slot, 0 = oldest; R..B, 1..5 = hints)")
    ax.set_ylabel(f"{result['partner']}'s last move")
    ax.set_title(f"P(response | partner's move): {result['agent']} with {result['partner']}, {result['games']} games")
    for k in (4.5, 9.5, 14.5):
        ax.axhline(k, color="white", lw=0.8)
        ax.axvline(k, color="white", lw=0.8)
    fig.colorbar(im, ax=ax, fraction=0.046, pad=0.04)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path


def write_report(result: dict[str, Any], out_dir: str | Path) -> dict[str, Path]:
    """Write ``action_matrix.png``, ``fingerprint.md`` and ``fingerprint.json`` into ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {
        "png": plot_action_matrix(result, out / "action_matrix.png"),
        "markdown": out / "fingerprint.md",
        "json": out / "fingerprint.json",
    }
    paths["markdown"].write_text(fingerprint_markdown(result))
    paths["json"].write_text(json.dumps(_jsonable(result), indent=1) + "\n")
    return paths
