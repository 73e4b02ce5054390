"""Settings of the lifelong-learning baselines (:mod:`lh_bench.agents.baselines`) and the R2D2 config they train.

:class:`CLConfig` defaults are the values of the paper's continual-training scripts (docs/paper-protocol.md): Adam
(eps 1.5e-5) or SGD (momentum 0.8) at ``lr = final_lr = 6.25e-5`` (no ``--decay_lr``; with ``decay_lr`` the task-k
rate is ``max(initial_lr * lr_gamma**k, lr)`` with the scripts' 0.02 and 0.2), clip 5, target sync every 2500
updates of a task, batch = the budget's (32) plus as many replayed sequences for ER, EWC lambda 50000 and gamma 1,
few-shot copies at ``lr`` with a target sync every 5 updates, multi-task batch 128 (4 x 32) and buffer 163,840 (5 x
32,768). Dropout is 0 (the original parses ``--dropout_p`` and never uses it).

Sizes of the network and replay come from the budget (``replay_buffer_size``, ``burn_in``, ``batch_size``,
``episodic_memory_size``, ``few_shot_buffer_size``, ``few_shot_burn_in``). ``CPU_PRESETS`` overrides a few
values for the CPU budgets ``smoke`` and ``small`` (a higher learning rate, a small fresh network, one torch
thread, a target sync that scales with the updates per task, and multi-task batch and buffer of the budget's size,
not 4x and 5x): the paper's learning rate moves a fresh network too little in the few thousand updates those
budgets run. The ``paper`` budget uses the paper values unchanged.
"""

from __future__ import annotations

import dataclasses
from dataclasses import asdict, dataclass, fields

OPTIMIZERS = ("adam", "sgd")
FISHER_SOURCES = ("last_batch", "task_replay")
METHODS = ("naive", "er", "agem", "ewc", "mtl")
#: The baseline learners of :mod:`lh_bench.agents.baselines` by class name (``--agent lh_bench.agents.baselines:NAME``)
BASELINE_NAMES = (
    "Naive", "NaiveSGD", "ER", "ERSGD", "ERFIFO", "ERReward", "AGEM", "AGEMSGD", "EWC", "EWCSGD", "EWCOnline",
    "EWCOnlineSGD", "MTL", "MTLSGD", "StableNaive", "StableER",
)  # fmt: skip


@dataclass(frozen=True)
class CLConfig:
    """One baseline's settings (see the module docstring). 0 for an int size means "from the budget"."""

    method: str = "naive"
    # ----- optimiser and learning-rate schedule
    optimizer: str = "adam"
    lr: float = 6.25e-5  # the scripts' final_lr (= the rate of every task without decay_lr)
    decay_lr: bool = False
    initial_lr: float = 0.02  # the scripts' INITIAL_LR (inert without decay_lr)
    lr_gamma: float = 0.2
    sgd_momentum: float = 0.8
    adam_eps: float = 1.5e-5
    grad_clip: float = 5.0
    # ----- batches, target network
    batch_size: int = 0  # 0: the budget's batch_size
    target_sync: int = 2500  # updates of one task between target syncs (0: 1/10 of a task's updates, >= 10)
    # ----- episodic memory (ER / A-GEM)
    memory_size: int = 0  # per task; 0: the budget's episodic_memory_size
    memory_priority: str = "td"  # td | fifo | reward (lh_bench.agents.cl_memory)
    # ----- EWC
    ewc_lambda: float = 50_000.0
    ewc_gamma: float = 1.0
    ewc_online: bool = False
    ewc_paper_online: bool = True  # online penalty x gamma x tasks so far, as the paper's code (quirk Q5)
    fisher_source: str = "last_batch"  # last_batch: the task's last training minibatch (the paper); task_replay
    fisher_batches: int = 1  # task_replay: minibatches of the task replay averaged into the Fisher
    # ----- multi-task
    mtl_batch_factor: int = 4  # 128 = 4 x 32
    mtl_buffer_factor: int = 0  # 0: one task buffer per partner (the paper's 163,840 = 5 x 32,768)
    # ----- "stable" options
    dropout: float = 0.0  # on the outputs of the feed-forward trunk during updates only
    # ----- few-shot copies
    few_shot_lr: float = 0.0  # 0: the current task's rate (task_lr), as the paper's final_lr without decay
    few_shot_target_sync: int = 5
    few_shot_optimizer: str = "fresh"  # fresh: a new optimiser, as the paper; kept: the learner's, at few_shot_lr
    # ----- a fresh network (when the task's learner has no weights) and threads
    fresh_type: int = 2  # the paper learner iql_2p_210 is Type-2
    fresh_hidden: int = 0  # 0: the type's
    torch_threads: int = 0  # 0: leave torch's default

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f"method must be one of {METHODS}, got {self.method!r}")
        if self.optimizer not in OPTIMIZERS:
            raise ValueError(f"optimizer must be one of {OPTIMIZERS}, got {self.optimizer!r}")
        if self.fisher_source not in FISHER_SOURCES:
            raise ValueError(f"fisher_source must be one of {FISHER_SOURCES}, got {self.fisher_source!r}")
        if self.few_shot_optimizer not in ("fresh", "kept"):
            raise ValueError(f"few_shot_optimizer must be fresh or kept, got {self.few_shot_optimizer!r}")
        if self.memory_priority not in ("td", "fifo", "reward"):
            raise ValueError(f"memory_priority must be td, fifo or reward, got {self.memory_priority!r}")
        if not 0.0 <= self.dropout < 1.0:
            raise ValueError("dropout must be in [0, 1)")
        if self.lr <= 0 or self.initial_lr <= 0 or not 0 < self.lr_gamma <= 1:
            raise ValueError("need lr > 0, initial_lr > 0 and 0 < lr_gamma <= 1")
        if min(self.mtl_batch_factor, self.fisher_batches, self.few_shot_target_sync) < 1 or self.mtl_buffer_factor < 0:
            raise ValueError(
                "mtl_batch_factor, fisher_batches, few_shot_target_sync must be >= 1, mtl_buffer_factor >= 0"
            )
        if self.ewc_lambda < 0 or self.ewc_gamma < 0:
            raise ValueError("ewc_lambda and ewc_gamma must be >= 0")

    def task_lr(self, task: int) -> float:
        """The learning rate of task ``task`` (0-based)."""
        if not self.decay_lr:
            return self.lr
        return max(self.initial_lr * self.lr_gamma ** max(0, int(task)), self.lr)

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict) -> CLConfig:
        known = {f.name for f in fields(cls)}
        bad = sorted(set(d) - known)
        if bad:
            raise ValueError(f"unknown CLConfig field(s): {', '.join(bad)}")
        return cls(**d)

    def replace(self, **kw) -> CLConfig:
        return dataclasses.replace(self, **kw)


