"""The partner pool: its manifest, cross-play matrix and statistics, and the agents built from it."""

from .manifest import MANIFEST_PATH, POOL_DIR, Pool, PoolAgent, load_agent, load_pool

__all__ = ["MANIFEST_PATH", "POOL_DIR", "Pool", "PoolAgent", "load_agent", "load_pool"]
