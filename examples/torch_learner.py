"""A complete, small continual learner in torch: an MLP Q-network trained on Monte-Carlo returns.

This is the example of docs/learners.md. It implements every method of ``lh_bench.harness.learner.Learner`` and
one optional hook (``begin_few_shot``); it is meant to be copied and changed, not to be competitive.

Check it and run it::

    lh-bench check agent examples/torch_learner.py:MLPLearner --learner
    lh-bench run smoke --agent examples/torch_learner.py:MLPLearner --budget smoke --out runs/mlp

Model: ``Q(s, .) = MLP(obs)`` with one hidden layer of ``hidden`` units, on the task's ``encoding`` (the
harness feeds the learner in the encoding its ``encoding`` attribute names, so taking the task's one keeps the
learner comparable with the baselines). Acting: greedy over legal actions in ``"eval"`` mode, epsilon-greedy in
``"train"`` mode. Learning: each own move is stored when its game ends, with the discounted sum of the team
rewards from that move to the game's end; an update regresses ``Q(s, a)`` on it (Huber loss, Adam).

The learner ignores the harness's ``initial`` keyword (the task's pool learner is an R2D2 network, not this MLP):
its constructor does not take it, and the run manifest says so.
"""

from __future__ import annotations

import copy
from typing import Any

import numpy as np
import torch
from torch import nn

OBS_SIZE = {"hle": 658, "sad": 783, "sad_greedy": 838}


