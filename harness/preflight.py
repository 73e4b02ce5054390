"""Everything ``lh-bench run`` can check before it writes a byte: arguments, limits, the device and every agent.

- :func:`load_checked_task`: the task spec, the code it names (``--allow-code``) and :func:`spec_problems`;
- :func:`check_arguments`: ``--seed`` in [0, 2**63), ``--timeout`` a finite number of seconds in (0, 7 days];
- :func:`spec_problems` (``validate`` runs it too): the task's seeds below 2**63 and every budget within the loop
  bounds of :func:`~lh_bench.harness.resources.budget_loop_problems`;
- :func:`check_device`: a device torch knows, and that this machine has;
- :func:`check_memory`: the chosen budget fits this machine's memory (:func:`~lh_bench.harness.resources.
  memory_problem`);
- :func:`check_agents`: the learner built once (its constructor limited by ``--timeout`` like every other
  call; its ``state_dict()`` taken and serialised as a checkpoint would be; a warning on stderr when it plays in
  another encoding than the task's), and every partner and held-out agent
  built once (pool weights checked against their sha256). The global random generators are restored afterwards,
  so a run's results do not depend on the check.

Each failure raises one line: :class:`~lh_bench.errors.LhBenchError` (2, or 1 when an agent misbehaves),
:class:`~lh_bench.exit_codes.EnvironmentFailure` (3) for the machine.
"""

from __future__ import annotations

import math
import os
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from lh_bench.errors import LhBenchError
from lh_bench.exit_codes import BAD_INPUT, EnvironmentFailure

from . import resources

MAX_SEED = 2**63
MAX_TIMEOUT = 7 * 24 * 3600.0
DEVICE_TYPES = ("cpu", "cuda", "mps")


def load_checked_task(path: str | Path, allow_code: bool, cli_agent: str | None = None, overrides=()):
    """The :class:`~lh_bench.harness.task_spec.TaskSpec` at ``path`` (a file, or a shipped task's name:
    :func:`~lh_bench.harness.task_spec.find_task`), refused (:class:`~lh_bench.harness.
    task_spec.TaskSpecError`, every ``FILE: FIELD: message`` line) when it is invalid, names code it may not run
    (:mod:`~lh_bench.harness.code_policy`) or has :func:`spec_problems`; ``validate`` and ``run`` both use it.
    ``overrides``: ``--set`` (key path, value) pairs (:func:`~lh_bench.harness.task_spec.apply_overrides`)."""
    from . import code_policy, task_spec

    path = task_spec.find_task(path)
    known = code_policy.known_agents(task_spec.pool_info().ids)
    spec = task_spec.load_task(path, known_agents=known, overrides=overrides)
    label = os.fspath(path)
    problems = code_policy.task_code_problems(spec, label, allow_code, cli_agent) + spec_problems(spec, label)
    if problems:
        raise task_spec.TaskSpecError(problems)
    return spec


def check_arguments(seed: int | None, timeout: float | None) -> None:
    if seed is not None and not 0 <= seed < MAX_SEED:
        raise LhBenchError(f"--seed must be in [0, 2**63), got {seed}", BAD_INPUT)
    if timeout is not None and not (math.isfinite(timeout) and 0 < timeout <= MAX_TIMEOUT):
        raise LhBenchError(
            f"--timeout must be a finite number of seconds in (0, {MAX_TIMEOUT:g}], got {timeout}", BAD_INPUT
        )


