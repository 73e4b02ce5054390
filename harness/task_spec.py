"""Task specs: YAML files that define one Lifelong Hanabi task, their validation and their resolved form.

A spec (``harness/task_schema.json``, JSON Schema draft 2020-12; read by :mod:`lh_bench.yaml_io`, safe and bounded)::

    id: hard-5                    # required; a-z 0-9 _ . -
    version: 1                    # required; integer >= 1
    description: ...              # optional
    players: 2                    # optional, only 2 for now
    scoring: {bomb_score: zero, max_moves: 0}          # optional; zero|keep, 0 = never truncate
    encoding: sad                 # optional (default sad, the paper's learner); hle | sad | sad_greedy
    learner: iql_2p_210           # required: a pool id, or {weights: rel/path.pt, sha256: HEX64, id: POOL_ID?}
    partners: [vdn_op_2p_7771, vdn_2p_726]             # required: pool ids in task order, or
    #   {derive: {difficulty: easy|hard, count: K, exclude: [ids, groups, has:TOKEN], cp: CSV|default,
    #             groups: CSV|default, band: [3, 12], partner_cp: X}}  (rules: harness/task_derive.py)
    held_out: [iql_2p_510]        # optional: agents of unseen groups for GIS / Inter-CP
    held_out_seen: [iql_2p_111]   # optional: agents of the learner's / partners' groups (Intra-CP), reported apart
    evaluation: {eval_every: 25, games: 5000, zero_shot: {enabled: true}, few_shot: {enabled: true, updates: 50}}
    protocol: {partner_experience: true, partner_exploration: true}   # optional; defaults = the paper's code
    seeds: {train: [10, 11, 12, 13, 14], eval: 9917}   # run r uses train[r]
    budgets: {smoke: {...}, small: {...}, paper: {...}}  # each preset is merged over DEFAULT_BUDGETS
    derived_from: {...}           # written by ``lh-bench tasks make``; informational

Every optional key defaults to the paper's setting (``DEFAULT_*`` below). A budget preset has the keys of
:class:`Budget`; ``eval_every``, ``eval_games`` and ``few_shot_updates`` default to the ``evaluation`` values (so the
``paper`` preset follows the protocol, while the default ``smoke`` and ``small`` presets scale it down).
Relative paths (learner weights, CP and agent-table CSVs) are relative to the spec's directory and may not leave it.

Errors are strings ``FILE: FIELD.PATH: message`` (``<root>`` for the whole file, ``line L, column C`` for YAML
syntax errors); :func:`validate_task_file` returns all of them, :func:`load_task` raises :class:`TaskSpecError`.
"""

from __future__ import annotations

import copy
import hashlib
import json
import os
import re
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, fields, replace
from functools import lru_cache
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Any

import jsonschema
import yaml

from lh_bench.errors import LhBenchError
from lh_bench.files import sha256_file
from lh_bench.yaml_io import DEFAULT_LIMITS, YamlError, parse_yaml_text, read_text_limited

from . import task_derive
from .pool import load_pool
from .pool.cp_io import read_cp_csv, read_method_groups
from .pool.crossplay import load_default_cp

DEFAULT_SCORING = {"bomb_score": "zero", "max_moves": 0}
DEFAULT_ENCODING = "sad"
DEFAULT_EVALUATION = {
    "eval_every": 25,
    "games": 5000,
    "zero_shot": {"enabled": True},
    "few_shot": {"enabled": True, "updates": 50},
}
DEFAULT_SEEDS = {"train": [10, 11, 12, 13, 14], "eval": 9917}
#: The continual protocol's options (docs/paper-protocol.md); each default is what the paper's code does.
DEFAULT_PROTOCOL = {"partner_experience": True, "partner_exploration": True}
#: Budget presets. ``paper`` is the released scripts' (500 epochs x 200 updates per task, batch 32,
#: 32,768-sequence buffer kept whole as episodic memory, 10k burn-in, 10 threads x 80 games, 5 runs; its evaluation
#: keys come from ``evaluation``). ``smoke`` is sized for a CI run of about a minute, ``small`` for a laptop: with
#: 5 partners the ER baseline takes about 11 CPU-minutes (21 min wall on 2 busy cores). ``lite`` is the CPU tier
#: of the paper's protocol (docs/budgets.md): 600 updates per task, an evaluation after the first and the last
#: epoch of every task with 1,000 games per pair, the paper's few-shot protocol (a fresh buffer of 1,000
#: sequences from 500 games, 50 updates), 5 runs, and only the learner's seat in its replay (``protocol``).
DEFAULT_BUDGETS = {
    "smoke": {
        "epochs_per_task": 2,
        "updates_per_epoch": 5,
        "batch_size": 8,
        "replay_buffer_size": 512,
        "burn_in": 64,
        "episodic_memory_size": 256,
        "num_envs": 16,
        "runs": 1,
        "eval_every": 1,
        "eval_games": 32,
        "few_shot_updates": 2,
        "few_shot_buffer_size": 128,
        "few_shot_burn_in": 16,
    },
    "small": {
        "epochs_per_task": 15,
        "updates_per_epoch": 50,
        "batch_size": 32,
        "replay_buffer_size": 8192,
        "burn_in": 1000,
        "episodic_memory_size": 2048,
        "num_envs": 128,
        "runs": 1,
        "eval_every": 5,
        "eval_games": 200,
        "few_shot_updates": 10,
        "few_shot_buffer_size": 2000,
        "few_shot_burn_in": 100,
    },
    "lite": {
        "epochs_per_task": 20,
        "updates_per_epoch": 30,
        "batch_size": 32,
        "replay_buffer_size": 8192,
        "burn_in": 1000,
        "episodic_memory_size": 2048,
        "num_envs": 128,
        "runs": 5,
        "eval_every": 20,
        "eval_games": 1000,
        "few_shot_updates": 50,
        "few_shot_buffer_size": 1000,
        "few_shot_burn_in": 500,
        # the one deviation of the tier: the partner seat's transitions stay out of the learner's replay; on the
        # validation task they erode the learner's play within 30 updates (docs/budgets.md)
        "protocol": {"partner_experience": False},
    },
    "paper": {
        "epochs_per_task": 500,
        "updates_per_epoch": 200,
        "batch_size": 32,
        "replay_buffer_size": 32768,
        "burn_in": 10000,
        "episodic_memory_size": 32768,
        "num_envs": 800,
        "runs": 5,
        "few_shot_buffer_size": 10000,
        "few_shot_burn_in": 1000,
    },
}
BUDGET_NAMES = tuple(DEFAULT_BUDGETS)
#: Budget keys that default to the ``evaluation`` section: budget key -> (evaluation path)
EVAL_LINKED = {"eval_every": ("eval_every",), "eval_games": ("games",), "few_shot_updates": ("few_shot", "updates")}
TOP_ORDER = (
    "id version description players scoring encoding learner partners held_out held_out_seen evaluation protocol seeds "
    "budgets derived_from"
).split()
ROOT = "<root>"

