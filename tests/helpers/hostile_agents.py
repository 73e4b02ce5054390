"""Learners and partners that attack the harness: they hang, swallow the timeout, hold the interpreter lock, exit,
raise MemoryError, or hold state that cannot be checkpointed. Each misbehaves from the first training epoch of
the second task on (like :mod:`cl_helpers`' bad learners) unless it attacks at construction.
"""

from __future__ import annotations

import ctypes
import signal
import sys
import time

import numpy as np
from cl_helpers import _Bad, _fail_at

from lh_bench.agents.linear_q import LinearQLearner


class SlowInitLearner(LinearQLearner):
    """Its constructor never returns."""

    def __init__(self, seed=0, budget=None, config=None):
        time.sleep(3600)


class SwallowInitLearner(LinearQLearner):
    """Its constructor catches everything, the timeout included, and goes on forever."""

    def __init__(self, seed=0, budget=None, config=None):
        while True:
            try:
                time.sleep(3600)
            except BaseException:  # noqa: S110 - the point of this agent
                pass


def _swallow_forever():
    while True:
        try:
            time.sleep(3600)
        except BaseException:  # noqa: S110
            pass


class SwallowingLearner(_Bad):
    """act catches the timeout signal's exception and keeps sleeping."""

    def corrupt(self, a, legal):
        _swallow_forever()


class SignalEaterLearner(_Bad):
    """act ignores SIGALRM and sleeps."""

    def corrupt(self, a, legal):
        signal.signal(signal.SIGALRM, signal.SIG_IGN)
        time.sleep(3600)
        return a


class GilLearner(_Bad):
    """act blocks SIGALRM and sleeps an hour inside C code that holds the GIL (ctypes.PyDLL keeps it): neither the
    signal nor a thread can stop it."""

    def corrupt(self, a, legal):
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGALRM})
        ctypes.PyDLL(None).sleep(3600)
        return a


class ExitInTrainLearner(LinearQLearner):
    """train calls sys.exit(0) in the second task."""

    def train(self, num_updates):
        if self.task == 1:
            sys.exit(0)
        return super().train(num_updates)


class ExitInInitLearner(LinearQLearner):
    def __init__(self, seed=0, budget=None, config=None):
        sys.exit(3)


class MemoryLearner(LinearQLearner):
    """train raises MemoryError in the second task."""

    def train(self, num_updates):
        if self.task == 1:
            raise MemoryError("cannot allocate 7 TiB")
        return super().train(num_updates)


class InterruptLearner(LinearQLearner):
    """train raises KeyboardInterrupt in the second task (as Ctrl-C would)."""

    def train(self, num_updates):
        if self.task == 1:
            raise KeyboardInterrupt
        return super().train(num_updates)


class UnpicklableLearner(LinearQLearner):
    """state_dict holds a lambda from the start."""

    def state_dict(self):
        return {**super().state_dict(), "hook": lambda: 0}


class LaterUnpicklableLearner(LinearQLearner):
    """state_dict holds a lambda once the second task has begun."""

    def state_dict(self):
        sd = super().state_dict()
        if self.task == 1:
            sd["hook"] = lambda: 0
        return sd


class NotADictLearner(LinearQLearner):
    def state_dict(self):
        return [1, 2, 3]


class ExitPartner:
    """A code partner whose act calls sys.exit(0)."""

    encoding = "hle"

    def reset(self, batch_size, seed):
        pass

    def act(self, obs, legal, first):
        sys.exit(0)


class GoodPartner:
    """A legal code partner (always the first legal move)."""

    encoding = "hle"

    def reset(self, batch_size, seed):
        pass

    def act(self, obs, legal, first):
        return np.argmax(legal, axis=1)


__all__ = [name for name in dir() if name.endswith(("Learner", "Partner"))] + ["_fail_at"]
