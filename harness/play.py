"""The one game loop: two policies on the batched engine, with hooks, for evaluation, training and checking.

:func:`play_games` plays B 2-player games between two *roles* (policy 0 and policy 1); ``seat0`` int[B] is the
seat role 0 takes in each game (role 1 takes the other). Every step, each role's policy is called for its seat in
all B games (finished games and seats not on turn must answer the no-op), fed its own encoding:

- ``"hle"``: ``engine.encode_hle()`` uint8[B, 658];
- ``"sad"``: :func:`lh_bench.suite.observe.encode_sad` float32[B, 783];
- ``"sad_greedy"``: float32[B, 838], ``sad`` plus the SAD section: the greedy move of the seat that moved at
  the previous step (its ``greedy_action()`` if it has one, else its action), zeros on a game's first step.

Every returned action goes through a validator (by default :func:`validate_actions`: shape (B,), integer dtype,
no NaN, legal under the mask, which also covers "the no-op when not on turn"); a violation raises
:class:`AgentError` naming the agent, the game and the step; so does an exception inside the policy and (with
``timeout``) a call that takes longer than ``timeout`` seconds. Timeouts use ``SIGALRM`` in the main thread; a call
that ignores the signal, or hangs inside compiled code, is ended by the :mod:`~lh_bench.harness.watchdog` when one
is installed (``lh-bench run --timeout`` installs it).

What the callers add, through arguments rather than copies of the loop:

- ``learner_role``: that role's policy also gets ``observe(...)`` after every step (training); with
  ``partner_experience``, a learner that has ``observe_partner`` also gets the other seat's step, in the
  learner's own encoding and with the partner's move (the paper's code puts both seats' transitions into the
  learner's buffer);
- ``hooks``: objects with any of ``before_step(engine, actions, running)`` (the state s_t and the moves chosen:
  int64[B, 2], the no-op for seats not on turn; ``running`` bool[B]), ``after_step(engine, actions, running)``
  (the state s_{t+1}; ``engine.state.la_*`` describe the move) and ``redealt(engine, rows)`` (bool[B]); hooks read
  the engine and must not change it (the game viewer and ``inspect`` record games this way);
- ``episodes`` and ``redeal``: every row plays ``episodes`` games back to back, a finished row being dealt again at
  once from ``redeal(rows) -> seeds[B]`` with ``first`` true on its next step (the conformance checker's
  mid-batch restarts);
- ``validate``: a stricter validator (the conformance checker's, which tells an illegal move from a missing no-op).

Seeds: :func:`derive_seed` maps a tuple of non-negative integers to a seed in ``[0, 2**63)`` (NumPy's
``SeedSequence``), so every random choice of the harness is a function of explicit counters.
"""

from __future__ import annotations

import signal
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from lh_bench.errors import LhBenchError, one_line
from lh_bench.exit_codes import ENVIRONMENT
from lh_bench.suite.engine import HanabiEngine

from . import threads, watchdog
from .protocol import ENCODINGS

MAX_STEPS = 1000  # no 2-player game lasts this long; reaching it means the engine never ended a game


class AgentError(LhBenchError):
    """A policy misbehaved (raised, illegal/ill-shaped/NaN action, timed out, called ``sys.exit``). One line; exit
    code 1 (3 when the agent's call ran out of memory).

    ``agent`` names the policy, ``where`` the place (e.g. ``"step 12, game 3"``), ``reason`` what happened.
    Callers add context with :meth:`within`.
    """

    def __init__(self, agent: str, where: str, reason: str, exit_code: int = 1):
        self.agent, self.where, self.reason = agent, where, reason
        super().__init__(f"agent {agent}: {where}: {reason}", exit_code)

    def within(self, context: str) -> AgentError:
        """The same error with ``context`` (e.g. ``"task 1 (partner piers), epoch 3, training"``) prefixed."""
        where = f"{context}, {self.where}" if context else self.where
        return AgentError(self.agent, where, self.reason, self.exit_code)


class CallTimeout(BaseException):
    """Raised inside a policy call that ran past its time limit (a BaseException: ``except Exception`` in the
    policy does not swallow it)."""


