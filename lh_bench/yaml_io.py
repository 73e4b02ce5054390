"""The one YAML reader: safe tags only, and limits on size, alias expansion and depth, checked while parsing.

Every YAML file lh-bench reads (task specs, sweeps, pool manifests, ``learned.yaml``, a run directory's
``spec.yaml``, the regression suite) goes through :func:`load_yaml_file` or :func:`parse_yaml_text`. PyYAML's
``safe_load`` builds any tree the file describes; a small file can still describe a huge one ("billion laughs":
anchors that alias anchors) or a deep one (``[[[[...]]]]``: RecursionError downstream). This loader composes the
node graph itself and refuses, before construction:

- a text over ``Limits.max_bytes`` bytes (a file is read at most that far);
- a node deeper than ``Limits.max_depth``;
- a document whose tree, with every alias expanded, would hold more than ``Limits.max_nodes`` nodes (each node's
  expanded size is summed bottom-up as it is composed, so a bomb is stopped at its first oversized anchor);
- more than ``Limits.max_aliases`` aliases, and an alias to a node that is still being composed (a cycle).

Every problem is a :class:`YamlError` (an :class:`~lh_bench.errors.LhBenchError`, exit code 2) whose message is
one line, ``LABEL: line L, column C: problem``; ``line`` / ``column`` (1-based, or None) and ``problem`` are
kept for callers that format their own lines. Scanning uses libyaml when PyYAML has it, composing is Python.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml
from yaml.composer import Composer
from yaml.constructor import SafeConstructor
from yaml.nodes import MappingNode, Node, SequenceNode
from yaml.resolver import Resolver

from .errors import LhBenchError

try:
    from yaml._yaml import CParser as _EventSource  # libyaml's scanner and parser
except ImportError:  # pragma: no cover - PyYAML without libyaml
    from yaml.parser import Parser
    from yaml.reader import Reader
    from yaml.scanner import Scanner

    class _EventSource(Reader, Scanner, Parser):  # type: ignore[no-redef]
        def __init__(self, stream):
            Reader.__init__(self, stream)
            Scanner.__init__(self)
            Parser.__init__(self)


@dataclass(frozen=True)
class Limits:
    """Bounds on one YAML document: bytes of text, nesting depth, nodes after alias expansion, aliases."""

    max_bytes: int = 4 << 20
    max_depth: int = 50
    max_nodes: int = 100_000
    max_aliases: int = 1_000


DEFAULT_LIMITS = Limits()


class YamlError(LhBenchError):
    """A YAML text that cannot be read: a syntax error, an unsafe tag, or a limit of :class:`Limits` exceeded."""

    def __init__(self, label: str, problem: str, line: int | None = None, column: int | None = None):
        self.label, self.problem, self.line, self.column = label, problem, line, column
        where = f"line {line}, column {column}: " if line is not None else ""
        super().__init__(f"{label}: {where}{problem}", 2)


class _LimitExceeded(Exception):
    def __init__(self, problem: str, node_or_event: Any):
        mark = getattr(node_or_event, "start_mark", None)
        self.problem = problem
        self.line = mark.line + 1 if mark is not None else None
        self.column = mark.column + 1 if mark is not None else None


class _LimitedLoader(Composer, _EventSource, SafeConstructor, Resolver):
    """A safe loader whose composer enforces :class:`Limits` (see the module docstring)."""

    def __init__(self, text: str, limits: Limits):
        _EventSource.__init__(self, text)
        Composer.__init__(self)
        SafeConstructor.__init__(self)
        Resolver.__init__(self)
        self.limits = limits
        self._depth = 0
        self._aliases = 0
        self._sizes: dict[int, int] = {}  # id(node) -> nodes in its expanded tree (set once composed)

    def compose_node(self, parent: Node | None, index: Any) -> Node:
        if self.check_event(yaml.AliasEvent):
            event = self.peek_event()
            self._aliases += 1
            if self._aliases > self.limits.max_aliases:
                raise _LimitExceeded(f"more than {self.limits.max_aliases} aliases", event)
            target = self.anchors.get(event.anchor)
            if target is not None and id(target) not in self._sizes:
                raise _LimitExceeded(f"alias *{event.anchor} refers to a node that contains it (a cycle)", event)
            return super().compose_node(parent, index)
        self._depth += 1
        if self._depth > self.limits.max_depth:
            raise _LimitExceeded(f"nested deeper than {self.limits.max_depth} levels", self.peek_event())
        node = super().compose_node(parent, index)
        self._depth -= 1
        size = 1
        if isinstance(node, SequenceNode):
            size += sum(self._sizes[id(child)] for child in node.value)
        elif isinstance(node, MappingNode):
            size += sum(self._sizes[id(k)] + self._sizes[id(v)] for k, v in node.value)
        self._sizes[id(node)] = size
        if size > self.limits.max_nodes:
            raise _LimitExceeded(
                f"the document expands to more than {self.limits.max_nodes} nodes (aliases of aliases?)", node
            )
        return node


def _mark_of(exc: yaml.YAMLError) -> tuple[int | None, int | None]:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    return (mark.line + 1, mark.column + 1) if mark is not None else (None, None)


def parse_yaml_text(text: str, label: str = "<text>", limits: Limits = DEFAULT_LIMITS) -> tuple[Any, Node | None]:
    """(data, root node) of a one-document YAML ``text``; (None, None) for an empty document.

    Raises :class:`YamlError` (``label`` names the file) for a syntax error, an unsafe or unknown tag, a value
    that cannot be built, and any limit of ``limits``."""
    size = len(text.encode("utf-8", errors="surrogatepass"))
    if size > limits.max_bytes:
        raise YamlError(label, f"{size} bytes is more than the {limits.max_bytes} a YAML file may have")
    loader = _LimitedLoader(text, limits)
    try:
        node = loader.get_single_node()
        data = loader.construct_document(node) if node is not None else None
    except _LimitExceeded as exc:
        raise YamlError(label, f"refusing YAML: {exc.problem}", exc.line, exc.column) from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise YamlError(label, f"YAML syntax error: {problem}", *_mark_of(exc)) from None
    except (ValueError, TypeError, OverflowError, RecursionError) as exc:
        raise YamlError(label, f"a value cannot be read ({type(exc).__name__}: {exc})") from None
    finally:
        loader.dispose()
    return data, node


def load_yaml_text(text: str, label: str = "<text>", limits: Limits = DEFAULT_LIMITS) -> Any:
    """The data of a one-document YAML ``text`` (see :func:`parse_yaml_text`)."""
    return parse_yaml_text(text, label, limits)[0]


def read_text_limited(path: str | Path, max_bytes: int) -> str:
    """The UTF-8 text of ``path``, reading at most ``max_bytes + 1`` bytes; one-line :class:`YamlError` for a
    missing, unreadable, oversized or non-UTF-8 file."""
    label = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read(max_bytes + 1)
    except IsADirectoryError:
        raise YamlError(label, "is a directory, not a YAML file") from None
    except FileNotFoundError:
        raise YamlError(label, "file not found") from None
    except OSError as exc:
        raise YamlError(label, f"cannot read ({exc.strerror or exc})") from None
    if len(raw) > max_bytes:
        raise YamlError(label, f"more than {max_bytes} bytes; a YAML file may have at most that many")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise YamlError(label, f"not a UTF-8 text file (byte {exc.start})") from None


def load_yaml_file(path: str | Path, limits: Limits = DEFAULT_LIMITS) -> Any:
    """The data of the YAML file at ``path`` (None when it is empty); :class:`YamlError` otherwise."""
    return load_yaml_text(read_text_limited(path, limits.max_bytes), str(path), limits)
