"""Turn a code spec (``module:Class`` or ``path/to/file.py:Class``) into a :class:`Policy`.

Spec forms:

- ``pkg.module:Name`` -- a dotted module importable from ``sys.path`` or the current directory;
- ``path/to/file.py:Name`` -- a Python file (absolute or relative to the current directory).

Pool ids are resolved one layer up, by :func:`lh_bench.harness.pool.load_agent`, which falls back to
:func:`load_policy` for code specs.

``Name`` is a class or any factory callable; it is called with ``**kwargs``. Every failure is raised as ONE line,
:class:`~lh_bench.errors.LhBenchError` (exit code 2) naming the spec and what is wrong.
"""

from __future__ import annotations

import hashlib
import importlib
import importlib.util
import os
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

from lh_bench.errors import LhBenchError, one_line
from lh_bench.exit_codes import AGENT_FAILURE

from .protocol import ENCODINGS, Policy


def _fail(spec: str, what: str) -> LhBenchError:
    return LhBenchError(f"agent {spec!r}: {what}", 2)


def _exited(spec: str, doing: str, exc: SystemExit) -> LhBenchError:
    """``sys.exit`` in the agent's code is an agent failure (exit code 1), not the end of lh-bench."""
    return LhBenchError(f"agent {spec!r}: {doing} called sys.exit({exc.code!r})", AGENT_FAILURE)


def _is_file_spec(target: str) -> bool:
    return target.endswith(".py") or os.sep in target or (os.altsep is not None and os.altsep in target)


def _import_file(spec: str, target: str):
    path = Path(target).expanduser()
    if not path.is_absolute():
        path = Path.cwd() / path
    if not path.is_file():
        raise _fail(spec, f"file {target} not found")
    digest = hashlib.sha1(str(path.resolve()).encode()).hexdigest()[:12]
    mod_name = f"_lh_bench_agent_{path.stem}_{digest}"
    if mod_name in sys.modules:
        return sys.modules[mod_name]
    mspec = importlib.util.spec_from_file_location(mod_name, path)
    if mspec is None or mspec.loader is None:
        raise _fail(spec, f"cannot load {target} as a Python module")
    module = importlib.util.module_from_spec(mspec)
    sys.modules[mod_name] = module  # dataclasses / pickling look the module up while it executes
    # let the file import its siblings, as `python file.py` would
    parent = str(path.parent)
    if parent not in sys.path:
        sys.path.append(parent)
    try:
        mspec.loader.exec_module(module)
    except SyntaxError as exc:
        del sys.modules[mod_name]
        raise _fail(spec, f"syntax error in {exc.filename or target}, line {exc.lineno}: {exc.msg}") from exc
    except Exception as exc:
        del sys.modules[mod_name]
        raise _fail(spec, f"importing {target} failed: {one_line(exc)}") from exc
    except SystemExit as exc:
        del sys.modules[mod_name]
        raise _exited(spec, f"importing {target}", exc) from None
    except BaseException:
        sys.modules.pop(mod_name, None)
        raise
    return module


def _import_dotted(spec: str, target: str):
    cwd = os.getcwd()
    if cwd not in sys.path and "" not in sys.path:
        sys.path.append(cwd)  # `--agent mymodule:Agent` from the current directory, like `python -m`
    try:
        return importlib.import_module(target)
    except ModuleNotFoundError as exc:
        missing = exc.name or ""
        if missing == target or target.startswith(missing + "."):
            raise _fail(spec, f"module {target!r} not found (not on sys.path nor in {cwd})") from exc
        raise _fail(spec, f"importing module {target!r} failed: {one_line(exc)}") from exc
    except SyntaxError as exc:
        raise _fail(spec, f"syntax error in {exc.filename or target}, line {exc.lineno}: {exc.msg}") from exc
    except Exception as exc:
        raise _fail(spec, f"importing module {target!r} failed: {one_line(exc)}") from exc
    except SystemExit as exc:
        raise _exited(spec, f"importing module {target!r}", exc) from None


