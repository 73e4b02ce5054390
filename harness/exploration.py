"""Partners that explore during training games, as the paper's partner actors do.

In the paper's continual training every actor, the fixed partner's included, plays epsilon-greedy with the
epsilon list of R2D2 (each seat draws ``eps`` from the list at the start of each game; the list is that of
:meth:`lh_bench.agents.r2d2.config.R2D2Config.explore_eps`: base 0.1, alpha 7, 80 values, mean 0.0068).
:class:`ExploringPartner` wraps any policy so: the policy is called as usual (its recurrent state advances on its
own choices) and, in each game where the seat is on turn and ``u < eps``, its move is replaced by a uniformly
random legal move. Evaluation games never use it.
"""

from __future__ import annotations

import numpy as np

from lh_bench.agents.r2d2.config import R2D2Config

#: the paper's epsilon list (float64[80])
PAPER_EPSILONS = np.asarray(R2D2Config().explore_eps(), dtype=np.float64)
EXPLORE_STREAM = 0xE95


class ExploringPartner:
    """``policy`` with epsilon-greedy exploration (see the module docstring); ``eps_list`` float[K]."""

    def __init__(self, policy, eps_list: np.ndarray = PAPER_EPSILONS):
        self.policy = policy
        self.encoding = policy.encoding
        self.eps_list = np.asarray(eps_list, dtype=np.float64)
        self._greedy: np.ndarray | None = None

    def reset(self, batch_size: int, seed: int) -> None:
        self.policy.reset(batch_size, seed)
        self.rng = np.random.default_rng([int(seed), EXPLORE_STREAM])
        self.eps = np.zeros(int(batch_size), dtype=np.float64)

    def set_mode(self, mode: str) -> None:
        if hasattr(self.policy, "set_mode"):
            self.policy.set_mode(mode)

    def act(self, obs, legal, first):
        out = np.asarray(self.policy.act(obs, legal, first))
        self._greedy = out
        first = np.asarray(first, dtype=np.bool_)
        n_first = int(first.sum())
        if n_first:
            self.eps[first] = self.eps_list[self.rng.integers(0, len(self.eps_list), size=n_first)]
        on_turn = legal[:, :-1].any(axis=1)
        explore = on_turn & (self.rng.random(legal.shape[0]) < self.eps)
        if not explore.any() or out.shape != (legal.shape[0],):
            return out
        rows = np.flatnonzero(explore)
        out = out.astype(np.int64, copy=True)
        out[rows] = (self.rng.random((rows.size, legal.shape[1])) * legal[rows]).argmax(axis=1)
        return out

    def greedy_action(self) -> np.ndarray:
        """The move the policy chose before exploration (its own ``greedy_action`` when it has one)."""
        if hasattr(self.policy, "greedy_action"):
            return self.policy.greedy_action()
        return self._greedy
