"""The learner protocol: a :class:`~lh_bench.harness.protocol.Policy` that can also be trained continually.

The harness owns the games; the learner owns its replay memory, optimiser and any lifelong-learning state
(episodic memory, Fisher information, ...). During training the harness calls, at every step of B games in
which the learner holds one seat:

1. ``act(obs, legal, first)`` for the learner's seat (exploration on: ``set_mode("train")``);
2. ``observe(obs, legal, action, reward, done, first)`` with what happened at that step for its seat:
   ``obs`` [B, D] and ``legal`` uint8[B, A] as given to ``act``, ``action`` int64[B] the action taken,
   ``reward`` float32[B] the team reward of the step (score difference), ``done`` bool[B] the game ended at
   this step, ``first`` bool[B] as given to ``act``. Rows where the seat was not on turn carry the no-op.
3. every so often ``train(num_updates)``, returning a dict of float diagnostics (losses, ...).

Around each task (one partner): ``begin_task(index, partner_id)`` and ``end_task(index, partner_id)``.
Evaluation uses ``set_mode("eval")`` (greedy, no exploration) and must not change the learner.
``state_dict()`` / ``load_state_dict(d)`` save and restore *everything* needed to resume exactly
(weights, optimiser, replay, RNG states, counters): the harness uses them for checkpoints and for the
few-shot copies it trains and throws away. ``state_dict`` returns tensors, arrays, numbers, strings, lists
and dicts only (it is written with ``torch.save`` and read back with ``weights_only=True``).
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

import numpy as np

from .protocol import Policy


@runtime_checkable
class Learner(Policy, Protocol):
    """A trainable policy for continual training (see the module docstring)."""

    def set_mode(self, mode: str) -> None:
        """``"train"`` (explore) or ``"eval"`` (greedy)."""

    def observe(
        self,
        obs: np.ndarray,
        legal: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        first: np.ndarray,
    ) -> None:
        """Receive one step of the learner seat's experience in B games."""

    def train(self, num_updates: int) -> dict[str, float]:
        """Run ``num_updates`` gradient updates; return diagnostics."""

    def begin_task(self, index: int, partner_id: str) -> None:
        """A new task (partner) starts."""

    def end_task(self, index: int, partner_id: str) -> None:
        """The task ends (lifelong-learning methods consolidate here)."""

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to restore the learner exactly."""

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore from :meth:`state_dict`."""
