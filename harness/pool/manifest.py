"""The partner pool: a versioned manifest of every agent, and how to build a policy from an entry.

The manifest (``harness/pool/pool_manifest.yaml``) lists each agent with its id, kind (``rule`` or ``learned``), family
or method, architecture, encoding, parameters or weights path with sha256, and its measured self-play score.
It is generated from the rule-agent registry (``lh_bench.agents.rule_pool``), the learned agents' entries
(``harness/pool/pool_weights/learned.yaml``) and the shipped cross-play matrix by ``lh-bench pool manifest --write``;
a test checks it is up to date.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from pathlib import Path

import yaml

from lh_bench.errors import LhBenchError
from lh_bench.files import sha256_file
from lh_bench.yaml_io import YamlError, load_yaml_file

POOL_NAME = "lh-bench-default"
POOL_VERSION = 4
#: the learner of the shipped tasks and of ``lh-bench tasks make`` unless one is given
DEFAULT_LEARNER = "r2d2-iql-value-t1-s1"
POOL_DIR = Path(__file__).resolve().parent
MANIFEST_PATH = POOL_DIR / "pool_manifest.yaml"
LEARNED_PATH = POOL_DIR / "pool_weights" / "learned.yaml"
KINDS = ("rule", "learned")
GROUP_KINDS = ("family", "method")


@dataclass(frozen=True)
class PoolAgent:
    """One manifest entry.

    ``params`` (rule agents) is the rule code and parameter list; ``weights``/``sha256`` (learned agents) point
    to a file relative to ``harness/pool/``. ``self_play`` is the mean self-play score on the shipped matrix's deals.
    """

    id: str
    kind: str
    family: str
    method: str
    architecture: str
    encoding: str
    description: str = ""
    params: dict | None = None
    weights: str | None = None
    sha256: str | None = None
    self_play: float | None = None
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = {k: v for k, v in asdict(self).items() if v not in (None, {}, "")}
        return d


class Pool:
    """The agents of one manifest, in manifest order."""

    def __init__(
        self, name: str, version: int, agents: list[PoolAgent], path: Path | None = None, default_learner=None
    ):
        self.name, self.version, self.path = name, version, path
        self.agents: dict[str, PoolAgent] = {a.id: a for a in agents}
        self.default_learner: str | None = default_learner

    @property
    def ids(self) -> list[str]:
        return list(self.agents)

    def __contains__(self, agent_id: str) -> bool:
        return agent_id in self.agents

    def get(self, agent_id: str) -> PoolAgent:
        try:
            return self.agents[agent_id]
        except KeyError:
            raise LhBenchError(f"unknown pool agent {agent_id!r} (see 'lh-bench pool list')") from None

    def groups(self, kind: str = "family") -> dict[str, str]:
        """id -> group name, grouping by ``family`` (convention family / training method) or ``method``."""
        if kind not in GROUP_KINDS:
            raise LhBenchError(f"groups must be one of {', '.join(GROUP_KINDS)}, got {kind!r}")
        return {a.id: getattr(a, kind) for a in self.agents.values()}

    def content_hash(self, ids: list[str] | None = None) -> str:
        """sha256 over the pool version and the manifest entries of ``ids`` (all agents by default), minus the
        measured self-play (which is derived from the matrix this hash keys)."""
        entries = []
        for i in ids or self.ids:
            d = self.get(i).to_dict()
            d.pop("self_play", None)
            entries.append(d)
        blob = json.dumps({"pool": self.name, "version": self.version, "agents": entries}, sort_keys=True)
        return hashlib.sha256(blob.encode()).hexdigest()

    def make_policy(self, agent_id: str, device: str = "cpu", precision: str = "fp32"):
        """A fresh :class:`~lh_bench.harness.protocol.Policy` for the agent; ``precision`` (``fp32`` or ``bf16``):
        a learned agent's inference precision (rule agents have none)."""
        a = self.get(agent_id)
        if a.kind == "rule":
            from lh_bench.agents.rule_policy import RuleBasedPolicy
            from lh_bench.agents.rule_pool import get_rule_agent

            return RuleBasedPolicy(get_rule_agent(a.id))
        from lh_bench.agents.r2d2.agent import load_r2d2_policy

        return load_r2d2_policy(POOL_DIR / a.weights, a.sha256, device=device, precision=precision)