#: The ``lite`` tier's learning rate, chosen on the validation task (docs/budgets.md): the rate of the largest
#: adaptation among those at which the learner passes the no-op task over a lite task's 600 updates
LITE_LR = 5e-4
#: Overrides for the CPU budgets (applied before a class's own defaults and the constructor's options).
_CPU = dict(target_sync=0, fresh_type=1, torch_threads=1, mtl_batch_factor=1, mtl_buffer_factor=1)
CPU_PRESETS: dict[str, dict] = {
    "smoke": dict(_CPU, lr=1e-3, few_shot_lr=1e-3, fresh_hidden=32),
    "small": dict(_CPU, lr=5e-4, few_shot_lr=5e-4, fresh_hidden=128),
    "lite": dict(_CPU, lr=LITE_LR, few_shot_lr=LITE_LR, fresh_hidden=128, mtl_batch_factor=4, mtl_buffer_factor=0),
}

#: The budget keys the learner reads (the harness passes the task's budget as a dict of these keys and more).
# Fields only a few-shot copy reads: a learner state saved under other values restores into a learner with these
# (the few-shot ablation of another rate), since the training trajectory never depends on them.
FEW_SHOT_ONLY_FIELDS = ("few_shot_lr", "few_shot_target_sync", "few_shot_optimizer")

BUDGET_KEYS = (
    "epochs_per_task",
    "updates_per_epoch",
    "batch_size",
    "replay_buffer_size",
    "burn_in",
    "episodic_memory_size",
    "few_shot_buffer_size",
    "few_shot_burn_in",
)


def make_cl_config(budget_name: str, class_defaults: dict | None = None, options: dict | None = None) -> CLConfig:
    """Paper values, then the CPU preset of ``budget_name`` (if any), then ``class_defaults``, then ``options``."""
    kw: dict = {}
    kw.update(CPU_PRESETS.get(budget_name, {}))
    kw.update(class_defaults or {})
    kw.update(options or {})
    return CLConfig(**kw)


def resolved_sizes(cl: CLConfig, budget: dict, n_partners: int = 0) -> dict[str, int]:
    """The integer sizes one learner uses, from ``cl``, the budget dict and the task's number of partners."""
    missing = [k for k in BUDGET_KEYS if budget.get(k) is None]
    if missing:
        raise ValueError(f"the budget lacks {', '.join(missing)} (pass a task budget, e.g. spec.budget('smoke'))")
    b = budget
    batch = int(cl.batch_size or b["batch_size"])
    capacity = int(b["replay_buffer_size"])
    burn_in = int(b["burn_in"])
    if cl.method == "mtl":
        batch *= cl.mtl_batch_factor
        capacity *= cl.mtl_buffer_factor or max(1, int(n_partners))
    per_task = int(b["epochs_per_task"]) * int(b["updates_per_epoch"])
    sync = int(cl.target_sync) if cl.target_sync > 0 else max(10, per_task // 10)
    return {
        "base_batch": max(1, int(cl.batch_size or b["batch_size"])),
        "batch_size": max(1, batch),
        "replay_capacity": max(capacity, batch),
        "burn_in": max(1, min(burn_in, capacity)),
        "memory_size": max(1, int(cl.memory_size or b["episodic_memory_size"])),
        "few_shot_capacity": max(1, int(b["few_shot_buffer_size"])),
        "few_shot_burn_in": max(1, int(b["few_shot_burn_in"])),
        "target_sync": max(1, sync),
    }
