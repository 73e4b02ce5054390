"""Self-play pre-training of the R2D2 agents on the batched engine: actors and learner alternate synchronously.

One :class:`SelfPlayActor` runs B games of :class:`~lh_bench.suite.HanabiEngine` with every seat driven by the
same agent (batched inference over all B*P rows, one recurrent state per row) or by a rule-based teacher, and
writes each step in packed form into the agent's episode builder (the work around the network runs in the fused
kernels of :mod:`lh_bench.agents.r2d2.act_kernels`):

- IQL: row (game, seat) is its own sequence (an item of 1 seat);
- VDN: row = game, an item holds both seats, whose chosen-action Qs are summed in the loss;
- SAD: the network input gets the greedy-action section of the seat that just moved (computed from the state
  before the move, :func:`lh_bench.suite.observe.greedy_section`), zero at a game's first step;
- Other-Play: each game draws colour permutations when it is dealt (one random seat keeps the identity);
  observations, legal masks and actions are in each seat's colour space, moves are mapped back before ``step``;
- AUX: the own-hand trinary target of every seat is stored with the observation.

Each seat draws its epsilon from the agent's list when its game is dealt. Training games are truncated at
``seq_len`` moves and the truncating step's reward is ``-(score before it)`` (the original's ``max_len``).

:func:`train_selfplay` is the whole recipe: optional behaviour-cloning warm start from a rule agent
(``init="bc:AGENT"``: the teacher's self-play games fill a replay and the network is trained on them with the
TD loss on the teacher's actions plus a large-margin loss towards them, DQfD-style), then ``total_updates``
RL updates, one round of ``updates_per_round`` after every ``act_steps_per_round`` engine steps.
:func:`evaluate_selfplay` measures greedy self-play on fixed deals (seeds 1..N, bomb 0, no move cap, no colour
permutation), the manifest's ``self_play``.

Seeds: training deals of run ``seed`` use seeds ``(seed + 1) << 40`` upwards (teacher games ``+ 1 << 39``),
far from the evaluation deals 1..N.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import torch
from numba import njit

from lh_bench.agents.r2d2.agent import R2D2Agent
from lh_bench.agents.r2d2.config import R2D2Config
from lh_bench.agents.rule_policies import agent_rng_seed, rule_act
from lh_bench.agents.rule_pool import RuleAgentSpec, get_rule_agent
from lh_bench.errors import LhBenchError
from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite import observe as ob
from lh_bench.suite import other_play as op
from lh_bench.suite.encode_sad import own_hand_trinary_parallel, own_hand_trinary_serial
from lh_bench.suite.jit import num_chunks
from lh_bench.suite.packing import NUM_CARD_IDS, packed_len, sad_from_hle
from lh_bench.suite.rules import RUNNING

from . import act_kernels, acting

EVAL_SEED0 = 1
TEACHER_SEED_OFFSET = 1 << 39


def train_seed_base(seed: int) -> int:
    return (int(seed) + 1) << 40


@njit(cache=True)
def rule_actions(code, params, bits, legal, cur, status, rngs, noop, out):
    """Rule agent ``code``/``params`` for the seat on turn of every running game (others: the no-op).

    ``bits`` uint8[B, P, hle_dim] and ``legal`` uint8[B, P, A] in true colours, ``rngs`` uint64[B, P, 1] the
    seats' SplitMix64 states (advanced in place), ``out`` int64[B, P]."""
    for g in range(bits.shape[0]):
        for p in range(bits.shape[1]):
            out[g, p] = noop
        if status[g] == RUNNING:
            c = cur[g]
            out[g, c] = rule_act(code, params, bits[g, c], legal[g, c], rngs[g, c])


@njit(cache=True)
def _seat_rngs(seeds, which, P, rngs):
    for g in range(seeds.shape[0]):
        if which[g]:
            for p in range(P):
                rngs[g, p, 0] = agent_rng_seed(seeds[g], p)


@dataclass
class ActorStats:
    env_steps: int = 0  # game-steps (one move of one game)
    episodes: int = 0
    score_sum: float = 0.0
    recent: list = field(default_factory=list)

    def mean_recent(self) -> float:
        return float(np.mean(self.recent)) if self.recent else float("nan")


