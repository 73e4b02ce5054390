"""The continual-training loop of the paper (docs/paper-protocol.md) for one task spec and one learner.

For every training seed ``s`` (one "run" each; the budget's ``runs`` seeds of ``spec.seeds.train``, or one
given seed):

1. **Before training**: build the learner (``seed=s``), save its ``state_dict`` as ``initial.pt`` and restore a
   frozen copy from it: the *initial self*, an extra evaluation partner. Evaluate the initial learner against
   every partner, the initial self (= its self-play, SP) and the held-out agents. Checkpoint 0.
2. **Task k** (partner k, in order): ``begin_task(k, id)``; play warm-up games until ``burn_in`` games have
   been collected (no updates); then ``epochs_per_task`` epochs, each playing ``num_envs`` games in train mode
   (``act`` / ``observe``) and calling ``train(updates_per_epoch)``. After epoch 1 and every ``eval_every``
   epochs (and always after the last epoch) evaluate:

   - **zero-shot** (if enabled): a copy restored from the current ``state_dict`` against every partner and the
     initial self;
   - **few-shot** (if enabled): for each of those N+1 agents, a copy restored from the current ``state_dict``
     (its ``begin_few_shot(agent_id)`` is called when it has one, e.g. to start a fresh buffer) plays
     ``few_shot_burn_in`` fresh games with that agent in train mode, runs ``train(few_shot_updates)``, is
     evaluated with it and discarded; the learner itself is untouched.

   After the last epoch ``end_task(k, id)`` is called before that evaluation, which also evaluates the held-out
   agents (GIS) and, after the last task, the learner's SP. Every evaluation ends with a checkpoint.

Evaluations use :func:`~lh_bench.harness.evaluate.evaluate_pair` with ``eval_games`` games and the spec's
``seeds.eval``: every pair, at every checkpoint, plays the same deals and seats.

**Determinism and resume.** Every random choice of the harness is ``derive_seed(STREAM, s, counters...)``:
training epoch (k, e) deals and seats from ``(TRAIN, s, k, e)``, warm-up batch i of task k from
``(WARMUP, s, k, i)``, few-shot games for checkpoint c and agent j from ``(FEW_SHOT, s, c, j, i)``; policies are
``reset`` with seeds derived the same way. Python's, NumPy's and torch's global generators are seeded with
``s`` at the start and saved in every checkpoint. A checkpoint holds the learner's ``state_dict``, this
harness's whole state (all scores so far, the next task/epoch) and those generator states; resuming restores
them and continues with the next epoch, so a resumed run gives the same results as an uninterrupted one as
long as the learner's ``state_dict`` captures it completely.

Deviations from the paper's code, on purpose (docs/paper-protocol.md lists them all): the learner's seat is
drawn per game (the code fixes it per task and actor device), only the learner's own seat feeds its
``observe`` (the code also pushes the partner's transitions into the learner's buffer), partners play greedily
(the code lets them explore with the learner's epsilon list), and an epoch is a fixed number of games followed
by ``updates_per_epoch`` updates (the code's actors run asynchronously).

Errors: a learner or partner that raises or returns a bad action (shape, dtype, NaN, illegal), or a learner
call (the learner or a copy of it) that exceeds the per-call ``timeout``, stops the run with one
:class:`~lh_bench.harness.play.AgentError` line that names the agent, the task, the epoch and the step.
Everything up to the last checkpoint stays on disk and resumable.
"""

from __future__ import annotations

import copy
import functools
import inspect
import math
import random
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from lh_bench.errors import LhBenchError
from lh_bench.suite.engine import HanabiEngine

from .agent_loading import load_policy, resolve_factory, source_record
from .checkpoints import KEEP_CHOICES, Checkpointer
from .code_policy import is_code, is_shipped
from .evaluate import evaluate_pair
from .exploration import ExploringPartner
from .learner import LEARNER_METHODS, is_multi_task
from .play import AgentError, derive_seed, guarded_call, play_games
from .pool import POOL_DIR, load_agent, load_pool
from .results import ResultsContext, SeedState, run_results
from .run_dir import RunDir, json_safe, set_global_rng_states
from .run_log import write_metrics_csv