def _agent_from_dict(d: dict, where: str) -> PoolAgent:
    if not isinstance(d, dict):
        raise LhBenchError(f"{where}: expected a mapping")
    missing = [k for k in ("id", "kind", "family", "method", "architecture", "encoding") if k not in d]
    if missing:
        raise LhBenchError(f"{where}: missing field(s) {', '.join(missing)}")
    if d["kind"] not in KINDS:
        raise LhBenchError(f"{where}.kind: expected one of {', '.join(KINDS)}, got {d['kind']!r}")
    if d["kind"] == "learned" and (not d.get("weights") or not d.get("sha256")):
        raise LhBenchError(f"{where}: a learned agent needs weights and sha256")
    known = set(PoolAgent.__dataclass_fields__)
    extra = {k: v for k, v in d.items() if k not in known}
    return PoolAgent(**{k: v for k, v in d.items() if k in known and k != "extra"}, extra=extra)


_CACHE: dict[tuple[str, int, int], Pool] = {}


def load_pool(path: str | Path | None = None) -> Pool:
    """Read a pool manifest (:mod:`lh_bench.yaml_io`, cached per file version); errors name the file and the entry."""
    path = Path(path) if path else MANIFEST_PATH
    try:
        st = path.stat()
    except FileNotFoundError:
        raise LhBenchError(f"{path}: pool manifest not found") from None
    key = (str(path.resolve()), st.st_mtime_ns, st.st_size)
    if key not in _CACHE:
        _CACHE[key] = _read_pool(path)
    return _CACHE[key]


def _read_pool(path: Path) -> Pool:
    try:
        data = load_yaml_file(path)
    except YamlError as exc:
        where = f"line {exc.line}, column {exc.column}: " if exc.line is not None else ""
        raise LhBenchError(f"{path}: not valid YAML ({where}{exc.problem})") from None
    if not isinstance(data, dict) or not isinstance(data.get("agents"), list):
        raise LhBenchError(f"{path}: expected a mapping with an 'agents' list")
    agents = [_agent_from_dict(d, f"{path}: agents[{i}]") for i, d in enumerate(data["agents"])]
    ids = [a.id for a in agents]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise LhBenchError(f"{path}: duplicate agent id(s) {', '.join(dup)}")
    learner = data.get("default_learner")
    if learner is not None and learner not in ids:
        raise LhBenchError(f"{path}: default_learner {learner!r} is not one of its agents")
    return Pool(str(data.get("pool", POOL_NAME)), int(data.get("version", 0)), agents, path, learner)


def registry_entries() -> list[PoolAgent]:
    """Manifest entries of the pool's rule-based agents (``PROPOSED_POOL``: the graded ring and five Walton-Rivers
    agents) and of the shipped learned agents."""
    from lh_bench.agents.rule_pool import PROPOSED_POOL, get_rule_agent

    out = []
    for spec in (get_rule_agent(i) for i in PROPOSED_POOL):
        out.append(
            PoolAgent(
                id=spec.id,
                kind="rule",
                family=spec.family,
                method="rule-based",
                architecture="production rules (numba)",
                encoding="hle",
                description=spec.description,
                params={"code": int(spec.code), "values": [float(v) for v in spec.params]},
            )
        )
    if LEARNED_PATH.exists():
        learned = load_yaml_file(LEARNED_PATH) or {}
        for i, d in enumerate(learned.get("agents", [])):
            a = _agent_from_dict(dict(d), f"{LEARNED_PATH}: agents[{i}]")
            actual = sha256_file(POOL_DIR / a.weights)
            if actual != a.sha256:
                raise LhBenchError(f"{LEARNED_PATH}: agents[{i}] ({a.id}): sha256 of {a.weights} is {actual}")
            out.append(a)
    return out