class SelfPlayActor:
    """B self-play games feeding ``agent``'s replay (see the module docstring).

    ``teacher``: a rule agent that plays every seat instead of the network (behaviour-cloning data);
    ``explore``: epsilon-greedy acting; ``store``: write experience into the agent's replay."""

    def __init__(
        self,
        agent: R2D2Agent,
        num_games: int,
        seed_base: int,
        *,
        teacher: RuleAgentSpec | None = None,
        explore: bool = True,
        store: bool = True,
        other_play: bool | None = None,
        max_games: int | None = None,
    ):
        self.agent, self.cfg = agent, agent.config
        self.B, self.P = int(num_games), agent.game.players
        self.game = GameConfig(players=self.P, max_moves=self.cfg.seq_len)
        self.engine = HanabiEngine(self.game, self.B)
        self.teacher, self.explore, self.store = teacher, explore, store
        self.other_play = self.cfg.other_play if other_play is None else other_play
        self.vdn = self.cfg.method == "vdn"
        self.seats_per_item = self.P if self.vdn else 1
        self.next_seed = int(seed_base)
        self.max_games = max_games
        self.games_started = 0
        self.stats = ActorStats()
        self.ctx = acting.new_context(agent, self.B * self.P)
        A, la = self.game.num_actions, self.game.last_action_dim
        D, W = self.game.hle_dim, self.game.sad_dim + (la if self.cfg.sad else 0)
        self.noop = self.game.noop
        self._rows = self.B * self.P // self.seats_per_item  # episode-builder rows: seats (IQL) or games (VDN)
        # preallocated step buffers (each step overwrites them; views are made once)
        net = teacher is None
        self._bits = np.zeros((0 if net else self.B, self.P, D), np.uint8)  # the teacher reads full bits
        self._packed = np.zeros((self.B * self.P if net else 0, packed_len(D)), np.uint8)  # the network's, packed
        self._scratch = np.zeros((num_chunks(self.B), self.P, D), np.uint8)  # one game's bits (per chunk)
        self._legal = np.zeros((self.B, self.P, A), np.uint8)
        self._true_legal = np.zeros((self.B if self.other_play else 0, self.P, A), np.uint8)
        net_rows = self.B * self.P if net else 0
        self._x = np.zeros((net_rows, W), np.float32)  # the network input
        self._legal_f = np.zeros((net_rows, A), np.float32)
        self._counts = np.zeros((num_chunks(self.B), NUM_CARD_IDS), np.int32)  # scratch of the sad kernel
        # SAD greedy section of the current observation and of the next one (swapped after each step)
        self._greedy_bits = np.zeros((self.B, self.P, la if self.cfg.sad else 0), np.uint8)
        self._greedy_next = np.zeros_like(self._greedy_bits)
        self._greedy_rows = self._greedy_bits.reshape(self.B * self.P, self._greedy_bits.shape[2])
        self._greedy_rows_next = self._greedy_next.reshape(self.B * self.P, self._greedy_next.shape[2])
        self._aux = np.zeros((self.B, self.P, self.game.hand_size * 3), np.uint8)
        self._out = np.zeros((self.B, self.P), np.int64)
        self._acts = np.zeros((self.B, self.P), np.int64)  # the network's exploring moves (seat colour spaces)
        self._true_acts = np.zeros((self.B, self.P), np.int64)  # the same in true colours
        self._greedy_true = np.zeros(self.B, np.int64)
        self._running = np.zeros(self.B, np.bool_)
        self._reward = np.zeros(self.B, np.int16)
        self._done = np.zeros(self.B, np.bool_)
        self.perms = op.identity_perms(self.B, self.P) if self.other_play else None
        self._perm_arg = self.perms if self.other_play else np.zeros((0, self.P, 5), np.int8)
        self._step_fields, self._step_fields_next = self._fields(self._greedy_bits), self._fields(self._greedy_next)
        self._again = np.zeros(self.B, np.bool_)  # games dealt again after this step
        self._seeds = np.zeros(self.B, np.uint64)  # their seeds
        self._final = np.zeros(self.B, np.float64)  # final scores of the games that ended
        self.rngs = np.zeros((self.B, self.P, 1), np.uint64)
        self.live = np.ones(self.B, dtype=np.bool_)  # rows still playing (False once max_games is reached)
        seeds = self._take_seeds(self.B)
        self.engine.reset(seeds)
        self._on_deal(seeds, np.ones(self.B, dtype=np.bool_))
        self.first = np.ones(self.B, dtype=np.bool_)
        if teacher is not None:
            self.code = int(teacher.code)
            self.params = teacher.params_array()

    def _take_seeds(self, n: int) -> np.ndarray:
        s = np.arange(self.next_seed, self.next_seed + n, dtype=np.uint64)
        self.next_seed += n
        self.games_started += n
        return s

    def _on_deal(self, seeds: np.ndarray, which: np.ndarray) -> None:
        """Per-deal state of the games ``which``: Other-Play permutations, teacher seat RNGs (their SAD greedy
        sections start at zero: allocated so, and zeroed by ``finish_games`` when a game is dealt again)."""
        if self.other_play:
            op.sample_perms(seeds, self.P, out=self.perms, which=which)
        if self.teacher is not None:
            _seat_rngs(seeds, which, self.P, self.rngs)

    def _swap_greedy(self) -> None:
        """The next greedy section becomes the current one (buffers and their views swap, nothing is copied)."""
        self._greedy_bits, self._greedy_next = self._greedy_next, self._greedy_bits
        self._greedy_rows, self._greedy_rows_next = self._greedy_rows_next, self._greedy_rows
        self._step_fields, self._step_fields_next = self._step_fields_next, self._step_fields

    def _fields(self, greedy: np.ndarray) -> dict[str, np.ndarray]:
        """Views [rows, seats_per_item, ...] of the step buffers (with greedy section ``greedy``), the observation
        fields of the episode builder."""
        r, s = self._rows, self.seats_per_item
        obs = self._packed if self.teacher is None else self._bits  # packed (network) or bits (teacher)
        f = {"obs": obs.reshape(r, s, obs.shape[-1]), "legal": self._legal.reshape(r, s, -1)}
        if self.cfg.sad:
            f["greedy"] = greedy.reshape(r, s, -1)
        if self.cfg.aux_weight > 0:
            f["aux"] = self._aux.reshape(r, s, -1)
        return f

    @property
    def done_all(self) -> bool:
        return not self.live.any()

    def run(self, steps: int) -> int:
        """``steps`` engine steps of all games; returns episodes pushed into the replay."""
        pushed = 0
        with torch.no_grad():  # acting only: one autograd switch for all the steps
            for _ in range(steps):
                if self.done_all:
                    break
                pushed += self.step()
        return pushed

    def _observe(self) -> None:
        """Network acting: ``_packed`` (the packed bits), ``_legal``, the network input ``_x`` and ``_legal_f``;
        teacher: ``_bits`` and ``_legal``. One fused kernel (:mod:`lh_bench.agents.r2d2.act_kernels`)."""
        eng = self.engine
        eng.require_reset()
        if self.teacher is None:
            fn = act_kernels.observe_packed_parallel if eng.parallel else act_kernels.observe_packed_serial
            fn(
                eng.state,
                eng.cfg,
                self._perm_arg,
                self.other_play,
                self._true_legal,
                self._scratch if eng.parallel else self._scratch[0],
                self._packed,
                self._legal,
                self._greedy_rows,
                self._x,
                self._legal_f,
                self._counts if eng.parallel else self._counts[0],
            )
        else:
            fn = act_kernels.observe_bits_parallel if eng.parallel else act_kernels.observe_bits_serial
            fn(eng.state, eng.cfg, self._perm_arg, self.other_play, self._true_legal, self._bits, self._legal)

    def step(self) -> int:
        eng, B, P, cfg = self.engine, self.B, self.P, self.cfg
        self._observe()
        bits, legal = self._bits, self._legal
        per_game = 1 if self.vdn else P
        if self.store:  # the observation half of the step goes into the episode builder while it is in cache
            if cfg.aux_weight > 0:  # the AUX target of the state before the move
                (own_hand_trinary_parallel if eng.parallel else own_hand_trinary_serial)(eng.state, eng.cfg, self._aux)
            acting.observe_begin(self.agent, self._step_fields, self.first & self.live, self.seats_per_item, per_game)
        if self.teacher is not None:
            tb = eng.encode_hle() if self.other_play else bits
            tl = eng.legal_mask() if self.other_play else legal
            rule_actions(
                self.code, self.params, tb, tl, eng.state.cur, eng.state.status, self.rngs, self.noop, self._out
            )
            true_actions = self._out
            if self.other_play:
                actions = np.empty_like(true_actions)
                for p in range(P):
                    op.moves_to_perm(true_actions[:, p], np.full(B, p, np.int8), self.perms, eng.cfg, actions[:, p])
            else:
                actions = true_actions
            greedy_rows, greedy_perm = true_actions.reshape(B * P), False  # the teacher's moves, true colours
        else:
            ag, ctx = self.agent, self.ctx
            greedy = acting.greedy_rows(ag, self._x, self._legal_f, np.repeat(self.first, P), ctx, self.explore)
            if self.explore:
                actions = acting.explore_actions(ag, ctx, greedy, self._legal_f, self._acts.reshape(B * P)).reshape(
                    B, P
                )
            else:
                actions = greedy.reshape(B, P)
            if self.other_play:  # chosen in each seat's colour space
                op.actions_to_true(actions, self.perms, eng.cfg, self._true_acts)
                true_actions = self._true_acts
            else:
                true_actions = actions
            greedy_rows, greedy_perm = greedy, self.other_play
        eng.require_reset()
        fn = act_kernels.advance_parallel if eng.parallel else act_kernels.advance_serial
        code, _, _, n_run = fn(
            eng.state,
            eng.cfg,
            self._perm_arg,
            greedy_perm,
            np.ascontiguousarray(true_actions, dtype=np.int64),
            greedy_rows,
            bool(cfg.sad),
            self._greedy_true,
            self._greedy_next,
            bool(cfg.truncation_penalty),
            self.live,
            self._running,
            self._reward,
            self._done,
        )
        if code != 0:
            eng.check_actions(true_actions)  # raises the engine's message for the bad action; nothing changed
            raise AssertionError("advance kernel and engine disagree on an action")
        reward, done = self._reward, self._done
        self.stats.env_steps += n_run
        pushed = 0
        if self.store:
            pushed = acting.observe_end(
                self.agent, actions.reshape(self._rows, self.seats_per_item), reward, done, per_game
            )
        if cfg.sad:
            self._swap_greedy()
        self._finish_games(done)
        return pushed

    def _finish_games(self, done: np.ndarray) -> None:
        """Score the games that ended in this step, deal the next ones (up to ``max_games``)."""
        eng = self.engine
        n_done, n_again, total, self.next_seed, self.games_started = act_kernels.finish_games(
            eng.state,
            eng.cfg,
            done,
            self.live,
            self.first,
            self._again,
            self._seeds,
            self._final,
            self._greedy_bits,
            self.next_seed,
            self.games_started,
            -1 if self.max_games is None else int(self.max_games),
        )
        if n_done:
            st = self.stats
            st.episodes += n_done
            st.score_sum += float(total)
            st.recent.extend(self._final[:n_done].tolist())
            if len(st.recent) > 1000:
                del st.recent[:-1000]
            if n_again and (self.other_play or self.teacher is not None):
                self._on_deal(self._seeds, self._again)


