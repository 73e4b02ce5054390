"""The paper's lifelong-learning baselines as learners of ``lh-bench run`` (docs/paper-protocol.md#the-baselines).

Load one with ``lh-bench run TASK.yaml --agent lh_bench.agents.baselines:ER`` (names in :data:`BASELINES`):

=================  ======================================================================================
``Naive``          plain sequential fine-tuning of the R2D2 learner (fresh optimiser and replay per task)
``ER``             + episodic memory: each update adds ``batch`` sequences shared equally among the past
                   tasks' memories (prioritised within a memory) to the current batch (``ERFIFO``: uniform
                   memories; ``ERReward``: memories prioritised by |reward|; :mod:`~.cl_memory`)
``AGEM``           the current gradient is projected when it conflicts with the gradient of a reference batch
                   of ``batch`` memory sequences (:func:`~.cl_math.agem_project`)
``EWC``            offline EWC (one Fisher per task), ``EWCOnline``: one running Fisher (lambda 50000, gamma 1)
``MTL``            multi-task: one shared buffer filled by games with every partner in every epoch
                   (``multi_task = True``, which the harness honours; see :mod:`lh_bench.harness.continual`)
=================  ======================================================================================

Each has an SGD twin (``NaiveSGD``, ``ERSGD``, ...; momentum 0.8) and ``StableNaive`` / ``StableER`` use the
"stable" regime (SGD, exponential learning-rate decay from 0.02 by 0.2 per task, dropout 0.25 on the
feed-forward trunk). Other settings: subclass with :func:`variant` (``MyER = variant(ER, "MyER",
batch_size=64)``) and load ``--agent my_file.py:MyER``, or pass :class:`~.cl_config.CLConfig` fields as keyword
arguments (``RunSettings.learner_kwargs``).

**The learner's start.** The harness passes the task's learner as ``initial`` (``{"id", "weights",
"sha256", "source"}``; the harness fills ``weights`` with the pool's file when the task's learner is a learned pool
agent). A weights file (sha256-checked) gives the starting network (architecture and weights; the SAD input flag is
kept, the learner is then trained with IQL, no Other-Play, no AUX, as in the paper). Otherwise (a rule-based
or unknown id, or none) the learner starts from a **fresh** R2D2 network (``CLConfig.fresh_type`` /
``fresh_hidden``; a small one for the CPU budgets). :attr:`CLLearner.init_info` says which and why; the harness
writes it into the run manifest (``learner_init``) and the events log.

**Per task** (``begin_task``): the learning rate ``CLConfig.task_lr(k)``, a fresh optimiser (Adam or SGD) and a
fresh task replay, the target network synced at the task's first update and every ``target_sync`` updates
after. ``end_task``: ER / A-GEM store the newest ``episodic_memory_size`` sequences of the task replay as that
task's memory; EWC takes the task's Fisher from its last training minibatch (the paper's estimate: squared
minibatch gradient of the loss without the penalty / batch size; ``fisher_source="task_replay"``: from
``fisher_batches`` fresh minibatches instead) and stores the parameters.

**Few-shot copies** (the harness's ``begin_few_shot`` hook): a fresh buffer of ``few_shot_buffer_size``
sequences, burn-in ``few_shot_burn_in``, a fresh optimiser of the same kind at the current task's learning rate
(``few_shot_lr`` if set; ``few_shot_optimizer="kept"`` keeps the learner's optimiser state instead), target sync
every 5 updates, plain R2D2 updates (no replay of memories, no penalty, no dropout).

Deviations from the paper's code, on purpose: ER refreshes a memory's priorities from the TD errors of the joint
forward pass (the code runs a second forward pass on the memory batch); A-GEM updates each memory's priorities from
the reference pass (the code's third-task mix-up, quirk Q6, is not replicated); online EWC keeps the code's penalty
scale (gamma x number of finished tasks, quirk Q5) unless ``ewc_paper_online=False``; dropout exists (the code
parses it and never uses it).

State: ``state_dict`` holds the R2D2 learner's state (weights, optimiser, task replay, partial episodes, RNGs)
plus the baseline's (settings, counters, episodic memories, Fishers and anchors, the dropout generator), so a
restored copy acts and updates bit for bit like the original.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np
import torch
from torch import nn

from lh_bench.errors import LhBenchError
from lh_bench.suite.rules import GameConfig

from .cl_config import BASELINE_NAMES, FEW_SHOT_ONLY_FIELDS, CLConfig, make_cl_config, resolved_sizes
from .cl_math import agem_project, ewc_penalty, fisher_from_grads, flat_grad, online_fisher, set_flat_grad
from .cl_memory import EpisodicMemory
from .r2d2.agent import R2D2Agent, load_r2d2_policy
from .r2d2.config import R2D2Config
from .r2d2.net import num_params

BATCH_KEYS_T = ("x", "legal", "action", "reward", "aux")  # time-major fields of a decoded batch


# ------------------------------------------------------------------------------------------ the starting network
@dataclass
class InitialNetwork:
    """Where the learner starts: ``net`` (state dict of the online network) and its ``config``, or None for a
    fresh network; ``info`` is what the run manifest records."""

    net: dict | None
    config: R2D2Config | None
    info: dict


_INITIAL_CACHE: dict[tuple, InitialNetwork] = {}


def resolve_initial(initial: dict | None, game: GameConfig, device: str = "cpu") -> InitialNetwork:
    """The starting network named by the harness's ``initial`` (see the module docstring); cached per file.

    ``initial``: ``{"id", "weights", "sha256", "source"}``; ``weights`` is a file (the task's own, ``source``
    "weights", or a learned pool agent's, ``source`` "pool") or None, and then ``why_fresh`` may say why."""
    initial = dict(initial or {})
    lid, path, sha = initial.get("id"), initial.get("weights"), initial.get("sha256")
    source = initial.get("source") or "weights"
    key = (lid, path, sha, source, initial.get("why_fresh"), game.players, game.hand_size)
    if key in _INITIAL_CACHE:
        return _INITIAL_CACHE[key]
    if path:
        agent = load_r2d2_policy(path, sha, device="cpu")
        if source == "pool":
            info = {"source": "pool", "learner": lid, "sha256": sha}
        else:
            info = {"source": "weights", "learner": lid, "weights": str(path), "sha256": sha}
        res = _from_agent(agent, game, info)
    elif lid:
        res = InitialNetwork(None, None, _fresh_info(lid, initial.get("why_fresh") or f"{lid!r} is not a pool id"))
    else:
        res = InitialNetwork(None, None, _fresh_info(None, "the task names no learner"))
    _INITIAL_CACHE[key] = res
    return res


def _fresh_info(lid: str | None, why: str) -> dict:
    return {
        "source": "fresh",
        "learner": lid,
        "reason": why,
        "note": "no learned default learner: the learner starts from a fresh (randomly initialised) R2D2 network",
    }


def _from_agent(agent: R2D2Agent, game: GameConfig, info: dict) -> InitialNetwork:
    if agent.game.players != game.players or agent.game.hand_size != game.hand_size:
        raise LhBenchError(
            f"learner {info.get('learner') or info.get('weights')}: its network was trained for "
            f"{agent.game.players} players, the task has {game.players}",
            2,
        )
    net = {k: v.detach().cpu().clone() for k, v in agent.online.state_dict().items()}
    return InitialNetwork(net, agent.config, info)


# ------------------------------------------------------------------------------------------ batches
def concat_batches(batches: list[dict[str, torch.Tensor]]) -> dict[str, torch.Tensor]:
    """One decoded batch from several (``SequenceReplay.decode`` form): the time-major fields zero-padded to the
    longest T and concatenated along the batch axis, ``seq_len`` concatenated. Padding lies beyond every item's
    ``seq_len``, where the loss masks it out."""
    if len(batches) == 1:
        return batches[0]
    T = max(int(b["x"].shape[0]) for b in batches)
    out: dict[str, torch.Tensor] = {}
    for key in BATCH_KEYS_T:
        if key not in batches[0]:
            continue
        parts = []
        for b in batches:
            t = b[key]
            if t.shape[0] < T:
                pad = torch.zeros((T - t.shape[0], *t.shape[1:]), dtype=t.dtype, device=t.device)
                t = torch.cat([t, pad], dim=0)
            parts.append(t)
        out[key] = torch.cat(parts, dim=1)
    out["seq_len"] = torch.cat([b["seq_len"] for b in batches], dim=0)
    return out


def _copy_tensors(d: dict) -> dict:
    return {k: v.detach().cpu().clone() for k, v in d.items()}


# ------------------------------------------------------------------------------------------ the base learner
class CLLearner(R2D2Agent):
    """The R2D2 learner with the hooks the baselines share; by itself it is :class:`Naive`.

    Constructor keywords (the harness passes those it has): ``seed``, ``budget`` (dict), ``config``
    (``GameConfig``), ``encoding`` (the spec's; ``sad_greedy`` gives a fresh network SAD inputs), ``device``,
    ``initial`` (the task's learner), ``budget_name``, ``partners`` (the task's partner ids); any other keyword
    is a :class:`CLConfig` field.
    """

    METHOD = "naive"
    DEFAULTS: dict = {}
    multi_task = False

    def __init__(
        self,
        seed: int = 0,
        budget: dict | None = None,
        config: GameConfig | None = None,
        encoding: str = "sad",
        device: str = "cpu",
        initial: dict | None = None,
        budget_name: str | None = None,
        partners: list[str] | tuple[str, ...] | None = None,
        **options: Any,
    ):
        budget = dict(budget or {})
        self.budget_name = str(budget_name or "paper")  # no name: the paper's values, no CPU preset
        self.cl: CLConfig = make_cl_config(self.budget_name, {"method": self.METHOD, **self.DEFAULTS}, options)
        self.partners = list(partners or [])  # the task's partner ids (MTL sizes its buffer by their number)
        self.sizes = resolved_sizes(self.cl, budget, len(self.partners))
        self.base_batch = self.sizes["base_batch"]  # the batch of a few-shot copy and of ER / A-GEM's memory part
        game = config or GameConfig()
        start = resolve_initial(initial, game, device)
        super().__init__(self._r2d2_config(start.config, encoding), device=device, seed=seed, game=game)
        if start.net is not None:
            self.online.load_state_dict(start.net)
            self.target.load_state_dict(self.online.state_dict())
        self.init_info = {
            **start.info,
            "class": type(self).__name__,
            "budget": self.budget_name,
            "architecture": self.config.arch_label(),
            "parameters": num_params(self.online),
            "encoding": self.encoding,
            "cl": self.cl.to_dict(),
            "sizes": dict(self.sizes),
        }
        self.task_updates = 0  # updates since the task (or few-shot copy) began: the target-sync clock
        self.few_shot = False
        self._dropout_on = False
        self.dropout_gen = torch.Generator(device=self.device)
        self.dropout_gen.manual_seed(int(seed) * 7 + 11)
        if self.cl.dropout > 0:
            for m in self.online.net:
                if isinstance(m, nn.ReLU):
                    m.register_forward_hook(self._dropout_hook)
        self._init_method()

    # ------------------------------------------------------------------ construction
    def _r2d2_config(self, start: R2D2Config | None, encoding: str) -> R2D2Config:
        """The R2D2 config: the starting network's architecture (or a fresh one) and this baseline's training
        values (IQL, no OP, no AUX: the harness gives no hidden-card targets)."""
        cl, s = self.cl, self.sizes
        if start is not None:
            arch = dict(type=start.type, rnn=start.rnn, num_ff=start.num_ff, num_rnn=start.num_rnn,
                        hidden=start.hidden, sad=start.sad)  # fmt: skip
        else:
            arch = dict(type=cl.fresh_type, hidden=cl.fresh_hidden, sad=encoding == "sad_greedy")
        return R2D2Config(
            method="iql", other_play=False, aux_weight=0.0, **arch,
            replay_capacity=s["replay_capacity"], burn_in=s["burn_in"], batch_size=s["batch_size"],
            lr=cl.task_lr(0), adam_eps=cl.adam_eps, grad_clip=cl.grad_clip, target_sync=s["target_sync"],
            torch_threads=cl.torch_threads,
        )  # fmt: skip

    def _init_method(self) -> None:
        """Method-specific state (overridden)."""

    def _new_optim(self, lr: float) -> torch.optim.Optimizer:
        if self.cl.optimizer == "sgd":
            return torch.optim.SGD(self.online.parameters(), lr=lr, momentum=self.cl.sgd_momentum)
        return torch.optim.Adam(self.online.parameters(), lr=lr, eps=self.cl.adam_eps)

    def _dropout_hook(self, module, inputs, output):
        if not self._dropout_on:
            return None
        keep = 1.0 - self.cl.dropout
        mask = torch.bernoulli(torch.full_like(output, keep), generator=self.dropout_gen)
        return output * mask / keep

    # ------------------------------------------------------------------ tasks
    def begin_task(self, index: int, partner_id: str) -> None:
        self.few_shot = False
        self.lr = self.cl.task_lr(index)
        super().begin_task(index, partner_id)  # fresh optimiser at self.lr, no replay
        self.task_updates = 0

    def end_task(self, index: int, partner_id: str) -> None:
        """Consolidate (overridden by ER / A-GEM / EWC)."""

    def begin_few_shot(self, agent_id: str) -> None:
        """The harness's few-shot copy: fresh small buffer and optimiser (``few_shot_optimizer="kept"``: the
        learner's optimiser and its state, at the few-shot rate), plain updates (module docstring)."""
        self.few_shot = True
        self.task_updates = 0
        self.lr = float(self.cl.few_shot_lr or self.cl.task_lr(max(0, self.task_index)))
        if self.cl.few_shot_optimizer == "kept":
            for group in self.optim.param_groups:
                group["lr"] = self.lr
        else:
            self.optim = self._new_optim(self.lr)
        self.drop_replay()
        self.ensure_replay(1, capacity=self.sizes["few_shot_capacity"])

    def ready(self, min_items: int | None = None) -> bool:
        if min_items is None:
            min_items = self.sizes["few_shot_burn_in"] if self.few_shot else self.sizes["burn_in"]
        return self.replay is not None and len(self.replay) >= max(1, int(min_items))

    # ------------------------------------------------------------------ updates
    def batch_size_now(self) -> int:
        return self.base_batch if self.few_shot else self.sizes["batch_size"]

    def update(self) -> dict[str, float]:
        """One update: sample the task replay, build the gradient (:meth:`_gradient`), clip, step, reprioritise."""
        if self.replay is None or len(self.replay) == 0:
            raise RuntimeError("update with an empty replay")
        sync = self.cl.few_shot_target_sync if self.few_shot else self.sizes["target_sync"]
        if self.task_updates % sync == 0:
            self.target.load_state_dict(self.online.state_dict())
        slots, w = self.replay.sample(self.batch_size_now())
        batch = self.replay.decode(slots, self.device)
        weights = torch.from_numpy(w).to(self.device)
        self.optim.zero_grad(set_to_none=True)
        self._dropout_on = self.cl.dropout > 0 and not self.few_shot
        try:
            if self.few_shot:
                stats, prio = self._plain_gradient(batch, weights)
            else:
                stats, prio = self._gradient(batch, weights)
        finally:
            self._dropout_on = False
        gn = torch.nn.utils.clip_grad_norm_(self.online.parameters(), self.cl.grad_clip)
        self.optim.step()
        self.replay.update_priority(slots, prio)
        self.num_updates += 1
        self.task_updates += 1
        stats["grad_norm"] = float(gn)
        return stats

    def _plain_gradient(self, batch: dict, weights: torch.Tensor) -> tuple[dict, np.ndarray]:
        loss, prio, stats = self.loss(batch, weights)
        loss.backward()
        return stats, prio

    def _gradient(self, batch: dict, weights: torch.Tensor) -> tuple[dict, np.ndarray]:
        """Leave the update's gradient in ``.grad``; return (stats, new priorities of the current batch)."""
        return self._plain_gradient(batch, weights)

    # ------------------------------------------------------------------ save / restore
    def _method_state(self) -> dict:
        return {}

    def _load_method_state(self, d: dict) -> None:
        """Restore what :meth:`_method_state` saved."""

    def state_dict(self) -> dict:
        d = super().state_dict()
        d["cl"] = {
            "class": type(self).__name__,
            "config": self.cl.to_dict(),
            "sizes": dict(self.sizes),
            "task_updates": self.task_updates,
            "few_shot": self.few_shot,
            "dropout_gen": self.dropout_gen.get_state(),
            "method": self._method_state(),
        }
        return d

    def load_state_dict(self, d: dict) -> None:
        c = d.get("cl")
        if c is None:
            raise ValueError("not a baseline learner's state_dict (no 'cl' entry)")
        saved = dataclasses.replace(
            CLConfig.from_dict(dict(c["config"])), **{f: getattr(self.cl, f) for f in FEW_SHOT_ONLY_FIELDS}
        )
        if saved != self.cl or dict(c["sizes"]) != self.sizes:
            raise ValueError(f"state_dict was saved by a {c.get('class')} learner with other settings or sizes")
        self.few_shot = bool(c["few_shot"])
        super().load_state_dict(d)
        self.task_updates = int(c["task_updates"])
        self.dropout_gen.set_state(c["dropout_gen"])
        self._load_method_state(c["method"])


class Naive(CLLearner):
    """Plain sequential fine-tuning (see the module docstring)."""


# ------------------------------------------------------------------------------------------ memory-based
class _MemoryLearner(CLLearner):
    """Shared by ER and A-GEM: the episodic memory filled at ``end_task``."""

    def _init_method(self) -> None:
        self.memory = EpisodicMemory(self.sizes["memory_size"], self.cl.memory_priority, seed=self.seed)

    def end_task(self, index: int, partner_id: str) -> None:
        if self.replay is not None and len(self.replay) > 0:
            self.memory.add_task(self.replay)

    def memory_batch(self, n: int) -> tuple[list, dict | None, torch.Tensor | None]:
        """(parts ``[(memory, slots, weights)]``, decoded batch, IS weights) of ``n`` memory sequences."""
        parts = self.memory.sample(n)
        if not parts:
            return [], None, None
        batch = concat_batches([self.memory.memories[i].decode(s, self.device) for i, s, _ in parts])
        w = torch.from_numpy(np.concatenate([w for _, _, w in parts])).to(self.device)
        return parts, batch, w

    def _refresh(self, parts: list, prio: np.ndarray) -> None:
        o = 0
        for i, s, _ in parts:
            self.memory.update_priority(i, s, prio[o : o + len(s)])
            o += len(s)

    def _method_state(self) -> dict:
        return {"memory": self.memory.state_dict()}

    def _load_method_state(self, d: dict) -> None:
        self.memory.load_state_dict(d["memory"], self.layout(1))


class ER(_MemoryLearner):
    """Experience replay (Chaudhry et al. 2019, the paper's ``make_batch_ER``): the current batch of B plus B
    memory sequences, ``B // m`` from each of the m past tasks (the first ``B % m`` one more), one step on the
    IS-weighted mean loss of all 2B."""

    METHOD = "er"

    def _gradient(self, batch, weights):
        parts, mem, w_mem = self.memory_batch(self.base_batch)
        if mem is None:
            return self._plain_gradient(batch, weights)
        k = int(weights.shape[0])
        loss, prio, stats = self.loss(concat_batches([batch, mem]), torch.cat([weights, w_mem]))
        loss.backward()
        self._refresh(parts, prio[k:])
        stats["memory_items"] = float(len(prio) - k)
        return stats, prio[:k]


class AGEM(_MemoryLearner):
    """A-GEM (Chaudhry et al. 2019): project the current gradient when it conflicts with the gradient of a
    reference batch of B memory sequences shared equally among the past tasks."""

    METHOD = "agem"

    def _gradient(self, batch, weights):
        parts, ref, w_ref = self.memory_batch(self.base_batch)
        if ref is None:
            return self._plain_gradient(batch, weights)
        params = list(self.online.parameters())
        ref_loss, ref_prio, _ = self.loss(ref, w_ref)
        ref_loss.backward()
        g_ref = flat_grad(params)
        self.optim.zero_grad(set_to_none=True)
        loss, prio, stats = self.loss(batch, weights)
        loss.backward()
        g, projected = agem_project(flat_grad(params), g_ref)
        if projected:
            set_flat_grad(params, g)
        self._refresh(parts, ref_prio)
        stats["ref_loss"] = float(ref_loss.detach())
        stats["projected"] = float(projected)
        return stats, prio


# ------------------------------------------------------------------------------------------ EWC
class EWC(CLLearner):
    """Elastic weight consolidation, offline (one Fisher and anchor per finished task) or online
    (``ewc_online``: one running Fisher); ``loss += ewc_lambda * penalty`` (:mod:`~.cl_math`)."""

    METHOD = "ewc"

    def _init_method(self) -> None:
        self.fishers: list[dict[str, torch.Tensor]] = []  # offline: one per task; online: at most one
        self.anchors: list[dict[str, torch.Tensor]] = []
        self.tasks_done = 0
        self.last_grad: dict[str, torch.Tensor] | None = None  # the last training minibatch's loss gradient
        self.last_batch = 0

    def penalty(self) -> torch.Tensor:
        """The EWC penalty of the current parameters (0 before the first task ends)."""
        params = dict(self.online.named_parameters())
        if not self.fishers:
            return torch.zeros((), device=self.device)
        if self.cl.ewc_online:
            scale = self.cl.ewc_gamma * self.tasks_done if self.cl.ewc_paper_online else 1.0
        else:
            scale = 1.0
        return ewc_penalty(params, zip(self.fishers, self.anchors), scale)

    def _gradient(self, batch, weights):
        loss, prio, stats = self.loss(batch, weights)
        loss.backward()
        if self.cl.fisher_source == "last_batch":  # the Fisher of the task's last update (the paper's code)
            self.last_grad = {
                n: (p.grad.detach().clone() if p.grad is not None else torch.zeros_like(p))
                for n, p in self.online.named_parameters()
            }
            self.last_batch = int(weights.shape[0])
        if self.fishers:
            pen = self.penalty()
            (self.cl.ewc_lambda * pen).backward()
            stats["ewc_penalty"] = float(pen.detach())
        return stats, prio

    def estimate_fisher(self) -> dict[str, torch.Tensor]:
        """``fisher_source = "task_replay"``: the paper's estimator (squared IS-weighted minibatch gradient / batch
        size) averaged over ``fisher_batches`` fresh minibatches of the task replay (priorities untouched, no
        dropout)."""
        bs = self.batch_size_now()
        named = list(self.online.named_parameters())
        total = {n: torch.zeros_like(p) for n, p in named}
        for _ in range(self.cl.fisher_batches):
            slots, w = self.replay.sample(bs)
            self.optim.zero_grad(set_to_none=True)
            loss, _, _ = self.loss(self.replay.decode(slots, self.device), torch.from_numpy(w).to(self.device))
            loss.backward()
            grads = {n: (p.grad if p.grad is not None else torch.zeros_like(p)) for n, p in named}
            for n, f in fisher_from_grads(grads, bs).items():
                total[n] += f / self.cl.fisher_batches
        self.optim.zero_grad(set_to_none=True)
        return total

    def end_task(self, index: int, partner_id: str) -> None:
        if self.cl.fisher_source == "last_batch":
            if self.last_grad is None:
                return  # no update in this task: no Fisher (as the code when a task ends early)
            fisher = fisher_from_grads(self.last_grad, self.last_batch)
            self.last_grad = None
        elif self.replay is None or len(self.replay) == 0:
            return
        else:
            fisher = self.estimate_fisher()
        star = {k: v.detach().clone() for k, v in self.online.named_parameters()}
        if self.cl.ewc_online:
            old = self.fishers[0] if self.fishers else None
            self.fishers, self.anchors = [online_fisher(fisher, old, self.cl.ewc_gamma)], [star]
        else:
            self.fishers.append(fisher)
            self.anchors.append(star)
        self.tasks_done += 1

    def _method_state(self) -> dict:
        return {
            "fishers": [_copy_tensors(f) for f in self.fishers],
            "anchors": [_copy_tensors(a) for a in self.anchors],
            "tasks_done": self.tasks_done,
            "last_grad": None if self.last_grad is None else _copy_tensors(self.last_grad),
            "last_batch": self.last_batch,
        }

    def _load_method_state(self, d: dict) -> None:
        self.fishers = [{k: v.to(self.device) for k, v in f.items()} for f in d["fishers"]]
        self.anchors = [{k: v.to(self.device) for k, v in a.items()} for a in d["anchors"]]
        self.tasks_done = int(d["tasks_done"])
        g = d.get("last_grad")
        self.last_grad = None if g is None else {k: v.to(self.device) for k, v in g.items()}
        self.last_batch = int(d.get("last_batch", 0))


# ------------------------------------------------------------------------------------------ multi-task
class MTL(CLLearner):
    """Multi-task learning: ``multi_task = True`` makes the harness play every epoch's games with all partners
    (split evenly) and warm up once with each; one shared buffer (``mtl_buffer_factor`` x the budget's), batch
    ``mtl_batch_factor`` x the budget's, one optimiser for the whole run (``begin_task`` of tasks > 0 keeps
    them). The paper's upper bound: it needs every partner at once."""

    METHOD = "mtl"
    multi_task = True

    def begin_task(self, index: int, partner_id: str) -> None:
        self.few_shot = False
        if index == 0 or self.replay is None:
            self.lr = self.cl.task_lr(0)
            super().begin_task(index, partner_id)
            self.ensure_replay(1, capacity=self.sizes["replay_capacity"])
        self.task_index = int(index)


# ------------------------------------------------------------------------------------------ variants
def variant(base: type, name: str, doc: str | None = None, **defaults: Any) -> type:
    """A subclass of ``base`` named ``name`` whose :class:`CLConfig` defaults are updated with ``defaults``."""
    body = {
        "DEFAULTS": {**base.DEFAULTS, **defaults},
        "__doc__": doc or f"{base.__name__} with {', '.join(f'{k}={v!r}' for k, v in defaults.items())}.",
        "__module__": __name__,
        "__qualname__": name,
    }
    return type(name, (base,), body)


EWCOnline = variant(EWC, "EWCOnline", "Online EWC (one running Fisher, gamma 1).", ewc_online=True)
ERFIFO = variant(ER, "ERFIFO", "ER with uniform memories (alpha 0, the paper's FIFO).", memory_priority="fifo")
ERReward = variant(ER, "ERReward", "ER with memories prioritised by |reward|.", memory_priority="reward")
NaiveSGD = variant(Naive, "NaiveSGD", optimizer="sgd")
ERSGD = variant(ER, "ERSGD", optimizer="sgd")
AGEMSGD = variant(AGEM, "AGEMSGD", optimizer="sgd")
EWCSGD = variant(EWC, "EWCSGD", optimizer="sgd")
EWCOnlineSGD = variant(EWC, "EWCOnlineSGD", ewc_online=True, optimizer="sgd")
MTLSGD = variant(MTL, "MTLSGD", optimizer="sgd")
STABLE = dict(optimizer="sgd", decay_lr=True, dropout=0.25)
_STABLE_DOC = "the 'stable' regime: SGD, lr decay 0.02 x 0.2^k, dropout 0.25."
StableNaive = variant(Naive, "StableNaive", f"Naive, {_STABLE_DOC}", **STABLE)
StableER = variant(ER, "StableER", f"ER, {_STABLE_DOC}", **STABLE)

#: name -> class of every shipped baseline
BASELINES: dict[str, type] = {name: globals()[name] for name in BASELINE_NAMES}
