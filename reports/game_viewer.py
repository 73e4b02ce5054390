"""Record one game move by move and export it: a self-contained HTML viewer, or hanab.live's JSON game format.

:func:`record_game` plays agent A in seat 0 (moving first) and agent B in seat 1 on the deal of ``seed``
(``HanabiEngine.reset(seed)``, both policies reset with ``reset(1, seed)``; for rule agents this is the game of
``play_rule_pair(A, B, [seed], [0])``) and returns a JSON-ready record:

- ``players`` [2] names, ``seed``, ``deck`` [50] card names in deal order (``"R1"``..``"B5"``), ``score``,
  ``status``, ``moves``;
- ``frames`` [moves + 1]: the state before the first move and after each move, each with ``turn`` (moves made),
  ``cur`` (seat on turn, -1 once over), ``hands`` [2][cards] (``card``, ``order`` = index in ``deck``,
  ``colours`` / ``ranks`` still possible for its holder, ``hint_colour`` / ``hint_rank`` revealed by a hint or
  null), ``fireworks`` {colour: rank}, ``discards`` [card names], ``info``, ``life``, ``deck_left``, ``score``,
  ``status`` and ``move`` (the move that led to this frame, null in frame 0: ``seat``, ``uid``, ``type`` =
  play / discard / colour / rank, ``slot``, ``card``, ``order``, ``scored``, ``target``, ``value``, ``touched``
  slots, ``text``). Hand slot 0 is the oldest card (the engine's order).

:func:`game_page_html` renders a record as one HTML page with inline CSS and JavaScript and the record embedded as
JSON (no network): Previous / Next buttons, the arrow keys (Home / End jump to the ends), a slider and a clickable
move log; it shows both hands (cards coloured, the holder's knowledge under each card, cards touched by the last
hint outlined), fireworks, discards, tokens, the last move and the score.

:func:`hanablive_json` exports hanab.live's game format (format 3.0.0 of ``misc/example_game_with_comments.jsonc``
in the Hanabi-Live/hanabi-live repository, the format the site stores games in and accepts for JSON replays):
``players`` (player 0 moves first), ``deck`` top to bottom as ``{"suitIndex", "rank"}`` (rank 1..5; cards are
dealt to player 0 until the hand is full, then to player 1, as the engine deals), ``actions`` as ``{"type",
"target", "value"}`` with type 0 play / 1 discard (``target`` = the card's index in ``deck``, not its hand slot),
2 colour clue / 3 rank clue (``target`` = the receiving player, ``value`` = suit index / rank 1..5) and 4 end game
(only for a game cut short by ``max_moves``: ``target`` = the player on turn, ``value`` 4 = terminated), and
``options.variant = "No Variant"``. HLE's colours R Y G W B map to suit indices 0..4, which that variant names
Red, Yellow, Green, Blue, Purple: the site shows white cards as blue and blue cards as purple.
"""

from __future__ import annotations

import json
from typing import Any

import numpy as np

from lh_bench.harness.play import play_games
from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.rules import COLOR_CHARS, STATUS_NAMES, card_name

COLOUR_NAMES = ("red", "yellow", "green", "white", "blue")
TYPE_NAMES = ("play", "discard", "colour", "rank")


