"""A user's own policy, as a file a task or ``pool cp`` names: it plays exactly like the pool's ``piers``."""

from lh_bench.harness.pool import load_agent


class PiersCopy:
    """Delegates every call to a fresh ``piers`` rule agent (so its scores are piers' scores)."""

    encoding = "hle"

    def __init__(self):
        self.inner = load_agent("piers")

    def reset(self, batch_size, seed):
        self.inner.reset(batch_size, seed)

    def act(self, obs, legal, first):
        return self.inner.act(obs, legal, first)