def build_manifest(self_play: dict[str, float] | None = None) -> dict:
    """The manifest as a dict, with self-play scores taken from ``self_play`` (id -> mean) when given."""
    agents = []
    for a in registry_entries():
        d = a.to_dict()
        extra = d.pop("extra", {})
        if self_play and a.id in self_play:
            d["self_play"] = round(float(self_play[a.id]), 4)
        agents.append({**d, **extra})
    return {
        "pool": POOL_NAME,
        "version": POOL_VERSION,
        "players": 2,
        "default_learner": DEFAULT_LEARNER,
        "agents": agents,
    }


def manifest_text(manifest: dict) -> str:
    head = (
        "# The lh-bench default partner pool. Generated by `lh-bench pool manifest --write`; do not edit by hand.\n"
        "# self_play: mean self-play score on the deals of the shipped cross-play matrix (harness/pool/data/).\n"
    )
    return head + yaml.safe_dump(manifest, sort_keys=False, width=120)


def load_agent(spec: str, device: str = "cpu", **kwargs):
    """The policy named by ``spec``: a pool id (built by the pool, on ``device``), a registered rule agent that is
    not in the pool (``lh-bench rule-agents list``: the convention families of pool version 1, graded ids), an R2D2
    weights file (``*.pt``, as ``lh-bench pool train`` writes them: :func:`weights_file_policy`), else a
    ``MODULE:CLASS`` or ``FILE.py:CLASS`` spec built by :func:`~lh_bench.harness.agent_loading.load_policy` with
    ``kwargs``.

    Errors are one line (:class:`~lh_bench.errors.LhBenchError`, exit code 2) naming the spec."""
    from lh_bench.errors import one_line
    from lh_bench.harness.agent_loading import check_policy_object, load_policy

    if not isinstance(spec, str) or not spec.strip():
        raise LhBenchError(f"agent spec must be MODULE:CLASS, FILE.py:CLASS or a pool id, got {spec!r}", 2)
    spec = spec.strip()
    if spec.endswith(".pt") and ":" not in spec:
        return check_policy_object(spec, weights_file_policy(spec, device=device))
    if ":" in spec:
        return load_policy(spec, **kwargs)
    pool = load_pool()
    if spec not in pool:
        from lh_bench.agents.rule_policy import RuleBasedPolicy
        from lh_bench.agents.rule_pool import get_rule_agent

        try:
            rule = get_rule_agent(spec)
        except KeyError:
            hint = "see 'lh-bench pool list', 'lh-bench rule-agents list'; a weights file ends in .pt"
            raise LhBenchError(f"agent {spec!r}: unknown pool id or rule agent ({hint})", 2) from None
        return check_policy_object(spec, RuleBasedPolicy(rule))
    try:
        obj = pool.make_policy(spec, device=device)
    except LhBenchError:
        raise
    except Exception as exc:
        raise LhBenchError(f"agent {spec!r}: building the pool agent failed: {one_line(exc)}", 2) from exc
    return check_policy_object(spec, obj)


def weights_file_policy(path: str | Path, device: str = "cpu"):
    """An eval-mode R2D2 policy from a weights file. When a ``learned.yaml`` beside the file (the folder
    ``lh-bench pool train --out`` wrote) lists it, the file must match that entry's sha256; a file no manifest
    lists is loaded as it is (``torch.load(..., weights_only=True)``: tensors and plain data only)."""
    from lh_bench.agents.r2d2.agent import load_r2d2_policy

    path = Path(path)
    if not path.is_file():
        raise LhBenchError(f"agent {str(path)!r}: weights file not found", 2)
    return load_r2d2_policy(path, recorded_sha256(path), device=device)


def recorded_sha256(path: str | Path) -> str | None:
    """The sha256 that the ``learned.yaml`` beside a weights file records for it, or None when no manifest
    there lists the file."""
    path = Path(path)
    manifest = path.parent / "learned.yaml"
    if not manifest.is_file():
        return None
    sha256 = None
    for e in (load_yaml_file(manifest) or {}).get("agents", []) or []:
        if isinstance(e, dict) and Path(str(e.get("weights", ""))).name == path.name and e.get("sha256") is not None:
            sha256 = str(e["sha256"])
    return sha256
