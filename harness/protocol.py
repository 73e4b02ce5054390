"""The policy protocol: what any Hanabi player — rule-based, learned, or a user's own — implements.

A *policy* plays one seat in B games at once. The harness calls it at **every** step for **every** seat (the
SAD/JaxMARL convention), so recurrent agents see every observation; a seat that is not on turn must return the
no-op id (``GameConfig.noop``, 20 for 2 players), which is then the only legal action in its mask.

Shapes for B games, D = the encoding's length, A = ``GameConfig.num_actions`` (moves + no-op, 21 for 2 players):

- ``obs``: the seat's observation in the policy's ``encoding``:
  ``"hle"`` uint8[B, 658] (HLE canonical bits), ``"sad"`` float32[B, 783] (the paper's layout, V0 belief),
  ``"sad_greedy"`` float32[B, 838] (``sad`` + the partner's greedy action, for SAD agents).
- ``legal``: uint8[B, A], 1 where the action is legal.
- ``first``: bool[B], true on the first step of a new game in that row (reset recurrent state there).
- returns int64[B] (any integer dtype is accepted): an action id per game, legal under ``legal``.

A minimal complete agent::

    import numpy as np

    class RandomAgent:
        encoding = "hle"

        def reset(self, batch_size, seed):
            self.rng = np.random.default_rng(seed)

        def act(self, obs, legal, first):
            noise = self.rng.random(legal.shape) * legal  # only legal actions get a positive score
            return noise.argmax(axis=1)
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

ENCODINGS = ("hle", "sad", "sad_greedy")


@runtime_checkable
class Policy(Protocol):
    """A player of one seat in B simultaneous games (see the module docstring for shapes)."""

    encoding: str

    def reset(self, batch_size: int, seed: int) -> None:
        """Start a new batch of ``batch_size`` games; ``seed`` makes any randomness reproducible."""

    def act(self, obs: np.ndarray, legal: np.ndarray, first: np.ndarray) -> np.ndarray:
        """One action per game (int[B]), legal under ``legal``."""


@runtime_checkable
class GreedyPolicy(Policy, Protocol):
    """A policy that can also say which action it would take greedily (SAD partners read it)."""

    def greedy_action(self) -> np.ndarray:
        """int[B]: the greedy action chosen at the last ``act`` call (before exploration)."""
