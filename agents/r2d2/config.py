"""One configuration dataclass for the R2D2 agents and their self-play training, with presets.

The defaults are the paper's pre-training values (docs/paper-protocol.md; ``pyhanabi/selfplay.py``
and the released scripts). Fields group into: what is trained (method, SAD, Other-Play, AUX), the network
(``type`` 1..5 sets ``rnn``/``num_ff``/``num_rnn``/``hidden``), the TD loss and replay, the optimiser, the
acting schedule, and the behaviour-cloning warm start.

Deliberate differences from the original, all documented here:

- actors and learner alternate synchronously on one machine (``act_steps_per_round`` engine steps of
  ``num_games`` games, then ``updates_per_round`` updates); the actors therefore always use the latest online
  weights (the original syncs actor copies every ``actor_sync_freq = 10`` updates);
- a new sequence enters the replay with the current maximum priority (the original computes an actor-side TD
  priority with an extra forward pass; on CPU that costs a third of an update per sequence);
- the replay is a plain FIFO ring of ``replay_capacity`` sequences (the original keeps a ring of 1.25x and
  evicts inside ``sample()``).

Everything else (3-step double Q, gamma 0.999, eta 0.9, alpha 0.9, beta 0.6, Huber, clip 5, Adam 6.25e-5 /
1.5e-5, target sync 2500, no R2D2 burn-in, zero initial hidden state, per-episode epsilon list, truncation at 80
moves with reward ``-score``) follows the original.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass, fields

# Paper architecture Types (docs/paper-protocol.md): (rnn, feed-forward layers, rnn layers, hidden)
TYPES: dict[int, tuple[str, int, int, int]] = {
    1: ("lstm", 1, 1, 256),
    2: ("lstm", 2, 2, 256),
    3: ("lstm", 1, 2, 512),
    4: ("gru", 1, 2, 256),
    5: ("gru", 2, 1, 512),
}

METHODS = ("iql", "vdn")


@dataclass(frozen=True)
class R2D2Config:
    """Everything that defines an R2D2 agent and how it is trained (see the module docstring).

    Network: ``type`` picks a paper architecture; ``rnn``/``num_ff``/``num_rnn``/``hidden`` are filled from it
    unless given explicitly (``hidden=0`` etc. mean "from the type").
    """

    # ----- what is trained
    method: str = "iql"  # "iql" (each seat its own sequences) or "vdn" (sum of the seats' chosen-action Qs)
    sad: bool = False  # input includes the partner's greedy action (encoding "sad_greedy", 838 floats)
    other_play: bool = False  # colour permutation per episode and seat (one random seat keeps the identity)
    aux_weight: float = 0.0  # weight of the own-hand trinary prediction loss (paper's AUX agents: 0.25)
    # ----- network
    type: int = 3  # pretrain.sh trains Type-3 (LSTM, 1 FF, 2 RNN layers, 512)
    rnn: str = ""
    num_ff: int = 0
    num_rnn: int = 0
    hidden: int = 0
    # ----- TD loss
    gamma: float = 0.999
    multi_step: int = 3
    seq_len: int = 80  # max_len: episodes are truncated at 80 moves (reward -score) and stored whole
    truncation_penalty: bool = True  # truncated episode: the last reward is -(score before the move) + delta
    # ----- prioritized sequence replay
    replay_capacity: int = 65_536  # sequences (pretrain.sh; continual training uses 32,768)
    burn_in: int = 10_000  # sequences in the replay before learning starts (the original --burn_in_frames)
    priority_exponent: float = 0.9  # alpha
    priority_weight: float = 0.6  # beta
    eta: float = 0.9  # sequence priority = eta * max|td| + (1 - eta) * mean|td|
    batch_size: int = 128  # sequences per update (VDN halves it, see vdn_halves)
    vdn_halves: bool = True  # VDN stores one item per game: batch, capacity and burn-in are divided by P
    # ----- optimiser
    lr: float = 6.25e-5
    adam_eps: float = 1.5e-5
    grad_clip: float = 5.0
    target_sync: int = 2500  # updates between target-network syncs
    # ----- acting
    num_games: int = 6400  # 80 threads x 80 games
    act_base_eps: float = 0.1  # eps_i = base^(1 + alpha * i / (N - 1)); scripts use 0.1 (code default 0.4)
    act_eps_alpha: float = 7.0
    num_eps: int = 80
    act_steps_per_round: int = 8  # engine steps of all games between rounds of updates
    updates_per_round: int = 1
    # ----- schedule
    total_updates: int = 5_000_000  # epoch_len 1000 x num_epoch 5000
    eval_every: int = 1000  # updates between greedy evaluations (one epoch)
    eval_games: int = 1000
    # ----- behaviour-cloning warm start (--init bc:AGENT)
    bc_updates: int = 0  # updates on the rule agent's self-play games (0: no warm start)
    bc_games: int = 0  # rule-agent self-play games the warm-start replay holds (filled before learning)
    bc_num_games: int = 256  # teacher games played in parallel
    bc_act_steps: int = 8  # teacher engine steps before each warm-start update (0: a fixed set of bc_games)
    bc_loss: str = "margin"  # "margin" (DQfD large-margin) or "ce" (cross-entropy of the legal-move softmax of Q)
    bc_margin: float = 0.8  # large-margin loss: max_a [Q(a) + margin * (a != a_rule)] - Q(a_rule)
    bc_margin_weight: float = 1.0  # weight of the imitation loss
    bc_td_weight: float = 1.0  # weight of the TD loss on the teacher's games during the warm start
    bc_lr: float = 6.25e-4
    bc_lr_final: float = 0.0  # > 0: the warm-start learning rate decays linearly from bc_lr to this
    bc_batch_size: int = 0  # sequences per warm-start update (0: batch_size)
    # ----- the value recipe (recipe="value", lh_bench.agents.r2d2.value_recipe): anchored RL after the warm start
    recipe: str = "selfplay"  # "selfplay" (selfplay.train_selfplay) or "value" (value_recipe.train_value_learner)
    rl_anchor_weight: float = 0.0  # large-margin loss towards the RL start network's greedy moves, at RL start
    rl_anchor_final: float = 0.0  # ... changing linearly to this over rl_anchor_updates RL updates (then 0)
    rl_anchor_updates: int = 0
    rl_lr_final: float = 0.0  # > 0: the RL learning rate changes linearly from lr to this (value recipe)
    # ----- reproducibility
    torch_threads: int = 0  # 0: leave torch's default; results are bit-identical only for equal thread counts

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if self.type not in TYPES:
            raise ValueError(f"type must be one of {sorted(TYPES)}, got {self.type!r}")
        rnn, ff, nr, h = TYPES[self.type]
        object.__setattr__(self, "rnn", self.rnn or rnn)
        object.__setattr__(self, "num_ff", self.num_ff or ff)
        object.__setattr__(self, "num_rnn", self.num_rnn or nr)
        object.__setattr__(self, "hidden", self.hidden or h)
        if self.rnn not in ("lstm", "gru"):
            raise ValueError(f"rnn must be 'lstm' or 'gru', got {self.rnn!r}")
        if min(self.num_ff, self.num_rnn, self.hidden) < 1:
            raise ValueError("num_ff, num_rnn and hidden must be >= 1")
        if not 0 < self.gamma <= 1 or self.multi_step < 1 or self.seq_len < 2:
            raise ValueError("need 0 < gamma <= 1, multi_step >= 1, seq_len >= 2")
        if self.batch_size < 1 or self.replay_capacity < self.batch_size:
            raise ValueError("need 1 <= batch_size <= replay_capacity")
        if self.num_games < 1 or self.act_steps_per_round < 1 or self.updates_per_round < 0:
            raise ValueError("need num_games >= 1, act_steps_per_round >= 1, updates_per_round >= 0")
        if self.bc_loss not in ("margin", "ce"):
            raise ValueError(f"bc_loss must be 'margin' or 'ce', got {self.bc_loss!r}")
        if self.num_eps < 1:
            raise ValueError("num_eps must be >= 1")
        if self.recipe not in ("selfplay", "value"):
            raise ValueError(f"recipe must be 'selfplay' or 'value', got {self.recipe!r}")
        if self.rl_anchor_weight < 0 or self.rl_anchor_final < 0 or self.rl_anchor_updates < 0:
            raise ValueError("rl_anchor_weight, rl_anchor_final and rl_anchor_updates must be >= 0")

    # ----- derived
    @property
    def encoding(self) -> str:
        """The Policy-protocol encoding the network reads."""
        return "sad_greedy" if self.sad else "sad"

    @property
    def method_name(self) -> str:
        """The paper's method label: iql, iql_aux, iql_op, vdn, vdn_aux, vdn_op, sad, sad_aux, sad_op, ..."""
        base = "sad" if self.sad and self.method == "vdn" else self.method + ("_sad" if self.sad else "")
        return base + ("_aux" if self.aux_weight > 0 else "") + ("_op" if self.other_play else "")

    def items_divisor(self, players: int) -> int:
        """VDN stores one item per game (all seats), so batch/capacity/burn-in count games, not seats."""
        return players if (self.method == "vdn" and self.vdn_halves) else 1

    def effective(self, players: int = 2) -> dict[str, int]:
        """batch_size, replay_capacity and burn_in in replay items for ``players`` seats."""
        d = self.items_divisor(players)
        return {
            "batch_size": max(1, self.batch_size // d),
            "replay_capacity": max(1, self.replay_capacity // d),
            "burn_in": self.burn_in // d,
        }

    def explore_eps(self) -> list[float]:
        """The per-episode epsilon list ``eps_i = base^(1 + alpha * i / (N-1))``, values < 1e-6 set to 0."""
        n = self.num_eps
        if n == 1:
            return [self.act_base_eps]
        out = []
        for i in range(n):
            e = self.act_base_eps ** (1 + i / (n - 1) * self.act_eps_alpha)
            out.append(0.0 if e < 1e-6 else e)
        return out

    def arch_label(self) -> str:
        """'Type-1 (LSTM, 1 FF, 1 RNN, 256)', or 'custom (...)' when the layers differ from the Type's."""
        name = (
            f"Type-{self.type}" if (self.rnn, self.num_ff, self.num_rnn, self.hidden) == TYPES[self.type] else "custom"
        )
        return f"{name} ({self.rnn.upper()}, {self.num_ff} FF, {self.num_rnn} RNN, {self.hidden})"

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> R2D2Config:
        """Inverse of :meth:`to_dict`; unknown keys are an error (a typo must not pass silently)."""
        known = {f.name for f in fields(cls)}
        bad = sorted(set(d) - known)
        if bad:
            raise ValueError(f"unknown R2D2Config field(s): {', '.join(bad)}")
        return cls(**d)

    def replace(self, **kw) -> R2D2Config:
        return dataclasses.replace(self, **kw)


# ---------------------------------------------------------------------------------------------------- presets
# Each preset is a dict of overrides of the paper defaults. Method/SAD/OP/AUX/type are set by the caller.
PRESETS: dict[str, dict] = {
    # the paper's pre-training run (days on 80 CPU threads + GPUs)
    "paper": {},
    # learns visibly on 2 CPU cores in minutes: BC warm start from a rule agent, then short RL fine-tuning
    "cpu_small": dict(
        num_games=128,
        replay_capacity=4096,
        burn_in=512,
        batch_size=32,
        act_steps_per_round=8,
        updates_per_round=1,
        total_updates=300,
        target_sync=100,
        eval_every=100,
        eval_games=500,
        bc_updates=1000,
        bc_games=2048,
        bc_batch_size=64,
        bc_lr=2e-3,
        bc_loss="ce",
        bc_td_weight=0.25,
        lr=6.25e-5,
        torch_threads=1,
    ),
    # the trained default pool: BC 6000 updates of 64 sequences on fresh teacher games, then 400 RL updates
    "cpu_pool": {},  # filled in below from cpu_small
    # CI: seconds; tiny network (Type-1 shape at hidden 64)
    "smoke": dict(
        hidden=64,
        num_games=16,
        replay_capacity=256,
        burn_in=32,
        batch_size=8,
        act_steps_per_round=8,
        updates_per_round=1,
        total_updates=20,
        target_sync=10,
        eval_every=10,
        eval_games=32,
        bc_updates=0,
        bc_games=64,
        bc_lr=1e-3,
        lr=1e-3,
        torch_threads=1,
    ),
}


PRESETS["cpu_pool"] = dict(
    PRESETS["cpu_small"],
    total_updates=400,
    eval_every=200,
    eval_games=1000,
    bc_updates=6000,
    bc_games=4096,
    bc_lr_final=2e-4,
)

# the value recipe (lh_bench.agents.r2d2.value_recipe, docs/pool.md "Value learners"): the cpu_pool warm start
# (cross-entropy + 0.25 TD on fresh teacher games, 6000 updates; 2500 left a clone at self-play 5.9), then 2000
# self-play RL updates with the large-margin anchor towards the warm-started network held at weight 1, the
# learning rate falling from 2.5e-4 to 6.25e-5
PRESETS["cpu_value"] = dict(
    PRESETS["cpu_pool"],
    recipe="value",
    lr=2.5e-4,
    rl_lr_final=6.25e-5,
    total_updates=2000,
    rl_anchor_weight=1.0,
    rl_anchor_final=1.0,
    rl_anchor_updates=2000,
    target_sync=100,
    eval_every=500,
)


def make_config(
    preset: str = "paper",
    *,
    method: str = "iql",
    sad: bool = False,
    other_play: bool = False,
    aux_weight: float = 0.0,
    type: int = 1,  # noqa: A002 - the paper's word
    **overrides,
) -> R2D2Config:
    """The preset's config for one method: e.g. ``make_config("cpu_small", method="vdn", sad=True, type=1)``."""
    if preset not in PRESETS:
        raise ValueError(f"unknown budget {preset!r}; known: {', '.join(PRESETS)}")
    kw = dict(PRESETS[preset])
    kw.update(method=method, sad=sad, other_play=other_play, aux_weight=aux_weight, type=type)
    kw.update(overrides)
    return R2D2Config(**kw)


def parse_method(text: str) -> dict:
    """'iql', 'vdn', 'sad', 'iql+op', 'iql+aux', 'sad+aux+op', 'vdn_op', ... -> make_config keyword arguments.

    'sad' alone means SAD trained with VDN, as in the paper's pool (``sad*`` agents use ``method=vdn``);
    'iql+sad' gives SAD inputs with IQL training. 'aux' sets the paper's weight 0.25.
    """
    tokens = [t for t in text.lower().replace("_", "+").replace("-", "+").split("+") if t]
    allowed = {"iql", "vdn", "sad", "op", "aux"}
    bad = [t for t in tokens if t not in allowed]
    if bad or not tokens:
        raise ValueError(f"method {text!r}: unknown part(s) {bad or [text]}; use iql|vdn|sad plus +op, +aux")
    if len(set(tokens)) != len(tokens):
        raise ValueError(f"method {text!r}: repeated part")
    if "iql" in tokens and "vdn" in tokens:
        raise ValueError(f"method {text!r}: iql and vdn exclude each other")
    if not {"iql", "vdn", "sad"} & set(tokens):
        raise ValueError(f"method {text!r}: needs iql, vdn or sad")
    base = "iql" if "iql" in tokens else "vdn"
    return {
        "method": base,
        "sad": "sad" in tokens,
        "other_play": "op" in tokens,
        "aux_weight": 0.25 if "aux" in tokens else 0.0,
    }
