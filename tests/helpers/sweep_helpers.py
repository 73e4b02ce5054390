"""Helpers of the sweep / executor tests: a learner whose worker process dies once, and a tiny sweep."""

from __future__ import annotations

import os
from pathlib import Path

import yaml

from lh_bench.agents.linear_q import LinearQLearner
from lh_bench.suite.rules import GameConfig

HERE = Path(__file__).resolve().parent
LEARNER = "lh_bench.agents.linear_q:LinearQLearner"
CRASH_LEARNER = f"{HERE / 'sweep_helpers.py'}:CrashOnceLearner"
CRASH_ENV = "LH_TEST_CRASH_DIR"
#: tiny but complete: 2 tasks (partners), 1 epoch each, evaluation and few-shot on
TINY_SMOKE = {"epochs_per_task": 1, "eval_games": 8, "few_shot_burn_in": 8}


class CrashOnceLearner(LinearQLearner):
    """LinearQLearner that kills its own process (``os._exit``) at its first ``train`` call of a seed, once per
    marker directory ``$LH_TEST_CRASH_DIR`` (the marker file is created first, so the retry survives)."""

    def __init__(self, seed: int = 0, budget: dict | None = None, config: GameConfig | None = None):
        super().__init__(seed=seed, budget=budget, config=config)
        self._crash_seed = int(seed)

    def train(self, num_updates: int):
        marker = Path(os.environ[CRASH_ENV]) / f"seed-{self._crash_seed}"
        if not marker.exists():
            marker.write_text(str(os.getpid()))
            os._exit(1)
        return super().train(num_updates)


def write_sweep(tmp: Path, agent: str = LEARNER, seeds=(3, 4)) -> Path:
    """A sweep of 1 task (partners piers, iggi; held out outer) x 1 agent x ``seeds`` x smoke; returns its path."""
    from cl_helpers import write_task

    write_task(tmp / "tiny.yaml", smoke=TINY_SMOKE)
    path = tmp / "sweep.yaml"
    path.write_text(yaml.safe_dump({"tasks": ["tiny.yaml"], "agents": [agent], "seeds": list(seeds)}))
    return path


def comparable(results: dict) -> dict:
    """``results`` without wall-clock fields (``seconds``, ``time``) and without the agent's name and source
    (``agent``, ``code``)."""

    def strip(x):
        if isinstance(x, dict):
            return {k: strip(v) for k, v in x.items() if k not in ("seconds", "time", "agent", "code")}
        if isinstance(x, list):
            return [strip(v) for v in x]
        return x

    return strip(results)