def spec_problems(spec: Any, label: str) -> list[str]:
    """``FILE: FIELD: message`` lines for a task that loads but cannot run: seeds too large, budgets whose loops
    exceed the bounds (every budget, so that ``validate`` and ``run`` agree)."""
    out = []
    for i, seed in enumerate(spec.seeds.train):
        if not 0 <= seed < MAX_SEED:
            out.append(f"{label}: seeds.train[{i}]: {seed} is too large (seeds are below 2**63)")
    if not 0 <= spec.seeds.eval < MAX_SEED:
        out.append(f"{label}: seeds.eval: {spec.seeds.eval} is too large (seeds are below 2**63)")
    tasks, held_out = len(spec.partners), len(spec.held_out)
    for budget in spec.budgets.values():
        problems = resources.budget_loop_problems(budget, tasks, tasks + 1, held_out, spec.evaluation.zero_shot,
                                                  spec.evaluation.few_shot)  # fmt: skip
        out += [f"{label}: {field}: {message}" for field, message in problems]
    return out


def check_device(device: str) -> None:
    import torch

    try:
        dev = torch.device(device)
    except (RuntimeError, TypeError, ValueError):
        raise LhBenchError(
            f"--device {device!r} is not a device (expected cpu, cuda, cuda:N or mps)", BAD_INPUT
        ) from None
    if dev.type not in DEVICE_TYPES:
        raise LhBenchError(
            f"--device {device!r}: device type {dev.type!r} is not supported (cpu, cuda, mps)", BAD_INPUT
        )
    if dev.type == "cuda":
        count = torch.cuda.device_count() if torch.cuda.is_available() else 0
        if count == 0:
            raise EnvironmentFailure(f"--device {device}: this machine has no CUDA device")
        if dev.index is not None and dev.index >= count:
            raise EnvironmentFailure(f"--device {device}: this machine has {count} CUDA device(s)")
    if dev.type == "mps" and not torch.backends.mps.is_available():
        raise EnvironmentFailure(f"--device {device}: MPS is not available on this machine")


def check_memory(spec: Any, budget: Any) -> None:
    problem = resources.memory_problem(budget, len(spec.partners), spec.game_config())
    if problem is not None:
        raise EnvironmentFailure(f"{spec.path or spec.id}: {problem}")


class _Sink:
    """A write-only file that counts bytes (``torch.save`` into nowhere)."""

    def __init__(self):
        self.size = 0

    def write(self, data) -> int:
        self.size += len(data)
        return len(data)

    def flush(self) -> None:
        pass


def check_agents(
    spec: Any,
    budget: Any,
    agent: str,
    seed: int,
    device: str,
    timeout: float | None,
    learner_kwargs: Mapping | None = None,
    others: Sequence[str] | None = None,
) -> None:
    """Build the learner (seed ``seed``) and every partner and held-out agent (or ``others``) once."""
    import torch

    from .continual import learner_factory, partner_factory
    from .play import AgentError, guarded_call
    from .run_dir import CheckpointError, global_rng_states, pack, set_global_rng_states

    saved = global_rng_states()
    try:
        learner = learner_factory(agent, spec, budget, device, learner_kwargs, timeout)(seed)
        if getattr(learner, "encoding", spec.encoding) != spec.encoding:
            print(f"lh-bench: warning: agent {agent!r} plays in encoding {learner.encoding!r}, the task's is "
                  f"{spec.encoding!r} (the task's learner and the baselines see {spec.encoding!r}; a constructor "
                  "that takes the 'encoding' keyword follows the task)", file=sys.stderr)  # fmt: skip
        where = f"seed {seed}, before training"
        sd = guarded_call(agent, where, "state_dict", learner.state_dict, timeout=timeout)
        if not isinstance(sd, Mapping):
            raise AgentError(agent, where, f"state_dict returned {type(sd).__name__}, expected a dict")
        try:
            torch.save(pack(dict(sd)), _Sink())
        except (OSError, MemoryError):
            raise
        except Exception as exc:
            from lh_bench.errors import one_line

            raise CheckpointError(f"agent {agent}: {where}: state_dict() cannot be checkpointed ({one_line(exc)})") \
                from None  # fmt: skip
        del learner, sd
        make = partner_factory(device, timeout)
        for pid in dict.fromkeys(others if others is not None else (*spec.partners, *spec.held_out)):
            make(pid)
    finally:
        set_global_rng_states(saved)
