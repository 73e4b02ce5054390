"""The Python API: run a task, evaluate an agent, read results, from a script or a notebook.

``import lh_bench`` loads none of this (the names below are looked up lazily by ``lh_bench.__getattr__``); the
first call imports the harness. docs/python-api.md and examples/api_notebook.py show each function.

- :func:`run`: ``lh-bench run`` (the same checks, run directory, checkpoints and results) -> :class:`Results`;
- :func:`evaluate`: an agent's cross-play row against partners (``lh-bench eval``) -> a pandas DataFrame;
- :func:`load_results`: a run directory or results.json -> :class:`Results`.

An agent or learner is a spec string (a pool id, ``MODULE:CLASS``, ``FILE.py:CLASS``) or a class defined at the
top level of a module or notebook (it is named ``MODULE:CLASS`` by its ``__module__`` and ``__qualname__``, so
the harness can build copies of it). Errors are :class:`~lh_bench.errors.LhBenchError` with the CLI's one line.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from lh_bench.errors import LhBenchError


def agent_spec(agent: Any) -> str:
    """The spec string of ``agent``: a string as it is; a class (or factory function) as ``MODULE:QUALNAME``,
    refused (one line) when that name does not lead back to it (a class defined inside a function)."""
    if isinstance(agent, str):
        return agent
    module, name = getattr(agent, "__module__", None), getattr(agent, "__qualname__", None)
    if not callable(agent) or not module or not name:
        raise LhBenchError(f"{agent!r}: expected a spec string or a class, got {type(agent).__name__}", 2)
    spec = f"{module}:{name}"
    from lh_bench.harness.agent_loading import resolve_factory

    if "<locals>" in name or resolve_factory(spec) is not agent:
        raise LhBenchError(f"{spec}: define the class at the top level of a module or notebook", 2)
    return spec


class Results:
    """One run's results: ``path`` (its results.json), ``data`` (the results.json dict), ``manifest`` and ``spec``
    (the run's manifest.json and resolved spec.yaml; {} when absent)."""

    def __init__(self, loaded: Any):
        self._loaded = loaded
        self.path: Path = loaded.path
        self.data: dict = loaded.results
        self.manifest: dict = loaded.manifest
        self.spec: dict = loaded.spec

    @property
    def status(self) -> str:
        """``complete``, ``running``, ``failed`` or ``interrupted``."""
        return self._loaded.state

    @property
    def seeds(self) -> list[int]:
        return [int(s) for s in self.data["seeds"]]

    def final(self) -> dict[str, float | None]:
        """The final metrics, mean over complete seeds (``zero_shot.A``, ``few_shot.F``, ``gis.intended``, ...;
        scores /25)."""
        return {k: v.get("mean") for k, v in self.data["aggregate"]["final"].items()}

    def to_pandas(self):
        """A DataFrame of the final metrics, one row per complete seed (index ``seed``), one column per metric."""
        import pandas as pd

        rows = {int(s["seed"]): s["final"] for s in self.data["per_seed"] if s["complete"]}
        return pd.DataFrame.from_dict(rows, orient="index").rename_axis("seed")

    def metrics(self):
        """``metrics.csv`` of the run directory as a DataFrame (every epoch's diagnostics, every evaluation)."""
        import pandas as pd

        path = self.path.parent / "metrics.csv"
        if not path.is_file():
            raise LhBenchError(f"{path}: no metrics.csv beside this results file", 2)
        return pd.read_csv(path)

    def table(self, tables: Sequence[int] = (1, 2), fmt: str = "md", digits: int = 3) -> str:
        """Table 1 and / or Table 2 of ``lh-bench report`` for this run, as ``md``, ``latex``, ``csv`` or ``html``."""
        from lh_bench.reports.grouping import group_runs
        from lh_bench.reports.table_formats import render
        from lh_bench.reports.tables import table1, table2

        groups = [g for g in group_runs([self._loaded]) if g.n]
        if not groups:
            raise LhBenchError(f"{self.path}: no complete seed; nothing to tabulate", 2)
        out = []
        if 1 in tables:
            out.append(table1(groups, digits=digits))
        if 2 in tables:
            out.append(table2(groups, digits=2))
        return render(out, fmt)

    def __repr__(self) -> str:
        task = self.data["task"]["id"]
        return f"Results({str(self.path)!r}, task={task!r}, agent={self.data['agent']!r}, status={self.status!r})"


def run(
    task: str | Path,
    learner: Any,
    budget: str = "smoke",
    seeds: int | Iterable[int] | None = None,
    out: str | Path | None = None,
    *,
    overrides: Mapping[str, Any] | None = None,
    learner_args: Mapping[str, Any] | None = None,
    log: Sequence[str] = (),
    device: str = "cpu",
    resume: bool = False,
    allow_code: bool = False,
    timeout: float | None = None,
    keep_checkpoints: str = "task_ends",
    threads: int | None = None,
) -> Results:
    """Train ``learner`` continually on ``task`` (a file or a shipped task's name) as ``lh-bench run`` does.

    ``seeds``: one seed, several (one run directory), or None for the budget's ``runs``; ``out``: the run
    directory (None: ``runs/ID-BUDGET-SEEDS``); ``overrides``: ``--set`` as a mapping (``{"budget.eval_games":
    16}``); ``learner_args``: ``--learner-arg``; ``log``: ``("tensorboard",)``; ``threads``: ``--threads`` (torch's
    threads for the rest of the process). Returns the run's :class:`Results`.
    """
    from lh_bench.harness.run_task import RunRequest, run_task

    if isinstance(seeds, int):
        seeds = [seeds]
    request = RunRequest(
        task=task, agent=agent_spec(learner), budget=budget, seeds=None if seeds is None else list(seeds), out=out,
        resume=resume, device=device, timeout=timeout, allow_code=allow_code, keep_checkpoints=keep_checkpoints,
        overrides=list((overrides or {}).items()), learner_args=dict(learner_args or {}), loggers=list(log),
        threads=threads,
    )  # fmt: skip
    _, path = run_task(request)
    return load_results(path)


def evaluate(agent: Any, partners: str | Sequence[str] = "pool", games: int = 500, seed: int = 0, device: str = "cpu"):
    """``agent`` (a spec, a class or a policy object) with each partner (ids or specs; ``"pool"``: every pool
    agent) over ``games`` greedy games on the cross-play matrix's deals of ``seed`` (the shipped matrix's by
    default): a DataFrame indexed by partner with ``mean``, ``sem`` (points, 0..25), ``perfect_rate``, ``games``."""
    import pandas as pd

    from lh_bench.harness.agent_eval import cp_row

    target = agent if hasattr(agent, "act") else agent_spec(agent)
    rows = cp_row(target, partners, games=games, seed=seed, device=device)
    return pd.DataFrame(rows).set_index("partner")


def load_results(path: str | Path) -> Results:
    """The :class:`Results` of a run directory or a results.json file (one run)."""
    from lh_bench.reports.results_io import find_results, load_results_file

    found = find_results(path)
    if len(found) != 1:
        raise LhBenchError(f"{path}: holds {len(found)} results files; give one run directory", 2)
    return Results(load_results_file(found[0]))