TRAIN, WARMUP, FEW_SHOT = 1, 2, 3
INITIAL_SELF = "initial_self"

__all__ = ["KEEP_CHOICES", "ContinualHarness", "RunSettings", "learner_factory", "partner_factory"]


@dataclass
class RunSettings:
    """What to run. ``agent``: the learner's ``MODULE:CLASS`` (or ``FILE.py:CLASS``) spec; ``spec``: a
    :class:`~lh_bench.harness.task_spec.TaskSpec`; ``budget``: one of its
    :class:`~lh_bench.harness.task_spec.Budget`."""

    spec: Any
    budget: Any
    agent: str
    seeds: Sequence[int]
    device: str = "cpu"
    timeout: float | None = None
    keep_checkpoints: str = "task_ends"
    learner_kwargs: dict = field(default_factory=dict)


# ------------------------------------------------------------------------------------------ building agents
def learner_factory(
    agent: str, spec: Any, budget: Any, device: str, extra: Mapping | None = None, timeout: float | None = None
) -> Callable:
    """``make(seed) -> learner``: loads ``agent`` with the keywords its constructor accepts.

    Offered keywords: ``seed``, ``budget`` (dict), ``budget_name`` (``smoke``/``small``/``paper``), ``config``
    (``GameConfig``), ``encoding`` (the spec's), ``device``, ``initial`` (the spec's learner, see
    :func:`initial_learner`), ``partners`` (the task's partner ids, in task order) and any ``extra``. A
    constructor with ``**kwargs`` gets them all. Importing and constructing is a guarded call limited to
    ``timeout`` seconds (:func:`~lh_bench.harness.play.guarded_call`).
    """
    learner = spec.learner
    offered = {
        "budget": budget.as_dict(),
        "budget_name": budget.name,
        "config": spec.game_config(),
        "encoding": spec.encoding,
        "device": device,
        "initial": initial_learner(learner.id, learner.weights, learner.sha256),
        "partners": list(spec.partners),
        **dict(extra or {}),
    }

    def make(seed: int):
        def build():
            return load_policy(agent, **accepted_keywords(agent, {"seed": int(seed), **offered}))

        obj = guarded_call(agent, f"seed {seed}", "constructing the learner", build, timeout=timeout,
                           passthrough=(LhBenchError,))  # fmt: skip
        missing = [m for m in LEARNER_METHODS if not callable(getattr(obj, m, None))]
        if missing:
            raise LhBenchError(
                f"agent {agent!r}: {type(obj).__name__} is not a Learner (missing {', '.join(missing)}); "
                "see lh_bench.harness.learner",
                2,
            )
        return obj

    make.takes_initial = "initial" in accepted_keywords(agent, {"initial": None})
    return make


def learner_start(
    learner: Any, takes_initial: bool | None, task_learner: str | None, task_encoding: str | None = None
) -> dict:
    """Where the learner started, as the run manifest records it (``learner_init`` by seed).

    The learner's own ``init_info`` (a JSON-able mapping, optional) with ``class`` (its class name) and
    ``initial_loaded``: true only when it says it loaded the task's learner (``source`` "pool" or "weights", as
    the baselines do). A constructor that takes no ``initial`` keyword ignored the task's learner: ``initial``
    is then "ignored" and ``note`` says so; one that takes it but has no ``init_info`` is "not reported".
    ``encoding`` is the one the learner plays in; ``encoding_note`` says when it is not the task's."""
    info = getattr(learner, "init_info", None)
    out = json_safe(dict(info)) if isinstance(info, Mapping) else {}
    out.setdefault("class", type(learner).__name__)
    out["encoding"] = getattr(learner, "encoding", None)
    if task_encoding is not None and out["encoding"] != task_encoding:
        out["encoding_note"] = (f"the learner plays in encoding {out['encoding']!r}, not the task's "
                                f"{task_encoding!r}")  # fmt: skip
    if takes_initial is False:
        out["initial"] = "ignored"
        if task_learner:
            out["note"] = (f"the learner's constructor takes no 'initial': it did not start from the task's learner "
                           f"{task_learner!r}")  # fmt: skip
    elif not isinstance(info, Mapping):
        out["initial"] = "not reported"
        out["note"] = "the learner takes 'initial' but has no init_info saying whether it loaded those weights"
    out["initial_loaded"] = takes_initial is not False and out.get("source") in ("pool", "weights")
    return out