class _GameRecorder:
    """Builds the frames of game 0 of a batch-1 engine, tracking each hand card's index in the deck."""

    def __init__(self, engine: HanabiEngine, names: list[str]):
        self.cfg = engine.config
        self.names = names
        s, h = engine.state, self.cfg.hand_size
        self.deck = [int(c) for c in s.deck[0]]
        self.orders = [list(range(p * h, (p + 1) * h)) for p in range(self.cfg.players)]
        self.frames = [self._frame(engine, None)]
        self._pending: tuple[int, int, int] | None = None

    def before_step(self, engine: HanabiEngine, actions: np.ndarray, running: np.ndarray) -> None:
        if not running[0]:
            self._pending = None
            return
        seat = int(engine.state.cur[0])
        self._pending = (seat, int(actions[0, seat]), int(engine.state.deck_pos[0]))

    def after_step(self, engine: HanabiEngine, actions: np.ndarray, running: np.ndarray) -> None:
        if self._pending is None:
            return
        seat, uid, deck_pos = self._pending
        s = engine.state
        move: dict[str, Any] = {"seat": seat, "uid": uid, "type": TYPE_NAMES[int(s.la_type[0])]}
        if move["type"] in ("play", "discard"):
            slot = int(s.la_index[0])
            order = self.orders[seat].pop(slot)
            if int(s.deck_pos[0]) > deck_pos:
                self.orders[seat].append(deck_pos)
            card = card_name(int(s.la_card[0]))
            if self.deck[order] != int(s.la_card[0]):
                raise RuntimeError(f"replay: card tracking lost at move {len(self.frames)}")
            move.update(slot=slot, order=order, card=card, scored=bool(s.la_scored[0]))
            if move["type"] == "play":
                ok = "scored" if move["scored"] else "misplayed it (a life lost)"
                move["text"] = f"{self.names[seat]} plays {card} from slot {slot}: {ok}"
            else:
                move["text"] = f"{self.names[seat]} discards {card} from slot {slot}"
        else:
            target = (seat + int(s.la_target[0])) % self.cfg.players
            touched = [i for i in range(self.cfg.hand_size) if (int(s.la_reveal[0]) >> i) & 1]
            if move["type"] == "colour":
                value: Any = COLOR_CHARS[int(s.la_color[0])]
                said = COLOUR_NAMES[int(s.la_color[0])]
            else:
                value = int(s.la_rank[0]) + 1
                said = f"{value}s"
            move.update(target=target, value=value, touched=touched)
            slots = ("slots " if len(touched) > 1 else "slot ") + ", ".join(str(i) for i in touched)
            move["text"] = f"{self.names[seat]} tells {self.names[target]} {said}: {slots}"
        self.frames.append(self._frame(engine, move))

    def _frame(self, engine: HanabiEngine, move: dict | None) -> dict[str, Any]:
        s, cfg = engine.state, self.cfg
        hands = []
        for p in range(cfg.players):
            cards = []
            for i in range(int(s.hand_len[0, p])):
                c = int(s.hand[0, p, i])
                if self.deck[self.orders[p][i]] != c:
                    raise RuntimeError(f"replay: card tracking lost in frame {len(getattr(self, 'frames', []))}")
                ch, rh = int(s.col_hint[0, p, i]), int(s.rank_hint[0, p, i])
                cp, rp = int(s.col_plaus[0, p, i]), int(s.rank_plaus[0, p, i])
                cards.append(
                    {
                        "card": card_name(c),
                        "order": self.orders[p][i],
                        "colours": "".join(COLOR_CHARS[k] for k in range(5) if (cp >> k) & 1),
                        "ranks": "".join(str(k + 1) for k in range(5) if (rp >> k) & 1),
                        "hint_colour": COLOR_CHARS[ch] if ch >= 0 else None,
                        "hint_rank": rh + 1 if rh >= 0 else None,
                    }
                )
            hands.append(cards)
        discards = [card_name(k) for k in range(25) for _ in range(int(s.discards[0, k]))]
        over = int(s.status[0]) != 0
        return {
            "turn": int(s.moves[0]),
            "cur": -1 if over else int(s.cur[0]),
            "hands": hands,
            "fireworks": {COLOR_CHARS[c]: int(s.fireworks[0, c]) for c in range(5)},
            "discards": discards,
            "info": int(s.info[0]),
            "life": int(s.life[0]),
            "deck_left": 50 - int(s.deck_pos[0]),
            "score": int(s.score[0]),
            "status": STATUS_NAMES[int(s.status[0])],
            "move": move,
        }


def record_game(agent_a: Any, agent_b: Any, seed: int, cfg: GameConfig | None = None) -> dict[str, Any]:
    """Play one game (A in seat 0, B in seat 1; policies or agent specs) and return its record (module doc)."""
    from lh_bench.harness.pool import load_agent

    cfg = cfg or GameConfig()
    if cfg.players != 2:
        raise ValueError("replays are recorded for 2-player games")
    if int(seed) < 0:
        raise ValueError(f"seed must be >= 0, got {seed}")
    specs = [agent_a, agent_b]
    names = [a if isinstance(a, str) else type(a).__name__ for a in specs]
    if names[0] == names[1]:
        names = [f"{names[0]} (seat 0)", f"{names[1]} (seat 1)"]
    pols = [load_agent(a) if isinstance(a, str) else a for a in specs]
    if pols[0] is pols[1]:
        raise ValueError("the two seats need distinct policy objects")
    for pol in pols:
        if hasattr(pol, "set_mode"):
            pol.set_mode("eval")
    engine = HanabiEngine(cfg, batch=1, parallel=False)

    class _Lazy:
        """Creates the recorder once the engine has dealt (play_games resets the engine itself)."""

        rec: _GameRecorder | None = None

        def before_step(self, eng, actions, running):
            if self.rec is None:
                self.rec = _GameRecorder(eng, names)
            self.rec.before_step(eng, actions, running)

        def after_step(self, eng, actions, running):
            self.rec.after_step(eng, actions, running)

    lazy = _Lazy()
    deal = np.array([seed], dtype=np.uint64)
    scores = play_games(engine, pols, names, deal, np.zeros(1, dtype=np.int64), [seed, seed], hooks=[lazy])
    rec = lazy.rec
    return {
        "players": names,
        "seed": int(seed),
        "config": cfg.to_dict(),
        "deck": [card_name(c) for c in rec.deck],
        "score": int(scores[0]),
        "status": engine.status_name(0),
        "moves": len(rec.frames) - 1,
        "frames": rec.frames,
    }