KnownAgents = Callable[[str], bool] | set | frozenset | None


class TaskSpecError(LhBenchError):
    """An invalid spec; ``errors`` holds every ``FILE: FIELD: message`` line. Exit code 2."""

    def __init__(self, errors: list[str]):
        self.errors = list(errors)
        more = f" (and {len(errors) - 1} more)" if len(errors) > 1 else ""
        super().__init__(f"{errors[0]}{more}" if errors else "invalid task spec", 2)


@dataclass(frozen=True)
class Scoring:
    bomb_score: str
    max_moves: int


@dataclass(frozen=True)
class Learner:
    """The learner: a pool ``id``, or ``weights`` (absolute path) with its ``sha256`` and optional pool ``id``."""

    id: str | None
    weights: Path | None = None
    weights_rel: str | None = None
    sha256: str | None = None


@dataclass(frozen=True)
class Evaluation:
    eval_every: int
    games: int
    zero_shot: bool
    few_shot: bool
    few_shot_updates: int


@dataclass(frozen=True)
class Protocol:
    """Options of the continual protocol: ``partner_experience`` (the partner seat's transitions reach the
    learner's ``observe_partner``), ``partner_exploration`` (partners play epsilon-greedy in training games)."""

    partner_experience: bool = True
    partner_exploration: bool = True

    def as_dict(self) -> dict[str, bool]:
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class Seeds:
    train: tuple[int, ...]
    eval: int


@dataclass(frozen=True)
class Budget:
    """One compute preset. Sizes are in sequences (buffers), gradient updates, games or parallel envs."""

    name: str
    epochs_per_task: int
    updates_per_epoch: int
    batch_size: int
    replay_buffer_size: int
    burn_in: int
    episodic_memory_size: int
    num_envs: int
    runs: int
    eval_every: int
    eval_games: int
    few_shot_updates: int
    few_shot_buffer_size: int
    few_shot_burn_in: int
    #: The protocol options this preset sets for its runs (they override the task's ``protocol``), e.g. the
    #: ``lite`` tier's ``partner_experience: false`` (docs/budgets.md); empty: the task's protocol.
    protocol: Mapping[str, bool] = field(default_factory=dict, hash=False)

    def as_dict(self) -> dict[str, int]:
        """The sizes (int); :attr:`protocol` is not among them."""
        return {k: getattr(self, k) for k in BUDGET_KEYS}

    def resolved(self) -> dict[str, Any]:
        """The sizes, plus ``protocol`` when the preset sets one (the form of a task file's budget)."""
        out: dict[str, Any] = self.as_dict()
        if self.protocol:
            out["protocol"] = dict(self.protocol)
        return out


BUDGET_KEYS = tuple(f.name for f in fields(Budget) if f.name not in ("name", "protocol"))