def derive_seed(*counters: int) -> int:
    """A seed in [0, 2**63) from non-negative integer counters (deterministic, well mixed)."""
    state = np.random.SeedSequence([int(c) for c in counters]).generate_state(2, dtype=np.uint32)
    return int((int(state[0]) << 31) ^ int(state[1])) & ((1 << 63) - 1)


class _Alarm:
    """The SIGALRM handler of one limited call; ``fired`` tells whether it went off."""

    def __init__(self):
        self.fired = False

    def __call__(self, signum, frame):
        self.fired = True
        raise CallTimeout()


def guarded_call(
    agent: str, where: str, what: str, fn: Callable, *args, timeout: float | None = None, passthrough: tuple = ()
) -> Any:
    """``fn(*args)``; any exception (or running past ``timeout`` s) becomes :class:`AgentError`.

    ``SystemExit`` raised by the agent is an :class:`AgentError` too; exceptions of the types in ``passthrough``
    are raised as they are. The limit is ``SIGALRM`` in the main thread; a call that returns after its limit
    (it swallowed the signal, or ran outside the main thread) is reported when it returns, and one that does not
    return is ended by the installed :mod:`~lh_bench.harness.watchdog`, if any.
    """
    threads.pin()  # torch's thread count, which a parallel Numba region may have changed
    limited = timeout is not None and timeout > 0
    use_alarm = limited and threading.current_thread() is threading.main_thread()
    dog = watchdog.active() if limited else None
    token = dog.arm(timeout, agent, where, what) if dog is not None else None
    t0 = time.monotonic()
    alarm = _Alarm() if use_alarm else None
    old = signal.signal(signal.SIGALRM, alarm) if use_alarm else None
    try:
        try:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, float(timeout))
            result = fn(*args)
        finally:
            if use_alarm:
                signal.setitimer(signal.ITIMER_REAL, 0)
    except CallTimeout:
        raise AgentError(agent, where, f"{what} did not return within {timeout:g} s (timeout)") from None
    except (AgentError, *passthrough):
        raise
    except SystemExit as exc:
        raise AgentError(agent, where, f"{what} called sys.exit({exc.code!r})") from None
    except MemoryError as exc:  # the machine ran out of memory: an environment failure, in the agent's call
        raise AgentError(agent, where, f"{what} raised {one_line(exc)} (out of memory)", ENVIRONMENT) from None
    except Exception as exc:
        raise AgentError(agent, where, f"{what} raised {one_line(exc)}") from exc
    finally:
        if use_alarm:
            signal.signal(signal.SIGALRM, old)
        if token is not None:
            dog.disarm(token)
    if limited and (time.monotonic() - t0 > timeout or (alarm is not None and alarm.fired)):
        took = time.monotonic() - t0
        raise AgentError(agent, where, f"{what} did not return within {timeout:g} s (timeout; it returned after "
                         f"{took:.1f} s)")  # fmt: skip
    return result


def validate_actions(agent: str, where: str, out: Any, legal: np.ndarray, game_offset: int = 0) -> np.ndarray:
    """``out`` as int64[B] if every entry is legal under ``legal`` uint8[B, A]; else :class:`AgentError`.

    Games are named ``game_offset + row`` in messages."""
    B, A = legal.shape
    try:
        a = np.asarray(out)
    except Exception as exc:
        raise AgentError(agent, where, f"act returned something that is not an array ({one_line(exc)})") from None
    if a.shape != (B,):
        raise AgentError(agent, where, f"act returned shape {a.shape}, expected ({B},)")
    if a.dtype.kind in "fc":
        nan = np.flatnonzero(np.isnan(a))
        if nan.size:
            at = f"{where}, game {game_offset + int(nan[0])}"
            raise AgentError(agent, at, f"act returned NaN ({nan.size} of {B} games)")
    if a.dtype.kind not in "iu":
        raise AgentError(agent, where, f"act returned dtype {a.dtype}, expected integers")
    a = a.astype(np.int64)
    in_range = (a >= 0) & (a < A)
    ok = in_range.copy()
    ok[in_range] = legal[np.flatnonzero(in_range), a[in_range]] != 0
    if not ok.all():
        g = int(np.flatnonzero(~ok)[0])
        legal_ids = np.flatnonzero(legal[g]).tolist()
        what = "the no-op is the only legal action" if legal_ids == [A - 1] else f"legal: {legal_ids}"
        raise AgentError(agent, f"{where}, game {game_offset + g}", f"illegal action {int(a[g])} ({what})")
    return a