def hanablive_json(record: dict[str, Any]) -> dict[str, Any]:
    """The record in hanab.live's JSON game format (see the module docstring)."""
    deck = [{"suitIndex": COLOR_CHARS.index(c[0]), "rank": int(c[1])} for c in record["deck"]]
    actions = []
    for f in record["frames"][1:]:
        m = f["move"]
        if m["type"] == "play":
            actions.append({"type": 0, "target": m["order"]})
        elif m["type"] == "discard":
            actions.append({"type": 1, "target": m["order"]})
        elif m["type"] == "colour":
            actions.append({"type": 2, "target": m["target"], "value": COLOR_CHARS.index(m["value"])})
        else:
            actions.append({"type": 3, "target": m["target"], "value": m["value"]})
    last = record["frames"][-1]
    if last["status"] == "truncated":
        cur = (record["frames"][-1]["move"]["seat"] + 1) % len(record["players"])
        actions.append({"type": 4, "target": cur, "value": 4})
    return {"players": record["players"], "deck": deck, "actions": actions, "options": {"variant": "No Variant"}}


def game_page_html(record: dict[str, Any]) -> str:
    """One self-contained HTML page that steps through the record (see the module docstring)."""
    data = json.dumps(record, separators=(",", ":")).replace("<", "\\u003c").replace(">", "\\u003e")
    title = f"{record['players'][0]} + {record['players'][1]}, seed {record['seed']}"
    title = title.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")
    return _PAGE.replace("__TITLE__", title).replace("__DATA__", data)


