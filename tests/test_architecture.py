"""The package's shape: layers that import downward only (import-linter contracts), no import cycles, no string
imports of the project's own modules, a command line that loads no engine, and docs that cite nothing outside
the repository (docs/architecture.md)."""

from __future__ import annotations

import ast
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
ROOTS = {"lh_bench": "lh_bench", "suite": "suite", "agents": "agents", "harness": "harness", "reports": "reports",
         "tasks": "tasks"}  # fmt: skip


def package_modules() -> dict[str, Path]:
    """Every module of the ``lh_bench`` namespace -> its file (the folders of pyproject's package mapping)."""
    out = {}
    for sub, folder in ROOTS.items():
        for path in sorted((REPO / folder).rglob("*.py")):
            rel = path.relative_to(REPO / folder).with_suffix("")
            parts = [] if sub == "lh_bench" else [sub]
            parts += [p for p in rel.parts if p != "__init__"]
            out[".".join(["lh_bench", *parts])] = path
    return out


def _imports(module: str, path: Path, known: set[str]) -> set[str]:
    """The project modules that ``module`` imports anywhere in its file (top level and inside functions)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    is_pkg = path.name == "__init__.py"
    base = module.split(".") if is_pkg else module.split(".")[:-1]
    found = set()
    for node in ast.walk(tree):
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                head = base[: len(base) - (node.level - 1)]
                target = ".".join(head + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            names = [target] + [f"{target}.{a.name}" for a in node.names]
        for name in names:
            while name and name not in known:
                name = name.rpartition(".")[0]
            if name and name != module:
                found.add(name)
    return found


def test_the_layer_contracts_hold(tmp_path):
    """``lint-imports`` with pyproject's contracts, run on a mirror of the package (its folders are mapped into
    ``lh_bench.*``, so the checker is given the layout the installed package has)."""
    if not any((Path(p) / "importlinter").is_dir() for p in sys.path if p):
        pytest.skip("import-linter is not installed (it is in the test extra)")
    mirror = tmp_path / "lh_bench"
    mirror.mkdir()
    for entry in (REPO / "lh_bench").iterdir():
        if entry.name != "__pycache__":
            (mirror / entry.name).symlink_to(entry)
    for sub, folder in ROOTS.items():
        if sub != "lh_bench":
            (mirror / sub).symlink_to(REPO / folder)
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    lint = Path(sys.executable).with_name("lint-imports")
    proc = subprocess.run(
        [str(lint), "--config", str(REPO / "pyproject.toml"), "--no-cache"],
        cwd=tmp_path, env=env, capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]
    assert "0 broken" in proc.stdout


def test_no_import_cycles_between_modules():
    modules = package_modules()
    known = set(modules)
    graph = {m: _imports(m, p, known) for m, p in modules.items()}
    # a package's own __init__ importing its submodules is not a cycle of the design; drop parent <- child edges
    for m in graph:
        graph[m] = {d for d in graph[m] if not m.startswith(d + ".") and not d.startswith(m + ".")}
    index, low, stack, on, sccs = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                sccs.append(sorted(comp))

    sys.setrecursionlimit(10_000)
    for v in sorted(graph):
        if v not in index:
            visit(v)
    assert not sccs, f"import cycles: {sccs}"


def test_no_string_imports_of_project_modules():
    pattern = re.compile(r"import_module\(\s*f?[\"']lh_bench|find_spec\(\s*f?[\"']lh_bench|__import__\(")
    offenders = [
        f"{p.relative_to(REPO)}:{i}"
        for p in package_modules().values()
        for i, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1)
        if pattern.search(line)
    ]
    assert not offenders, offenders


def _heavy_modules_after(code: str) -> str:
    """Which of numba, torch, numpy, pandas and yaml a fresh interpreter has loaded after running ``code``."""
    code += "; print(sorted({m.split('.')[0] for m in sys.modules} & {'numba', 'torch', 'numpy', 'pandas', 'yaml'}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=True)
    return out.stdout.strip() + out.stderr


def test_the_command_line_parser_loads_no_engine_torch_or_numpy():
    assert _heavy_modules_after("import sys, lh_bench.cli; lh_bench.cli.build_parser().format_help()") == "[]"


def test_import_lh_bench_loads_no_engine_torch_or_numpy():
    """The Python API's names are looked up lazily (lh_bench.__getattr__)."""
    assert _heavy_modules_after("import sys, lh_bench; assert 'run' in lh_bench.__all__") == "[]"


def test_nothing_cites_files_outside_the_repository():
    pattern = re.compile(r"\.\./shared|original-code\.md|hle-engine\.md|science-audit|architecture-review")
    files = subprocess.run(["git", "ls-files"], cwd=REPO, capture_output=True, text=True, check=True).stdout.split()
    offenders = []
    for name in files:
        path = REPO / name
        if path.suffix not in (".py", ".md", ".yaml", ".toml", ".txt", ".cfg", ".json") or not path.is_file():
            continue
        if path.resolve() == Path(__file__).resolve():
            continue
        for i, line in enumerate(path.read_text(encoding="utf-8", errors="replace").splitlines(), 1):
            if pattern.search(line):
                offenders.append(f"{name}:{i}")
    assert not offenders, offenders
