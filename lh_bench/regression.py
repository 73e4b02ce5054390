"""The smoke suite behind ``lh-bench baseline update|check`` (committed results in ``lh_bench/baselines/``).

``lh_bench/baselines/suite.yaml`` names a task file (beside it), a budget, the training seeds and the learners;
``update`` runs every learner on every seed in-process (``ContinualHarness``; torch pinned to one thread so that
R2D2 updates are bit-reproducible on one machine) and writes, for each learner, ``results/<CLASS>/`` with its
``results.json``, ``spec.yaml`` and a trimmed ``manifest.json`` (no times, paths or command lines), plus
``fingerprint.json`` (the CPU and library versions the results were made with). ``check`` re-runs the suite into
a temporary folder and compares (:mod:`.compare`):

- ``mode="exact"``: every per-seed score must equal the committed one (``exact_tol``) *and* the statistical
  two-sided check must pass;
- ``mode="stat"``: the two-sided statistical check only (``abs_tol``, ``k`` of the suite file);
- ``mode="auto"`` (default): exact when this machine's :func:`fingerprint` equals the committed one, else stat
  (runs are deterministic on one machine, but float reductions in other CPUs or library versions may change a
  greedy action and from there the scores, by amounts of the order of the seed variance).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import platform
import shutil
import sys
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

from lh_bench.errors import LhBenchError
from lh_bench.reports.compare import Comparison, compare_groups
from lh_bench.reports.figures import slug
from lh_bench.reports.grouping import group_runs
from lh_bench.reports.results_io import load_sources
from lh_bench.reports.tolerance import DEFAULT_ABS_TOL, DEFAULT_EXACT_TOL, DEFAULT_K, Tolerance
from lh_bench.yaml_io import YamlError, load_yaml_file

BASELINE_DIR = Path(__file__).resolve().parent / "baselines"
SUITE_FILE = "suite.yaml"
FINGERPRINT_FILE = "fingerprint.json"
RUNS = "results"
MODES = ("auto", "exact", "stat")
MANIFEST_DROP = ("task_file", "created", "command_line", "resumes", "timeout")


@dataclass
class Suite:
    """The suite file, resolved: ``task`` path, ``budget``, ``seeds``, ``agents`` (MODULE:CLASS) and tolerances."""

    folder: Path
    task: Path
    budget: str
    seeds: list[int]
    agents: list[str]
    abs_tol: float = DEFAULT_ABS_TOL
    k: float = DEFAULT_K
    exact_tol: float = DEFAULT_EXACT_TOL

    def run_name(self, agent: str) -> str:
        return slug(agent.rpartition(":")[2] or agent)


def load_suite(folder: str | Path | None = None) -> Suite:
    folder = Path(folder) if folder else BASELINE_DIR
    path = folder / SUITE_FILE
    try:
        raw = load_yaml_file(path) or {}
    except YamlError as exc:
        raise LhBenchError(f"{path}: cannot read the baseline suite ({exc})", 2) from None
    try:
        cmp = raw.get("compare") or {}
        suite = Suite(
            folder=folder,
            task=folder / str(raw["task"]),
            budget=str(raw.get("budget", "smoke")),
            seeds=[int(s) for s in raw["seeds"]],
            agents=[str(a) for a in raw["agents"]],
            abs_tol=float(cmp.get("abs_tol", DEFAULT_ABS_TOL)),
            k=float(cmp.get("k", DEFAULT_K)),
            exact_tol=float(cmp.get("exact_tol", DEFAULT_EXACT_TOL)),
        )
    except (KeyError, TypeError, ValueError, AttributeError) as exc:
        raise LhBenchError(f"{path}: needs task, seeds and agents (and optional budget, compare): {exc}", 2) from None
    if not suite.agents or not suite.seeds:
        raise LhBenchError(f"{path}: agents and seeds must not be empty", 2)
    names = [suite.run_name(a) for a in suite.agents]
    if len(set(names)) != len(names):
        raise LhBenchError(f"{path}: two agents share the class name; each run folder is named after its class", 2)
    return suite


# ------------------------------------------------------------------------------------------ environment
def _cpu_info() -> tuple[str, str]:
    """(model name, sha256 prefix of the CPU feature flags: the instruction sets math libraries dispatch on)."""
    model, flags = "", ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            key, _, value = line.partition(":")
            key = key.strip().lower()
            if key == "model name" and not model:
                model = value.strip()
            elif key in ("flags", "features") and not flags:
                flags = " ".join(sorted(value.split()))
    except OSError:
        pass
    model = model or platform.processor() or "unknown"
    return model, hashlib.sha256(flags.encode()).hexdigest()[:16] if flags else ""


def fingerprint() -> dict:
    """What the exactness of the scores depends on besides the code: CPU, architecture and library versions."""
    from lh_bench.provenance import package_versions

    v = package_versions()
    model, flags = _cpu_info()
    return {
        "cpu": model,
        "cpu_flags": flags,
        "machine": platform.machine(),
        "system": platform.system(),
        **{k: (v.get(k) or "").split("+")[0] or None for k in ("python", "numpy", "numba", "torch")},
    }


@contextlib.contextmanager
def _one_torch_thread():
    try:
        import torch
    except ImportError:  # pragma: no cover - torch is a dependency
        yield
        return
    before = torch.get_num_threads()
    torch.set_num_threads(1)
    try:
        yield
    finally:
        torch.set_num_threads(before)


# ------------------------------------------------------------------------------------------ running
def run_suite(
    suite: Suite, dest: str | Path, agents: Sequence[str] | None = None, log: Callable[[str], None] | None = None
) -> list[Path]:
    """Run the suite's learners (or ``agents``, a subset) into ``dest/<CLASS>/``; returns the run folders."""
    from lh_bench.harness.continual import ContinualHarness, RunSettings
    from lh_bench.harness.run_dir import RunDir, build_manifest
    from lh_bench.harness.task_spec import load_task

    log = log or (lambda s: print(s, file=sys.stderr, flush=True))
    spec = load_task(suite.task)
    budget = spec.budget(suite.budget)
    chosen = list(agents) if agents else suite.agents
    unknown = [a for a in chosen if a not in suite.agents]
    if unknown:
        raise LhBenchError(f"not in the suite: {', '.join(unknown)} (agents: {', '.join(suite.agents)})", 2)
    dest = Path(dest)
    out = []
    with _one_torch_thread():
        for agent in chosen:
            t0 = time.perf_counter()
            rd = RunDir(dest / suite.run_name(agent))
            manifest = build_manifest(
                task=spec.id, agent=agent, budget=budget.name, seeds=list(suite.seeds), task_file=str(suite.task),
                task_sha256=spec.source_sha256, eval_seed=spec.seeds.eval, device="cpu", timeout=None,
                created=time.time(), suite="lh-bench baseline",
            )  # fmt: skip
            rd.create(spec.resolved(), manifest)
            settings = RunSettings(
                spec=spec, budget=budget, agent=agent, seeds=list(suite.seeds), keep_checkpoints="last"
            )
            ContinualHarness(settings, rd).run()
            log(f"baseline: {agent} ({len(suite.seeds)} seeds) {time.perf_counter() - t0:.1f} s")
            out.append(rd.path)
    return out