@dataclass(frozen=True)
class TaskSpec:
    """A validated task with every default filled in and derived partners made explicit.

    ``budgets`` and ``derived_from`` are read-only mappings. ``path`` / ``source_sha256`` identify the file.
    """

    id: str
    version: int
    description: str
    players: int
    scoring: Scoring
    encoding: str
    learner: Learner
    partners: tuple[str, ...]
    held_out: tuple[str, ...]
    evaluation: Evaluation
    seeds: Seeds
    budgets: Mapping[str, Budget]
    derived_from: Mapping[str, Any] | None = None
    protocol: Protocol = field(default_factory=Protocol)
    held_out_seen: tuple[str, ...] = ()
    path: Path | None = field(default=None, compare=False)
    source_sha256: str | None = field(default=None, compare=False)

    def budget(self, name: str) -> Budget:
        if name not in self.budgets:
            raise LhBenchError(f"unknown budget {name!r} (expected one of {', '.join(self.budgets)})", 2)
        return self.budgets[name]

    def protocol_for(self, budget: str | Budget) -> Protocol:
        """The protocol of runs at ``budget`` (a name or one of :attr:`budgets`): the task's, with the options the
        budget preset sets."""
        preset = self.budget(budget) if isinstance(budget, str) else budget
        return replace(self.protocol, **dict(preset.protocol))

    def game_config(self):
        """The engine's ``GameConfig`` for this task (imports the engine lazily)."""
        from lh_bench.suite.rules import GameConfig

        return GameConfig(players=self.players, bomb_score=self.scoring.bomb_score, max_moves=self.scoring.max_moves)

    def resolved(self) -> dict[str, Any]:
        """A plain, JSON-serialisable dict of everything; itself a valid spec (for run manifests)."""
        if self.learner.weights_rel is not None:
            learner: Any = {"weights": self.learner.weights_rel, "sha256": self.learner.sha256}
            if self.learner.id is not None:
                learner["id"] = self.learner.id
        else:
            learner = self.learner.id
        out = {
            "id": self.id,
            "version": self.version,
            "description": self.description,
            "players": self.players,
            "scoring": {"bomb_score": self.scoring.bomb_score, "max_moves": self.scoring.max_moves},
            "encoding": self.encoding,
            "learner": learner,
            "partners": list(self.partners),
            "held_out": list(self.held_out),
            "held_out_seen": list(self.held_out_seen),
            "evaluation": {
                "eval_every": self.evaluation.eval_every,
                "games": self.evaluation.games,
                "zero_shot": {"enabled": self.evaluation.zero_shot},
                "few_shot": {"enabled": self.evaluation.few_shot, "updates": self.evaluation.few_shot_updates},
            },
            "protocol": self.protocol.as_dict(),
            "seeds": {"train": list(self.seeds.train), "eval": self.seeds.eval},
            "budgets": {name: b.resolved() for name, b in self.budgets.items()},
        }
        if self.derived_from is not None:
            out["derived_from"] = _thaw(self.derived_from)
        return out


# ----------------------------------------------------------------------------------------------------------------
# small helpers


