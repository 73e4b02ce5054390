"""The Numba Hanabi engine, its encoders and the partner pool."""

from .engine import EngineInputError, HanabiEngine
from .rules import GameConfig

__all__ = ["EngineInputError", "GameConfig", "HanabiEngine"]
