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

Optional, read by the harness when present (:class:`LearnerHooks`): ``multi_task = True`` (train with every
partner in every epoch, the MTL baseline), ``begin_few_shot(agent_id)`` (called on a few-shot copy before its
burn-in, e.g. to start a fresh buffer), ``observe_partner(...)`` (the partner seat's step, with the task's
``protocol.partner_experience``), ``greedy_action()`` (for ``sad_greedy`` partners) and ``init_info`` (a
JSON-able dict saying where the learner's weights came from; written to the run manifest).

The constructor is called with the keywords of :data:`CONSTRUCTOR_KEYWORDS` that it accepts (all of them with
``**kwargs``); docs/learners.md describes each.
"""

from __future__ import annotations

from collections.abc import Mapping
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


#: The methods a learner has beyond the Policy protocol (the harness checks them when it builds one).
LEARNER_METHODS = ("set_mode", "observe", "train", "begin_task", "end_task", "state_dict", "load_state_dict")


#: The keywords the harness offers a learner's constructor (it passes those the signature names).
CONSTRUCTOR_KEYWORDS = ("seed", "budget", "budget_name", "config", "encoding", "device", "initial", "partners")


class LearnerHooks(Protocol):
    """The optional parts of a learner (see the module docstring); a learner may have any of them."""

    #: True: every epoch trains with every partner (the MTL baseline); warm-up plays every partner once.
    multi_task: bool
    #: Where the learner's weights came from (``source``: "pool", "weights" or "fresh", ...); in the manifest.
    init_info: Mapping[str, Any]

    def begin_few_shot(self, agent_id: str) -> None:
        """This copy of the learner is about to be fine-tuned few-shot with ``agent_id``."""

    def observe_partner(
        self,
        obs: np.ndarray,
        legal: np.ndarray,
        action: np.ndarray,
        reward: np.ndarray,
        done: np.ndarray,
        first: np.ndarray,
    ) -> None:
        """The partner seat's step, in the learner's encoding (only with ``protocol.partner_experience``)."""

    def greedy_action(self) -> np.ndarray:
        """int[B]: the greedy action of the last ``act`` (read when a ``sad_greedy`` policy plays with it)."""


#: The names of the optional hooks (:class:`LearnerHooks`).
LEARNER_HOOKS = ("multi_task", "init_info", "begin_few_shot", "observe_partner", "greedy_action")


def is_multi_task(learner: Any) -> bool:
    """Whether ``learner`` asks to train with every partner in every epoch."""
    return bool(getattr(learner, "multi_task", False))
