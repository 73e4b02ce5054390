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
        params: numbers the rules read (``NUM_STYLE_PARAMS`` floats for the convention agents of codes 10-17,
            ``NUM_PARAMS`` for graded agents, empty for WR agents); padded with zeros to ``NUM_PARAMS``.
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
        assert len(spec.params) in (0, rp.NUM_STYLE_PARAMS) and spec.code in rp.VALID_CODES, aid
    return agents


# ---------------------------------------------------------------------------------------------- graded agents
# A graded agent (code CODE_GRADED) is described completely by its id:
#   gr-<colour readings>-<rank readings>-c<chop>-s<style>[-<flags>]
# colour readings: 5 letters for the hint colours R Y G W B, rank readings: 5 letters for ranks 1..5, each
# n (play the newest touched card), o (play the oldest touched card) or i (information only); chop o / n (the
# oldest / newest unhinted card); style 1..7: the STYLES preset (risk, targets, hint type, saves, ...), with
# style 8 = preset 1 and style 9 = preset 3 giving the most informative hint type (no colour/rank preference);
# flags: "t2" / "t3" (trust: below 2 / 3 life tokens never play a card on a hint alone, only cards known to be
# playable, so misread hints cost tempo instead of the last life), "f" (below the trust level, hint like IGGI:
# colour, then rank of partner's oldest playable card), "r" (prefer play hints that are safe under the newest
# and the oldest reading), "k" (careful: save / dead / stall hints safe under those readings too).
GRADED_ID = re.compile(r"^gr-([noi]{5})-([noi]{5})-c([on])-s([1-9])((?:-(?:t2|t3|f|r|k))*)$")
_READ_LETTERS = {"i": rp.READ_INFO, "n": rp.READ_NEWEST, "o": rp.READ_OLDEST}
_STYLE_EXTRA = {8: (1, 2.0), 9: (3, 2.0)}  # style -> (preset, hint type)


def graded_params(agent_id: str) -> tuple[float, ...]:
    """The NUM_PARAMS params of the graded agent ``agent_id`` (ValueError if it does not follow the grammar)."""
    m = GRADED_ID.match(agent_id)
    if not m:
        raise ValueError(f"not a graded agent id: {agent_id!r}")
    col, rank, chop, style, flags = m.group(1), m.group(2), m.group(3), int(m.group(4)), m.group(5)
    flags = set(flags.split("-")[1:])
    p = [0.0] * rp.NUM_PARAMS
    preset, hint_type = _STYLE_EXTRA.get(style, (style, None))
    p[: rp.NUM_STYLE_PARAMS] = STYLES[preset - 1][0]
    if hint_type is not None:
        p[rp.P_TYPE] = hint_type
    for k in range(5):
        p[rp.G_COL_READ + k] = float(_READ_LETTERS[col[k]])
        p[rp.G_RANK_READ + k] = float(_READ_LETTERS[rank[k]])
    p[rp.G_CHOP] = float(rp.CHOP_NEWEST if chop == "n" else rp.CHOP_OLDEST)
    p[rp.G_TRUST_LIVES] = 3.0 if "t3" in flags else 2.0 if "t2" in flags else 1.0
    p[rp.G_GUARD] = 1.01  # below the trust level: never play on a hint alone
    p[rp.G_FALLBACK] = 1.0 if "f" in flags else 0.0
    p[rp.G_ROBUST] = 1.0 if "r" in flags else 0.0
    p[rp.G_CAREFUL] = 1.0 if "k" in flags else 0.0
    return tuple(p)


_FLAG_WORDS = {
    "t2": "no play on a hint alone below 2 lives",
    "t3": "no play on a hint alone below 3 lives",
    "f": "IGGI hints below the trust level",
    "r": "robust play hints",
    "k": "careful hints",
}


def describe_graded(agent_id: str) -> str:
    """One line for humans: the readings, chop, style and flags of a graded id."""
    m = GRADED_ID.match(agent_id)
    if not m:
        raise ValueError(f"not a graded agent id: {agent_id!r}")
    style = int(m.group(4))
    preset, hint_type = _STYLE_EXTRA.get(style, (style, None))
    words = [
        f"colour RYGWB {m.group(1)}, rank 1-5 {m.group(2)} (n newest, o oldest, i information)",
        f"chop {'newest' if m.group(3) == 'n' else 'oldest'}",
        STYLES[preset - 1][1] + ("; most informative hint type" if hint_type is not None else ""),
    ]
    words += [_FLAG_WORDS[f] for f in m.group(5).split("-")[1:]]
    return "; ".join(words)