class Observer:
    """Builds each needed encoding of B games: ``obs[enc]`` float32/uint8[B, P, D] (see the module docstring)."""

    def __init__(self, engine: HanabiEngine, encodings: Sequence[str]):
        unknown = sorted(set(encodings) - set(ENCODINGS))
        if unknown:
            raise ValueError(f"unknown encoding(s) {unknown}; expected {', '.join(ENCODINGS)}")
        self.engine = engine
        self.cfg = engine.config
        self.encodings = tuple(dict.fromkeys(encodings))
        self.needs_greedy = "sad_greedy" in self.encodings
        B, P = engine.batch, self.cfg.players
        self._hle = np.empty((B, P, self.cfg.hle_dim), dtype=np.uint8)
        self._sad = np.empty((B, P, self.cfg.sad_dim), dtype=np.float32)
        self._tail = np.zeros((B, P, self.cfg.last_action_dim), dtype=np.float32)
        self._full = np.empty((B, P, self.cfg.sad_dim + self.cfg.last_action_dim), dtype=np.float32)
        if {"sad", "sad_greedy"} & set(self.encodings):
            from lh_bench.suite.observe import encode_sad

            self._encode_sad = encode_sad

    def start(self) -> None:
        """A new batch of games: the greedy section starts as zeros."""
        self._tail[...] = 0.0

    def observe(self) -> dict[str, np.ndarray]:
        out: dict[str, np.ndarray] = {}
        if "hle" in self.encodings:
            out["hle"] = self.engine.encode_hle(self._hle)
        if "sad" in self.encodings or "sad_greedy" in self.encodings:
            out["sad"] = self._sad = self._encode_sad(self.engine, out=self._sad)
            if "sad_greedy" in self.encodings:
                d = self.cfg.sad_dim
                self._full[..., :d] = self._sad
                self._full[..., d:] = self._tail
                out["sad_greedy"] = self._full
        return out

    def restart(self, rows: np.ndarray) -> None:
        """Rows ``rows`` (bool[B]) were dealt new games: their greedy section starts as zeros again."""
        self._tail[rows] = 0.0

    def before_step(self, greedy: np.ndarray) -> None:
        """sad_greedy: remember the SAD section of the move ``greedy`` int[B] (-1: none) of the seat on turn."""
        if self.needs_greedy:
            full = self._encode_sad(self.engine, greedy=greedy)
            self._tail[...] = full[..., self.cfg.sad_dim :]


Timeout = float | None | Sequence[float | None]


def role_timeouts(timeout: Timeout) -> tuple[float | None, float | None]:
    """(role 0, role 1) per-call limits from one limit for both or a pair."""
    if timeout is None or isinstance(timeout, int | float):
        return timeout, timeout
    t = tuple(timeout)
    if len(t) != 2:
        raise ValueError("timeout must be a number, None or a pair (one per role)")
    return t[0], t[1]


def seat_rows(seat0: np.ndarray, role: int) -> np.ndarray:
    """int64[B]: the seat of ``role`` (0 or 1) in each game, given role 0's seats ``seat0`` int[B]."""
    s = np.asarray(seat0, dtype=np.int64)
    return s if role == 0 else 1 - s


Validator = Callable[[str, str, Any, np.ndarray, int], np.ndarray]
"""``validate(agent, where, returned, legal uint8[B, A], game_offset) -> int64[B]`` or raise :class:`AgentError`."""


def _call_hooks(hooks: Sequence[Any], name: str, *args) -> None:
    for hook in hooks:
        fn = getattr(hook, name, None)
        if fn is not None:
            fn(*args)