# ---------------------------------------------------------------------------------------------- evaluation
def evaluate_selfplay(
    agent: R2D2Agent, num_games: int = 1000, seed0: int = EVAL_SEED0, batch: int = 1000, bomb_score: str = "zero"
) -> dict:
    """Greedy self-play of ``agent`` with itself on deals ``seed0 .. seed0 + num_games - 1`` (bomb 0 unless
    ``bomb_score="keep"``, no move cap, no colour permutation, epsilon 0). Returns mean, s.e.m., perfect-game
    rate and the scores."""
    game = GameConfig(players=agent.game.players, bomb_score=bomb_score)
    P = game.players
    scores = []
    for start in range(0, num_games, batch):
        n = min(batch, num_games - start)
        eng = HanabiEngine(game, n)
        eng.reset(np.arange(seed0 + start, seed0 + start + n, dtype=np.uint64))
        ctx = acting.new_context(agent, n * P)
        first = np.ones(n * P, dtype=np.bool_)
        greedy_bits = np.zeros((n, P, game.last_action_dim), np.uint8)
        while not eng.done.all():
            bits = eng.encode_hle()
            legal = eng.legal_mask()
            x = sad_from_hle(
                bits.reshape(n * P, -1), game, greedy_bits.reshape(n * P, -1) if agent.config.sad else None
            )
            a = acting.act_rows(agent, x, legal.reshape(n * P, -1), first, ctx, explore=False).reshape(n, P)
            first[:] = False
            if agent.config.sad:
                cur = eng.cur_player.astype(np.int64)
                g = np.where(eng.status == RUNNING, a[np.arange(n), cur], -1)
                greedy_bits[...] = ob.greedy_section(eng, g) > 0.5
            eng.step(a)
        scores.append(eng.score.astype(np.float64))
    s = np.concatenate(scores)
    return {
        "games": int(num_games),
        "seed0": int(seed0),
        "mean": float(s.mean()),
        "sem": float(s.std() / np.sqrt(len(s))),
        "perfect": float((s == 25).mean()),
        "scores": s,
    }


