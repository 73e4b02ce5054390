"""Helpers of the continual-harness tests: broken learners and task specs (partners are pool rule agents)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import yaml

from lh_bench.agents.linear_q import LinearQLearner

HERE = Path(__file__).resolve().parent
REPO = HERE.parents[1]
LEARNER = "lh_bench.agents.linear_q:LinearQLearner"


# ------------------------------------------------------------------------------------------ bad learners
def _fail_at(learner, what: str) -> bool:
    """True from the first training epoch of the second task on (checkpoints 0-2 exist by then), unless the
    environment variable LH_TEST_BREAK is "0" (then the learner behaves like LinearQLearner)."""
    if os.environ.get("LH_TEST_BREAK", "1") == "0":
        return False
    return learner.task == 1 and learner.mode == "train" and learner.epoch_calls >= 2 and what == learner.fail_in


class _Bad(LinearQLearner):
    fail_in = "act"

    def __init__(self, seed=0, budget=None, config=None):
        super().__init__(seed=seed, budget=budget, config=config)
        self.epoch_calls = 0

    def begin_task(self, index, partner_id):
        super().begin_task(index, partner_id)
        self.epoch_calls = 0

    def reset(self, batch_size, seed):
        super().reset(batch_size, seed)
        if self.mode == "train":
            self.epoch_calls += 1

    def act(self, obs, legal, first):
        a = super().act(obs, legal, first)
        if _fail_at(self, "act"):
            return self.corrupt(a, legal)
        return a

    def corrupt(self, a, legal):
        return a

    def state_dict(self):
        return {**super().state_dict(), "epoch_calls": self.epoch_calls}

    def load_state_dict(self, state):
        super().load_state_dict(state)
        self.epoch_calls = int(state["epoch_calls"])


class RaisingLearner(_Bad):
    def corrupt(self, a, legal):
        raise RuntimeError("learner exploded\nwith a second line")


class IllegalLearner(_Bad):
    def corrupt(self, a, legal):
        on_turn = np.flatnonzero(legal[:, 20] == 0)
        b = a.copy()
        b[on_turn] = 20  # the no-op is illegal for the seat on turn
        return b


class ShapeLearner(_Bad):
    def corrupt(self, a, legal):
        return a[:, None]


class NaNLearner(_Bad):
    def corrupt(self, a, legal):
        b = a.astype(np.float64)
        b[0] = np.nan
        return b


class HangingLearner(_Bad):
    def corrupt(self, a, legal):
        time.sleep(3600)
        return a


BAD_LEARNERS = {
    "raise": ("RaisingLearner", "act raised RuntimeError: learner exploded | with a second line"),
    "illegal": ("IllegalLearner", "illegal action 20"),
    "shape": ("ShapeLearner", "act returned shape"),
    "nan": ("NaNLearner", "act returned NaN"),
    "hang": ("HangingLearner", "did not return within"),
}


# ------------------------------------------------------------------------------------------ task specs
SMOKE = {
    "epochs_per_task": 2,
    "updates_per_epoch": 5,
    "batch_size": 16,
    "replay_buffer_size": 64,
    "burn_in": 8,
    "episodic_memory_size": 8,
    "num_envs": 8,
    "runs": 1,
    "eval_every": 1,
    "eval_games": 16,
    "few_shot_updates": 2,
    "few_shot_buffer_size": 16,
    "few_shot_burn_in": 8,
}


def write_task(
    path: Path, partners=("piers", "iggi"), held_out=("outer",), smoke: dict | None = None, task_id: str = "t-cl"
) -> Path:
    """A task spec with rule partners, one held-out agent and a tiny smoke budget; returns its path."""
    spec = {
        "id": task_id,
        "version": 1,
        "encoding": "hle",
        "learner": "van-den-bergh",
        "partners": list(partners),
        "held_out": list(held_out),
        "evaluation": {"eval_every": 1, "games": 16, "few_shot": {"enabled": True, "updates": 2}},
        "seeds": {"train": [3, 4, 5, 6, 7], "eval": 77},
        "budgets": {"smoke": {**SMOKE, **(smoke or {})}},
    }
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    return path


def cli(*args: str, cwd: Path | None = None, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run ``python -m lh_bench ARGS`` in a subprocess (stdout/stderr captured as text)."""
    env = {**os.environ, "PYTHONPATH": f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    return subprocess.run(
        [sys.executable, "-m", "lh_bench", *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout
    )


def start_cli(*args: str, cwd: Path | None = None) -> subprocess.Popen:
    env = {**os.environ, "PYTHONPATH": f"{HERE}{os.pathsep}{os.environ.get('PYTHONPATH', '')}"}
    return subprocess.Popen(
        [sys.executable, "-m", "lh_bench", *args], cwd=cwd, env=env, stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


def kill9(proc: subprocess.Popen) -> None:
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=30)
