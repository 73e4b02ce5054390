"""What a budget asks of the machine: how many games and updates a run plays, and how much memory it needs.

Two checks, both before anything is written:

- :func:`budget_loop_problems` (machine independent; ``validate`` runs it too): every budget value is at most
  :data:`MAX_VALUE`, and one seed plays at most :data:`MAX_GAMES` games (training, warm-up, few-shot burn-in and
  evaluation) and :data:`MAX_UPDATES` gradient updates, 500 times the paper's budget, so that a typo (``epochs:
  9223372036854775807``) is an error instead of a run that never ends;
- :func:`memory_problem` (this machine): a lower bound of the memory the run needs (:func:`memory_needs`: the
  replay buffers the budget sizes, in the R2D2 baselines' layout, and the per-game arrays of ``num_envs``
  parallel games) against the memory the process may use (:func:`machine_memory`). It only refuses what cannot
  fit; a learner that allocates more than its budget says is not foreseen.
"""

from __future__ import annotations

import math
import os
import resource
from pathlib import Path

MAX_VALUE = 2**31 - 1
MAX_GAMES = 10**9
MAX_UPDATES = 10**9
SEQ_LEN = 80  # the longest stored episode of the baselines' replay (R2D2Config.seq_len)


def evaluations_per_task(epochs: int, eval_every: int) -> int:
    """Evaluations of one task, at most: after epoch 1, every ``eval_every`` epochs and after the last."""
    return min(epochs, epochs // eval_every + 2)


def run_counts(budget, tasks: int, eval_agents: int, held_out: int, zero_shot: bool, few_shot: bool) -> dict:
    """Games and updates of one seed (exact Python integers, however large the budget)."""
    b = budget
    E, B = int(b.epochs_per_task), int(b.num_envs)
    evals = tasks * evaluations_per_task(E, int(b.eval_every))
    burn = math.ceil(int(b.burn_in) / B) * B
    fs_batch = min(B, int(b.few_shot_burn_in))
    fs_games = math.ceil(int(b.few_shot_burn_in) / fs_batch) * fs_batch
    rows = eval_agents * (int(zero_shot) + int(few_shot))
    return {
        "training games": tasks * E * B,
        "warm-up games": tasks * burn,
        "evaluation games": (evals * rows + tasks * held_out + eval_agents + held_out) * int(b.eval_games),
        "few-shot burn-in games": evals * eval_agents * fs_games if few_shot else 0,
        "updates": tasks * E * int(b.updates_per_epoch)
        + (evals * eval_agents * int(b.few_shot_updates) if few_shot else 0),  # fmt: skip
    }


def budget_loop_problems(budget, tasks: int, eval_agents: int, held_out: int, zero_shot: bool = True,
                         few_shot: bool = True) -> list[tuple[str, str]]:  # fmt: skip
    """(field, message) pairs for a budget whose values or loops exceed the bounds of the module docstring;
    fields are ``budgets.NAME[.KEY]``."""
    where = f"budgets.{budget.name}"
    out = []
    for key, value in budget.as_dict().items():
        if int(value) > MAX_VALUE:
            out.append((f"{where}.{key}", f"{value} is more than {MAX_VALUE}; lower it"))
    if out:
        return out
    counts = run_counts(budget, tasks, eval_agents, held_out, zero_shot, few_shot)
    games = sum(v for k, v in counts.items() if k != "updates")
    if games > MAX_GAMES:
        big = max((k for k in counts if k != "updates"), key=counts.get)
        fix = {
            "training games": "epochs_per_task or num_envs",
            "warm-up games": "burn_in",
            "evaluation games": "eval_games or eval_every",
            "few-shot burn-in games": "few_shot_burn_in or eval_every",
        }[big]
        out.append((where, f"one seed would play {games:.3g} games ({counts[big]:.3g} {big}), more than the "
                           f"{MAX_GAMES:.0e} a run may play; lower {fix}"))  # fmt: skip
    if counts["updates"] > MAX_UPDATES:
        out.append((where, f"one seed would make {counts['updates']:.3g} updates, more than the {MAX_UPDATES:.0e} a "
                           "run may make; lower updates_per_epoch or epochs_per_task"))  # fmt: skip
    return out


def memory_needs(budget, tasks: int, game) -> dict[str, int]:
    """Bytes a run needs at least: ``buffers`` (task replay + one episodic memory per task + few-shot buffer, in
    the layout of :class:`~lh_bench.agents.r2d2.sequence_replay.ItemLayout`) and ``games`` (observations of both
    seats in every encoding and two in-flight sequences per game, for ``num_envs`` games)."""
    from lh_bench.agents.r2d2.sequence_replay import ItemLayout

    item = ItemLayout(SEQ_LEN, 1, True, True, game).item_bytes()
    sequences = int(budget.replay_buffer_size) + int(budget.episodic_memory_size) * tasks
    sequences += int(budget.few_shot_buffer_size)
    players = int(game.players)
    obs = players * (game.hle_dim + 4 * game.sad_dim + 4 * (game.sad_dim + game.last_action_dim))
    per_game = obs + 2 * item
    return {"buffers": sequences * item, "games": int(budget.num_envs) * per_game}


def _cgroup_limit() -> int | None:
    for path in ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"):
        try:
            raw = Path(path).read_text().strip()
        except OSError:
            continue
        if raw.isdigit():
            return int(raw)
    return None


def machine_memory() -> int | None:
    """Bytes this process may use: physical memory, lowered by a cgroup limit or ``RLIMIT_AS``; None if unknown."""
    limits = []
    try:
        limits.append(os.sysconf("SC_PHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        pass
    cg = _cgroup_limit()
    if cg is not None:
        limits.append(cg)
    soft = resource.getrlimit(resource.RLIMIT_AS)[0]
    if soft not in (resource.RLIM_INFINITY, -1) and soft > 0:
        limits.append(soft)
    return min(limits) if limits else None


def _size(n: float) -> str:
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB"):
        if n < 1024 or unit == "PiB":
            return f"{n:.1f} {unit}" if unit != "B" else f"{int(n)} B"
        n /= 1024
    return f"{n:.1f} PiB"


def memory_problem(budget, tasks: int, game, available: int | None = None) -> str | None:
    """One line when the budget's memory needs exceed what the machine has, else None."""
    available = machine_memory() if available is None else available
    if available is None:
        return None
    need = memory_needs(budget, tasks, game)
    total = sum(need.values())
    if total <= available:
        return None
    fix = "replay_buffer_size, episodic_memory_size or few_shot_buffer_size" if need["buffers"] >= need["games"] \
        else "num_envs"  # fmt: skip
    return (f"budget {budget.name!r} needs at least {_size(total)} of memory (buffers {_size(need['buffers'])}, "
            f"{budget.num_envs} parallel games {_size(need['games'])}) but this machine has {_size(available)}; "
            f"lower {fix}")  # fmt: skip