# ---------------------------------------------------------------------------------------------- the recipe
@dataclass
class TrainResult:
    agent: R2D2Agent
    self_play: dict
    env_steps: int
    teacher_steps: int
    updates: int
    bc_updates: int
    wall_s: float
    history: list


def parse_init(init: str | None) -> RuleAgentSpec | None:
    """``None``/``"none"``/``"r2d2:..."`` (no teacher) or ``"bc:AGENT_ID"`` (a rule agent id) -> the teacher."""
    if init in (None, "", "none") or init.startswith("r2d2:"):
        return None
    if not init.startswith("bc:"):
        raise LhBenchError(f"--init must be none, bc:RULE_AGENT_ID or r2d2:AGENT_ID, got {init!r}", 2)
    try:
        return get_rule_agent(init[3:])
    except KeyError as exc:
        raise LhBenchError(str(exc.args[0]), 2) from None


def resolve_r2d2_init(init: str, weights_dir) -> tuple[Path, str]:
    """``r2d2:AGENT_ID`` -> (weights file, sha256) from ``<weights_dir>/learned.yaml``; the file must match."""
    from lh_bench.yaml_io import load_yaml_file

    aid = init[len("r2d2:") :]
    manifest = Path(weights_dir) / "learned.yaml"
    entries = (load_yaml_file(manifest) or {}).get("agents", []) if manifest.exists() else []
    for e in entries:
        if e.get("id") == aid:
            return Path(weights_dir) / f"{aid}.pt", str(e["sha256"])
    raise LhBenchError(f"--init {init}: no agent {aid!r} in {manifest}", 2)


