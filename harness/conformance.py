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

from lh_bench.suite import GameConfig, HanabiEngine

from .agent_loading import one_line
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


class _CheckFailed(Exception):
    def __init__(self, failure: Failure):
        super().__init__(failure.line())
        self.failure = failure


# --------------------------------------------------------------------------------------------- observations
class _Observer:
    """Produces float/uint8[B, P, D] observations in one encoding; raises RuntimeError with one clear line."""

    def __init__(self, encoding: str, engine: HanabiEngine):
        self.encoding = encoding
        self.engine = engine
        self.cfg = engine.config
        self._tail: np.ndarray | None = None  # sad_greedy: greedy section computed before the last step
        if encoding in ("sad", "sad_greedy"):
            try:
                from lh_bench.suite.observe import encode_sad
            except ImportError as exc:
                raise RuntimeError(
                    f"encoding {encoding!r} needs lh_bench.suite.observe.encode_sad, which is unavailable "
                    f"({one_line(exc)})"
                ) from exc
            self._encode_sad = encode_sad

    @property
    def dim(self) -> int:
        if self.encoding == "hle":
            return self.cfg.hle_dim
        return self.cfg.sad_dim + (self.cfg.last_action_dim if self.encoding == "sad_greedy" else 0)

    def observe(self, first: np.ndarray) -> np.ndarray:
        if self.encoding == "hle":
            return self.engine.encode_hle()
        base = np.asarray(self._encode_sad(self.engine), dtype=np.float32)
        if self.encoding == "sad":
            return base
        B, P = self.engine.batch, self.cfg.players
        out = np.zeros((B, P, self.dim), dtype=np.float32)
        out[..., : self.cfg.sad_dim] = base[..., : self.cfg.sad_dim]
        if self._tail is not None:
            out[..., self.cfg.sad_dim :] = self._tail
            out[first, :, self.cfg.sad_dim :] = 0.0  # a new game's first state has no greedy action
        return out

    def before_step(self, greedy: np.ndarray) -> None:
        """sad_greedy: remember the greedy section of the seat on turn (greedy int[B], -1 = none) pre-move."""
        if self.encoding != "sad_greedy":
            return
        full = np.asarray(self._encode_sad(self.engine, greedy=greedy), dtype=np.float32)
        self._tail = full[..., self.cfg.sad_dim : self.dim].copy()


def _check_shape(obs: np.ndarray, encoding: str, B: int, P: int, dim: int) -> None:
    want = (B, P, dim)
    if obs.shape != want:
        raise RuntimeError(f"the {encoding!r} encoder returned shape {obs.shape}, expected {want}")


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


