"""The R2D2 agent: a :class:`~lh_bench.harness.protocol.Policy` and :class:`~lh_bench.harness.learner.Learner`.

``R2D2Agent(config, device="auto"|"cpu"|"cuda", seed=...)`` holds the online and target :class:`R2D2Net`, the
Adam optimiser, the prioritized sequence replay (allocated on first use) and the random generators. It acts for
any number of rows at once (one row = one seat of one game, with its own recurrent state):

- Policy protocol: ``encoding`` is ``"sad"`` (783 floats) or ``"sad_greedy"`` (838, SAD agents);
  ``reset(B, seed)``, ``act(obs, legal, first)`` (epsilon-greedy in ``"train"`` mode with one epsilon per row
  drawn from the list at each ``first``, greedy in ``"eval"`` mode) and ``greedy_action()``.
- Learner protocol: ``observe`` builds each row's episode and pushes finished ones into the replay (IQL items);
  ``train(n)`` runs n prioritized updates; ``begin_task`` starts a fresh optimiser and replay (as the
  original's continual training does); ``state_dict``/``load_state_dict`` cover weights, optimiser, replay,
  partial episodes, counters and every RNG, so a restored agent continues bit for bit.
- Self-play training (:mod:`lh_bench.agents.r2d2.selfplay`) acts and records on all seats of all games with one
  network through :mod:`lh_bench.agents.r2d2.acting` (IQL: each seat its own sequences; VDN: one item per game,
  the seats' chosen-action Qs summed).

Loss (docs/paper-protocol.md): 3-step double-Q targets from the target network, Huber per step summed over
time, IS-weighted mean over the batch, ``+ aux_weight * AUX cross-entropy`` and, in the behaviour-cloning
warm start, ``+ bc_margin_weight * large-margin loss`` (``max_a[Q(a) + m * (a != a_teacher)] - Q(a_teacher)``
on the steps where the seat is on turn).

Determinism: on CPU, equal seeds and equal ``torch_threads`` give identical weights and actions.
"""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import torch
import torch.nn.functional as F

from lh_bench.errors import LhBenchError
from lh_bench.files import sha256_file
from lh_bench.suite.rules import GameConfig

from . import acting
from .config import R2D2Config
from .net import R2D2Net, greedy_from_q
from .pcg64_stream import PCG64Words
from .sequence_replay import EpisodeBuilder, ItemLayout, SequenceReplay, hle_bits_from_sad, rng_state, set_rng_state

WEIGHTS_FORMAT = "lh-bench-r2d2/1"


def resolve_device(device: str = "auto") -> torch.device:
    """ "auto" -> cuda when available, else cpu."""
    if device == "auto":
        return torch.device("cuda" if torch.cuda.is_available() else "cpu")
    if device not in ("cpu", "cuda") and not str(device).startswith("cuda:"):
        raise LhBenchError(f"device must be auto, cpu or cuda, got {device!r}")
    if str(device).startswith("cuda") and not torch.cuda.is_available():
        raise LhBenchError("device cuda requested but torch sees no CUDA device")
    return torch.device(device)