def _store(run: Path, target: Path) -> None:
    target.mkdir(parents=True, exist_ok=True)
    shutil.copyfile(run / "results.json", target / "results.json")
    shutil.copyfile(run / "spec.yaml", target / "spec.yaml")
    manifest = json.loads((run / "manifest.json").read_text())
    for k in MANIFEST_DROP:
        manifest.pop(k, None)
    (target / "manifest.json").write_text(json.dumps(manifest, indent=1) + "\n")


def update(folder: str | Path | None = None, agents: Sequence[str] | None = None, log=None) -> list[Path]:
    """Regenerate the committed results (all learners, or ``agents``); returns the stored run folders."""
    suite = load_suite(folder)
    stored = []
    with tempfile.TemporaryDirectory(prefix="lh-baseline-") as tmp:
        for run in run_suite(suite, tmp, agents, log):
            target = suite.folder / RUNS / run.name
            if target.exists():
                shutil.rmtree(target)
            _store(run, target)
            stored.append(target)
    fp = {
        "fingerprint": fingerprint(),
        "budget": suite.budget,
        "seeds": suite.seeds,
        "agents": suite.agents,
        "updated": time.strftime("%Y-%m-%d", time.gmtime()),
    }
    (suite.folder / FINGERPRINT_FILE).write_text(json.dumps(fp, indent=1) + "\n")
    return stored


def committed_fingerprint(folder: str | Path | None = None) -> dict | None:
    path = (Path(folder) if folder else BASELINE_DIR) / FINGERPRINT_FILE
    try:
        return json.loads(path.read_text())["fingerprint"]
    except (OSError, ValueError, KeyError):
        return None


@dataclass
class CheckResult:
    mode: str  # exact or stat (what was applied)
    reason: str
    comparison: Comparison
    run_dir: Path | None


def check(
    folder: str | Path | None = None, mode: str = "auto", keep: str | Path | None = None, log=None
) -> CheckResult:
    """Re-run the suite and compare with the committed results (see the module docstring)."""
    if mode not in MODES:
        raise LhBenchError(f"mode must be one of {', '.join(MODES)}, got {mode!r}", 2)
    suite = load_suite(folder)
    missing = [a for a in suite.agents if not (suite.folder / RUNS / suite.run_name(a) / "results.json").is_file()]
    if missing:
        raise LhBenchError(
            f"{suite.folder / RUNS}: no committed results for {', '.join(missing)}; run 'lh-bench baseline update'", 2
        )
    applied, reason = mode, f"--mode {mode}"
    if mode == "auto":
        same = committed_fingerprint(suite.folder) == fingerprint()
        applied = "exact" if same else "stat"
        reason = "same machine fingerprint as the baseline" if same else "machine fingerprint differs from the baseline"
    tmp_ctx = tempfile.TemporaryDirectory(prefix="lh-baseline-check-") if keep is None else contextlib.nullcontext()
    with tmp_ctx as tmp:
        dest = Path(keep) if keep is not None else Path(tmp)
        if keep is not None and dest.exists() and any(dest.iterdir()):
            raise LhBenchError(f"{dest}: --keep needs an empty or new folder", 2)
        runs = run_suite(suite, dest, None, log)
        new = group_runs(load_sources(runs))
        base = group_runs(load_sources([suite.folder / RUNS / suite.run_name(a) for a in suite.agents]))
        cmp = compare_groups(
            new, base, tolerance=Tolerance(suite.abs_tol, suite.k), two_sided=True,
            exact=applied == "exact", exact_tol=suite.exact_tol,
        )  # fmt: skip
    return CheckResult(applied, reason, cmp, Path(keep) if keep is not None else None)
