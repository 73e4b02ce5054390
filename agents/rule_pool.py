"""Registry of the rule-based partners: the single source of truth for their ids, families, codes and params.

``RULE_AGENTS`` maps id -> :class:`RuleAgentSpec`, in a fixed order: the seven Walton-Rivers agents, then
eight convention families of seven members each. Within a convention family every member reads hints the
same way (the family's ``code``); members differ only in style parameters (``params``, see ``P_*`` in
:mod:`lh_bench.agents.rule_policies`). Changing an entry changes the agent: treat ids as versioned names.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from . import rule_policies as rp

ID_PATTERN = re.compile(r"^[a-z0-9_-]+$")


@dataclass(frozen=True)
class RuleAgentSpec:
    """One rule-based agent.

    Attributes:
        id: registry key, lowercase ``[a-z0-9_-]``.
        family: family name; agents of one family share their conventions.
        code: rule-list code passed to :func:`~lh_bench.agents.rule_policies.rule_act` (``CODE_*``).
        params: numbers the rules read (``NUM_PARAMS`` floats for convention agents, empty for WR agents).
        description: one line for humans.
    """

    id: str
    family: str
    code: int
    params: tuple[float, ...]
    description: str

    def params_array(self) -> np.ndarray:
        """float64[NUM_PARAMS]: ``params`` padded with zeros."""
        out = np.zeros(rp.NUM_PARAMS, dtype=np.float64)
        out[: len(self.params)] = self.params
        return out


WR_FAMILY = "walton-rivers"

_WR = (
    ("legal-random", rp.CODE_LEGAL_RANDOM, "LegalRandom: a uniformly random legal move"),
    ("internal", rp.CODE_INTERNAL, "Osawa internal: safe plays, random attribute of a playable card"),
    ("outer", rp.CODE_OUTER, "Osawa outer: safe plays, tells the unknown attribute of playable cards"),
    ("iggi", rp.CODE_IGGI, "IGGI: certain/safe plays, tells useful cards, discards oldest"),
    ("piers", rp.CODE_PIERS, "Piers: IGGI plus probable plays (0.6), hail mary, tells dispensable cards"),
    ("van-den-bergh", rp.CODE_VAN_DEN_BERGH, "Van den Bergh: probable plays (0.6), most-information hints"),
    ("flawed", rp.CODE_FLAWED, "Flawed: plays cards 25% likely playable, random hints"),
    ("van-den-bergh-port", rp.CODE_VDB_PORT, "Van den Bergh as the HLE port plays it (no most-information hints)"),
)

# convention families: (family name, code offset, description of how it reads hints)
CONVENTION_FAMILIES = (
    ("col-new", 0, "colour hint = play the newest touched card; rank hints inform; chop = oldest unhinted"),
    ("col-old", 1, "colour hint = play the oldest touched card; rank hints inform; chop = newest unhinted"),
    ("rank-new", 2, "rank hint = play the newest touched card; colour hints inform; chop = oldest unhinted"),
    ("rank-old", 3, "rank hint = play the oldest touched card; colour hints inform; chop = newest unhinted"),
    ("mix-cnro", 4, "colour hint = play newest touched, rank hint = play oldest touched; chop = oldest"),
    ("mix-corn", 5, "colour hint = play oldest touched, rank hint = play newest touched; chop = newest"),
    ("pos-col", 6, "colour hint c = play slot c (positional); rank hints inform; chop = oldest unhinted"),
    ("pos-rank", 7, "rank hint r = play slot r (positional); colour hints inform; chop = newest unhinted"),
)

# style presets shared by every convention family:
# (risk, risk_lives, target, type_pref, save, tell_dead, hail_mary, play_order), label
NEVER = 9.0
STYLES = (
    ((1.01, 3.0, 0.0, 0.0, 1.0, NEVER, 0.0, 0.0), "cautious, lowest-rank targets, colour first, saves"),
    ((1.01, 3.0, 1.0, 1.0, 2.0, NEVER, 1.0, 1.0), "cautious, oldest targets, rank first, saves first, hail mary"),
    ((0.80, 2.0, 2.0, 0.0, 1.0, 6.0, 1.0, 0.0), "plays 80%-safe cards with 2+ lives, newest targets"),
    ((0.60, 3.0, 0.0, 1.0, 1.0, 4.0, 1.0, 1.0), "plays 60%-safe cards with 3 lives, tells useless cards"),
    ((1.01, 3.0, 2.0, 1.0, 0.0, NEVER, 0.0, 0.0), "cautious, newest targets, rank first, no saves"),
    ((0.90, 2.0, 1.0, 0.0, 2.0, 5.0, 1.0, 0.0), "plays 90%-safe cards, saves first, tells useless cards"),
    ((0.70, 2.0, 0.0, 1.0, 1.0, NEVER, 1.0, 1.0), "plays 70%-safe cards with 2+ lives, rank first"),
)


def _build() -> dict[str, RuleAgentSpec]:
    agents: dict[str, RuleAgentSpec] = {}
    for aid, code, desc in _WR:
        agents[aid] = RuleAgentSpec(aid, WR_FAMILY, code, (), desc)
    for fam, offset, fam_desc in CONVENTION_FAMILIES:
        for k, (params, style) in enumerate(STYLES, start=1):
            aid = f"{fam}-{k:02d}"
            agents[aid] = RuleAgentSpec(aid, fam, rp.CODE_CONV_FIRST + offset, params, f"{fam_desc}; {style}")
    for aid, spec in agents.items():
        assert ID_PATTERN.match(aid), aid
        assert len(spec.params) in (0, rp.NUM_PARAMS) and spec.code in rp.VALID_CODES, aid
    return agents


RULE_AGENTS: dict[str, RuleAgentSpec] = _build()
FAMILIES: tuple[str, ...] = tuple(dict.fromkeys(s.family for s in RULE_AGENTS.values()))


def get_rule_agent(agent_id: str) -> RuleAgentSpec:
    """The spec registered under ``agent_id`` (KeyError with the known ids otherwise)."""
    try:
        return RULE_AGENTS[agent_id]
    except KeyError:
        raise KeyError(f"unknown rule agent {agent_id!r}; known: {', '.join(RULE_AGENTS)}") from None


def rule_agent_ids(family: str | None = None) -> list[str]:
    """Registered ids in registry order, optionally of one family."""
    return [a for a, s in RULE_AGENTS.items() if family is None or s.family == family]


def spec_arrays(specs) -> tuple[np.ndarray, np.ndarray]:
    """(codes int64[N], params float64[N, NUM_PARAMS]) for a sequence of specs, as the game loops take them."""
    specs = list(specs)
    bad = [s.id for s in specs if s.code not in rp.VALID_CODES]
    if bad:
        raise ValueError(f"rule agent(s) with an unknown code: {', '.join(bad)}")
    codes = np.array([s.code for s in specs], dtype=np.int64)
    params = np.zeros((len(specs), rp.NUM_PARAMS), dtype=np.float64)
    for i, s in enumerate(specs):
        params[i] = s.params_array()
    return codes, params