_PAGE = """<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<title>Hanabi replay: __TITLE__</title>
<style>
body { font-family: system-ui, sans-serif; background: #20242b; color: #e8e8e8; margin: 16px; }
h1 { font-size: 18px; margin: 0 0 8px 0; }
.bar { display: flex; gap: 10px; align-items: center; margin: 8px 0; flex-wrap: wrap; }
button { font-size: 15px; padding: 4px 12px; }
.stat { background: #333a45; border-radius: 6px; padding: 4px 10px; }
.row { display: flex; gap: 24px; flex-wrap: wrap; }
.panel { background: #2a3039; border-radius: 8px; padding: 8px 12px; margin: 8px 0; }
.hand { display: flex; gap: 8px; margin-top: 4px; }
.slot { display: flex; flex-direction: column; align-items: center; width: 66px; }
.card { width: 52px; height: 70px; border-radius: 6px; border: 3px solid #111; display: flex; align-items: center;
  justify-content: center; font-size: 22px; font-weight: bold; color: #111; }
.card.small { width: 30px; height: 40px; font-size: 13px; border-width: 2px; }
.card.touched { border-color: #ff9800; box-shadow: 0 0 8px #ff9800; }
.c-R { background: #e53935; } .c-Y { background: #fdd835; } .c-G { background: #43a047; }
.c-W { background: #f5f5f5; } .c-B { background: #1e88e5; } .c-none { background: #555; color: #ccc; }
.know { font-size: 11px; text-align: center; margin-top: 3px; line-height: 1.3; color: #cfd8dc; }
.know .hint { color: #ffb74d; font-weight: bold; }  /* revealed by a hint */
.slotno { font-size: 10px; color: #90a4ae; }
.onturn { color: #ffd54f; }
#fireworks { display: flex; gap: 8px; }
#discards { display: flex; gap: 4px; flex-wrap: wrap; max-width: 720px; }
#log { position: relative; max-height: 260px; overflow-y: auto; font-size: 13px; margin: 0; padding-left: 28px; }
#log li { cursor: pointer; } #log li.current { background: #455a64; }
#lastmove { font-size: 15px; }
</style>
</head>
<body>
<h1>Hanabi replay: __TITLE__</h1>
<div class="bar">
  <button id="first" title="Home">&laquo; First</button>
  <button id="prev" title="left arrow">&#x25C0; Previous</button>
  <button id="next" title="right arrow">Next &#x25B6;</button>
  <button id="last" title="End">Last &raquo;</button>
  <input id="slider" type="range" min="0" value="0">
  <span class="stat" id="turn"></span>
  <span class="stat" id="score"></span>
  <span class="stat" id="info"></span>
  <span class="stat" id="life"></span>
  <span class="stat" id="deck"></span>
  <span class="stat" id="status"></span>
</div>
<div class="panel"><b>Last move:</b> <span id="lastmove"></span></div>
<div class="row">
  <div class="panel"><b>Fireworks</b><div id="fireworks"></div></div>
  <div class="panel"><b>Discards</b><div id="discards"></div></div>
</div>
<div id="hands"></div>
<div class="panel"><b>Moves</b><ol id="log" start="1"></ol></div>
<script type="application/json" id="game-data">__DATA__</script>
<script>
"use strict";
const GAME = JSON.parse(document.getElementById("game-data").textContent);
const N = GAME.frames.length - 1;
let t = 0;
function el(tag, cls, text) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
}
function cardEl(name, small) {
  const e = el("div", "card c-" + name[0] + (small ? " small" : ""), name);
  e.dataset.card = name;
  return e;
}
const log = document.getElementById("log");
GAME.frames.slice(1).forEach((f, i) => {
  const li = el("li", "", f.move.text);
  li.addEventListener("click", () => show(i + 1));
  log.appendChild(li);
});
const slider = document.getElementById("slider");
slider.max = N;
slider.addEventListener("input", () => show(parseInt(slider.value, 10)));
function show(i) {
  t = Math.max(0, Math.min(N, i));
  const f = GAME.frames[t];
  slider.value = t;
  document.getElementById("turn").textContent = "Turn " + t + " / " + N;
  document.getElementById("score").textContent = "Score " + f.score;
  document.getElementById("info").textContent = "Info " + f.info + "/" + GAME.config.max_info_tokens;
  document.getElementById("life").textContent = "Lives " + f.life + "/" + GAME.config.max_life_tokens;
  document.getElementById("deck").textContent = "Deck " + f.deck_left;
  document.getElementById("status").textContent = f.status.replace(/_/g, " ");
  document.getElementById("lastmove").textContent = f.move ? f.move.text : "(start of the game)";
  const fw = document.getElementById("fireworks");
  fw.replaceChildren();
  for (const [c, r] of Object.entries(f.fireworks)) {
    const e = cardEl(c + r, false);
    e.classList.add("firework");
    e.dataset.color = c;
    e.dataset.rank = r;
    if (r === 0) { e.classList.remove("c-" + c); e.classList.add("c-none"); }
    fw.appendChild(e);
  }
  const disc = document.getElementById("discards");
  disc.replaceChildren();
  for (const d of f.discards) disc.appendChild(cardEl(d, true));
  if (!f.discards.length) disc.appendChild(el("span", "", "none"));
  const hands = document.getElementById("hands");
  hands.replaceChildren();
  const touched = f.move && (f.move.type === "colour" || f.move.type === "rank") ? f.move : null;
  f.hands.forEach((hand, p) => {
    const panel = el("div", "panel hand-panel");
    panel.id = "seat-" + p;
    const on = p === f.cur;
    panel.appendChild(el("div", on ? "onturn" : "", "Seat " + p + ": " + GAME.players[p] + (on ? " (on turn)" : "")));
    const row = el("div", "hand");
    hand.forEach((c, i) => {
      const slot = el("div", "slot");
      const card = cardEl(c.card, false);
      if (touched && touched.target === p && touched.touched.includes(i)) card.classList.add("touched");
      slot.appendChild(card);
      const know = el("div", "know");
      const hc = el("div", c.hint_colour ? "hint" : "", c.colours);
      const hr = el("div", c.hint_rank ? "hint" : "", c.ranks);
      know.append(hc, hr);
      slot.appendChild(know);
      slot.appendChild(el("div", "slotno", "slot " + i));
      row.appendChild(slot);
    });
    panel.appendChild(row);
    hands.appendChild(panel);
  });
  [...log.children].forEach((li, k) => li.classList.toggle("current", k + 1 === t));
  const cur = log.children[t - 1];
  if (cur) log.scrollTop = cur.offsetTop - log.clientHeight / 2;
  document.getElementById("prev").disabled = t === 0;
  document.getElementById("next").disabled = t === N;
}
document.getElementById("first").addEventListener("click", () => show(0));
document.getElementById("prev").addEventListener("click", () => show(t - 1));
document.getElementById("next").addEventListener("click", () => show(t + 1));
document.getElementById("last").addEventListener("click", () => show(N));
document.addEventListener("keydown", (e) => {
  if (e.target === slider) return;
  if (e.key === "ArrowLeft") show(t - 1);
  else if (e.key === "ArrowRight") show(t + 1);
  else if (e.key === "Home") show(0);
  else if (e.key === "End") show(N);
  else return;
  e.preventDefault();
});
show(0);
</script>
</body>
</html>
"""