def check_policy_object(spec: str, obj: Any) -> Policy:
    """Return ``obj`` if it implements the protocol (``encoding`` in ENCODINGS, callable ``reset`` and ``act``)."""
    missing = [name for name in ("encoding", "reset", "act") if not hasattr(obj, name)]
    if missing:
        raise _fail(spec, f"{type(obj).__name__} does not implement the Policy protocol: missing {', '.join(missing)}")
    for name in ("reset", "act"):
        if not callable(getattr(obj, name)):
            raise _fail(spec, f"{type(obj).__name__}.{name} is not callable")
    enc = obj.encoding
    if not isinstance(enc, str) or enc not in ENCODINGS:
        raise _fail(spec, f"unknown encoding {enc!r} (expected one of {', '.join(ENCODINGS)})")
    return obj


def resolve_factory(spec: str) -> Callable[..., Any]:
    """The class or factory named by the code spec ``MODULE:NAME`` / ``FILE.py:NAME`` (imported once; modules are
    cached). One-line :class:`LhBenchError` for a missing module, file or attribute or a non-callable."""
    target, _, attr = spec.rpartition(":")
    if not target or not attr:
        raise _fail(spec, "expected MODULE:CLASS or FILE.py:CLASS")
    module = _import_file(spec, target) if _is_file_spec(target) else _import_dotted(spec, target)
    if not hasattr(module, attr):
        public = sorted(
            n
            for n, v in vars(module).items()
            if isinstance(v, type) and not n.startswith("_") and v.__module__ == module.__name__
        )
        hint = f" (classes there: {', '.join(public)})" if public else ""
        raise _fail(spec, f"{target} has no attribute {attr!r}{hint}")
    factory = getattr(module, attr)
    if not callable(factory):
        raise _fail(spec, f"{attr!r} in {target} is a {type(factory).__name__} object, not a class or factory")
    return factory


def source_record(spec: str) -> dict[str, str | None]:
    """``{"file", "sha256"}`` of the source file that defines the class or factory of the code spec ``spec``
    (importing it once, as building it would): what results.json records for an agent given as code. A module
    whose file cannot be found (a builtin, a notebook's ``__main__``) has both None."""
    import inspect

    from lh_bench.files import sha256_file

    factory = resolve_factory(spec)
    try:
        path = inspect.getsourcefile(factory) or inspect.getfile(factory)
    except (TypeError, OSError):
        path = None
    if not path or not Path(path).is_file():
        return {"file": None, "sha256": None}
    return {"file": str(Path(path).resolve()), "sha256": sha256_file(path)}


def load_policy(name: str, **kwargs: Any) -> Policy:
    """Build the policy named by the code spec ``name`` (see the module docstring); ``kwargs`` go to its constructor.

    Raises :class:`LhBenchError` (exit code 2), one line, for: an empty spec, a missing module or file, a syntax
    or import error inside it, a missing attribute, a constructor that raises, an object without
    ``encoding``/``reset``/``act``, or an unknown encoding.
    """
    if not isinstance(name, str) or not name.strip():
        raise LhBenchError(f"agent spec must be MODULE:CLASS or FILE.py:CLASS, got {name!r}", 2)
    spec = name.strip()
    if ":" not in spec:
        raise _fail(spec, "expected MODULE:CLASS or FILE.py:CLASS (pool ids are resolved by the pool)")
    factory = resolve_factory(spec)
    attr = spec.rpartition(":")[2]
    try:
        obj = factory(**kwargs)
    except Exception as exc:
        raise _fail(spec, f"constructing {attr}({', '.join(kwargs)}) raised {one_line(exc)}") from exc
    except SystemExit as exc:
        raise _exited(spec, f"constructing {attr}", exc) from None
    return check_policy_object(spec, obj)