def _freeze(value: Any) -> Any:
    if isinstance(value, Mapping):
        return MappingProxyType({k: _freeze(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return tuple(_freeze(v) for v in value)
    return value


def _thaw(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {k: _thaw(v) for k, v in value.items()}
    if isinstance(value, tuple):
        return [_thaw(v) for v in value]
    return value


def _is_int(value: Any) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _show(value: Any) -> str:
    """A short rendering of a YAML value for messages."""
    if value is None:
        return "nothing (null)"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        text = value if len(value) <= 60 else value[:57] + "..."
        return repr(text)
    if isinstance(value, int | float):
        return repr(value)
    if isinstance(value, list):
        return "an empty list" if not value else "a list"
    if isinstance(value, dict):
        return "a mapping"
    return repr(value)


_PLAIN_KEY = re.compile(r"[A-Za-z0-9_.<> ,-]+")  # keys, and the "line L, column C" of YAML errors


def _fmt_path(path: Iterable[Any]) -> str:
    out = ""
    for part in path:
        if isinstance(part, int) and not isinstance(part, bool):
            out += f"[{part}]"
        elif not _PLAIN_KEY.fullmatch(str(part)):
            out += f"[{str(part)!r}]"  # a key with spaces, newlines or other characters, quoted
        else:
            out += f".{part}" if out else str(part)
    return out or ROOT


def _sort_key(err: tuple[tuple, str]) -> tuple:
    path, message = err
    head = str(path[0]) if path else ""
    rank = TOP_ORDER.index(head) if head in TOP_ORDER else (-1 if not path else len(TOP_ORDER))
    rest = tuple((0, p, "") if _is_int(p) else (1, 0, str(p)) for p in path[1:])
    return (rank, head, rest, message)


@lru_cache(maxsize=1)
def task_schema() -> dict:
    """The JSON Schema (draft 2020-12) of a task spec."""
    return json.loads(resources.files("lh_bench.harness").joinpath("task_schema.json").read_text(encoding="utf-8"))


@lru_cache(maxsize=1)
def _validator() -> jsonschema.Draft202012Validator:
    schema = task_schema()
    jsonschema.Draft202012Validator.check_schema(schema)
    return jsonschema.Draft202012Validator(schema)


# ----------------------------------------------------------------------------------------------------------------
# the pool


@dataclass
class PoolInfo:
    """Known pool ids and method groups (None: not given, e.g. with an explicit CP matrix and agent table)."""

    ids: frozenset | None = None
    groups: dict | None = None


def pool_info() -> PoolInfo:
    """The shipped pool's ids and groups, its families (a convention family of rule agents, a method of learned
    agents; the groups of task derivation and of Intra-/Inter-CP), LhBenchError when its manifest cannot be read."""
    pool = load_pool()
    return PoolInfo(ids=frozenset(pool.ids), groups=dict(pool.groups("family")))


def default_cp_matrix() -> tuple[Any, list[str]]:
    """(M float[N, N], ids) of the pool's shipped CP matrix; LhBenchError (one line) when it cannot be read."""
    cp = load_default_cp()
    return cp.mean, [str(a) for a in cp.ids]


def resolve_known_agents(known_agents: KnownAgents) -> Callable[[str], bool]:
    """The id checker: ``known_agents`` as a predicate; ``None`` means the shipped pool's ids."""
    if known_agents is None:
        return pool_info().ids.__contains__
    if isinstance(known_agents, set | frozenset | list | tuple):
        return frozenset(known_agents).__contains__
    if callable(known_agents):
        return known_agents
    raise TypeError("known_agents must be a callable, a set of ids or None")


# ----------------------------------------------------------------------------------------------------------------
# parsing


def _parse_yaml(text: str) -> tuple[Any, list[tuple[tuple, str]]]:
    """(data, errors). Errors carry a pseudo-path: ``()`` for the file, ``("line L, column C",)`` for syntax.
    The text goes through :mod:`lh_bench.yaml_io` (safe tags; size, depth and alias-expansion limits)."""
    try:
        data, node = parse_yaml_text(text)
    except YamlError as exc:
        where = (f"line {exc.line}, column {exc.column}",) if exc.line is not None else ()
        return None, [(where, exc.problem)]
    dup_errors = _duplicate_keys(node, ()) if node is not None else []
    if data is None:
        return None, [((), "the file is empty (expected a mapping with id, version, learner, partners, ...)")]
    if not isinstance(data, dict):
        return None, [((), f"expected a mapping at the top level, got {_show(data)}")]
    return data, dup_errors


def _duplicate_keys(node: yaml.Node, path: tuple) -> list[tuple[tuple, str]]:
    out = []
    if isinstance(node, yaml.MappingNode):
        seen: dict[str, int] = {}
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else None
            if key is not None:
                line = key_node.start_mark.line + 1
                if key in seen:
                    where = f"twice on line {line}" if seen[key] == line else f"lines {seen[key]} and {line}"
                    out.append((path + (key,), f"duplicate key ({where})"))
                else:
                    seen[key] = line
            out += _duplicate_keys(value_node, path + ((key if key is not None else "?"),))
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            out += _duplicate_keys(item, path + (i,))
    return out


# ----------------------------------------------------------------------------------------------------------------
# JSON Schema errors -> readable messages


def _describe(schema: Mapping) -> str:
    if "x-expected" in schema:
        return schema["x-expected"]
    if "enum" in schema:
        return "one of " + ", ".join(repr(v) for v in schema["enum"])
    if "const" in schema:
        return repr(schema["const"])
    kind = schema.get("type")
    base = {
        "integer": "an integer",
        "number": "a number",
        "string": "a string",
        "boolean": "true or false",
        "array": "a list",
        "object": "a mapping",
    }.get(kind, "a valid value")
    lo, hi = schema.get("minimum"), schema.get("maximum")
    if lo is not None and hi is not None:
        return f"{base} in [{lo}, {hi}]"
    if lo is not None:
        return f"{base} >= {lo}"
    if hi is not None:
        return f"{base} <= {hi}"
    if kind == "string" and schema.get("minLength", 0) >= 1:
        return "a non-empty string"
    if kind == "array" and schema.get("minItems", 0) >= 1:
        return f"a list of at least {schema['minItems']} entr{'y' if schema['minItems'] == 1 else 'ies'}"
    return base


def _translate(err: jsonschema.ValidationError) -> list[tuple[tuple, str]]:
    path = tuple(err.absolute_path)
    kind, schema, value = err.validator, err.schema, err.instance
    if kind in ("oneOf", "anyOf"):
        branches: dict[int, list[jsonschema.ValidationError]] = {}
        for sub in err.context or []:
            branches.setdefault(sub.relative_schema_path[0], []).append(sub)
        for index in sorted(branches):
            subs = branches[index]
            wrong_type = any(s.validator == "type" and not list(s.relative_path) for s in subs)
            if not wrong_type:
                return [t for s in subs for t in _translate(s)]
        return [(path, f"expected {_describe(schema)}, got {_show(value)}")]
    if kind == "required":
        return [(path + (k,), "required key missing") for k in err.validator_value if k not in value]
    if kind == "additionalProperties":
        allowed = list(schema.get("properties", {}))
        hint = f" (allowed: {', '.join(allowed)})" if allowed else ""
        return [(path + (str(k),), f"unknown key{hint}") for k in value if k not in allowed]
    if kind in ("type", "minimum", "maximum", "exclusiveMinimum", "exclusiveMaximum", "minLength", "pattern", "const"):
        hint = ""
        if schema.get("type") == "string" and isinstance(value, int | float) and not isinstance(value, bool):
            hint = " (YAML read a number: put the value in quotes)"
        return [(path, f"expected {_describe(schema)}, got {_show(value)}{hint}")]
    if kind == "enum":
        return [(path, f"expected {_describe(schema)}, got {_show(value)}")]
    if kind == "minItems":
        n = err.validator_value
        return [(path, f"expected at least {n} entr{'y' if n == 1 else 'ies'}, got {_show(value)}")]
    return [(path, err.message)]


def _schema_errors(data: dict) -> list[tuple[tuple, str]]:
    out = []
    for err in _validator().iter_errors(data):
        out += _translate(err)
    return out


# ----------------------------------------------------------------------------------------------------------------
# semantic checks and resolution


class _Checker:
    """Collects errors while resolving a schema-checked document into a TaskSpec's parts."""

    def __init__(self, data: dict, base_dir: Path, known: Callable[[str], bool] | None, pool: Callable[[], PoolInfo]):
        self.data = data
        self.base_dir = base_dir
        self.known = known
        self._pool_fn = pool
        self._pool: PoolInfo | None = None
        self.errors: list[tuple[tuple, str]] = []

    def pool(self) -> PoolInfo:
        if self._pool is None:
            self._pool = self._pool_fn()
        return self._pool

    def error(self, path: tuple, message: str) -> None:
        self.errors.append((path, message))

    def agent(self, path: tuple, value: Any) -> bool:
        if isinstance(value, str) and value and self.known is not None and not self.known(value):
            self.error(path, f"unknown agent {value!r}")
            return False
        return True

    def local_path(self, path: tuple, value: Any, what: str) -> Path | None:
        """A file inside the spec's directory, or None after recording why not."""
        if not isinstance(value, str) or not value:
            return None
        raw = Path(value)
        if raw.is_absolute() or value.startswith("~"):
            self.error(path, f"expected a path relative to the spec's directory, got {_show(value)}")
            return None
        base = self.base_dir.resolve()
        target = (base / raw).resolve()
        if target != base and base not in target.parents:
            self.error(path, f"path {value!r} escapes the spec's directory")
            return None
        if not target.is_file():
            self.error(path, f"{what} not found: {value!r}")
            return None
        return target

    # -- sections -------------------------------------------------------------------------------------------------

    def learner(self) -> Learner | None:
        value = self.data.get("learner")
        if isinstance(value, str):
            self.agent(("learner",), value)
            return Learner(id=value)
        if not isinstance(value, dict):
            return None
        pool_id = value.get("id")
        if isinstance(pool_id, str):
            self.agent(("learner", "id"), pool_id)
        weights = self.local_path(("learner", "weights"), value.get("weights"), "weights file")
        sha = value.get("sha256")
        if weights is not None and isinstance(sha, str) and len(sha) == 64:
            actual = sha256_file(weights)
            if actual != sha.lower():
                self.error(("learner", "sha256"), f"does not match the weights file (its sha256 is {actual})")
        if weights is None or not isinstance(sha, str):
            return None
        return Learner(
            id=pool_id if isinstance(pool_id, str) else None, weights=weights, weights_rel=value["weights"], sha256=sha
        )

    def id_list(self, key: str) -> list[str | None]:
        """The ids of a list section, None where an entry is not a string (indices stay those of the file)."""
        value = self.data.get(key)
        if not isinstance(value, list):
            return []
        first: dict[str, int] = {}
        for i, item in enumerate(value):
            if not isinstance(item, str) or not item:
                continue
            if item in first:
                self.error((key, i), f"duplicate of {key}[{first[item]}] ({item!r})")
                continue
            first[item] = i
            self.agent((key, i), item)
        return [v if isinstance(v, str) else None for v in value]

    def cross_checks(
        self, learner_id: str | None, partners: list[str], held_out: list[str], held_out_seen: list[str], explicit: bool
    ) -> None:
        """The learner may be its own partner (a frozen copy of it: the no-op task), never a held-out agent; no
        agent is both a partner and held out, or in both held-out lists."""
        for key, ids in (("held_out", held_out), ("held_out_seen", held_out_seen)):
            if learner_id is not None and learner_id in ids:
                self.error((key, ids.index(learner_id)), f"{learner_id!r} is the learner")
            for i, agent in enumerate(ids):
                if agent is None or ids.index(agent) != i:
                    continue
                if explicit and agent in partners:
                    self.error((key, i), f"{agent!r} is also a partner (partners[{partners.index(agent)}])")
        for i, agent in enumerate(held_out_seen):
            if agent is not None and agent in held_out:
                self.error(("held_out_seen", i), f"{agent!r} is also in held_out")

    def derive(self, block: dict, learner_id: str | None, held_out: list[str]) -> tuple[list[str], dict] | None:
        """(partners, derived_from record) from a ``{derive: {...}}`` block, or None after recording errors."""
        where = ("partners", "derive")
        spec = block.get("derive") if isinstance(block.get("derive"), dict) else None
        if spec is None:
            return None
        cp_value = spec.get("cp", "default")
        matrix = self._cp_matrix(where + ("cp",), cp_value)
        groups_value = spec.get("groups", "default" if cp_value == "default" else None)
        groups = self._groups(where + ("groups",), groups_value, explicit="groups" in spec)
        raw_exclude = spec.get("exclude", [])
        raw_exclude = raw_exclude if isinstance(raw_exclude, list) else []
        exclude = [e for e in raw_exclude if isinstance(e, str) and e]
        bad = False
        for i, entry in enumerate(raw_exclude):
            if matrix is not None and isinstance(entry, str) and entry:
                try:
                    task_derive.resolve_exclusions([entry], matrix[1], groups)
                except task_derive.DeriveError as exc:
                    bad = True
                    self.error(where + ("exclude", i), str(exc))
        if learner_id is None and isinstance(self.data.get("learner"), dict):
            self.error(where, "needs the learner's pool id to read its CP row (set learner.id)")
        if matrix is None or learner_id is None:
            return None
        M, ids = matrix
        if learner_id not in ids:
            self.error(where + ("cp",), f"the CP matrix has no row for the learner {learner_id!r}")
            return None
        count, difficulty = spec.get("count"), spec.get("difficulty")
        band = tuple(spec.get("band", task_derive.DEFAULT_BAND))
        partner_cp = spec.get("partner_cp")
        if bad or not _is_int(count) or count < 1 or difficulty not in task_derive.DIFFICULTIES:
            return None
        if len(band) != 2 or not band[0] < band[1]:
            self.error(where + ("band",), f"needs lo < hi, got {list(band)}")
            return None
        try:
            partners = task_derive.derive_partners(
                M, ids, learner_id, difficulty, count, exclude, groups, taken=held_out, band=band,
                partner_cp=None if partner_cp is None else float(partner_cp),
            )  # fmt: skip
        except task_derive.DeriveError as exc:
            self.error(where + ("count",) if "requested" in str(exc) else where, str(exc))
            return None
        for agent in partners:
            if self.known is not None and not self.known(agent):
                self.error(where, f"derived partner {agent!r} (from the CP matrix) is not a known agent")
        record = {
            "tool": "lh_bench.harness.task_spec",
            "difficulty": difficulty,
            "count": count,
            "learner": learner_id,
            "exclude": exclude,
            "cp": cp_value,
            "band": [float(b) for b in band],
            "rule": RULES[difficulty],
            "mean_cp": round(task_derive.mean_cp(M, ids, learner_id, partners), 4),
            "partner_pair_cp": round(task_derive.pair_cp(M, ids, partners), 4),
        }
        if partner_cp is not None:
            record["partner_cp"] = float(partner_cp)
        if groups_value is not None:
            record["groups"] = groups_value
        return partners, record

    def _cp_matrix(self, where: tuple, value: Any) -> tuple | None:
        if value == "default":
            try:
                return default_cp_matrix()
            except LhBenchError as exc:
                self.error(where, f"no default CP matrix: {exc}; give a CSV path relative to the spec")
                return None
        path = self.local_path(where, value, "CP matrix")
        if path is None:
            return None
        try:
            return read_cp_csv(path)
        except LhBenchError as exc:
            self.error(where, str(exc))
            return None

    def _groups(self, where: tuple, value: Any, explicit: bool) -> dict | None:
        if value is None:
            return None
        if value == "default":
            groups = self.pool().groups
            if groups is None and explicit:
                self.error(where, "'default' needs the pool's groups, which are not available")
            return groups
        path = self.local_path(where, value, "agent table")
        if path is None:
            return None
        try:
            return read_method_groups(path)
        except LhBenchError as exc:
            self.error(where, str(exc))
            return None

    def evaluation(self) -> Evaluation:
        ev = _merged(DEFAULT_EVALUATION, self.data.get("evaluation"))
        if not ev["zero_shot"]["enabled"] and not ev["few_shot"]["enabled"]:
            self.error(("evaluation",), "zero_shot and few_shot are both disabled: nothing would be evaluated")
        return Evaluation(
            eval_every=int(ev["eval_every"]),
            games=int(ev["games"]),
            zero_shot=bool(ev["zero_shot"]["enabled"]),
            few_shot=bool(ev["few_shot"]["enabled"]),
            few_shot_updates=int(ev["few_shot"]["updates"]),
        )

    def seeds(self) -> Seeds:
        s = _merged(DEFAULT_SEEDS, self.data.get("seeds"))
        train = s["train"]
        first: dict[int, int] = {}
        for i, seed in enumerate(train):
            if seed in first:
                self.error(("seeds", "train", i), f"duplicate of seeds.train[{first[seed]}] ({seed})")
            first.setdefault(seed, i)
        return Seeds(train=tuple(int(t) for t in train), eval=int(s["eval"]))

    def budgets(self, evaluation: Evaluation, seeds: Seeds) -> dict[str, Budget]:
        given = self.data.get("budgets") or {}
        linked = {"eval_every": evaluation.eval_every, "eval_games": evaluation.games}
        linked["few_shot_updates"] = evaluation.few_shot_updates
        out = {}
        for name in BUDGET_NAMES:
            values = {**linked, **DEFAULT_BUDGETS[name], **(given.get(name) or {})}
            where = ("budgets", name)
            for small, big in (
                ("burn_in", "replay_buffer_size"),
                ("episodic_memory_size", "replay_buffer_size"),
                ("few_shot_burn_in", "few_shot_buffer_size"),
            ):
                if values[small] > values[big]:
                    self.error(where + (small,), f"{values[small]} exceeds {big} ({values[big]})")
            if values["runs"] > len(seeds.train):
                origin = "" if name in given else f" (the default preset: the file sets no budgets.{name})"
                self.error(
                    ("seeds", "train"),
                    f"lists {len(seeds.train)} seed(s) but budget {name!r}{origin} has {values['runs']} runs",
                )
            protocol = {k: bool(v) for k, v in (values.get("protocol") or {}).items()}
            out[name] = Budget(name=name, **{k: int(values[k]) for k in BUDGET_KEYS}, protocol=_freeze(protocol))
        return out


RULES = {
    "easy": (
        "easy: candidates with lo <= S[l,c] < hi, S=(M+M.T)/2; of the sets whose mean S[l,c] is within 1 of the "
        "candidates' median, the one with the highest mean S[p,q] between partners (harness/task_derive.py)"
    ),
    "hard": (
        "hard: candidates with lo <= S[l,c] < hi, S=(M+M.T)/2; of the sets whose mean S[l,c] is within 1 of the "
        "candidates' median, the one with the lowest mean S[p,q] between partners (harness/task_derive.py)"
    ),
}


def _merged(default: Mapping, given: Any) -> dict:
    """Deep merge of a (schema-valid) given mapping over a default one."""
    out = copy.deepcopy(dict(default))
    if isinstance(given, dict):
        for key, value in given.items():
            if isinstance(value, dict) and isinstance(out.get(key), dict):
                out[key] = _merged(out[key], value)
            else:
                out[key] = value
    return out


_KEY = re.compile(r"[A-Za-z0-9_-]+(\.[A-Za-z0-9_-]+)*")
_EXPONENT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)[eE][-+]?\d+")  # 3e-4: a string to YAML 1.1, a number here


def parse_assignments(items: Iterable[str], flag: str) -> list[tuple[str, Any]]:
    """``KEY.PATH=VALUE`` strings as (key path, value) pairs, each value read as YAML (``8``, ``false``, ``[a, b]``,
    ``text``; ``3e-4``, which YAML 1.1 reads as a string, is a number); one-line :class:`LhBenchError` (exit 2)
    naming ``flag`` and the item for a malformed one."""
    from lh_bench.yaml_io import load_yaml_text

    out = []
    for item in items:
        key, eq, raw = item.partition("=")
        if not eq or not _KEY.fullmatch(key.strip()):
            raise LhBenchError(f"{flag} {item!r}: expected KEY=VALUE (KEY like budgets.smoke.num_envs)", 2)
        try:
            value = load_yaml_text(raw, f"{flag} {key}") if raw.strip() else ""
        except YamlError as exc:
            raise LhBenchError(f"{flag} {item!r}: the value is not YAML ({exc.problem})", 2) from None
        if isinstance(value, str) and _EXPONENT.fullmatch(value.strip()):
            value = float(value)
        out.append((key.strip(), value))
    return out


def budget_key(key: str, budget: str) -> str:
    """``budget.KEY`` (an override of the chosen budget) is ``budgets.<budget>.KEY``; other keys stay."""
    return f"budgets.{budget}.{key[len('budget.') :]}" if key.startswith("budget.") else key


def apply_overrides(data: dict, overrides: Iterable[tuple[str, Any]]) -> list[tuple[tuple, str]]:
    """Set each (``a.b.c``, value) of ``overrides`` in the parsed spec ``data`` (mappings created where missing; a
    number indexes a list); the (path, message) errors of paths that cannot be set."""
    errors = []
    for key, value in overrides:
        parts: list[Any] = key.split(".")
        node: Any = data
        for i, part in enumerate(parts):
            last = i == len(parts) - 1
            if isinstance(node, list) and part.isdigit() and int(part) < len(node):
                part = parts[i] = int(part)
            elif not isinstance(node, dict):
                errors.append((tuple(parts[:i]), f"--set {key}: {_show(node)} is not a mapping"))
                break
            if last:
                node[part] = copy.deepcopy(value)
            else:
                if isinstance(node, dict) and node.get(part) is None:
                    node[part] = {}
                node = node[part]
    return errors


def _analyse(
    text: str,
    label: str,
    base_dir: Path,
    known: Callable[[str], bool] | None,
    pool: Callable[[], PoolInfo],
    overrides: Iterable[tuple[str, Any]] = (),
) -> tuple[list[str], TaskSpec | None]:
    data, errors = _parse_yaml(text)
    if data is None:
        return [f"{label}: {_fmt_path(p)}: {m}" for p, m in errors], None
    errors += apply_overrides(data, overrides)
    errors += _schema_errors(data)
    check = _Checker(data, base_dir, known, pool)
    learner = check.learner()
    raw_learner = data.get("learner")
    learner_id = raw_learner if isinstance(raw_learner, str) else None
    if isinstance(raw_learner, dict) and isinstance(raw_learner.get("id"), str):
        learner_id = raw_learner["id"]
    held_out = check.id_list("held_out")
    held_out_seen = check.id_list("held_out_seen")
    record = data.get("derived_from")
    if isinstance(data.get("partners"), dict):
        taken = [a for a in held_out + held_out_seen if a is not None]
        derived = check.derive(data["partners"], learner_id, taken)
        partners, record = derived if derived is not None else ([], None)
        check.cross_checks(learner_id, partners, held_out, held_out_seen, explicit=False)
    else:
        partners = check.id_list("partners")
        check.cross_checks(learner_id, partners, held_out, held_out_seen, explicit=True)
    spec = None
    broken = {p[0] if p else ROOT for p, _ in errors}  # sections with schema errors are not checked further
    evaluation = check.evaluation() if "evaluation" not in broken else None
    seeds = check.seeds() if "seeds" not in broken else None
    budgets = check.budgets(evaluation, seeds) if evaluation and seeds and "budgets" not in broken else None
    if not errors and not check.errors and budgets is not None:
        if learner is not None:
            scoring = _merged(DEFAULT_SCORING, data.get("scoring"))
            spec = TaskSpec(
                id=data["id"],
                version=int(data["version"]),
                description=data.get("description", ""),
                players=data.get("players", 2),
                scoring=Scoring(bomb_score=scoring["bomb_score"], max_moves=int(scoring["max_moves"])),
                encoding=data.get("encoding", DEFAULT_ENCODING),
                learner=learner,
                partners=tuple(partners),
                held_out=tuple(held_out),
                held_out_seen=tuple(held_out_seen),
                evaluation=evaluation,
                seeds=seeds,
                budgets=MappingProxyType(budgets),
                derived_from=_freeze(record) if record is not None else None,
                protocol=Protocol(**_merged(DEFAULT_PROTOCOL, data.get("protocol"))),
            )
    unique = sorted(set(errors + check.errors), key=_sort_key)
    return [f"{label}: {_fmt_path(p)}: {m}" for p, m in unique], spec


# ----------------------------------------------------------------------------------------------------------------
# public API


def validate_task_text(
    text: str,
    label: str = "<text>",
    base_dir: str | Path = ".",
    known_agents: KnownAgents = None,
) -> list[str]:
    """All errors of a spec given as text (``label`` stands for the file name; paths are relative to base_dir)."""
    return _analyse(text, label, Path(base_dir), resolve_known_agents(known_agents), pool_info)[0]


def _read(path: str | Path) -> tuple[str | None, str | None]:
    label = os.fspath(path)
    try:
        return read_text_limited(path, DEFAULT_LIMITS.max_bytes), None
    except YamlError as exc:
        return None, f"{label}: {ROOT}: {exc.problem}"


def _load(
    path: str | Path, known_agents: KnownAgents, overrides: Iterable[tuple[str, Any]] = ()
) -> tuple[list[str], TaskSpec | None]:
    text, problem = _read(path)
    if problem is not None:
        return [problem], None
    label = os.fspath(path)
    known = resolve_known_agents(known_agents)
    errors, spec = _analyse(text, label, Path(path).parent, known, pool_info, overrides)
    if spec is not None:
        object.__setattr__(spec, "path", Path(path).resolve())
        object.__setattr__(spec, "source_sha256", hashlib.sha256(text.encode("utf-8")).hexdigest())
    return errors, spec


def shipped_tasks() -> dict[str, Path]:
    """Name -> file of every task spec shipped with the package (``lh_bench.tasks``, the repository's ``tasks/``),
    by name: ``hard`` is ``tasks/hard.yaml``."""
    root = resources.files("lh_bench.tasks")
    files = sorted((e for e in root.iterdir() if e.name.endswith(".yaml")), key=lambda e: e.name)
    return {e.name[: -len(".yaml")]: Path(os.fspath(e)) for e in files}


def find_task(name: str | Path) -> Path:
    """The task file ``name`` names: the file itself when it exists; else, when ``name`` is ``NAME``,
    ``NAME.yaml`` or ``tasks/NAME.yaml``, the shipped task ``NAME`` (:func:`shipped_tasks`), from any directory.
    A name of that form that is neither raises :class:`TaskSpecError` (one line naming it and the shipped names);
    any other path is returned as it is (its reader says the file is not found)."""
    path = Path(name)
    if path.exists() or path.parent not in (Path("."), Path("tasks")):
        return path
    shipped = shipped_tasks()
    stem = path.name[: -len(".yaml")] if path.name.endswith(".yaml") else path.name
    if stem in shipped:
        return shipped[stem]
    names = ", ".join(shipped) or "none"
    raise TaskSpecError([f"{os.fspath(name)}: {ROOT}: file not found, and no shipped task of that name (shipped: "
                         f"{names}; lh-bench tasks list)"])  # fmt: skip


def validate_task_file(path: str | Path, known_agents: KnownAgents = None) -> list[str]:
    """Every error in the spec at ``path`` as ``FILE: FIELD.PATH: message`` lines ([] if valid).

    ``known_agents``: a set of pool ids, a predicate, or None for the shipped pool's ids.
    """
    return _load(path, known_agents)[0]


def load_task(
    path: str | Path, known_agents: KnownAgents = None, overrides: Iterable[tuple[str, Any]] = ()
) -> TaskSpec:
    """The resolved :class:`TaskSpec` at ``path``; raises :class:`TaskSpecError` (all errors) if invalid.

    ``overrides``: (``key.path``, value) pairs set in the file's data before it is checked
    (``lh-bench run --set``; :func:`apply_overrides`)."""
    errors, spec = _load(path, known_agents, overrides)
    if errors or spec is None:
        raise TaskSpecError(errors or [f"{os.fspath(path)}: {ROOT}: invalid task spec"])
    return spec