def _random_actions(rng: np.random.Generator, legal: np.ndarray) -> np.ndarray:
    return (rng.random(legal.shape) * legal).argmax(axis=1)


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
    """Play one scenario; ``seats`` holds a Policy or RANDOM per seat."""
    name = SCENARIOS[scenario_idx]
    run = _Run()
    B, P, noop = games, config.players, config.noop
    engine = HanabiEngine(config, batch=B, parallel=False)
    deal_rng = np.random.default_rng([seed, scenario_idx])
    rand_rng = np.random.default_rng([seed, scenario_idx, 99])
    engine.reset(deal_rng.integers(0, 2**62, size=B, dtype=np.int64))
    observer = _Observer(seats_encoding(seats), engine)
    for p, pol in enumerate(seats):
        if pol is RANDOM:
            continue
        try:
            pol.reset(B, seed + p)
        except Exception as exc:
            run.failure = Failure("reset", name, None, "all", p, f"reset({B}, {seed + p}) raised {one_line(exc)}")
            return run
    first = np.ones(B, dtype=np.bool_)
    games_done = np.zeros(B, dtype=np.int64)
    finished = np.zeros(B, dtype=np.bool_)
    try:
        for step in range(max_steps):
            try:
                obs = observer.observe(first)
                _check_shape(obs, observer.encoding, B, P, observer.dim)
            except Exception as exc:  # the encoder (not the policy) failed
                raise _CheckFailed(Failure("encoding", name, step, "all", None, one_line(exc))) from None
            mask = engine.legal_mask().copy()
            running = engine.status == 0
            cur = engine.cur_player.astype(np.int64)
            actions = np.empty((B, P), dtype=np.int64)
            greedy = np.full(B, -1, dtype=np.int64)
            partial = bool(first.any() and not first.all())
            run.partial_first_steps += partial
            for p, pol in enumerate(seats):
                legal = mask[:, p]
                on_turn = running & (cur == p)
                if pol is RANDOM:
                    actions[:, p] = _random_actions(rand_rng, legal)
                    greedy[on_turn] = actions[on_turn, p]
                    continue
                where = {"scenario": name, "step": step, "seat": p}
                o, lg, f = np.ascontiguousarray(obs[:, p]), legal.copy(), first.copy()
                o_ref, lg_ref = o.copy(), lg.copy()
                t0 = time.perf_counter()
                try:
                    out = pol.act(o, lg, f)
                except Exception as exc:
                    if partial:
                        rows = np.flatnonzero(first).tolist()
                        why = f"act raised {one_line(exc)} when only games {rows} restarted (first=True)"
                        raise _CheckFailed(Failure("first", game=str(rows), reason=why, **where)) from None
                    raise _CheckFailed(
                        Failure("act", game="all", reason=f"act raised {one_line(exc)}", **where)
                    ) from None
                run.act_time += time.perf_counter() - t0
                run.act_calls += 1
                actions[:, p] = _validate(out, legal, on_turn, noop, where)
                if not (np.array_equal(o, o_ref) and np.array_equal(lg, lg_ref)):
                    bad = np.flatnonzero((o != o_ref).any(axis=1) | (lg != lg_ref).any(axis=1))
                    why = "act modified its obs/legal input arrays in place"
                    raise _CheckFailed(Failure("no_mutation", game=str(int(bad[0])), reason=why, **where))
                g_act = actions[:, p]
                if observer.encoding == "sad_greedy" and hasattr(pol, "greedy_action"):
                    g_act = _greedy(pol, B, where)
                    bad = np.flatnonzero(on_turn & ((g_act < 0) | (g_act >= noop) | ~_take(legal, g_act)))
                    if bad.size:
                        why = f"greedy_action {int(g_act[bad[0]])} is not a legal move for the seat on turn"
                        raise _CheckFailed(Failure("greedy", game=str(int(bad[0])), reason=why, **where))
                    run.greedy_calls += 1
                greedy[on_turn] = g_act[on_turn]
            try:
                observer.before_step(greedy)
            except Exception as exc:
                raise _CheckFailed(Failure("encoding", name, step, "all", None, one_line(exc))) from None
            engine.step(actions)
            run.actions.append(actions)
            run.steps = step + 1
            first[:] = False
            newly = engine.done & ~finished
            games_done[newly] += 1
            again = newly & (games_done < episodes)
            finished |= newly & ~again
            if again.any():
                run.restarts += int(again.sum())
                engine.reset(deal_rng.integers(0, 2**62, size=B, dtype=np.int64), where=again)
                first[again] = True
            if finished.all():
                break
        else:
            left = np.flatnonzero(~finished).tolist()
            run.failure = Failure(
                "act", name, max_steps, str(left), None, f"games still running after {max_steps} steps"
            )
    except _CheckFailed as exc:
        run.failure = exc.failure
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


def seats_encoding(seats: list) -> str:
    encs = {pol.encoding for pol in seats if pol is not RANDOM}
    return encs.pop() if len(encs) == 1 else "hle"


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
        try:
            probe = _Observer(encoding, HanabiEngine(config, batch=1, parallel=False))
            dtype = "uint8" if encoding == "hle" else "float32"
            put("encoding", "pass", f"{encoding}: {dtype}[B, {probe.dim}]")
        except RuntimeError as exc:
            put("encoding", "FAIL", str(exc), Failure("encoding", "setup", None, "all", None, str(exc)))
            enc_ok = False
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
