"""A minimal complete agent (the example of ``lh_bench.harness.protocol``): uniformly random legal moves.

Check it with ``lh-bench check agent examples/random_agent.py:RandomAgent``.
"""

import numpy as np


class RandomAgent:
    encoding = "hle"

    def reset(self, batch_size, seed):
        self.rng = np.random.default_rng(seed)

    def act(self, obs, legal, first):
        noise = self.rng.random(legal.shape) * legal  # only legal actions get a positive score
        return noise.argmax(axis=1)