class MLPLearner:
    """An epsilon-greedy MLP Q-learner with a replay buffer of own moves (see the module docstring).

    Keywords the harness offers and this constructor takes: ``seed`` (the training seed), ``budget`` (the budget
    preset as a dict: ``batch_size``, ``replay_buffer_size``, ``few_shot_buffer_size``, ...), ``encoding`` (the
    task's) and ``device``. ``hidden``, ``lr``, ``epsilon`` and ``gamma`` are this learner's own options
    (``lh-bench run --learner-arg hidden=128``).
    """

    def __init__(
        self,
        seed: int = 0,
        budget: dict | None = None,
        encoding: str = "sad",
        device: str = "cpu",
        hidden: int = 64,
        lr: float = 1e-3,
        epsilon: float = 0.1,
        gamma: float = 0.99,
    ):
        budget = dict(budget or {})
        self.encoding = encoding if encoding in OBS_SIZE else "sad"
        self.device = torch.device(device)
        self.batch_size = int(budget.get("batch_size", 32))
        self.task_capacity = int(budget.get("replay_buffer_size", 1024)) * 40  # about 40 own moves per game
        self.few_shot_capacity = int(budget.get("few_shot_buffer_size", 256)) * 40
        self.epsilon, self.gamma = float(epsilon), float(gamma)
        self.hidden, self.lr = int(hidden), float(lr)
        gen = torch.Generator().manual_seed(int(seed))
        self.net = nn.Sequential(nn.Linear(OBS_SIZE[self.encoding], self.hidden), nn.ReLU(), nn.Linear(self.hidden, 21))
        with torch.no_grad():  # initialised from the seed alone, not from torch's global generator
            for p in self.net.parameters():
                p.copy_(torch.empty_like(p).uniform_(-0.05, 0.05, generator=gen))
        self.net.to(self.device)
        self.opt = torch.optim.Adam(self.net.parameters(), lr=self.lr)
        self.sample_rng = np.random.default_rng(int(seed) + 1)
        self.act_rng = np.random.default_rng(int(seed))
        self.mode = "eval"
        self.updates = 0
        self._new_buffer(self.task_capacity)
        self._episodes: list[list] = []

    # ---------------------------------------------------------------- Policy
    def reset(self, batch_size: int, seed: int) -> None:
        """A new batch of ``batch_size`` games: new exploration generator, empty per-game move lists."""
        self.act_rng = np.random.default_rng(seed)
        self._episodes = [[] for _ in range(batch_size)]

    def set_mode(self, mode: str) -> None:
        """``"train"`` explores with probability ``epsilon``; ``"eval"`` is greedy."""
        self.mode = mode

    def act(self, obs: np.ndarray, legal: np.ndarray, first: np.ndarray) -> np.ndarray:
        """The greedy legal action per game (epsilon-greedy in train mode); the no-op when it is the only one."""
        with torch.no_grad():
            q = self.net(torch.as_tensor(obs, dtype=torch.float32, device=self.device)).cpu().numpy()
        q = np.where(legal > 0, q, -np.inf)
        action = q.argmax(axis=1)
        if self.mode == "train":
            explore = self.act_rng.random(len(action)) < self.epsilon
            noise = self.act_rng.random(legal.shape) * legal
            action = np.where(explore, noise.argmax(axis=1), action)
        return action.astype(np.int64)

    # ---------------------------------------------------------------- Learner
    def observe(self, obs, legal, action, reward, done, first) -> None:
        """Keep the seat's own moves per game; credit every step's team reward to them; store at the game's end."""
        noop = legal.shape[1] - 1
        for g in range(len(action)):
            if first[g]:
                self._episodes[g] = []
            moves = self._episodes[g]
            if action[g] != noop:
                moves.append([obs[g].astype(np.float32), int(action[g]), 0.0])
            if moves:
                moves[-1][2] += float(reward[g])
            if done[g]:
                self._store(moves)
                self._episodes[g] = []

    def train(self, num_updates: int) -> dict[str, float]:
        """``num_updates`` Adam steps on minibatches of stored moves; the mean loss and Q of the last one."""
        if self.size == 0 or num_updates <= 0:
            return {"loss": float("nan"), "buffer": float(self.size)}
        loss_value, q_mean = 0.0, 0.0
        for _ in range(num_updates):
            idx = self.sample_rng.integers(0, self.size, size=min(self.batch_size, self.size))
            obs = torch.as_tensor(self.obs[idx], device=self.device)
            act = torch.as_tensor(self.act_ids[idx], device=self.device)
            ret = torch.as_tensor(self.ret[idx], device=self.device)
            q = self.net(obs).gather(1, act[:, None]).squeeze(1)
            loss = nn.functional.smooth_l1_loss(q, ret)
            self.opt.zero_grad()
            loss.backward()
            self.opt.step()
            self.updates += 1
            loss_value, q_mean = float(loss.detach()), float(q.detach().mean())
        return {"loss": loss_value, "q_mean": q_mean, "buffer": float(self.size)}

    def begin_task(self, index: int, partner_id: str) -> None:
        """A new partner: start an empty buffer (as the paper's learners do)."""
        self._new_buffer(self.task_capacity)

    def end_task(self, index: int, partner_id: str) -> None:
        """Nothing to consolidate for this learner (EWC would compute its Fisher information here)."""

    def begin_few_shot(self, agent_id: str) -> None:
        """Optional hook: this copy will be fine-tuned with ``agent_id`` alone; give it a fresh, smaller buffer."""
        self._new_buffer(self.few_shot_capacity)

    def state_dict(self) -> dict[str, Any]:
        """Weights, optimiser, buffer, generator states and counters: everything to continue exactly."""
        n = self.size
        return {
            "net": {k: v.detach().cpu().clone() for k, v in self.net.state_dict().items()},
            "opt": copy.deepcopy(self.opt.state_dict()),
            "buffer": {
                "obs": self.obs[:n].copy(),
                "act": self.act_ids[:n].copy(),
                "ret": self.ret[:n].copy(),
                "capacity": self.capacity,
                "next": self.next,
            },
            "sample_rng": copy.deepcopy(self.sample_rng.bit_generator.state),
            "updates": self.updates,
            "mode": self.mode,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`state_dict`."""
        self.net.load_state_dict(state["net"])
        self.opt.load_state_dict(state["opt"])
        buf = state["buffer"]
        self._new_buffer(int(buf["capacity"]))
        n = len(buf["act"])
        self.obs[:n], self.act_ids[:n], self.ret[:n] = buf["obs"], buf["act"], buf["ret"]
        self.size, self.next = n, int(buf["next"])
        self.sample_rng = np.random.default_rng()
        self.sample_rng.bit_generator.state = copy.deepcopy(state["sample_rng"])
        self.updates = int(state["updates"])
        self.mode = str(state["mode"])

    # ---------------------------------------------------------------- the buffer
    def _new_buffer(self, capacity: int) -> None:
        self.capacity = max(1, int(capacity))
        self.obs = np.zeros((self.capacity, OBS_SIZE[self.encoding]), dtype=np.float32)
        self.act_ids = np.zeros(self.capacity, dtype=np.int64)
        self.ret = np.zeros(self.capacity, dtype=np.float32)
        self.size = self.next = 0

    def _store(self, moves: list) -> None:
        """Discounted returns of one finished game's moves, written into the ring buffer."""
        g = 0.0
        for obs, action, reward in reversed(moves):
            g = reward + self.gamma * g
            i = self.next
            self.obs[i], self.act_ids[i], self.ret[i] = obs, action, g
            self.next = (i + 1) % self.capacity
            self.size = min(self.size + 1, self.capacity)