class R2D2Agent:
    """See the module docstring."""

    def __init__(
        self,
        config: R2D2Config | None = None,
        device: str = "auto",
        seed: int = 0,
        game: GameConfig | None = None,
    ):
        self.config = config or R2D2Config()
        self.game = game or GameConfig()
        self.device = resolve_device(device)
        self._on_cpu = self.device.type == "cpu"
        self.seed = int(seed)
        self._pin_threads()
        self.in_dim = self.game.sad_dim + (self.game.last_action_dim if self.config.sad else 0)
        self.num_actions = self.game.num_actions
        self.noop = self.game.noop
        with torch.random.fork_rng(devices=[]):
            torch.manual_seed(self.seed)
            self.online = R2D2Net.from_config(self.config, self.in_dim, self.num_actions, self.game.hand_size)
        self.online.to(self.device)
        self.target = copy.deepcopy(self.online)
        for p in self.target.parameters():
            p.requires_grad_(False)
        self.lr = self.config.lr
        self.optim = self._new_optim(self.lr)
        self.rng = np.random.default_rng([self.seed, 1])  # exploration (train-mode acting)
        self._rng_words: PCG64Words | None = None  # its state words for the exploration kernel
        self.eps_list = np.asarray(self.config.explore_eps(), dtype=np.float64)
        self.mode = "train"
        self.num_updates = 0
        self.bc_mode = False  # the behaviour-cloning warm start adds the large-margin loss
        self.replay: SequenceReplay | None = None
        self.builder: EpisodeBuilder | None = None
        self.partner_builder: EpisodeBuilder | None = None  # the partner seat's episodes (observe_partner)
        self._ctx: acting.RowContext | None = None
        self.task_index = -1

    # ------------------------------------------------------------------ construction helpers
    @property
    def encoding(self) -> str:
        return self.config.encoding

    def _new_optim(self, lr: float) -> torch.optim.Adam:
        return torch.optim.Adam(self.online.parameters(), lr=lr, eps=self.config.adam_eps)

    def set_lr(self, lr: float, fresh: bool = True) -> None:
        """Switch the learning rate (with a fresh Adam state when ``fresh``)."""
        self.lr = float(lr)
        if fresh:
            self.optim = self._new_optim(self.lr)
        else:
            for g in self.optim.param_groups:
                g["lr"] = self.lr

    def layout(self, seats: int = 1) -> ItemLayout:
        return ItemLayout(self.config.seq_len, seats, self.config.sad, self.config.aux_weight > 0, self.game)

    def ensure_replay(self, seats: int = 1, capacity: int | None = None, rows: int = 0) -> SequenceReplay:
        """The replay for items of ``seats`` seats (allocated on first use, or again when the layout or an
        explicitly given ``capacity`` differs) and, with ``rows``, an episode builder of that many rows."""
        lay = self.layout(seats)
        if capacity is None and (self.replay is None or self.replay.layout != lay):
            capacity = self.config.effective(self.game.players)["replay_capacity"] if seats > 1 else None
            capacity = capacity or self.config.replay_capacity
        if self.replay is None or self.replay.layout != lay or (capacity and self.replay.capacity != capacity):
            self.replay = SequenceReplay(
                lay,
                int(capacity),
                self.config.priority_exponent,
                self.config.priority_weight,
                seed=self.seed * 7919 + 17 + max(0, self.task_index),
            )
        if rows and (self.builder is None or self.builder.rows != rows or self.builder.layout != lay):
            self.builder = EpisodeBuilder(lay, rows)
        return self.replay

    def drop_replay(self) -> None:
        """Forget the replay and any partial episodes (e.g. between the warm start and RL)."""
        self.replay, self.builder, self.partner_builder = None, None, None

    # ------------------------------------------------------------------ acting
    def _pin_threads(self) -> None:
        """Re-apply ``torch_threads`` before torch work. Numba's ``omp`` threading layer shares the OpenMP
        runtime with torch, so every parallel Numba kernel (the engine's batch drivers, ``sad_from_hle``) resets
        torch's intra-op thread count to Numba's; two spinning torch threads per process made two 1-thread
        trainings side by side on 2 cores several times slower."""
        n = self.config.torch_threads
        if n > 0 and torch.get_num_threads() != n:
            torch.set_num_threads(n)

    # Policy protocol
    def reset(self, batch_size: int, seed: int) -> None:
        self._ctx = acting.new_context(self, batch_size)
        self.rng = np.random.default_rng([int(seed), 2])

    def act(self, obs: np.ndarray, legal: np.ndarray, first: np.ndarray) -> np.ndarray:
        if self._ctx is None or self._ctx.rows != obs.shape[0]:
            self.reset(obs.shape[0], self.seed)
        return acting.act_rows(self, obs, legal, first, self._ctx, explore=self.mode == "train")

    def greedy_action(self) -> np.ndarray:
        if self._ctx is None:
            raise RuntimeError("greedy_action before act")
        return self._ctx.greedy.copy()

    def set_mode(self, mode: str) -> None:
        if mode not in ("train", "eval"):
            raise ValueError(f"mode must be 'train' or 'eval', got {mode!r}")
        self.mode = mode

    # ------------------------------------------------------------------ experience
    def observe(self, obs, legal, action, reward, done, first, aux_target=None) -> None:
        """Learner protocol: one step of the learner seat in B games (float ``obs`` as given to ``act``).

        ``aux_target`` (optional uint8[B, hand*3], the own-hand trinary target) is only known to a harness
        that can see the hidden cards; without it the AUX loss of those items is zero."""
        acting.observe_rows(self, self._packed_step(obs, legal, action, reward, aux_target), first, done, seats=1)

    def observe_partner(self, obs, legal, action, reward, done, first) -> None:
        """Optional learner hook: the partner seat's step in the same B games, seen in this learner's encoding
        (``obs`` is the partner's view, ``action`` the partner's move). Its episodes go into the same replay as
        the learner's own (IQL items), as in the paper's code, through a second episode builder."""
        step = self._packed_step(obs, legal, action, reward, None)
        B = step["action"].shape[0]
        replay = self.replay if self.replay is not None else self.ensure_replay(1)
        pb = self.partner_builder
        if pb is None or pb.rows != B or not (pb.layout is replay.layout or pb.layout == replay.layout):
            self.partner_builder = pb = EpisodeBuilder(replay.layout, B)
        pb.add(step, first, done, replay, 1)

    def _packed_step(self, obs, legal, action, reward, aux_target) -> dict[str, np.ndarray]:
        """One step of B rows as the episode builder stores it (packed bits; see :meth:`observe`)."""
        obs = np.asarray(obs, dtype=np.float32)
        B = obs.shape[0]
        bits = hle_bits_from_sad(obs, self.game)
        step = {
            "obs": np.packbits(bits, axis=-1)[:, None],
            "legal": np.packbits(np.asarray(legal, dtype=np.uint8), axis=-1)[:, None],
            "action": np.asarray(action, dtype=np.int8).reshape(B, 1),
            "reward": np.rint(np.asarray(reward, dtype=np.float32)).astype(np.int8),
        }
        if self.config.sad:
            g = obs[:, self.game.sad_dim :] > 0.5
            step["greedy"] = np.packbits(g.astype(np.uint8), axis=-1)[:, None]
        if self.config.aux_weight > 0:
            a = np.zeros((B, self.game.hand_size * 3), np.uint8) if aux_target is None else aux_target
            step["aux"] = np.packbits(np.asarray(a, dtype=np.uint8), axis=-1)[:, None]
        return step

    # ------------------------------------------------------------------ learning
    def loss(self, batch: dict[str, torch.Tensor], weights: torch.Tensor):
        """(scalar loss, priority float32[K], stats) for a decoded batch of K items (see SequenceReplay.decode)."""
        self._pin_threads()
        cfg = self.config
        x, legal, action, reward, lens = batch["x"], batch["legal"], batch["action"], batch["reward"], batch["seq_len"]
        T, N = action.shape
        K = reward.shape[1]
        S = N // K
        q, o, _ = self.online(x, legal)
        t = torch.arange(T, device=x.device).unsqueeze(1)
        mask = (t < lens.unsqueeze(0)).float()
        greedy = greedy_from_q(q.detach(), legal)
        td_weight = cfg.bc_td_weight if self.bc_mode else 1.0
        stats: dict[str, float] = {}
        if td_weight > 0:
            online_qa = q.gather(2, action.unsqueeze(2)).squeeze(2)
            with torch.no_grad():
                tq, _, _ = self.target(x, legal)
                target_qa = tq.gather(2, greedy.unsqueeze(2)).squeeze(2)
            online_qa = online_qa.view(T, K, S).sum(-1)
            target_qa = target_qa.view(T, K, S).sum(-1)
            n, gamma = cfg.multi_step, cfg.gamma
            ret = torch.zeros_like(reward)
            r = reward * mask  # nothing counts after the episode's end
            for k in range(n):
                ret[: T - k] += (gamma**k) * r[k:]
            shifted = torch.zeros_like(target_qa)
            if T > n:
                shifted[: T - n] = target_qa[n:]
            boot = (t + n < lens.unsqueeze(0)).float()
            target = ret + boot * (gamma**n) * shifted
            err = (target - online_qa) * mask
            rl = F.smooth_l1_loss(err, torch.zeros_like(err), reduction="none").sum(0)
            loss = td_weight * rl
            stats["rl_loss"] = float(rl.detach().mean())
            with torch.no_grad():
                a = err.abs()
                prio = cfg.eta * a.max(0).values + (1 - cfg.eta) * a.sum(0) / lens.clamp(min=1).float()
        else:
            loss = torch.zeros(K, device=x.device)
            prio = None
        if cfg.aux_weight > 0 and "aux" in batch:
            tgt = batch["aux"].view(T, N, self.game.hand_size, 3)
            slot = tgt.sum(-1)
            logp = F.log_softmax(self.online.aux_logits(o), dim=-1)
            xent = -(tgt * logp).sum(-1)
            per_step = (xent * slot).sum(-1) / slot.sum(-1).clamp(min=1e-6)
            step_mask = mask.repeat_interleave(S, dim=1)
            aux = (per_step * step_mask).sum(0).view(K, S).sum(-1)
            loss = loss + cfg.aux_weight * aux
            stats["aux_loss"] = float(aux.detach().mean())
        if self.bc_mode:
            step_mask = mask.repeat_interleave(S, dim=1)
            on_turn = (legal[..., : self.noop].sum(-1) > 0).float() * step_mask
            if cfg.bc_loss == "ce":
                logp = F.log_softmax(q - (1.0 - legal) * 1e9, dim=-1)
                per = -logp.gather(2, action.unsqueeze(2)).squeeze(2)
            else:
                margin = cfg.bc_margin * (1.0 - F.one_hot(action, self.num_actions).float())
                best = (q + margin - (1.0 - legal) * 1e9).max(-1).values
                per = best - q.gather(2, action.unsqueeze(2)).squeeze(2)
            bc = (per * on_turn).sum(0).view(K, S).sum(-1)
            loss = loss + cfg.bc_margin_weight * bc
            with torch.no_grad():
                agree = ((greedy == action).float() * on_turn).sum() / on_turn.sum().clamp(min=1)
            stats["bc_loss"] = float(bc.detach().mean())
            stats["bc_agreement"] = float(agree)
        total = (loss * weights).mean()
        if prio is None:  # no TD term: prioritise by the item's loss per step
            prio = loss.detach() / lens.clamp(min=1).float()
        stats["loss"] = float(total.detach())
        return total, prio.cpu().numpy(), stats

    def update(self, extra_loss=None) -> dict[str, float]:
        """One prioritized update from the replay. ``extra_loss(batch, weights, stats)``, when given, returns a
        scalar tensor added to the loss (or None: nothing added), e.g. the value recipe's anchor term."""
        self._pin_threads()
        cfg = self.config
        bs = cfg.bc_batch_size if (self.bc_mode and cfg.bc_batch_size > 0) else cfg.batch_size
        if self.replay.layout.seats > 1 and cfg.vdn_halves:
            bs = max(1, bs // self.replay.layout.seats)
        slots, w = self.replay.sample(bs)
        batch = self.replay.decode(slots, self.device)
        if self.num_updates % cfg.target_sync == 0:
            self.target.load_state_dict(self.online.state_dict())
        wt = torch.from_numpy(w).to(self.device)
        loss, prio, stats = self.loss(batch, wt)
        if extra_loss is not None:
            extra = extra_loss(batch, wt, stats)
            if extra is not None:
                loss = loss + extra
        self.optim.zero_grad(set_to_none=True)
        loss.backward()
        gn = torch.nn.utils.clip_grad_norm_(self.online.parameters(), cfg.grad_clip)
        self.optim.step()
        self.replay.update_priority(slots, prio)
        self.num_updates += 1
        stats["grad_norm"] = float(gn)
        return stats

    def ready(self, min_items: int | None = None) -> bool:
        """Enough items in the replay to learn (``burn_in`` items unless given)."""
        if self.replay is None:
            return False
        if min_items is None:
            min_items = self.config.effective(self.game.players)["burn_in"] if self.replay.layout.seats > 1 else None
            min_items = self.config.burn_in if min_items is None else min_items
        return len(self.replay) >= max(1, min_items)

    def train(self, num_updates: int) -> dict[str, float]:
        """Learner protocol: ``num_updates`` updates (none before the replay holds ``burn_in`` items)."""
        if not self.ready():
            return {"updates": 0.0, "replay_size": float(0 if self.replay is None else len(self.replay))}
        acc: dict[str, float] = {}
        for _ in range(int(num_updates)):
            for k, v in self.update().items():
                acc[k] = acc.get(k, 0.0) + v
        out = {k: v / max(1, num_updates) for k, v in acc.items()}
        out["updates"] = float(num_updates)
        out["replay_size"] = float(len(self.replay))
        return out

    def begin_task(self, index: int, partner_id: str) -> None:
        """A fresh optimiser and replay per task, as in the original's continual training."""
        self.task_index = int(index)
        self.optim = self._new_optim(self.lr)
        self.drop_replay()

    def end_task(self, index: int, partner_id: str) -> None:
        """Plain R2D2 consolidates nothing."""

    # ------------------------------------------------------------------ save / restore
    def weights_dict(self) -> dict:
        """What a pool weights file holds: format tag, config, game and the online network's state dict."""
        return {
            "format": WEIGHTS_FORMAT,
            "config": self.config.to_dict(),
            "game": self.game.to_dict(),
            "net": {k: v.detach().cpu().clone() for k, v in self.online.state_dict().items()},
        }

    def load_weights(self, d: dict) -> None:
        self.online.load_state_dict(d["net"])
        self.target.load_state_dict(self.online.state_dict())

    def state_dict(self) -> dict:
        d = {
            "format": WEIGHTS_FORMAT,
            "config": self.config.to_dict(),
            "game": self.game.to_dict(),
            "seed": self.seed,
            "online": {k: v.detach().cpu().clone() for k, v in self.online.state_dict().items()},
            "target": {k: v.detach().cpu().clone() for k, v in self.target.state_dict().items()},
            "optim": self.optim.state_dict(),
            "lr": self.lr,
            "num_updates": self.num_updates,
            "bc_mode": self.bc_mode,
            "mode": self.mode,
            "task_index": self.task_index,
            "rng": rng_state(self.rng),
        }
        if self.replay is not None:
            d["replay"] = self.replay.state_dict()
            d["replay_seats"] = self.replay.layout.seats
        if self.builder is not None:
            d["builder"] = self.builder.state_dict()
        if self.partner_builder is not None:
            d["partner_builder"] = self.partner_builder.state_dict()
        if self._ctx is not None:
            d["ctx"] = {
                "hid": self._ctx.hid.detach().cpu().clone(),
                "eps": torch.from_numpy(self._ctx.eps.copy()),
                "greedy": torch.from_numpy(self._ctx.greedy.copy()),
            }
        return d

    def load_state_dict(self, d: dict) -> None:
        if R2D2Config.from_dict(dict(d["config"])) != self.config:
            raise ValueError("state_dict was saved by an agent with another config")
        self.online.load_state_dict(d["online"])
        self.target.load_state_dict(d["target"])
        self.lr = float(d["lr"])
        self.optim = self._new_optim(self.lr)
        self.optim.load_state_dict(d["optim"])
        self.num_updates = int(d["num_updates"])
        self.bc_mode = bool(d["bc_mode"])
        self.mode = str(d["mode"])
        self.task_index = int(d["task_index"])
        set_rng_state(self.rng, d["rng"])
        self.drop_replay()
        if "replay" in d:
            self.ensure_replay(int(d["replay_seats"]), capacity=int(d["replay"]["capacity"]))
            self.replay.load_state_dict(d["replay"])
        if "builder" in d:
            rows = int(d["builder"]["pos"].shape[0])
            self.builder = EpisodeBuilder(self.layout(int(d.get("replay_seats", 1))), rows)
            self.builder.load_state_dict(d["builder"])
        if "partner_builder" in d:
            rows = int(d["partner_builder"]["pos"].shape[0])
            self.partner_builder = EpisodeBuilder(self.layout(1), rows)
            self.partner_builder.load_state_dict(d["partner_builder"])
        if "ctx" in d:
            c = d["ctx"]
            self._ctx = acting.new_context(self, int(c["eps"].shape[0]))
            self._ctx.hid = c["hid"].to(self.device)
            self._ctx.eps = c["eps"].numpy().copy()
            self._ctx.greedy = c["greedy"].numpy().copy()


# ---------------------------------------------------------------------------------------------- loading
def save_weights(agent: R2D2Agent, path: str | Path) -> str:
    """Write the agent's weights file (``torch.save`` of :meth:`R2D2Agent.weights_dict`); returns its sha256."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    torch.save(agent.weights_dict(), path)
    return sha256_file(path)


def load_r2d2_policy(path: str | Path, sha256: str | None, device: str = "cpu", precision: str = "fp32") -> R2D2Agent:
    """An eval-mode :class:`R2D2Agent` from a weights file; refuses (LhBenchError) a file whose sha256 is not
    ``sha256`` (pass None only for files you just wrote yourself). ``precision``: its network's inference
    precision (:meth:`R2D2Net.set_inference_precision`)."""
    path = Path(path)
    if not path.is_file():
        raise LhBenchError(f"R2D2 weights {path} not found", 2)
    if sha256 is not None:
        actual = sha256_file(path)
        if actual != str(sha256).lower():
            raise LhBenchError(
                f"R2D2 weights {path}: sha256 mismatch (expected {sha256}, file has {actual}); refusing to load", 2
            )
    try:
        d = torch.load(path, map_location="cpu", weights_only=True)
    except Exception as exc:  # noqa: BLE001 - one line for the user
        raise LhBenchError(f"R2D2 weights {path}: cannot be read ({type(exc).__name__}: {exc})", 2) from None
    if not isinstance(d, dict) or d.get("format") != WEIGHTS_FORMAT:
        raise LhBenchError(f"R2D2 weights {path}: not an {WEIGHTS_FORMAT} file", 2)
    cfg = R2D2Config.from_dict(dict(d["config"]))
    agent = R2D2Agent(cfg.replace(torch_threads=0), device=device, seed=0, game=GameConfig(**d["game"]))
    agent.load_weights(d)
    agent.set_mode("eval")
    agent.online.set_inference_precision(precision)
    return agent