def warm_start_from(agent: R2D2Agent, path: Path, sha256: str) -> None:
    """Copy a trained agent's network into ``agent`` (same architecture). A non-SAD source into a SAD agent:
    the first layer's 55 extra input columns (the greedy-action section) start at zero, so the copied policy
    is unchanged until training uses them."""
    from lh_bench.agents.r2d2.agent import load_r2d2_policy

    src = load_r2d2_policy(path, sha256, device="cpu")
    sd = src.online.state_dict()
    dst = agent.online.state_dict()
    for k, v in dst.items():
        w = sd.get(k)
        if w is None:
            raise LhBenchError(f"warm start from {path}: parameter {k} missing (another architecture?)", 2)
        if w.shape == v.shape:
            dst[k] = w.clone()
        elif k == "net.0.weight" and w.shape[0] == v.shape[0] and w.shape[1] < v.shape[1]:
            nw = torch.zeros_like(v)
            nw[:, : w.shape[1]] = w
            dst[k] = nw
        else:
            raise LhBenchError(f"warm start from {path}: {k} has shape {tuple(w.shape)}, need {tuple(v.shape)}", 2)
    agent.online.load_state_dict(dst)
    agent.target.load_state_dict(dst)


def teacher_agreement(agent: R2D2Agent, replay, chunk: int = 128) -> float:
    """Fraction of the on-turn steps of every item in ``replay`` where the agent's greedy move is the stored
    (teacher's) move."""
    hit, tot = 0.0, 0.0
    with torch.no_grad():
        for s0 in range(0, len(replay), chunk):
            b = replay.decode(np.arange(s0, min(len(replay), s0 + chunk)), agent.device)
            q, _, _ = agent.online(b["x"], b["legal"])
            g = (q - (1.0 - b["legal"]) * 1e9).argmax(-1)
            T = g.shape[0]
            S = g.shape[1] // b["seq_len"].shape[0]
            valid = (torch.arange(T, device=g.device)[:, None] < b["seq_len"].repeat_interleave(S)[None]) & (
                b["legal"][..., : agent.noop].sum(-1) > 0
            )
            hit += float(((g == b["action"]) & valid).sum())
            tot += float(valid.sum())
    return hit / max(1.0, tot)


