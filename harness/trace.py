"""The evaluation game loop with a hook on every move: what ``lh-bench inspect`` and ``lh-bench replay`` record.

:func:`play_traced` plays exactly the games of :func:`lh_bench.harness.evaluate.play_games` (same resets, same
observations, same validation of every action, so the same moves and scores), and calls a *recorder* around each
engine step:

- ``recorder.before(engine, actions, running)``: the state s_t, before the move; ``actions`` int64[B, 2] (the
  seat on turn's move uid, the no-op elsewhere), ``running`` bool[B] (games not over before this step);
- ``recorder.after(engine, actions, running)``: the state s_{t+1} (``engine.state.la_*`` describe the move).

Recorders read ``engine.state`` and must not change it.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol

import numpy as np

from lh_bench.suite import HanabiEngine

from .evaluate import MAX_STEPS, Observer, Timeout, guarded_call, role_timeouts, seat_rows, validate_actions


class Recorder(Protocol):
    def before(self, engine: HanabiEngine, actions: np.ndarray, running: np.ndarray) -> None: ...

    def after(self, engine: HanabiEngine, actions: np.ndarray, running: np.ndarray) -> None: ...


def play_traced(
    engine: HanabiEngine,
    policies: Sequence[Any],
    names: Sequence[str],
    deal_seeds: np.ndarray,
    seat0: np.ndarray,
    reset_seeds: Sequence[int],
    recorder: Recorder,
    *,
    where: str = "",
    timeout: Timeout = None,
    game_offset: int = 0,
) -> np.ndarray:
    """Play one 2-player game per engine row to the end, calling ``recorder`` around every step; returns the
    final scores int64[B]. Arguments as :func:`~lh_bench.harness.evaluate.play_games` (without a learner)."""
    if engine.config.players != 2 or len(policies) != 2:
        raise ValueError("play_traced plays 2-player games between exactly two policies")
    B = engine.batch
    rows = np.arange(B)
    seats = [seat_rows(seat0, 0), seat_rows(seat0, 1)]
    if seats[0].shape != (B,) or not np.isin(seats[0], (0, 1)).all():
        raise ValueError(f"seat0 must be int[{B}] of 0/1")
    pre = f"{where}, " if where else ""
    limits = role_timeouts(timeout)
    for r, pol in enumerate(policies):
        guarded_call(names[r], f"{pre}reset", "reset", pol.reset, B, int(reset_seeds[r]), timeout=limits[r])
    engine.reset(np.asarray(deal_seeds, dtype=np.uint64))
    observer = Observer(engine, [pol.encoding for pol in policies])
    observer.start()
    noop = engine.config.noop
    first = np.ones(B, dtype=np.bool_)
    finished = np.zeros(B, dtype=np.bool_)
    greedy_of = [getattr(pol, "greedy_action", None) if observer.needs_greedy else None for pol in policies]
    for step in range(MAX_STEPS):
        obs = observer.observe()
        mask = engine.legal_mask()
        cur = engine.cur_player.astype(np.int64)
        running = ~finished
        actions = np.full((B, 2), noop, dtype=np.int64)
        greedy = np.full(B, -1, dtype=np.int64)
        at = f"{pre}step {step}"
        for r, pol in enumerate(policies):
            o = obs[pol.encoding][rows, seats[r]]
            lg = mask[rows, seats[r]]
            out = guarded_call(names[r], at, "act", pol.act, o, lg, first.copy(), timeout=limits[r])
            a = validate_actions(names[r], at, out, lg, game_offset)
            actions[rows, seats[r]] = a
            if observer.needs_greedy:
                on_turn = running & (cur == seats[r])
                g = a
                if greedy_of[r] is not None:
                    g = guarded_call(names[r], at, "greedy_action", greedy_of[r], timeout=limits[r])
                    g = validate_actions(names[r], f"{at} (greedy_action)", g, lg, game_offset)
                greedy[on_turn] = g[on_turn]
        observer.before_step(np.where(greedy == noop, -1, greedy))
        recorder.before(engine, actions, running.copy())
        engine.step(actions)
        recorder.after(engine, actions, running.copy())
        finished |= engine.done
        first[:] = False
        if finished.all():
            return engine.score.astype(np.int64).copy()
    raise RuntimeError(f"{pre}games still running after {MAX_STEPS} steps (engine bug?)")
