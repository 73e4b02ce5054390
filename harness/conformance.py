"""Conformance checker for policies (in the spirit of Gymnasium's ``check_env``): ``lh-bench check agent``.

The policy is driven in 2-player games on :class:`~lh_bench.suite.HanabiEngine` in three scenarios, so it plays
both seats: ``self-play`` (two instances), ``seat 0 vs random`` and ``seat 1 vs random`` (a random-legal
partner). Each scenario runs ``games`` rows (B = ``games``) and every row plays ``episodes`` games back to back:
a finished row is re-dealt at once and its ``first`` flag is true on the next step, so restarts happen mid-batch.
Rows that finished all their games stay finished (only the no-op is legal there) until every row is done.

Checks (one row each in the report; the first failure of a scenario ends that scenario):

``encoding``     the policy's encoding is known and its observations can be produced;
``reset``        ``reset(B, seed)`` does not raise;
``act``          ``act`` does not raise;
``shape``        ``act`` returns shape (B,);
``nan``          a float return holds no NaN;
``dtype``        the return has an integer dtype;
``legal``        the seat on turn plays a legal move;
``noop``         seats not on turn (and every seat of a finished game) play the no-op;
``first``        ``act`` copes with ``first`` true for only some rows (mid-batch restarts);
``no_mutation``  ``act`` leaves its ``obs`` and ``legal`` arrays unchanged;
``greedy``       (``sad_greedy`` policies with ``greedy_action``) it returns int[B];
``determinism``  resetting with the same seed and replaying gives identical actions;
``speed``        actions per second inside ``act`` (reported, never failed).

Seeds: deals come from ``numpy.random.default_rng([seed, scenario])``; the policy in seat p is reset with
``seed + p``; the random partner uses ``default_rng([seed, scenario, 99])``.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field

import numpy as np

from lh_bench.errors import one_line
from lh_bench.suite import GameConfig, HanabiEngine

from .learner import LEARNER_METHODS
from .play import AgentError, play_games
from .protocol import ENCODINGS, Policy

CHECK_NAMES = (
    "encoding",
    "reset",
    "act",
    "shape",
    "nan",
    "dtype",
    "legal",
    "noop",
    "first",
    "no_mutation",
    "greedy",
    "determinism",
    "speed",
)
SCENARIOS = ("self-play", "seat 0 vs random", "seat 1 vs random")
RANDOM = "random"  # marker for the random-legal partner seat


@dataclass
class Failure:
    """The first failure of one check: where (scenario, step, game, seat) and why (one line)."""

    check: str
    scenario: str
    step: int | None
    game: str  # a game index, a list of them, or "all"
    seat: int | None
    reason: str

    def where(self) -> str:
        parts = [self.scenario]
        if self.step is not None:
            parts.append(f"step {self.step}")
        parts.append(f"game {self.game}")
        if self.seat is not None:
            parts.append(f"seat {self.seat}")
        return ", ".join(parts)

    def line(self) -> str:
        return f"{self.check}: {self.where()}: {self.reason}"


@dataclass
class CheckResult:
    """One row of the report; ``status`` is "pass", "FAIL", "skip" or "info"."""

    name: str
    status: str
    detail: str
    failure: Failure | None = None


@dataclass
class ConformanceReport:
    agent: str
    encoding: str
    games: int
    seed: int
    checks: list[CheckResult] = field(default_factory=list)
    actions_per_s: float = float("nan")

    @property
    def passed(self) -> bool:
        return all(c.status != "FAIL" for c in self.checks)

    @property
    def failures(self) -> list[Failure]:
        return [c.failure for c in self.checks if c.failure is not None]

    def result(self, name: str) -> CheckResult:
        return next(c for c in self.checks if c.name == name)

    def to_dict(self) -> dict:
        return {
            "agent": self.agent,
            "encoding": self.encoding,
            "games": self.games,
            "seed": self.seed,
            "passed": self.passed,
            "actions_per_s": None if not np.isfinite(self.actions_per_s) else round(self.actions_per_s, 1),
            "checks": [
                {
                    "name": c.name,
                    "status": c.status,
                    "detail": c.detail,
                    "failure": None if c.failure is None else asdict(c.failure),
                }
                for c in self.checks
            ],
        }

    def table(self) -> str:
        from tabulate import tabulate

        rows = [(c.name, c.status, c.detail) for c in self.checks]
        head = f"agent {self.agent} (encoding {self.encoding}), {self.games} games x 3 scenarios, seed {self.seed}"
        verdict = "all checks passed" if self.passed else f"{len(self.failures)} check(s) FAILED"
        return f"{head}\n{tabulate(rows, headers=('check', 'result', 'detail'))}\n{verdict}"


class _CheckFailed(AgentError):
    """A check failed inside a policy call; :func:`~lh_bench.harness.play.guarded_call` lets it through as is."""

    def __init__(self, failure: Failure):
        super().__init__("policy", failure.where(), failure.reason)
        self.failure = failure


def observation_dim(encoding: str, config: GameConfig) -> int:
    """The length of one observation in ``encoding``."""
    if encoding == "hle":
        return config.hle_dim
    return config.sad_dim + (config.last_action_dim if encoding == "sad_greedy" else 0)


# --------------------------------------------------------------------------------------------- one scenario
@dataclass
class _Run:
    actions: list[np.ndarray] = field(default_factory=list)  # int64[B, P] per step
    failure: Failure | None = None
    act_time: float = 0.0
    act_calls: int = 0
    restarts: int = 0
    partial_first_steps: int = 0
    steps: int = 0
    greedy_calls: int = 0


class _RandomPartner:
    """The random-legal seat of a scenario: its own generator, whatever seed ``reset`` gets."""

    encoding = "hle"

    def __init__(self, rng_seed: list[int]):
        self.rng_seed = rng_seed

    def reset(self, batch_size: int, seed: int) -> None:
        self.rng = np.random.default_rng(self.rng_seed)

    def act(self, obs, legal, first):
        return (self.rng.random(legal.shape) * legal).argmax(axis=1)


class _Checked:
    """The policy under test in one seat: every call is checked, and a problem raises :class:`_CheckFailed`
    naming the check (the conformance checker's strict validation)."""

    def __init__(self, policy, run: _Run, scenario: str, seat: int, noop: int):
        self.policy, self.run, self.scenario, self.seat, self.noop = policy, run, scenario, seat, noop
        self.encoding = policy.encoding
        self.count_steps = seat == 0  # one seat counts the steps with partial restarts
        self.step = -1
        self.on_turn = np.zeros(0, dtype=np.bool_)
        self.legal = np.zeros((0, 0), dtype=np.uint8)
        if self.encoding == "sad_greedy" and hasattr(policy, "greedy_action"):
            self.greedy_action = self._greedy

    def where(self) -> dict:
        return {"scenario": self.scenario, "step": self.step, "seat": self.seat}

    def reset(self, batch_size: int, seed: int) -> None:
        try:
            self.policy.reset(batch_size, seed)
        except Exception as exc:
            why = f"reset({batch_size}, {seed}) raised {one_line(exc)}"
            raise _CheckFailed(Failure("reset", self.scenario, None, "all", self.seat, why)) from None

    def act(self, obs, legal, first):
        self.step += 1
        where = self.where()
        partial = bool(first.any() and not first.all())
        if self.count_steps:
            self.run.partial_first_steps += partial
        o, lg, f = np.ascontiguousarray(obs), legal.copy(), first.copy()
        o_ref, lg_ref = o.copy(), lg.copy()
        t0 = time.perf_counter()
        try:
            out = self.policy.act(o, lg, f)
        except Exception as exc:
            if partial:
                rows = np.flatnonzero(first).tolist()
                why = f"act raised {one_line(exc)} when only games {rows} restarted (first=True)"
                raise _CheckFailed(Failure("first", game=str(rows), reason=why, **where)) from None
            raise _CheckFailed(Failure("act", game="all", reason=f"act raised {one_line(exc)}", **where)) from None
        self.run.act_time += time.perf_counter() - t0
        self.run.act_calls += 1
        self.on_turn = legal[:, : self.noop].any(axis=1)
        self.legal = legal
        a = _validate(out, legal, self.on_turn, self.noop, where)
        if not (np.array_equal(o, o_ref) and np.array_equal(lg, lg_ref)):
            bad = np.flatnonzero((o != o_ref).any(axis=1) | (lg != lg_ref).any(axis=1))
            why = "act modified its obs/legal input arrays in place"
            raise _CheckFailed(Failure("no_mutation", game=str(int(bad[0])), reason=why, **where))
        return a

    def _greedy(self) -> np.ndarray:
        where = self.where()
        g = _greedy(self.policy, self.legal.shape[0], where)
        bad = np.flatnonzero(self.on_turn & ((g < 0) | (g >= self.noop) | ~_take(self.legal, g)))
        if bad.size:
            why = f"greedy_action {int(g[bad[0]])} is not a legal move for the seat on turn"
            raise _CheckFailed(Failure("greedy", game=str(int(bad[0])), reason=why, **where))
        self.run.greedy_calls += 1
        return np.where(self.on_turn, g, self.noop)


class _ScenarioRecorder:
    """Hook of :func:`play_games`: the actions of every step, the step count and the restarts."""

    def __init__(self, run: _Run):
        self.run = run

    def after_step(self, engine, actions, running) -> None:
        self.run.actions.append(actions.copy())
        self.run.steps += 1

    def redealt(self, engine, rows) -> None:
        self.run.restarts += int(rows.sum())


def _validate(out, legal: np.ndarray, on_turn: np.ndarray, noop: int, where: dict) -> np.ndarray:
    """Return ``out`` as int64[B] or raise _CheckFailed naming the first problem."""
    B = legal.shape[0]
    try:
        a = np.asarray(out)
    except Exception as exc:  # e.g. a ragged list
        raise _CheckFailed(Failure("shape", game="all", reason=f"act returned {one_line(exc)}", **where)) from None
    if a.shape != (B,):
        reason = f"act returned shape {a.shape}, expected ({B},)"
        raise _CheckFailed(Failure("shape", game="all", reason=reason, **where))
    if a.dtype.kind in "fc":
        nan = np.flatnonzero(np.isnan(a))
        if nan.size:
            reason = f"act returned NaN ({a.dtype}) for {nan.size} of {B} games"
            raise _CheckFailed(Failure("nan", game=str(int(nan[0])), reason=reason, **where))
    if a.dtype.kind not in "iu":
        reason = f"act returned dtype {a.dtype}, expected an integer dtype (e.g. int64)"
        raise _CheckFailed(Failure("dtype", game="all", reason=reason, **where))
    a = a.astype(np.int64)
    A = legal.shape[1]
    for g in range(B):
        act = int(a[g])
        if on_turn[g]:
            if not (0 <= act < A) or not legal[g, act]:
                legal_ids = np.flatnonzero(legal[g]).tolist()
                reason = f"illegal action {act} for the seat on turn (legal: {legal_ids})"
                raise _CheckFailed(Failure("legal", game=str(g), reason=reason, **where))
        elif act != noop:
            reason = f"action {act} from a seat not on turn (or a finished game); expected the no-op {noop}"
            raise _CheckFailed(Failure("noop", game=str(g), reason=reason, **where))
    return a


def _run_scenario(
    seats: list, scenario_idx: int, games: int, episodes: int, seed: int, config: GameConfig, max_steps: int
) -> _Run:
    """Play one scenario through :func:`play_games`; ``seats`` holds a Policy or RANDOM per seat."""
    name = SCENARIOS[scenario_idx]
    run = _Run()
    B, noop = games, config.noop
    engine = HanabiEngine(config, batch=B, parallel=False)
    deal_rng = np.random.default_rng([seed, scenario_idx])
    roles = [
        _RandomPartner([seed, scenario_idx, 99]) if pol is RANDOM else _Checked(pol, run, name, p, noop)
        for p, pol in enumerate(seats)
    ]
    if isinstance(roles[0], _RandomPartner):  # then the checked seat counts the partial-restart steps
        roles[1].count_steps = True
    deals = deal_rng.integers(0, 2**62, size=B, dtype=np.int64)

    def redeal(rows: np.ndarray) -> np.ndarray:
        return deal_rng.integers(0, 2**62, size=B, dtype=np.int64)

    try:
        play_games(
            engine, roles, ("seat 0", "seat 1"), deals, np.zeros(B, dtype=np.int64), [seed, seed + 1],
            hooks=[_ScenarioRecorder(run)], episodes=episodes, redeal=redeal, max_steps=max_steps,
        )  # fmt: skip
    except _CheckFailed as exc:
        run.failure = exc.failure
    except RuntimeError as exc:
        if "still running" not in str(exc):
            raise
        run.failure = Failure("act", name, max_steps, "all", None, f"games still running after {max_steps} steps")
    except Exception as exc:  # the encoder (not the policy) failed
        run.failure = Failure("encoding", name, run.steps, "all", None, one_line(exc))
    return run


def _greedy(pol, B: int, where: dict) -> np.ndarray:
    try:
        g = np.asarray(pol.greedy_action())
    except Exception as exc:
        raise _CheckFailed(
            Failure("greedy", game="all", reason=f"greedy_action raised {one_line(exc)}", **where)
        ) from None
    if g.shape != (B,) or g.dtype.kind not in "iu":
        why = f"greedy_action returned {g.dtype}{g.shape}, expected int[{B}]"
        raise _CheckFailed(Failure("greedy", game="all", reason=why, **where))
    return g.astype(np.int64)


def _take(legal: np.ndarray, acts: np.ndarray) -> np.ndarray:
    """bool[B]: legal[g, acts[g]] (False where acts[g] is out of range)."""
    ok = (acts >= 0) & (acts < legal.shape[1])
    out = np.zeros(len(acts), dtype=np.bool_)
    out[ok] = legal[np.flatnonzero(ok), acts[ok]] != 0
    return out


def _first_difference(a: list[np.ndarray], b: list[np.ndarray]) -> tuple[int, int, int] | None:
    for t in range(min(len(a), len(b))):
        if not np.array_equal(a[t], b[t]):
            g, p = np.argwhere(a[t] != b[t])[0]
            return t, int(g), int(p)
    if len(a) != len(b):
        return min(len(a), len(b)), -1, -1
    return None


# --------------------------------------------------------------------------------------------- the checker
def check_policy(
    factory: Callable[[], Policy],
    *,
    games: int = 16,
    seed: int = 0,
    episodes: int = 2,
    name: str = "agent",
    config: GameConfig | None = None,
    max_steps: int = 5000,
) -> ConformanceReport:
    """Run every check on policies made by ``factory()`` (called once per policy seat: 4 times).

    Returns a :class:`ConformanceReport`; ``report.passed`` is False when any check failed. ``factory`` errors
    propagate (the CLI's loader turns them into one-line errors).
    """
    if games < 1:
        raise ValueError("games must be >= 1")
    config = config or GameConfig(players=2)
    if config.players != 2:
        raise ValueError("the conformance checker plays 2-player games")
    agents = [factory() for _ in range(4)]  # self-play x2, vs random seat 0, vs random seat 1
    encoding = getattr(agents[0], "encoding", "?")
    report = ConformanceReport(agent=name, encoding=str(encoding), games=games, seed=seed)
    status: dict[str, CheckResult] = {}

    def put(check: str, st: str, detail: str, failure: Failure | None = None) -> None:
        if check not in status or status[check].status != "FAIL":
            status[check] = CheckResult(check, st, detail, failure)

    # encoding
    enc_ok = encoding in ENCODINGS
    if not enc_ok:
        put("encoding", "FAIL", f"unknown encoding {encoding!r} (expected one of {', '.join(ENCODINGS)})")
    else:
        dtype = "uint8" if encoding == "hle" else "float32"
        put("encoding", "pass", f"{encoding}: {dtype}[B, {observation_dim(encoding, config)}]")
    if not enc_ok:
        for c in CHECK_NAMES[1:]:
            put(c, "skip", "not run: no observations")
        report.checks = [status[c] for c in CHECK_NAMES]
        return report

    line_ups = [[agents[0], agents[1]], [agents[2], RANDOM], [RANDOM, agents[3]]]
    runs: list[_Run] = []
    for i, seats in enumerate(line_ups):
        run = _run_scenario(seats, i, games, episodes, seed, config, max_steps)
        runs.append(run)
        if run.failure is not None:
            put(run.failure.check, "FAIL", run.failure.line(), run.failure)
    clean = [r.failure is None for r in runs]

    # determinism: reset the same objects with the same seed and replay every scenario
    for i, seats in enumerate(line_ups):
        if not clean[i]:
            continue
        rerun = _run_scenario(seats, i, games, episodes, seed, config, max_steps)
        diff = _first_difference(runs[i].actions, rerun.actions)
        if diff is None and rerun.failure is not None:
            diff = (rerun.failure.step or 0, -1, -1)
        if diff is not None:
            t, g, p = diff
            reason = "a second run with the same seed gave different actions"
            if g >= 0:
                reason += f" ({int(runs[i].actions[t][g, p])} then {int(rerun.actions[t][g, p])})"
            if rerun.failure is not None:
                reason += f"; the rerun failed: {rerun.failure.reason}"
            fail = Failure("determinism", SCENARIOS[i], t, str(g) if g >= 0 else "all", p if p >= 0 else None, reason)
            put("determinism", "FAIL", fail.line(), fail)
    if all(clean):
        put("determinism", "pass", f"3 scenarios replayed identically ({sum(r.steps for r in runs)} steps)")
    else:
        put("determinism", "skip", "not judged: a scenario failed first")

    total_steps = sum(r.steps for r in runs)
    passed_detail = {
        "reset": "reset(B, seed) ran for every seat",
        "act": f"{sum(r.act_calls for r in runs)} act calls",
        "shape": f"int[{games}] every step",
        "nan": "no NaN",
        "dtype": "integer dtype",
        "legal": f"only legal moves over {total_steps} steps",
        "noop": "the no-op whenever not on turn",
        "no_mutation": "inputs left unchanged",
    }
    finished = all(clean)
    for check, detail in passed_detail.items():
        put(check, "pass" if finished else "skip", detail if finished else "not fully exercised: a scenario failed")
    restarts = sum(r.restarts for r in runs)
    partial = sum(r.partial_first_steps for r in runs)
    put(
        "first",
        "pass" if finished else "skip",
        f"{restarts} restarts, {partial} steps with first true for only some games",
    )
    greedy_calls = sum(r.greedy_calls for r in runs)
    if greedy_calls:
        put("greedy", "pass" if finished else "skip", f"greedy_action gave int[{games}] {greedy_calls} times")
    else:
        put("greedy", "skip", "n/a (not a sad_greedy policy with greedy_action)")
    act_time = sum(r.act_time for r in runs)
    calls = sum(r.act_calls for r in runs)
    if act_time > 0:
        report.actions_per_s = calls * games / act_time
        put("speed", "info", f"{report.actions_per_s:,.0f} actions/s inside act (B={games}, {calls} calls)")
    else:
        put("speed", "info", "not measured")
    report.checks = [status[c] for c in CHECK_NAMES]
    return report


# =============================================================================================================
# Learners: ``lh-bench check agent SPEC --learner``
# =============================================================================================================
#: The learner checks, in report order (see :func:`check_learner`).
LEARNER_CHECK_NAMES = (
    "methods",
    "play",
    "train",
    "tasks",
    "state_dict",
    "restore",
    "same_actions",
    "same_update",
    "determinism",
)
# The script every learner instance under test follows: (operation, argument). "play" plays train-mode games
# (act + observe) against a random-legal partner, "eval" plays greedy games without observe; the argument of
# play/eval picks the deals, that of begin_task/end_task the task index.
_DRIVE = (("begin_task", 0), ("play", 0), ("train", 0), ("end_task", 0), ("begin_task", 1), ("play", 1), ("train", 1))
_CONTINUE = (("eval", 2), ("play", 3), ("train", 2), ("end_task", 1))


@dataclass
class LearnerReport:
    """The learner checks' results (same conventions as :class:`ConformanceReport`)."""

    agent: str
    encoding: str
    games: int
    seed: int
    updates: int
    checks: list[CheckResult] = field(default_factory=list)

    @property
    def passed(self) -> bool:
        return all(c.status != "FAIL" for c in self.checks)

    @property
    def failures(self) -> list[Failure]:
        return [c.failure for c in self.checks if c.failure is not None]

    def result(self, name: str) -> CheckResult:
        return next(c for c in self.checks if c.name == name)

    def to_dict(self) -> dict:
        return {
            "agent": self.agent,
            "encoding": self.encoding,
            "games": self.games,
            "seed": self.seed,
            "updates": self.updates,
            "passed": self.passed,
            "checks": [
                {"name": c.name, "status": c.status, "detail": c.detail,
                 "failure": None if c.failure is None else asdict(c.failure)}
                for c in self.checks
            ],
        }  # fmt: skip

    def table(self) -> str:
        from tabulate import tabulate

        rows = [(c.name, c.status, c.detail) for c in self.checks]
        head = (
            f"learner {self.agent} (encoding {self.encoding}), {self.games} games per phase, "
            f"train({self.updates}), seed {self.seed}"
        )
        verdict = "all checks passed" if self.passed else f"{len(self.failures)} check(s) FAILED"
        return f"{head}\n{tabulate(rows, headers=('check', 'result', 'detail'))}\n{verdict}"


class _LearnerFailed(Exception):
    def __init__(self, failure: Failure):
        super().__init__(failure.line())
        self.failure = failure


class _RandomLegal:
    """The partner of the learner checks: a uniformly random legal move (encoding hle)."""

    encoding = "hle"

    def reset(self, batch_size: int, seed: int) -> None:
        self.rng = np.random.default_rng([int(seed), 7])

    def act(self, obs, legal, first):
        return (self.rng.random(legal.shape) * legal).argmax(axis=1)


class _Recorder:
    """Wraps a learner for ``play_games`` and keeps a copy of every action it returns."""

    def __init__(self, learner, actions: list):
        self._learner, self._actions = learner, actions

    def __getattr__(self, name):
        return getattr(self._learner, name)

    def act(self, obs, legal, first):
        out = self._learner.act(obs, legal, first)
        self._actions.append(np.array(out, copy=True))
        return out


@dataclass
class _LearnerTrace:
    actions: list = field(default_factory=list)  # int[B] per learner act call
    diags: list = field(default_factory=list)  # dict per train call


def _learner_step(learner, op: str, arg: int, trace: _LearnerTrace, games: int, seed: int, updates: int, config):
    """Run one operation of the script on ``learner``; raises _LearnerFailed naming the check on any problem."""

    where = {"scenario": f"{op} {arg}", "step": None, "game": "all", "seat": None}
    try:
        if op == "begin_task":
            learner.begin_task(arg, f"random-{arg}")
        elif op == "end_task":
            learner.end_task(arg, f"random-{arg}")
        elif op == "train":
            diag = learner.train(updates)
            if diag is None:
                diag = {}
            if not isinstance(diag, dict):
                raise _LearnerFailed(Failure("train", reason=f"train returned {type(diag).__name__}, expected a dict",
                                             **where))  # fmt: skip
            try:
                trace.diags.append({str(k): float(v) for k, v in diag.items()})
            except (TypeError, ValueError) as exc:
                why = f"train returned a value that is not a number ({one_line(exc)})"
                raise _LearnerFailed(Failure("train", reason=why, **where)) from None
        else:  # play (train mode, observed) or eval (greedy, not observed)
            rng = np.random.default_rng([seed, 1000 + arg])
            deals = rng.integers(0, 2**62, size=games, dtype=np.int64).astype(np.uint64)
            seat0 = np.arange(games, dtype=np.int64) % 2
            learner.set_mode("train" if op == "play" else "eval")
            engine = HanabiEngine(config, batch=games, parallel=False)
            play_games(
                engine, (_Recorder(learner, trace.actions), _RandomLegal()), ("learner", "random"), deals, seat0,
                [seed * 31 + arg, seed * 31 + arg + 1], learner_role=0 if op == "play" else None,
            )  # fmt: skip
    except _LearnerFailed:
        raise
    except AgentError as exc:
        check = "play" if op in ("play", "eval") else ("train" if op == "train" else "tasks")
        raise _LearnerFailed(Failure(check, reason=str(exc), **where)) from None
    except Exception as exc:
        check = {"train": "train", "play": "play", "eval": "play"}.get(op, "tasks")
        raise _LearnerFailed(Failure(check, reason=f"{op} raised {one_line(exc)}", **where)) from None


def _state_difference(a, b, path: str = "state") -> str | None:
    """The first place where two state dicts differ (type, keys, shape or a value), or None."""
    import torch

    if isinstance(a, torch.Tensor) or isinstance(b, torch.Tensor):
        if not (isinstance(a, torch.Tensor) and isinstance(b, torch.Tensor)):
            return f"{path}: tensor vs {type(b if isinstance(a, torch.Tensor) else a).__name__}"
        if a.shape != b.shape or a.dtype != b.dtype:
            return f"{path}: {a.dtype}{list(a.shape)} vs {b.dtype}{list(b.shape)}"
        return None if torch.equal(a, b) else f"{path}: values differ"
    if isinstance(a, np.ndarray) or isinstance(b, np.ndarray):
        if not (isinstance(a, np.ndarray) and isinstance(b, np.ndarray)) or a.shape != b.shape or a.dtype != b.dtype:
            return f"{path}: arrays of another type or shape"
        return None if np.array_equal(a, b) else f"{path}: values differ"
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return f"{path}: keys {sorted(map(str, set(a) ^ set(b)))[:4]} in one only"
        for k in a:
            d = _state_difference(a[k], b[k], f"{path}.{k}")
            if d:
                return d
        return None
    if isinstance(a, list | tuple) and isinstance(b, list | tuple):
        if len(a) != len(b):
            return f"{path}: lengths {len(a)} vs {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            d = _state_difference(x, y, f"{path}[{i}]")
            if d:
                return d
        return None
    if type(a) is not type(b):
        return f"{path}: {type(a).__name__} vs {type(b).__name__}"
    if isinstance(a, float) and np.isnan(a) and np.isnan(b):
        return None
    return None if a == b else f"{path}: {a!r} vs {b!r}"


def _save_load(sd):
    """``sd`` through a checkpoint's way to disk: pack, torch.save, torch.load(weights_only=True), unpack."""
    import io

    import torch

    from .run_dir import pack, unpack

    buf = io.BytesIO()
    torch.save(pack(sd), buf)
    buf.seek(0)
    return unpack(torch.load(buf, weights_only=True))


def _first_action_difference(a: list, b: list) -> str | None:
    if len(a) != len(b):
        return f"{len(a)} act calls vs {len(b)}"
    for t, (x, y) in enumerate(zip(a, b)):
        if x.shape != y.shape or not np.array_equal(x, y):
            g = int(np.flatnonzero(x != y)[0]) if x.shape == y.shape else -1
            return f"act call {t}, game {g}: {int(x[g])} vs {int(y[g])}" if g >= 0 else f"act call {t}: shapes differ"
    return None


def check_learner(
    factory: Callable[[int], object],
    *,
    games: int = 8,
    seed: int = 0,
    updates: int = 2,
    name: str = "learner",
    config: GameConfig | None = None,
) -> LearnerReport:
    """Check a :class:`~lh_bench.harness.learner.Learner` made by ``factory(seed)`` (called 3 times).

    Script (against a random-legal partner, the learner in seat 0 of even games and seat 1 of odd ones):
    ``begin_task(0)``, ``games`` train-mode games with ``observe``, ``train(updates)``, ``end_task(0)``,
    ``begin_task(1)``, games, ``train``. Then ``state_dict`` must survive a checkpoint's save/load (plain types,
    ``torch.load(weights_only=True)``) and ``load_state_dict`` into a fresh instance; the original and the
    restored copy then play greedy games, train-mode games and ``train(updates)``: their actions
    (``same_actions``), diagnostics and final state dicts (``same_update``) must be identical. A third instance
    built with the same seed and run through the same script must reproduce the first one (``determinism``).
    For the next update to be exercised, build the learner so that ``games`` sequences suffice to train.
    """
    import copy

    if games < 1 or updates < 0:
        raise ValueError("need games >= 1 and updates >= 0")
    config = config or GameConfig(players=2)
    status: dict[str, CheckResult] = {}

    def put(check: str, st: str, detail: str, failure: Failure | None = None) -> None:
        if check not in status or status[check].status != "FAIL":
            status[check] = CheckResult(check, st, detail, failure)

    def finish(report: LearnerReport) -> LearnerReport:
        for c in LEARNER_CHECK_NAMES:
            status.setdefault(c, CheckResult(c, "skip", "not run: an earlier check failed"))
        report.checks = [status[c] for c in LEARNER_CHECK_NAMES]
        return report

    def fail(f: Failure) -> None:
        put(f.check, "FAIL", f.line(), f)

    a = factory(seed)
    report = LearnerReport(name, str(getattr(a, "encoding", "?")), games, seed, updates)
    missing = [m for m in LEARNER_METHODS if not callable(getattr(a, m, None))]
    if missing or report.encoding not in ENCODINGS or not callable(getattr(a, "act", None)):
        why = f"missing {', '.join(missing)}" if missing else f"encoding {report.encoding!r} or act is unusable"
        fail(Failure("methods", "setup", None, "all", None, why))
        return finish(report)
    put("methods", "pass", f"{', '.join(LEARNER_METHODS)}, encoding {report.encoding}")

    def run_script(learner, script, trace):
        for op, arg in script:
            _learner_step(learner, op, arg, trace, games, seed, updates, config)

    trace_a = _LearnerTrace()
    try:
        run_script(a, _DRIVE, trace_a)
    except _LearnerFailed as exc:
        fail(exc.failure)
        return finish(report)
    put("play", "pass", f"{len(trace_a.actions)} act calls, legal, observed")
    put("train", "pass", f"train({updates}) twice -> {sorted(trace_a.diags[-1])[:6]}")
    put("tasks", "pass", "begin_task / end_task of 2 tasks")
    try:
        sd = a.state_dict()
        if not isinstance(sd, dict):
            raise TypeError(f"state_dict returned {type(sd).__name__}, expected a dict")
        saved = _save_load(sd)
    except Exception as exc:
        fail(Failure("state_dict", "after 2 tasks", None, "all", None, f"state_dict: {one_line(exc)}"))
        return finish(report)
    diff = _state_difference(_save_load(a.state_dict()), saved)
    if diff:
        fail(Failure("state_dict", "after 2 tasks", None, "all", None, f"two calls in a row differ at {diff}"))
        return finish(report)
    put("state_dict", "pass", "plain types; survives torch.save / torch.load(weights_only=True)")
    try:
        b = factory(seed)  # built as the harness builds its copies (same seed), then restored
        b.load_state_dict(copy.deepcopy(saved))  # a copy, as the harness passes (the learner may keep references)
    except Exception as exc:
        fail(Failure("restore", "load_state_dict", None, "all", None, one_line(exc)))
        return finish(report)
    diff = _state_difference(_save_load(b.state_dict()), saved)
    if diff:
        fail(Failure("restore", "load_state_dict", None, "all", None, f"restored state differs at {diff}"))
        return finish(report)
    put("restore", "pass", "load_state_dict into a fresh instance gives the same state_dict")

    cont_a, cont_b = _LearnerTrace(), _LearnerTrace()
    try:
        run_script(a, _CONTINUE, cont_a)
        run_script(b, _CONTINUE, cont_b)
    except _LearnerFailed as exc:
        fail(exc.failure)
        return finish(report)
    diff = _first_action_difference(cont_a.actions, cont_b.actions)
    if diff:
        fail(Failure("same_actions", "after restore", None, "all", None, f"original vs restored: {diff}"))
    else:
        put("same_actions", "pass", f"{len(cont_a.actions)} act calls (greedy and exploring) identical")
    diff = None if cont_a.diags == cont_b.diags else f"train diagnostics {cont_a.diags} vs {cont_b.diags}"
    diff = diff or _state_difference(_save_load(a.state_dict()), _save_load(b.state_dict()))
    if diff:
        fail(Failure("same_update", "after restore", None, "all", None, f"original vs restored: {diff}"))
    else:
        put("same_update", "pass", f"train({updates}) gave identical diagnostics and state")

    trace_c = _LearnerTrace()
    try:
        c = factory(seed)
        run_script(c, _DRIVE, trace_c)
        diff = _first_action_difference(trace_a.actions, trace_c.actions)
        diff = diff or (None if trace_a.diags == trace_c.diags else "train diagnostics differ")
        diff = diff or _state_difference(saved, _save_load(c.state_dict()))
    except _LearnerFailed as exc:
        diff = exc.failure.reason
    if diff:
        fail(Failure("determinism", "second instance, same seed", None, "all", None, diff))
    else:
        put("determinism", "pass", "a second instance with the same seed reproduced actions, diagnostics, state")
    return finish(report)
