"""Deliberately broken policies for the conformance-checker tests; each breaks exactly one rule.

``EXPECTED_FAILURE`` maps a class name to the check that must catch it; ``LOAD_ERRORS`` to a phrase of the
loader's one-line error.
"""

import time

import numpy as np

NOOP = 20  # 2 players


class _Base:
    encoding = "hle"

    def reset(self, batch_size, seed):
        self.rng = np.random.default_rng(seed)

    def legal_random(self, legal):
        return (self.rng.random(legal.shape) * legal).argmax(axis=1)


class RaisesAgent(_Base):
    def act(self, obs, legal, first):
        raise RuntimeError("boom\nsecond line")


class IllegalAgent(_Base):
    """Plays the first illegal move (or the no-op, illegal on turn) for the seat on turn."""

    def act(self, obs, legal, first):
        a = self.legal_random(legal)
        on_turn = legal[:, NOOP] == 0
        illegal = legal[:, :NOOP].argmin(axis=1)
        a[on_turn] = np.where(legal[on_turn, illegal[on_turn]] == 0, illegal[on_turn], NOOP)
        return a


class WrongShapeAgent(_Base):
    def act(self, obs, legal, first):
        return self.legal_random(legal)[:, None]


class NaNAgent(_Base):
    def act(self, obs, legal, first):
        a = self.legal_random(legal).astype(np.float64)
        a[-1] = np.nan
        return a


class FloatAgent(_Base):
    def act(self, obs, legal, first):
        return self.legal_random(legal).astype(np.float32)


class NondeterministicAgent(_Base):
    def reset(self, batch_size, seed):
        self.rng = np.random.default_rng(time.perf_counter_ns())  # ignores the seed

    def act(self, obs, legal, first):
        return self.legal_random(legal)


class NotNoopAgent(_Base):
    """Answers a seat that is not on turn with move 0 instead of the no-op."""

    def act(self, obs, legal, first):
        a = self.legal_random(legal)
        a[a == NOOP] = 0
        return a


class MutatingAgent(_Base):
    def act(self, obs, legal, first):
        a = self.legal_random(legal)
        legal[:] = 0
        return a


class MixedFirstAgent(_Base):
    """Assumes every row restarts together (a common recurrent-state bug)."""

    def act(self, obs, legal, first):
        if first.any() and not first.all():
            raise ValueError("expected first to be all-true or all-false")
        return self.legal_random(legal)


EXPECTED_FAILURE = {
    "RaisesAgent": "act",
    "IllegalAgent": "legal",
    "WrongShapeAgent": "shape",
    "NaNAgent": "nan",
    "FloatAgent": "dtype",
    "NondeterministicAgent": "determinism",
    "NotNoopAgent": "noop",
    "MutatingAgent": "no_mutation",
    "MixedFirstAgent": "first",
}


# ----------------------------------------------------------------------------- objects the loader must reject
class NoActAgent:
    encoding = "hle"

    def reset(self, batch_size, seed):
        pass


class NoEncodingAgent:
    def reset(self, batch_size, seed):
        pass

    def act(self, obs, legal, first):
        return legal.argmax(axis=1)


class BadEncodingAgent(_Base):
    encoding = "pixels"

    def act(self, obs, legal, first):
        return legal.argmax(axis=1)


class CtorRaisesAgent(_Base):
    def __init__(self):
        raise OSError("weights file missing")

    def act(self, obs, legal, first):
        return legal.argmax(axis=1)


not_a_class = 42

LOAD_ERRORS = {
    "NoActAgent": "missing act",
    "NoEncodingAgent": "missing encoding",
    "BadEncodingAgent": "unknown encoding 'pixels'",
    "CtorRaisesAgent": "raised OSError: weights file missing",
    "not_a_class": "not a class or factory",
    "Missing": "has no attribute 'Missing'",
}
