"""When lh-bench runs code that a file names: only with ``--allow-code``, or when it is the command line's ``--agent``.

An agent spec is *code* when it has the form ``MODULE:CLASS`` or ``FILE.py:CLASS`` (:mod:`~lh_bench.harness.
agent_loading`); a pool id is not. A task file can name code as a partner or a held-out agent, a sweep file names its
learners; a task or sweep file downloaded from someone else must not run code the user did not ask for. So:

- code that lh-bench ships (a dotted module under ``lh_bench.``) is always allowed;
- any other code named by a task or sweep file is refused (exit 2) unless the command has ``--allow-code``, or the
  spec is the very ``--agent`` of the command line;
- a task's ``learner`` is a pool id or a weights file, never code (the learner's code is ``--agent``).

``lh-bench validate`` and ``lh-bench run`` apply the same rule (:func:`task_code_problems`), so they accept the
same files. Refusals are ``FILE: FIELD: message`` lines like every task-spec error.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable

ALLOW_HINT = "pass --allow-code to run code named by a file"


def is_code(agent: str) -> bool:
    """True for ``MODULE:CLASS`` / ``FILE.py:CLASS`` specs."""
    return isinstance(agent, str) and ":" in agent


def is_shipped(agent: str) -> bool:
    """True for code inside the lh-bench package (a dotted ``lh_bench.`` module)."""
    target = agent.rpartition(":")[0]
    return target.startswith("lh_bench.") and not target.endswith(".py") and "/" not in target and "\\" not in target


def allowed(agent: str, allow_code: bool, cli_agent: str | None = None) -> bool:
    """May ``agent``, named by a file, be imported and run?"""
    return not is_code(agent) or allow_code or is_shipped(agent) or agent == cli_agent


def known_agents(pool_ids: Iterable[str]) -> Callable[[str], bool]:
    """The task-spec id checker of ``validate`` and ``run``: a pool id, or anything of the form of code (whether
    the code may run is :func:`task_code_problems`'s business)."""
    ids = frozenset(pool_ids)
    return lambda agent: agent in ids or is_code(agent)


def task_code_problems(spec, label: str, allow_code: bool, cli_agent: str | None = None) -> list[str]:
    """``FILE: FIELD: message`` lines for the code that the task spec ``spec`` (a TaskSpec) names but may not
    run (see the module docstring); [] when there is none."""
    out = []
    learner_id = spec.learner.id
    if learner_id is not None and is_code(learner_id):
        field = "learner.id" if spec.learner.weights is not None else "learner"
        out.append(f"{label}: {field}: {learner_id!r} is code, not a pool id (the learner's code is --agent)")
    for key in ("partners", "held_out"):
        for i, agent in enumerate(getattr(spec, key)):
            if not allowed(agent, allow_code, cli_agent):
                out.append(f"{label}: {key}[{i}]: {agent!r} is code; {ALLOW_HINT}")
    return out


def sweep_code_problems(path: str, agents: Iterable[str], allow_code: bool) -> list[str]:
    """``FILE: agents[i]: message`` lines for the learners of a sweep file that may not run."""
    return [
        f"{path}: agents[{i}]: {agent!r} is code; {ALLOW_HINT}"
        for i, agent in enumerate(agents)
        if not allowed(agent, allow_code)
    ]