def initial_learner(learner_id: str | None, weights: Any = None, sha256: str | None = None) -> dict:
    """The ``initial`` keyword of a learner's constructor: ``{"id", "weights", "sha256", "source"}``.

    The task's own weights file (``source`` "weights"); else, for a learned pool agent, the pool's file
    (``source`` "pool"); else no weights, with ``why_fresh`` saying why (a rule agent, an unknown id)."""
    if weights:
        return {"id": learner_id, "weights": str(weights), "sha256": sha256, "source": "weights"}
    out: dict = {"id": learner_id, "weights": None, "sha256": None, "source": None}
    if learner_id:
        entry = load_pool().agents.get(learner_id)
        if entry is not None and entry.kind == "learned":
            out.update(weights=str(POOL_DIR / entry.weights), sha256=entry.sha256, source="pool")
        elif entry is not None:
            kind = f"kind {entry.kind}, method {entry.method}"
            out["why_fresh"] = f"pool agent {learner_id!r} is not a learned network ({kind})"
        else:
            out["why_fresh"] = f"{learner_id!r} is not a pool id"
    return out


def check_learner_args(agent: str, kwargs: Mapping) -> None:
    """Refuse (one line, exit 2) ``--learner-arg`` keywords that the learner's constructor does not take or that
    the harness itself passes (:data:`~lh_bench.harness.learner.CONSTRUCTOR_KEYWORDS`)."""
    from .learner import CONSTRUCTOR_KEYWORDS

    for key in kwargs:
        if key in CONSTRUCTOR_KEYWORDS:
            raise LhBenchError(f"--learner-arg {key}: {key!r} is passed by the harness (use --set for the task)", 2)
    params = inspect.signature(resolve_factory(agent)).parameters
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return
    takes = [n for n, p in params.items() if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    for key in kwargs:
        if key not in takes:
            raise LhBenchError(f"--learner-arg {key}: agent {agent!r} takes no keyword {key!r} (it takes: "
                               f"{', '.join(takes) or 'none'})", 2)  # fmt: skip


def accepted_keywords(agent: str, offered: dict) -> dict:
    """The subset of ``offered`` that the factory named by ``agent`` accepts (all of it for ``**kwargs``)."""
    try:
        params = inspect.signature(resolve_factory(agent)).parameters
    except (LhBenchError, TypeError, ValueError):
        return {}  # load_policy will report the problem
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values()):
        return offered
    return {k: v for k, v in offered.items() if k in params}


def partner_factory(device: str = "cpu", timeout: float | None = None) -> Callable[[str], Any]:
    """``make(agent_id) -> Policy``: a pool id (built by the pool) or a ``MODULE:CLASS`` / ``FILE.py:CLASS`` (its
    construction limited to ``timeout`` seconds)."""

    def make(agent_id: str):
        if ":" in agent_id:
            build = functools.partial(load_policy, agent_id)
            return guarded_call(agent_id, "construction", "constructing the agent", build, timeout=timeout,
                                passthrough=(LhBenchError,))  # fmt: skip
        try:
            return load_agent(agent_id, device=device)
        except LhBenchError as exc:
            raise LhBenchError(f"partner {agent_id!r} cannot be built: {exc}", 2) from exc

    return make


def agent_groups(ids: Sequence[str]) -> dict[str, str | None]:
    """id -> the pool's family of that agent (None for ids that are not in the pool)."""
    groups = load_pool().groups("family")
    return {i: groups.get(i) for i in ids}