def behaviour_clone(agent: R2D2Agent, teacher: RuleAgentSpec, seed: int, log=print) -> dict:
    """Warm start from a rule agent (``--init bc:AGENT``).

    ``bc_num_games`` teacher self-play games run alongside the learner: the replay (``bc_games`` games) is
    filled first, then every update of ``bc_batch_size`` sequences follows ``bc_act_steps`` more teacher steps,
    so the network keeps seeing fresh games (a fixed set of a few thousand games is memorised, not learnt).
    Loss: ``bc_td_weight`` x the TD loss on the teacher's moves + ``bc_margin_weight`` x the imitation loss
    (``bc_loss``), learning rate ``bc_lr`` (fresh Adam). The agreement with the teacher is measured on 256
    held-out teacher games."""
    cfg = agent.config
    P = agent.game.players
    seats = P if cfg.method == "vdn" else 1
    base = train_seed_base(seed) + TEACHER_SEED_OFFSET
    # held-out games for the agreement
    agent.ensure_replay(seats=seats, capacity=max(1, 256 * P // seats))
    val = SelfPlayActor(agent, 256, base + (1 << 38), teacher=teacher, explore=False, max_games=256)
    while not val.done_all:
        val.run(64)
    val_replay = agent.replay
    agent.drop_replay()
    agent.ensure_replay(seats=seats, capacity=max(1, cfg.bc_games * P // seats))
    actor = SelfPlayActor(agent, min(cfg.bc_games, cfg.bc_num_games), base, teacher=teacher, explore=False)
    t0 = time.perf_counter()
    while agent.replay.added < agent.replay.capacity:
        actor.run(16)
    gen_s = time.perf_counter() - t0
    log(
        f"bc: {actor.stats.episodes} {teacher.id} self-play games "
        f"(mean {actor.stats.score_sum / max(1, actor.stats.episodes):.2f}), {len(agent.replay)} sequences, "
        f"{gen_s:.1f}s; then {cfg.bc_act_steps} steps of {actor.B} teacher games per update"
    )
    agent.bc_mode = True
    agent.set_lr(cfg.bc_lr)
    hist = []
    t0 = time.perf_counter()
    acc: dict[str, float] = {}
    n_acc = 0
    every = max(1, min(100, cfg.bc_updates))
    val_every = max(every, cfg.bc_updates // 8 // every * every)
    for i in range(cfg.bc_updates):
        if cfg.bc_lr_final > 0:
            agent.set_lr(cfg.bc_lr + (cfg.bc_lr_final - cfg.bc_lr) * i / max(1, cfg.bc_updates - 1), fresh=False)
        if cfg.bc_act_steps:
            actor.run(cfg.bc_act_steps)
        for k, v in agent.update().items():
            acc[k] = acc.get(k, 0.0) + v
        n_acc += 1
        if (i + 1) % every == 0 or i + 1 == cfg.bc_updates:
            row = {k: v / n_acc for k, v in acc.items()}
            row["update"] = i + 1
            row["s"] = time.perf_counter() - t0
            extra = ""
            if (i + 1) % val_every == 0 or i + 1 == cfg.bc_updates:
                row["val_agreement"] = teacher_agreement(agent, val_replay)
                extra = f", held-out {row['val_agreement']:.3f}"
            hist.append(row)
            log(
                f"bc update {i + 1}/{cfg.bc_updates}: loss {row['loss']:.3f} agree {row.get('bc_agreement', 0):.3f}"
                f"{extra} ({row['s']:.0f}s)"
            )
            acc, n_acc = {}, 0
    agent.bc_mode = False
    agent.drop_replay()
    agent.set_lr(cfg.lr)
    return {
        "teacher": teacher.id,
        "games": actor.stats.episodes,
        "teacher_steps": actor.stats.env_steps + val.stats.env_steps,
        "val_agreement": hist[-1].get("val_agreement") if hist else None,
        "history": hist,
    }


def new_agent(config: R2D2Config, seed: int, init: str | None, device: str, weights_dir, log=print) -> R2D2Agent:
    """A fresh agent, with the weights of an ``r2d2:AGENT_ID`` ``init`` when given (sha256-checked)."""
    agent = R2D2Agent(config, device=device, seed=seed)
    if init and init.startswith("r2d2:"):
        path, sha = resolve_r2d2_init(init, weights_dir)
        warm_start_from(agent, path, sha)
        log(f"warm start from {path} (sha256 {sha[:12]}...)")
    return agent


def train_selfplay(
    config: R2D2Config,
    seed: int = 0,
    *,
    init: str | None = None,
    device: str = "auto",
    log=print,
    eval_games: int | None = None,
    weights_dir: str | Path = ".",
) -> TrainResult:
    """Train one agent by self-play (with an optional ``bc:AGENT`` warm start) and measure its self-play score."""
    t_start = time.perf_counter()
    teacher = parse_init(init)
    agent = new_agent(config, seed, init, device, weights_dir, log)
    history: list = []
    teacher_steps, bc_updates = 0, 0
    if teacher is not None and config.bc_updates > 0:
        bc = behaviour_clone(agent, teacher, seed, log)
        teacher_steps, bc_updates = bc["teacher_steps"], agent.num_updates
        sp = evaluate_selfplay(agent, min(200, config.eval_games), seed0=EVAL_SEED0 + 100_000)
        log(f"after warm start: greedy self-play {sp['mean']:.2f} on {sp['games']} validation deals")
        history.append({"phase": "bc", "updates": agent.num_updates, "sp_val": sp["mean"], "log": bc["history"]})
    env_steps = 0
    if config.total_updates > 0:
        actor = SelfPlayActor(agent, config.num_games, train_seed_base(seed))
        agent.ensure_replay(seats=actor.seats_per_item, rows=actor.B * (1 if actor.vdn else actor.P))
        t0 = time.perf_counter()
        while not agent.ready():
            actor.run(config.act_steps_per_round)
        log(
            f"rl: replay warm-up {len(agent.replay)} items, {actor.stats.env_steps} steps, "
            f"{time.perf_counter() - t0:.0f}s"
        )
        rl_done, n_acc = 0, 0
        acc: dict[str, float] = {}
        t0 = time.perf_counter()
        while rl_done < config.total_updates:
            actor.run(config.act_steps_per_round)
            for _ in range(config.updates_per_round):
                for k, v in agent.update().items():
                    acc[k] = acc.get(k, 0.0) + v
                n_acc += 1
                rl_done += 1
                if rl_done % config.eval_every == 0 or rl_done == config.total_updates:
                    sp = evaluate_selfplay(agent, min(200, config.eval_games), seed0=EVAL_SEED0 + 100_000)
                    row = {k: v / max(1, n_acc) for k, v in acc.items()}
                    row.update(
                        phase="rl",
                        updates=rl_done,
                        env_steps=actor.stats.env_steps,
                        train_score=actor.stats.mean_recent(),
                        sp_val=sp["mean"],
                        s=time.perf_counter() - t0,
                    )
                    history.append(row)
                    log(
                        f"rl update {rl_done}/{config.total_updates}: train-game score {row['train_score']:.2f}, "
                        f"greedy self-play {sp['mean']:.2f} ({sp['games']} validation deals), "
                        f"{actor.stats.env_steps} steps, {row['s']:.0f}s"
                    )
                    acc, n_acc = {}, 0
                if rl_done >= config.total_updates:
                    break
        env_steps = actor.stats.env_steps
    return final_result(agent, config, eval_games, log, env_steps, teacher_steps, bc_updates, t_start, history)


def final_result(
    agent: R2D2Agent,
    config: R2D2Config,
    eval_games: int | None,
    log,
    env_steps: int,
    teacher_steps: int,
    bc_updates: int,
    t_start: float,
    history: list,
) -> TrainResult:
    """The end of a training run: greedy self-play on ``eval_games`` deals (default ``config.eval_games``) from
    ``EVAL_SEED0``, logged, and the run's :class:`TrainResult` (wall time from ``t_start``, a ``perf_counter``)."""
    n_eval = config.eval_games if eval_games is None else eval_games
    sp = evaluate_selfplay(agent, n_eval)
    log(f"final greedy self-play on deals {EVAL_SEED0}..{EVAL_SEED0 + n_eval - 1}: {sp['mean']:.3f} +- {sp['sem']:.3f}")
    return TrainResult(
        agent=agent,
        self_play=sp,
        env_steps=env_steps,
        teacher_steps=teacher_steps,
        updates=agent.num_updates - bc_updates,
        bc_updates=bc_updates,
        wall_s=time.perf_counter() - t_start,
        history=history,
    )  # fmt: skip