def graded_spec(agent_id: str, family: str, description: str = "") -> RuleAgentSpec:
    """A graded agent from its id (see GRADED_ID); ``family`` names the base convention it was generated from."""
    return RuleAgentSpec(
        agent_id, family, rp.CODE_GRADED, graded_params(agent_id), description or describe_graded(agent_id)
    )


def graded_readings(agent_id: str) -> str:
    """The 10 reading letters (colours R..B, ranks 1..5) and the chop letter of a graded id, e.g. 'nnnnnoooooo'."""
    m = GRADED_ID.match(agent_id)
    if not m:
        raise ValueError(f"not a graded agent id: {agent_id!r}")
    return m.group(1) + m.group(2) + m.group(3)


# The ring of graded families. Entry order of a reading string: colours R Y G W B (0-4), ranks 1-5 (5-9).
# Base 0 is mix-cnro's convention (colour hints: newest, rank hints: oldest); walking round the ring flips one
# reading at a time in the order R, 1, Y, 2, G, 3, W, 4, B, 5 (after 10 flips: mix-corn's readings, after 20:
# back to base 0). Family k sits 2k flips along, so neighbouring families differ in 2 readings and opposite
# ones in all 10. Each family has 7 members: style presets 1-7, chop side alternating, robustness flags, and
# two "dialects" that change one reading of the base (members 4 and 7).
RING_START = "nnnnn" + "ooooo"
RING_ORDER = (0, 5, 1, 6, 2, 7, 3, 8, 4, 9)
RING_FAMILIES = 10
RING_STEP = 2
RING_FLAGS = ("", "-t2", "", "-r-k", "", "-t2-r", "-r")  # member j (0-6) of every family
_SWAP = {"n": "o", "o": "n", "i": "n"}


def ring_base(k: int) -> str:
    """The 10 reading letters of ring family ``k`` (RING_STEP * k flips from RING_START)."""
    r = list(RING_START)
    for t in range(RING_STEP * k):
        e = RING_ORDER[t % 10]
        r[e] = _SWAP[r[e]]
    return "".join(r)


def ring_member(k: int, j: int) -> str:
    """Id of member ``j`` (0-6) of ring family ``k``."""
    r = list(ring_base(k))
    if j == 3:  # dialect A: one reading switched between newest and oldest
        e = (3 * k + 1) % 10
        r[e] = _SWAP[r[e]]
    elif j == 6:  # dialect B: one value read as information only
        r[(7 * k + 4) % 10] = "i"
    chop = "n" if (k + j) % 2 else "o"
    return f"gr-{''.join(r[:5])}-{''.join(r[5:])}-c{chop}-s{j + 1}{RING_FLAGS[j]}"


def ring_family(k: int) -> str:
    b = ring_base(k)
    return f"grade-{b[:5]}-{b[5:]}"


def _build_graded() -> dict[str, RuleAgentSpec]:
    agents: dict[str, RuleAgentSpec] = {}
    for k in range(RING_FAMILIES):
        for j in range(len(RING_FLAGS)):
            aid = ring_member(k, j)
            assert ID_PATTERN.match(aid) and aid not in agents, aid
            agents[aid] = graded_spec(aid, ring_family(k), f"ring family {k}: {describe_graded(aid)}")
    return agents


RULE_AGENTS: dict[str, RuleAgentSpec] = _build()
FAMILIES: tuple[str, ...] = tuple(dict.fromkeys(s.family for s in RULE_AGENTS.values()))
# graded agents: registered apart from RULE_AGENTS (the convention families of pool version 1)
GRADED_AGENTS: dict[str, RuleAgentSpec] = _build_graded()
GRADED_FAMILIES: tuple[str, ...] = tuple(dict.fromkeys(s.family for s in GRADED_AGENTS.values()))
# the default pool's rule agents (harness/pool/pool_manifest.yaml): the graded ring plus five Walton-Rivers agents
PROPOSED_WR = ("outer", "iggi", "piers", "van-den-bergh", "van-den-bergh-port")
PROPOSED_POOL: tuple[str, ...] = tuple(GRADED_AGENTS) + PROPOSED_WR


def get_rule_agent(agent_id: str) -> RuleAgentSpec:
    """The spec registered under ``agent_id`` in RULE_AGENTS or GRADED_AGENTS; any id following the graded
    grammar (GRADED_ID) is built on the fly (family "graded"). KeyError with the known ids otherwise."""
    if agent_id in RULE_AGENTS:
        return RULE_AGENTS[agent_id]
    if agent_id in GRADED_AGENTS:
        return GRADED_AGENTS[agent_id]
    if GRADED_ID.match(agent_id):
        return graded_spec(agent_id, "graded")
    raise KeyError(f"unknown rule agent {agent_id!r}; known: {', '.join(RULE_AGENTS)}, {', '.join(GRADED_AGENTS)}")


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