# ------------------------------------------------------------------------------------------ the harness
class ContinualHarness:
    """Runs (or resumes) the seeds of :class:`RunSettings` in a :class:`RunDir`; see the module docstring.

    ``on_event(event)`` (optional) sees every event as it is logged (progress display).
    """

    def __init__(
        self,
        settings: RunSettings,
        run_dir: RunDir,
        on_event: Callable[[dict], None] | None = None,
        make_learner: Callable[[int], Any] | None = None,
        make_partner: Callable[[str], Any] | None = None,
    ):
        self.s = settings
        self.spec, self.budget = settings.spec, settings.budget
        self.protocol = self.spec.protocol_for(self.budget)  # the lite preset's own options (docs/budgets.md)
        self.game = self.spec.game_config()
        self.dir = run_dir
        self.checkpointer = Checkpointer(run_dir, settings.keep_checkpoints)
        self.on_event = on_event
        self.make_learner = make_learner or learner_factory(
            settings.agent, self.spec, self.budget, settings.device, settings.learner_kwargs, settings.timeout
        )
        self.make_partner = make_partner or partner_factory(settings.device, settings.timeout)
        self.partner_ids = list(self.spec.partners)
        self.held_out_ids = list(self.spec.held_out)
        self.held_out_seen_ids = list(self.spec.held_out_seen)
        self.eval_ids = self.partner_ids + [INITIAL_SELF]
        self.name = settings.agent
        self.timeout = settings.timeout
        self._agents: dict[str, Any] = {}
        self._engines: dict[int, HanabiEngine] = {}
        self._finished: dict[int, SeedState] = {}
        self.results_context = ResultsContext(
            task={"id": self.spec.id, "version": self.spec.version, "source_sha256": self.spec.source_sha256},
            agent=settings.agent,
            budget={"name": self.budget.name, **self.budget.as_dict()},
            seeds=tuple(int(s) for s in settings.seeds),
            partners=tuple(self.partner_ids),
            eval_agents=tuple(self.eval_ids),
            held_out=tuple(self.held_out_ids),
            held_out_seen=tuple(self.held_out_seen_ids),
            eval={"games": self.budget.eval_games, "seed": self.spec.seeds.eval},
            few_shot=bool(self.spec.evaluation.few_shot),
            protocol=self.protocol.as_dict(),
            learner_id=self.spec.learner.id,
            code={
                a: source_record(a)
                for a in dict.fromkeys([settings.agent, *self.partner_ids, *self.held_out_ids, *self.held_out_seen_ids])
                if is_code(a) and not is_shipped(a)  # lh-bench's own code is named by the manifest's commit
            },
            groups=agent_groups(
                self.partner_ids + self.held_out_ids + self.held_out_seen_ids + [self.spec.learner.id or ""]
            ),
        )

    # -------------------------------------------------------------- public
    def run(self, resume: bool = False) -> dict:
        """Run every seed (continuing from checkpoints if ``resume``); returns the final results dict."""
        for i, seed in enumerate(self.s.seeds):
            self._finished[int(seed)] = self._run_seed(i, int(seed), resume)
        results = self.results([self._finished[int(s)] for s in self.s.seeds])
        self.dir.write_results(results)
        self._event({"event": "run_end", "complete": True})
        write_metrics_csv(self.dir, self.partner_ids, self.budget.epochs_per_task)
        return results

    def results(self, states: Sequence[SeedState]) -> dict:
        """The results dict of these seed states (:func:`lh_bench.harness.results.run_results`)."""
        return run_results(self.results_context, states)

    def results_partial(self, state: SeedState) -> dict:
        """results.json while seed ``state.seed`` is running (earlier seeds as they finished)."""
        done = [self._finished[int(s)] for s in self.s.seeds if int(s) in self._finished and int(s) != state.seed]
        return self.results(done + [state])

    # -------------------------------------------------------------- one seed
    def _run_seed(self, index: int, seed: int, resume: bool) -> SeedState:
        """1. build the learner and its frozen initial self, evaluate them (or resume from the latest
        checkpoint); 2. train task after task (:meth:`_train`)."""
        latest = self.checkpointer.latest(seed) if resume else None
        if latest is not None:
            path, ck = latest
            state = SeedState.from_dict(ck["harness"])
            if state.complete:
                return state
            self.dir.events.truncate(int(ck["events_offset"]))
            self.seed = seed
            self._event({"event": "resume", "checkpoint": path.name})
            self.learner = self.make_learner(seed)
            self._call(self.learner.load_state_dict, "load_state_dict", "resume", ck["learner"])
            self.initial = self._restore(seed, self.checkpointer.initial(seed), "resume")
            set_global_rng_states(ck["rng"])  # last: building the learners above may draw from them
            del ck
        else:
            if resume:
                self.dir.events.truncate(self.checkpointer.seed_start_offset(self.s.seeds, index))
            self.seed = seed
            self._event({"event": "seed_start", "seed": seed, "index": index})
            _seed_global_generators(seed)
            self.learner = self.make_learner(seed)
            self._record_learner_init(seed)
            initial_sd = self._state_dict(self.learner, "initialisation")
            self.checkpointer.save_initial(seed, initial_sd)
            self.initial = self._restore(seed, initial_sd, "initialisation")
            state = SeedState(seed=seed)
            self._before(state, initial_sd)
        self._train(state)
        return state

    def _before(self, state: SeedState, initial_sd: dict) -> None:
        """Evaluate the initial learner against every partner, its initial self (= SP) and the held-out agents."""
        ctx = "before training"
        self._event({"event": "phase", "phase": "before"})
        clone = self._restore(self.seed, initial_sd, ctx)
        state.before = self._eval_row(clone, self.eval_ids, ctx)
        state.held_out["before"] = self._eval_row(clone, self.held_out_ids, ctx) if self.held_out_ids else None
        if self.held_out_seen_ids:
            state.held_out_seen["before"] = self._eval_row(clone, self.held_out_seen_ids, ctx)
        state.sp["before"] = state.before["mean"][-1]  # the initial learner with its frozen copy
        state.partner_sp = [self._partner_self_play(pid, ctx) for pid in self.partner_ids]
        self._checkpoint(state, "before", initial_sd)

    def _train(self, state: SeedState) -> None:
        """For task k: ``begin_task``, warm-up games, then the epochs; after epoch 1, every ``eval_every`` epochs
        and after the last (preceded by ``end_task``) evaluate and checkpoint."""
        E = self.budget.epochs_per_task
        for k in range(state.next_task, len(self.partner_ids)):
            pid = self.partner_ids[k]
            partner = self._agent(pid)
            if state.next_epoch == 0:
                self._event({"event": "task_start", "task": k, "partner": pid})
                self._call(self.learner.begin_task, "begin_task", self._ctx(k), k, pid)
                self._warm_up(k, pid, partner)
            for e in range(state.next_epoch, E):
                self._epoch(state, k, e, pid, partner)
                last = e == E - 1
                if e == 0 or (e + 1) % self.budget.eval_every == 0 or last:
                    if last:
                        self._call(self.learner.end_task, "end_task", self._ctx(k, e), k, pid)
                    sd = self._evaluate(state, k, e, end_of_task=last)
                    state.next_task, state.next_epoch = (k + 1, 0) if last else (k, e + 1)
                    state.complete = last and k == len(self.partner_ids) - 1
                    self._checkpoint(state, "task_end" if last else "eval", sd)
        state.complete = True

    def _warm_up(self, k: int, pid: str, partner: Any) -> None:
        """``burn_in`` games with the task's partner before its first update (a multi-task learner: once, before
        the first task, ``burn_in`` games with every partner; seeds tagged by partner)."""
        B = self.budget.num_envs
        n = math.ceil(self.budget.burn_in / B)
        if is_multi_task(self.learner):
            ids = self.partner_ids if k == 0 else []
            for j, qid in enumerate(ids):
                for i in range(n):
                    self._play_train(self.learner, self._agent(qid), qid, B, derive_seed(WARMUP, self.seed, k, i, j),
                                     f"{self._ctx(k)}, multi-task warm-up with {qid}, batch {i + 1}/{n}")  # fmt: skip
            self._event({"event": "warm_up", "task": k, "games": n * B * len(ids)})
            return
        for i in range(n):
            self._play_train(self.learner, partner, pid, B, derive_seed(WARMUP, self.seed, k, i), f"{self._ctx(k)}, "
                             f"warm-up batch {i + 1}/{n}")  # fmt: skip
        self._event({"event": "warm_up", "task": k, "games": n * B})

    def _epoch(self, state: SeedState, k: int, e: int, pid: str, partner: Any) -> None:
        """``num_envs`` training games (a multi-task learner: split evenly among the partners, the first
        ``num_envs % N`` one more, partner j's from ``(TRAIN, s, k, e, j)``), then ``train(updates_per_epoch)``."""
        t0 = time.perf_counter()
        ctx = f"{self._ctx(k, e)}, training"
        if is_multi_task(self.learner):
            N = len(self.partner_ids)
            base, extra = divmod(self.budget.num_envs, N)
            parts = []
            for j, qid in enumerate(self.partner_ids):
                n_j = base + (j < extra)
                if n_j > 0:
                    seed_j = derive_seed(TRAIN, self.seed, k, e, j)
                    at = f"{ctx} with {qid}"
                    parts.append(self._play_train(self.learner, self._agent(qid), qid, n_j, seed_j, at))
            scores = np.concatenate(parts)
        else:
            scores = self._play_train(self.learner, partner, pid, self.budget.num_envs,
                                      derive_seed(TRAIN, self.seed, k, e), ctx)  # fmt: skip
        diag = self._call(self.learner.train, "train", ctx, self.budget.updates_per_epoch)
        diag = _diagnostics(self.name, ctx, diag)
        state.train.append({"task": k, "epoch": e + 1, "score": float(scores.mean()), **diag})
        self._event(
            {"event": "epoch", "task": k, "epoch": e + 1, "epochs": self.budget.epochs_per_task,
             "train_score": float(scores.mean()), "diagnostics": diag, "seconds": time.perf_counter() - t0}
        )  # fmt: skip

    def _evaluate(self, state: SeedState, k: int, e: int, end_of_task: bool) -> dict:
        """Zero-shot and few-shot rows of the learner's current state (plus the held-out agents at a task's end
        and SP after the last task); returns that ``state_dict``."""
        t0 = time.perf_counter()
        c = state.counter + 1
        ctx = f"{self._ctx(k, e)}, evaluation"
        sd = self._state_dict(self.learner, ctx)
        clone = self._restore(self.seed, sd, ctx)
        zs = None
        if self.spec.evaluation.zero_shot:
            zs = self._eval_row(clone, self.eval_ids, f"{ctx} (zero-shot)")
            for key in zs:
                state.zero_shot[key].append(zs[key])
        if self.spec.evaluation.few_shot:
            fs = self._few_shot_row(sd, c, f"{ctx} (few-shot)")
            for key in fs:
                state.few_shot[key].append(fs[key])
        E = self.budget.epochs_per_task
        state.checkpoints.append(
            {"index": c, "task": k, "partner": self.partner_ids[k], "epoch": e + 1, "global_epoch": k * E + e + 1,
             "end_of_task": end_of_task}
        )  # fmt: skip
        held: dict[str, float] = {}  # agent -> mean score of the held-out rows, for the log
        if end_of_task and self.held_out_ids:
            row = self._eval_row(clone, self.held_out_ids, f"{ctx} (held-out)")
            state.held_out["end_of_task"].append({"task": k, **row})
            held.update(zip(self.held_out_ids, row["mean"]))
        if end_of_task and self.held_out_seen_ids:
            row = self._eval_row(clone, self.held_out_seen_ids, f"{ctx} (held-out, seen groups)")
            state.held_out_seen["end_of_task"].append({"task": k, **row})
            held.update(zip(self.held_out_seen_ids, row["mean"]))
        if end_of_task and k == len(self.partner_ids) - 1:
            other = self._restore(self.seed, sd, ctx)
            r = self._pair(clone, other, self.name, f"{ctx} (self-play)")
            state.sp["after"] = r["mean"]
        self._event(
            {"event": "evaluation", "task": k, "epoch": e + 1, "checkpoint": c, "zero_shot": zs and zs["mean"],
             "few_shot": state.few_shot["mean"][-1] if self.spec.evaluation.few_shot else None,
             "agents": self.eval_ids, **({"held_out": held} if held else {}), "seconds": time.perf_counter() - t0}
        )  # fmt: skip
        return sd

    def few_shot_scores(self, seed: int, learner_sd: dict, checkpoint: int, updates: int) -> dict:
        """The few-shot row (``{"mean", "sem", "perfect_rate"}``, each float[N+1] over the partners and the initial
        self) of a learner state ``learner_sd`` saved by this run at ``checkpoint`` for ``seed``, with ``updates``
        few-shot updates instead of the budget's: the run's own procedure (same burn-in games and evaluation
        deals). The global generators are seeded from (seed, checkpoint, updates), so the row is reproducible;
        it differs from the run's recorded row by the replay sampling of the updates. Nothing is written."""
        self.seed = int(seed)
        self.initial = self._restore(self.seed, self.checkpointer.initial(self.seed), "few-shot ablation")
        _seed_global_generators(derive_seed(FEW_SHOT, self.seed, int(checkpoint), int(updates)) % 2**31)
        ctx = f"seed {seed}, checkpoint {checkpoint}, few-shot ablation with {updates} updates"
        return self._few_shot_row(learner_sd, int(checkpoint), ctx, updates=int(updates))

    def _few_shot_row(self, sd: dict, c: int, ctx: str, updates: int | None = None) -> dict:
        """For each evaluation agent: a copy of the learner (``begin_few_shot`` if it has one) plays
        ``few_shot_burn_in`` games with it, trains ``updates`` (default ``few_shot_updates``) updates, is
        evaluated and discarded."""
        updates = self.budget.few_shot_updates if updates is None else updates
        out = {"mean": [], "sem": [], "perfect_rate": []}
        B = min(self.budget.num_envs, self.budget.few_shot_burn_in)
        n = math.ceil(self.budget.few_shot_burn_in / B)
        for j, aid in enumerate(self.eval_ids):
            at = f"{ctx} with {aid}"
            copy_ = self._restore(self.seed, sd, at)
            hook = getattr(copy_, "begin_few_shot", None)
            if callable(hook):
                self._call(hook, "begin_few_shot", at, aid)
            partner = self.initial if aid == INITIAL_SELF else self._agent(aid)
            for i in range(n):
                self._play_train(copy_, partner, aid, B, derive_seed(FEW_SHOT, self.seed, c, j, i), f"{at}, burn-in")
            self._call(copy_.train, "train", at, updates)
            r = self._pair(copy_, partner, aid, at)
            for key in out:
                out[key].append(r[key])
        return out

    def _checkpoint(self, state: SeedState, kind: str, learner_sd: dict) -> None:
        """Checkpoint (:class:`~lh_bench.harness.checkpoints.Checkpointer`), then results.json and metrics.csv."""
        self.checkpointer.save(state, kind, learner_sd, self._event)
        self.dir.write_results(self.results_partial(state))
        write_metrics_csv(self.dir, self.partner_ids, self.budget.epochs_per_task)

    # -------------------------------------------------------------- games
    def _play_train(self, learner: Any, partner: Any, pid: str, B: int, seed: int, ctx: str) -> np.ndarray:
        rng = np.random.default_rng(seed)
        deals = rng.integers(0, 2**63 - 1, size=B, dtype=np.int64).astype(np.uint64)
        seat0 = rng.integers(0, 2, size=B, dtype=np.int64)
        self._call(learner.set_mode, "set_mode", ctx, "train")
        if hasattr(partner, "set_mode"):
            guarded_call(pid, ctx, "set_mode", partner.set_mode, "eval", timeout=self._limit(pid))
        if self.protocol.partner_exploration:
            partner = ExploringPartner(partner)
        seeds = [derive_seed(seed, 0), derive_seed(seed, 1)]
        return play_games(
            self._engine(B), (learner, partner), (self.name, pid), deals, seat0, seeds,
            learner_role=0, partner_experience=self.protocol.partner_experience, where=ctx,
            timeout=(self.timeout, self._limit(pid)),
        )  # fmt: skip

    def _eval_row(self, clone: Any, ids: Sequence[str], ctx: str) -> dict:
        out = {"mean": [], "sem": [], "perfect_rate": []}
        for aid in ids:
            partner = self.initial if aid == INITIAL_SELF else self._agent(aid)
            r = self._pair(clone, partner, aid, f"{ctx} with {aid}")
            for key in out:
                out[key].append(r[key])
        return out

    def _pair(self, learner: Any, partner: Any, pid: str, ctx: str) -> dict:
        return evaluate_pair(
            learner, partner, self.budget.eval_games, self.spec.seeds.eval, self.game,
            names=(self.name, pid), timeout=(self.timeout, self._limit(pid)), where=ctx,
        )  # fmt: skip

    def _partner_self_play(self, pid: str, ctx: str) -> float:
        """The partner's score with a second instance of itself (the ``SP_t`` of the adaptation metric)."""
        limit = self._limit(pid)
        return evaluate_pair(
            self._agent(pid), self.make_partner(pid), self.budget.eval_games, self.spec.seeds.eval, self.game,
            names=(pid, pid), timeout=(limit, limit), where=f"{ctx}, self-play of partner {pid}",
        )["mean"]  # fmt: skip

    def _limit(self, agent_id: str) -> float | None:
        """The per-call timeout applies to user code: the learner, its copies and code partners, not pool agents."""
        return self.timeout if agent_id in (INITIAL_SELF, self.name) or ":" in agent_id else None

    # -------------------------------------------------------------- helpers
    def _record_learner_init(self, seed: int) -> None:
        """Where the learner started (:func:`learner_start`: its optional ``init_info``, its class, whether it took
        and loaded ``initial``) goes into the events log and the run manifest (``learner_init`` by seed)."""
        takes = getattr(self.make_learner, "takes_initial", None)
        info = learner_start(self.learner, takes, self.spec.learner.id, self.spec.encoding)
        self._event({"event": "learner_init", "info": info})
        if self.dir.manifest_path.exists():
            manifest = self.dir.read_manifest()
            manifest.setdefault("learner_init", {})[str(seed)] = info
            self.dir.write_manifest(manifest)

    def _ctx(self, k: int, e: int | None = None) -> str:
        out = f"seed {self.seed}, task {k + 1}/{len(self.partner_ids)} (partner {self.partner_ids[k]})"
        return out if e is None else f"{out}, epoch {e + 1}/{self.budget.epochs_per_task}"

    def _call(self, fn: Callable, what: str, ctx: str, *args):
        return guarded_call(self.name, ctx, what, fn, *args, timeout=self.timeout)

    def _state_dict(self, learner: Any, ctx: str) -> dict:
        sd = self._call(learner.state_dict, "state_dict", ctx)
        if not isinstance(sd, Mapping):
            raise AgentError(self.name, ctx, f"state_dict returned {type(sd).__name__}, expected a dict")
        return copy.deepcopy(dict(sd))

    def _restore(self, seed: int, sd: dict, ctx: str) -> Any:
        obj = self.make_learner(seed)
        self._call(obj.load_state_dict, "load_state_dict", ctx, copy.deepcopy(sd))
        self._call(obj.set_mode, "set_mode", ctx, "eval")
        return obj

    def _agent(self, agent_id: str) -> Any:
        if agent_id not in self._agents:
            self._agents[agent_id] = self.make_partner(agent_id)
        return self._agents[agent_id]

    def _engine(self, B: int) -> HanabiEngine:
        if B not in self._engines:
            self._engines[B] = HanabiEngine(self.game, batch=B)
        return self._engines[B]

    def _event(self, event: dict) -> None:
        event = json_safe({**event, "seed": getattr(self, "seed", None), "time": round(time.time(), 3)})
        self.dir.events.append(event)
        if self.on_event is not None:
            self.on_event(event)


def _seed_global_generators(seed: int) -> None:
    """Python's, NumPy's legacy and torch's global generators from the training seed (for learners that use them)."""
    random.seed(seed)
    np.random.seed(seed % 2**32)  # noqa: NPY002 - the legacy global generator, for learners that use it
    try:
        import torch

        torch.manual_seed(seed)
    except ImportError:  # pragma: no cover - torch is a dependency
        pass


def _diagnostics(agent: str, ctx: str, diag: Any) -> dict:
    if diag is None:
        return {}
    if not isinstance(diag, Mapping):
        raise AgentError(agent, ctx, f"train returned {type(diag).__name__}, expected a dict of floats")
    out = {}
    for k, v in diag.items():
        try:
            out[str(k)] = float(v)
        except (TypeError, ValueError):
            continue
    return out
