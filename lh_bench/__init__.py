"""lh-bench: the Lifelong Hanabi benchmark (continual coordination with a pool of fixed partners)."""

__version__ = "0.1.0"