def play_games(
    engine: HanabiEngine,
    policies: Sequence[Any],
    names: Sequence[str],
    deal_seeds: np.ndarray,
    seat0: np.ndarray,
    reset_seeds: Sequence[int],
    *,
    learner_role: int | None = None,
    partner_experience: bool = False,
    where: str = "",
    timeout: Timeout = None,
    game_offset: int = 0,
    hooks: Sequence[Any] = (),
    episodes: int = 1,
    redeal: Callable[[np.ndarray], np.ndarray] | None = None,
    validate: Validator | None = None,
    max_steps: int = MAX_STEPS,
) -> np.ndarray:
    """Play ``episodes`` games in each of the engine's B rows to the end; return the last games' scores int64[B].

    ``policies`` / ``names``: the two roles; role r sits in seat ``seat_rows(seat0, r)``. Each policy is reset
    with ``reset(B, reset_seeds[r])`` first. ``learner_role``: this role's policy also gets ``observe(obs, legal,
    action, reward, done, first)`` after every step (training). ``where`` prefixes error locations, in which
    row g is called game ``game_offset + g``. ``timeout``: per-call limit in seconds for both roles, or a pair.
    ``hooks``, ``episodes``, ``redeal``, ``validate``: see the module docstring. More than ``max_steps`` steps
    raise RuntimeError (no 2-player game is that long).
    """
    if engine.config.players != 2 or len(policies) != 2:
        raise ValueError("play_games plays 2-player games between exactly two policies")
    if episodes < 1 or (episodes > 1 and redeal is None):
        raise ValueError("episodes must be >= 1, and more than one needs redeal")
    validate = validate or validate_actions
    observe_partner = None
    if learner_role is not None and partner_experience:
        observe_partner = getattr(policies[learner_role], "observe_partner", None)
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
    games_done = np.zeros(B, dtype=np.int64)
    greedy_of = [getattr(pol, "greedy_action", None) if observer.needs_greedy else None for pol in policies]
    for step in range(max_steps):
        obs = observer.observe()
        mask = engine.legal_mask()
        cur = engine.cur_player.astype(np.int64)
        running = ~finished
        actions = np.full((B, 2), noop, dtype=np.int64)
        greedy = np.full(B, -1, dtype=np.int64)
        seen = None
        at = f"{pre}step {step}"
        for r, pol in enumerate(policies):
            o = obs[pol.encoding][rows, seats[r]]
            lg = mask[rows, seats[r]]
            out = guarded_call(names[r], at, "act", pol.act, o, lg, first.copy(), timeout=limits[r])
            a = validate(names[r], at, out, lg, game_offset)
            actions[rows, seats[r]] = a
            if observer.needs_greedy:
                on_turn = running & (cur == seats[r])
                g = a
                if greedy_of[r] is not None:
                    g = guarded_call(names[r], at, "greedy_action", greedy_of[r], timeout=limits[r])
                    g = validate(names[r], f"{at} (greedy_action)", g, lg, game_offset)
                greedy[on_turn] = g[on_turn]
            if r == learner_role:
                seen = (o, lg, a)
        if observe_partner is not None:
            pr = 1 - learner_role
            seen_partner = (obs[policies[learner_role].encoding][rows, seats[pr]], mask[rows, seats[pr]],
                            actions[rows, seats[pr]])  # fmt: skip
        observer.before_step(np.where(greedy == noop, -1, greedy))
        _call_hooks(hooks, "before_step", engine, actions, running.copy())
        reward, done = engine.step(actions)
        _call_hooks(hooks, "after_step", engine, actions, running.copy())
        newly = done & ~finished
        if seen is not None:
            reward = np.where(finished, np.float32(0.0), reward).astype(np.float32)
            pol = policies[learner_role]
            guarded_call(
                names[learner_role], at, "observe", pol.observe, seen[0], seen[1], seen[2], reward, newly.copy(),
                first.copy(), timeout=limits[learner_role],
            )  # fmt: skip
            if observe_partner is not None:
                guarded_call(
                    names[learner_role], at, "observe_partner", observe_partner, *seen_partner, reward,
                    newly.copy(), first.copy(), timeout=limits[learner_role],
                )  # fmt: skip
        first[:] = False
        games_done[newly] += 1
        again = newly & (games_done < episodes)
        finished |= newly & ~again
        if again.any():
            engine.reset(redeal(again), where=again)
            observer.restart(again)
            first[again] = True
            _call_hooks(hooks, "redealt", engine, again.copy())
        if finished.all():
            return engine.score.astype(np.int64).copy()
    raise RuntimeError(f"{pre}games still running after {max_steps} steps (engine bug?)")
