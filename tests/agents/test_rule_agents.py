"""Rule-based partners: bit decoding, no cheating, determinism, legality, hint conventions, scores, pool structure."""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.agents import rule_policies as rp
from lh_bench.agents import rule_view as rv
from lh_bench.agents.rule_games import (
    cp_structure,
    cross_play_means,
    play_rule_matrix,
    play_rule_pair,
    self_play_means,
    standard_games,
)
from lh_bench.agents.rule_policies import NUM_PARAMS, NUM_STYLE_PARAMS, rule_act
from lh_bench.agents.rule_policy import RuleBasedPolicy
from lh_bench.agents.rule_pool import (
    FAMILIES,
    GRADED_AGENTS,
    GRADED_FAMILIES,
    ID_PATTERN,
    PROPOSED_POOL,
    RULE_AGENTS,
    WR_FAMILY,
    RuleAgentSpec,
    get_rule_agent,
    graded_readings,
    ring_base,
)
from lh_bench.harness.protocol import GreedyPolicy, Policy
from lh_bench.suite import GameConfig, HanabiEngine
from lh_bench.suite.encode_hle import encode_hle_game
from lh_bench.suite.state import copy_state

CFG = GameConfig()
SPECS = list(RULE_AGENTS.values())
GRADED = list(GRADED_AGENTS.values())


# ------------------------------------------------------------------------------------------------ helpers
def run_engine_games(id0: str, id1: str, seed: int, batch: int, record=None):
    """Play ``batch`` games (deals seed, seed+1, ...) with the protocol wrappers in a Python loop over the engine.

    ``record(engine, obs, legal, actions)`` is called before every step. Returns the final scores int[batch].
    """
    eng = HanabiEngine(CFG, batch)
    eng.reset(seed)
    pols = [RuleBasedPolicy(id0), RuleBasedPolicy(id1)]
    for p in pols:
        p.reset(batch, seed)
    first = np.ones(batch, dtype=bool)
    while not eng.done.all():
        obs = eng.encode_hle().copy()
        legal = eng.legal_mask().copy()
        acts = np.stack([pols[p].act(obs[:, p], legal[:, p], first) for p in range(2)], axis=1)
        if record is not None:
            record(eng, obs, legal, acts)
        eng.step(acts)
        first[:] = False
    return eng.score.astype(np.int64)


def sample_states(n_games: int = 8, seed: int = 100, every: int = 9):
    """Mid-game states (snapshot, game index) from mixed agent pairs, early to late game (deck empty too)."""
    states = []
    pairs = [("piers", "col-new-03"), ("rank-old-02", "rank-old-05"), ("outer", "pos-col-01"), ("mix-corn-04", "iggi")]
    # graded agents of distant ring families: misreads, lost lives and the trust fallback (-t2) happen here
    pairs += [(GRADED[1].id, GRADED[37].id), (GRADED[40].id, GRADED[5].id)]

    for k, (a, b) in enumerate(pairs):

        def rec(eng, obs, legal, acts, out=states):
            for g in range(eng.batch):
                if not eng.done[g] and int(eng.state.moves[g]) % every == 3:
                    out.append((eng.snapshot(), g))

        run_engine_games(a, b, seed + 1000 * k, n_games, rec)
    return states


def plausible_ids(s, g, p, j):
    cp, rp = int(s.col_plaus[g, p, j]), int(s.rank_plaus[g, p, j])
    return {c * 5 + r for c in range(5) for r in range(5) if (cp >> c) & 1 and (rp >> r) & 1}


def consistent_swap(s, g, seat, rng) -> bool:
    """Replace seat's own cards (in place) by others its knowledge allows, taken from the undealt deck or swapped
    within the hand, so that card counts stay right. Returns whether any card changed."""
    before = s.hand[g, seat].copy()
    n = int(s.hand_len[g, seat])
    for j in rng.permutation(n):
        ok = plausible_ids(s, g, seat, j)
        here = int(s.hand[g, seat, j])
        options = [
            ("deck", k) for k in range(int(s.deck_pos[g]), 50) if int(s.deck[g, k]) in ok and s.deck[g, k] != here
        ]
        options += [
            ("hand", i)
            for i in range(n)
            if i != j
            and int(s.hand[g, seat, i]) in ok
            and here in plausible_ids(s, g, seat, i)
            and s.hand[g, seat, i] != here
        ]
        if not options:
            continue
        kind, k = options[rng.integers(len(options))]
        if kind == "deck":
            s.hand[g, seat, j], s.deck[g, k] = s.deck[g, k], here
        else:
            s.hand[g, seat, j], s.hand[g, seat, k] = s.hand[g, seat, k], here
    return not np.array_equal(before, s.hand[g, seat])


def encode(s, g, seat):
    out = np.empty(CFG.hle_dim, dtype=np.uint8)
    encode_hle_game(s, g, seat, CFG.kernel_args(), out)
    return out


def legal_row(s, g, seat):
    eng = HanabiEngine(CFG, s.deck.shape[0])
    eng.restore(s)
    return eng.legal_mask()[g, seat].copy()


# ------------------------------------------------------------------------------------------------ registry
def test_registry_ids_families_and_params():
    assert len(RULE_AGENTS) >= 60
    assert len(FAMILIES) >= 8
    assert list(RULE_AGENTS) == [s.id for s in SPECS]
    for aid, s in RULE_AGENTS.items():
        assert ID_PATTERN.match(aid) and s.id == aid
        assert len(s.params) in (0, NUM_STYLE_PARAMS)
        assert s.params_array().shape == (NUM_PARAMS,)
    for wr in ("legal-random", "internal", "outer", "iggi", "piers", "van-den-bergh", "flawed"):
        assert get_rule_agent(wr).family == WR_FAMILY
    # a family shares one convention code; members differ in parameters only
    for fam in FAMILIES:
        members = [s for s in SPECS if s.family == fam]
        if fam != WR_FAMILY:
            assert len({s.code for s in members}) == 1
            assert len({s.params for s in members}) == len(members)
    with pytest.raises(KeyError, match="unknown rule agent"):
        get_rule_agent("no-such-agent")


# ------------------------------------------------------------------------------------------------ decoding
def test_decode_view_matches_the_state():
    """Every decoded quantity equals the one read directly from the engine state (relative to the observer)."""
    states = sample_states(n_games=4, every=5)
    assert len(states) > 30
    w = np.empty(rv.VIEW_LEN, dtype=np.int64)
    for s, g in states:
        for seat in range(2):
            other = 1 - seat
            rv.decode_view(encode(s, g, seat), w)
            assert w[rv.INFO] == s.info[g] and w[rv.LIFE] == s.life[g]
            assert w[rv.DECK] == 50 - s.deck_pos[g]
            assert list(w[rv.FW : rv.FW + 5]) == list(s.fireworks[g])
            assert list(w[rv.DISC : rv.DISC + 25]) == list(s.discards[g])
            assert w[rv.MY_LEN] == s.hand_len[g, seat] and w[rv.PA_LEN] == s.hand_len[g, other]
            for j in range(5):
                assert w[rv.PA_CARD + j] == s.hand[g, other, j]
                for who, base in ((seat, rv.MY_PLAUS), (other, rv.PA_PLAUS)):
                    want = sum(1 << k for k in plausible_ids(s, g, who, j)) if j < s.hand_len[g, who] else 0
                    assert w[base + j] == want
                assert w[rv.MY_CH + j] == s.col_hint[g, seat, j] and w[rv.MY_RH + j] == s.rank_hint[g, seat, j]
                assert w[rv.PA_CH + j] == s.col_hint[g, other, j] and w[rv.PA_RH + j] == s.rank_hint[g, other, j]
            # unseen copies: full deck minus discards, fireworks and partner's hand (an independent count)
            unseen = np.array([3, 2, 2, 2, 1] * 5) - s.discards[g]
            for c in range(5):
                unseen[c * 5 : c * 5 + s.fireworks[g, c]] -= 1
            for j in range(s.hand_len[g, other]):
                unseen[s.hand[g, other, j]] -= 1
            assert list(w[rv.UNSEEN : rv.UNSEEN + 25]) == list(unseen)
            if s.la_player[g] >= 0:
                assert w[rv.LA_ACTOR] == (0 if s.la_player[g] == seat else 1)
                assert w[rv.LA_TYPE] == s.la_type[g]
                if s.la_type[g] >= 2:
                    target = (s.la_player[g] + s.la_target[g]) % 2
                    assert w[rv.LA_TARGET] == (0 if target == seat else 1)
                    assert w[rv.LA_VALUE] == (s.la_color[g] if s.la_type[g] == 2 else s.la_rank[g])
                    assert w[rv.LA_REVEAL] == s.la_reveal[g]
                else:
                    assert w[rv.LA_INDEX] == s.la_index[g] and w[rv.LA_CARD] == s.la_card[g]
                    assert w[rv.LA_SCORED] == s.la_scored[g]


def test_playable_dead_critical_sets():
    """Card-set logic on a hand-made public state."""
    w = np.zeros(rv.VIEW_LEN, dtype=np.int64)
    obs = np.zeros(CFG.hle_dim, dtype=np.uint8)
    # fireworks R=2 (R1, R2 played); both Y2 discarded; one G3 discarded
    obs[167 + 1] = 1  # red firework shows R2
    obs[203 + 10 * 1 + 3 : 203 + 10 * 1 + 5] = 1  # both Y2 (colour 1, rank index 1) discarded
    obs[203 + 10 * 2 + 5] = 1  # one G3 discarded
    rv.decode_view(obs, w)
    ids = lambda m: {k for k in range(25) if (m >> k) & 1}  # noqa: E731
    assert ids(w[rv.PLAYABLE]) == {2, 5, 10, 15, 20}  # R3 and every other 1
    assert ids(w[rv.DEAD]) == {0, 1, 6, 7, 8, 9}  # R1, R2 played; Y2 gone so Y2..Y5 dead
    assert {4, 14, 19, 24, 12} <= ids(w[rv.CRITICAL])  # the 5s and the last G3
    assert 9 not in ids(w[rv.CRITICAL])  # Y5 is dead, not critical


# ------------------------------------------------------------------------------------------------ no cheating
def test_no_cheating_actions_ignore_own_hidden_cards():
    """For every agent: swapping its own hidden cards for others consistent with its knowledge changes neither its
    observation nor its action (same RNG state)."""
    rng = np.random.default_rng(7)
    states = sample_states()
    checked = 0
    for s, g in states:
        seat = int(s.cur[g])
        alt = copy_state(s)
        if not consistent_swap(alt, g, seat, rng):
            continue
        assert not np.array_equal(alt.hand[g, seat], s.hand[g, seat])
        obs, obs_alt = encode(s, g, seat), encode(alt, g, seat)
        assert np.array_equal(obs, obs_alt)
        assert not np.array_equal(encode(s, g, 1 - seat), encode(alt, g, 1 - seat))  # partner does see the change
        legal, legal_alt = legal_row(s, g, seat), legal_row(alt, g, seat)
        assert np.array_equal(legal, legal_alt)
        for spec in SPECS + GRADED:
            r1 = np.array([12345 + checked], dtype=np.uint64)
            r2 = r1.copy()
            a1 = rule_act(spec.code, spec.params_array(), obs, legal, r1)
            a2 = rule_act(spec.code, spec.params_array(), obs_alt, legal_alt, r2)
            assert a1 == a2 and r1[0] == r2[0], spec.id
        checked += 1
    assert checked >= 40


# ------------------------------------------------------------------------------------------------ determinism
def test_games_are_deterministic_and_independent_of_batching():
    ids = ["internal", "outer", "col-new-02", "pos-rank-04", "legal-random"]
    specs = [get_rule_agent(i) for i in ids]
    seeds, seat = standard_games(16, seed=5)
    pairs = np.array([[0, 1], [2, 3], [1, 4], [0, 0]])
    m1 = play_rule_matrix(specs, pairs, seeds, seat)
    m2 = play_rule_matrix(specs, pairs, seeds, seat)
    assert np.array_equal(m1, m2)
    for k, (a, b) in enumerate(pairs):
        assert np.array_equal(play_rule_pair(specs[a], specs[b], seeds, seat), m1[k])
    # games depend on (agents, seed, seat) only: a reversed seed order gives the reversed scores
    rev = play_rule_matrix(specs, pairs, seeds[::-1].copy(), seat[::-1].copy())
    assert np.array_equal(rev, m1[:, ::-1])
    # swapping the agents and flipping every seat is the same set of games
    swapped = play_rule_pair(specs[1], specs[0], seeds, 1 - seat)
    assert np.array_equal(swapped, m1[0])
    # a different seed gives different deals
    other = play_rule_pair(specs[0], specs[1], seeds + 1000, seat)
    assert not np.array_equal(other, m1[0])


def test_bad_inputs_are_rejected():
    a = get_rule_agent("iggi")
    seeds, seat = standard_games(4)
    with pytest.raises(ValueError, match="unknown code"):
        play_rule_pair(a, RuleAgentSpec("x", "y", 9, (), ""), seeds, seat)
    with pytest.raises(ValueError, match="2 players"):
        play_rule_pair(a, a, seeds, seat, GameConfig(players=3))
    with pytest.raises(ValueError, match="seat_a"):
        play_rule_pair(a, a, seeds, np.full(4, 2))
    with pytest.raises(ValueError, match="pair indices"):
        play_rule_matrix([a], [[0, 1]], seeds, seat)


# ------------------------------------------------------------------------------------------------ legality
def test_no_illegal_move_in_many_games():
    """Every agent with every agent (a few games per pair) and long self-play: the loops raise on an illegal move.
    Also under truncation and keep-on-bomb scoring, which the agents cannot see."""
    cp = cross_play_means(SPECS, 3, seed=11)
    assert np.isfinite(cp).all()
    sp = self_play_means(SPECS, 60, seed=77)
    assert (sp >= 0).all()
    seeds, seat = standard_games(40, seed=3)
    pairs = np.array([[i, (i * 7 + 3) % len(SPECS)] for i in range(len(SPECS))])
    for cfg in (GameConfig(max_moves=45), GameConfig(bomb_score="keep")):
        scores = play_rule_matrix(SPECS, pairs, seeds, seat, cfg)
        assert scores.min() >= 0 and scores.max() <= 25


def test_only_noop_legal_gives_noop():
    legal = np.zeros(CFG.num_actions, dtype=np.uint8)
    legal[CFG.noop] = 1
    obs = np.zeros(CFG.hle_dim, dtype=np.uint8)
    for spec in SPECS + GRADED:
        assert rule_act(spec.code, spec.params_array(), obs, legal, np.ones(1, np.uint64)) == CFG.noop


# ------------------------------------------------------------------------------------------------ conventions
# how each convention family reads a colour and a rank hint (docs/rule_agents.md), re-stated independently
READINGS = {
    "col-new": ("newest", None),
    "col-old": ("oldest", None),
    "rank-new": (None, "newest"),
    "rank-old": (None, "oldest"),
    "mix-cnro": ("newest", "oldest"),
    "mix-corn": ("oldest", "newest"),
    "pos-col": ("slot", None),
    "pos-rank": (None, "slot"),
}


def focus_of(reading, reveal: int, value: int, hand_len: int):
    touched = [j for j in range(hand_len) if (reveal >> j) & 1]
    if reading == "newest":
        return touched[-1]
    if reading == "oldest":
        return touched[0]
    if reading == "slot":
        return value if value < hand_len else None
    return None


def test_families_cover_the_readings():
    assert set(READINGS) | {WR_FAMILY} == set(FAMILIES)


@pytest.mark.parametrize("family", sorted(READINGS))
def test_receiver_plays_the_focus_of_a_hint(family):
    """Seat 0 opens with a hint touching two or more of seat 1's cards. A member of the family then plays exactly
    the card its convention names whenever that card may be playable given its knowledge; a colour hint the family
    reads as information makes it play none of the touched cards (each is only 30% likely to be a 1)."""
    spec = get_rule_agent(f"{family}-01")
    col_read, rank_read = READINGS[family]
    checked = {True: 0, False: 0}
    for seed in range(80):
        eng = HanabiEngine(CFG, 1)
        eng.reset(seed)
        hand = eng.state.hand[0, 1, :5].copy()
        for is_color in (True, False):
            vals = hand // 5 if is_color else hand % 5
            value = int(np.bincount(vals, minlength=5).argmax()) if is_color else 0  # rank hints: the 1s
            reveal = sum(1 << j for j in range(5) if vals[j] == value)
            if bin(reveal).count("1") < 2:
                continue
            reading = col_read if is_color else rank_read
            if reading is None and not is_color:
                continue  # touched 1s are surely playable, so any family plays one
            eng.reset(seed)
            eng.step_current(np.array([(10 if is_color else 15) + value]))
            obs = eng.encode_hle_seat(0, 1)
            legal = eng.legal_mask()[0, 1].copy()
            act = rule_act(spec.code, spec.params_array(), obs, legal, np.ones(1, np.uint64))
            want = focus_of(reading, reveal, value, 5)
            if reading is None:
                assert not (5 <= act < 10 and (reveal >> (act - 5)) & 1), (family, seed)
            else:
                touched = (reveal >> want) & 1
                # the focus may be a 1 unless the hint says it is not one (an untouched slot after a "1" hint)
                if not is_color and not touched:
                    continue
                assert act == 5 + want, (family, seed, is_color, act)
            checked[is_color] += 1
    assert checked[True] >= 10
    assert checked[False] >= (10 if rank_read is not None else 0)


@pytest.mark.parametrize("family", sorted(READINGS))
def test_hinter_points_only_at_playable_cards(family):
    """In self-play, every hint the family reads as "play" names a playable card, or a card partner's knowledge
    after the hint shows cannot be playable (a harmless save/stall hint)."""
    col_read, rank_read = READINGS[family]
    stats = {"play": 0, "harmless": 0}

    def rec(eng, obs, legal, acts):
        s = eng.state
        for g in range(eng.batch):
            if s.status[g] != 0:
                continue
            cur = int(s.cur[g])
            a = int(acts[g, cur])
            if a < 10:
                continue
            is_color = a < 15
            value = a - 10 if is_color else a - 15
            target = 1 - cur
            n = int(s.hand_len[g, target])
            cards = s.hand[g, target, :n]
            reveal = sum(1 << j for j in range(n) if (cards[j] // 5 if is_color else cards[j] % 5) == value)
            f = focus_of(col_read if is_color else rank_read, reveal, value, n)
            if f is None:
                continue
            card = int(cards[f])
            if card % 5 == s.fireworks[g, card // 5]:
                stats["play"] += 1
                continue
            # partner's knowledge of the focus after the hint, restricted to ids with a copy not yet discarded/played
            ids = plausible_ids(s, g, target, f)
            ids = {k for k in ids if (k // 5 == value if is_color else k % 5 == value) == bool((reveal >> f) & 1)}
            alive = {k for k in ids if k % 5 >= s.fireworks[g, k // 5] and s.discards[g, k] < (3, 2, 2, 2, 1)[k % 5]}
            assert not any(k % 5 == s.fireworks[g, k // 5] for k in alive), (family, g, a)
            stats["harmless"] += 1

    member = f"{family}-0{1 + len(family) % 7}"
    run_engine_games(member, member, 500, 24, rec)
    assert stats["play"] >= 100


# ------------------------------------------------------------------------------------------------ protocol
@pytest.mark.parametrize(
    "ids", [("internal", "outer"), ("piers", "col-new-03"), ("legal-random", "iggi"), ("pos-rank-06", "van-den-bergh")]
)
def test_protocol_wrapper_matches_play_rule_pair(ids):
    """The wrapper driven by a Python loop over the engine gives exactly play_rule_pair's scores, both seatings."""
    assert isinstance(RuleBasedPolicy(ids[0]), Policy)
    seed, batch = 40, 24
    seeds = np.arange(seed, seed + batch, dtype=np.uint64)
    a, b = get_rule_agent(ids[0]), get_rule_agent(ids[1])
    direct_a0 = play_rule_pair(a, b, seeds, np.zeros(batch, np.int8))
    direct_a1 = play_rule_pair(a, b, seeds, np.ones(batch, np.int8))
    assert np.array_equal(run_engine_games(ids[0], ids[1], seed, batch), direct_a0)
    assert np.array_equal(run_engine_games(ids[1], ids[0], seed, batch), direct_a1)


def test_protocol_wrapper_returns_noop_off_turn_and_checks_shapes():
    pol = RuleBasedPolicy("piers")
    pol.reset(3, 0)
    eng = HanabiEngine(CFG, 3)
    eng.reset(0)
    obs, legal = eng.encode_hle(), eng.legal_mask()
    out = pol.act(obs[:, 1], legal[:, 1], np.ones(3, bool))
    assert out.dtype == np.int64 and (out == CFG.noop).all()
    assert isinstance(pol, GreedyPolicy)
    on_turn = RuleBasedPolicy("piers")
    on_turn.reset(3, 0)
    moves = on_turn.act(obs[:, 0], legal[:, 0], np.ones(3, bool))
    assert np.array_equal(on_turn.greedy_action(), moves) and (legal[np.arange(3), 0, moves] == 1).all()
    with pytest.raises(ValueError, match="expected obs"):
        pol.act(obs[:2, 0], legal[:2, 0], np.ones(2, bool))


# ------------------------------------------------------------------------------------------------ scores
# Walton-Rivers agents, 2-player self-play with bomb score 0: the HLE port of these rule lists measures
# (docs/rules-and-encodings.md) Internal 10.15, Outer 13.91, IGGI 15.72, Van den Bergh 16.04, Piers 17.07 (s.e. <=
# 0.15), Legal Random and Flawed 0.00 (every game bombs out). Our rules are re-implemented from the rule descriptions,
# not ported: the port's notes say its OsawaDiscard differs from the Java one and its TellMostInformation never fires,
# and the inference of our PlaySafe/PlayProbablySafe counts visible copies. So we accept the port's figure +- 2.5
# points (about 15%), plus the orderings the rule lists imply: random-attribute hints (Internal) waste more hints than
# hinting unknown attributes (Outer), which wastes more than IGGI/Piers' targeted "useful card" hints.
WR_BANDS = {"internal": 10.15, "outer": 13.91, "iggi": 15.72, "van-den-bergh-port": 16.04, "piers": 17.07}


def test_walton_rivers_self_play_bands():
    ids = ["legal-random", "flawed", "internal", "outer", "iggi", "piers", "van-den-bergh", "van-den-bergh-port"]
    specs = [get_rule_agent(i) for i in ids]
    seeds, seat = standard_games(400, seed=1)
    scores, status = play_rule_matrix(specs, np.stack([np.arange(len(ids))] * 2, 1), seeds, seat, return_status=True)
    sp = dict(zip(ids, scores.mean(axis=1)))
    bombs = dict(zip(ids, (status == 1).mean(axis=1)))
    assert sp["legal-random"] < 0.5 and sp["flawed"] < 0.5
    assert bombs["legal-random"] == 1.0 and bombs["flawed"] == 1.0  # the port: 100% bomb-outs
    assert bombs["internal"] == bombs["outer"] == 0.0  # only certain plays: the port has no bomb-out either
    for aid, port in WR_BANDS.items():
        assert abs(sp[aid] - port) <= 2.5, (aid, sp[aid], port)
    assert 12.0 <= sp["van-den-bergh"] <= 18.5
    assert sp["internal"] < sp["outer"] < min(sp["iggi"], sp["piers"])


def test_pool_structure_families_and_cross_play():
    """>= 60 agents in >= 8 families; most self-play >= 12; mean inter-family CP <= 70% of mean SP; intra-family CP
    above inter-family CP overall and for each convention family (measured on 12 games per pair)."""
    n_games = 12
    m = cross_play_means(SPECS, n_games, seed=2024)
    fams = [s.family for s in SPECS]
    res = cp_structure(m, fams)
    sp = self_play_means(SPECS, 100, seed=9)
    assert len(SPECS) >= 60 and len(set(fams)) >= 8
    assert (sp >= 12).mean() >= 0.75
    assert res["inter_cp"] <= 0.7 * res["self_play"]
    assert res["intra_cp"] > res["inter_cp"] + 3
    fam = np.array(fams)
    for f in READINGS:
        inside = fam == f
        intra = m[np.ix_(inside, inside)][~np.eye(inside.sum(), dtype=bool)].mean()
        inter = m[np.ix_(inside, ~inside)].mean()
        assert intra > inter + 3, (f, intra, inter)


# ------------------------------------------------------------------------------------------------ command line
def test_cli_selfplay_and_errors(capsys):
    from lh_bench.cli import main

    assert main(["rule-agents", "selfplay", "--ids", "iggi", "outer", "--games", "20", "--json"]) == 0
    import json

    res = json.loads(capsys.readouterr().out)
    by_id = {r["id"]: r for r in res["agents"]}
    want = self_play_means([get_rule_agent("outer"), get_rule_agent("iggi")], 20)
    assert by_id["outer"]["mean"] == pytest.approx(want[0]) and by_id["iggi"]["mean"] == pytest.approx(want[1])
    assert main(["rule-agents", "selfplay", "--ids", "nobody"]) == 2
    assert "unknown rule agent nobody" in capsys.readouterr().err
    assert main(["rule-agents", "crossplay", "--pool", "v1", "--family", "pos-col", "--games", "2"]) == 0
    assert "inter-family CP" in capsys.readouterr().out


# ------------------------------------------------------------------------------------------------ graded agents
# Graded agents (code 20) read each hint value by its own convention (agents/rule_pool.py, GRADED_ID); the ring
# families sit 2 readings apart (docs/rule_agents.md, "Graded conventions").
def plain_member(k: int, style: int = 3) -> str:
    """Id of the plain member (no flags, no dialect) with ``style`` of ring family ``k``."""
    b = ring_base(k)
    chop = "n" if (k + style - 1) % 2 else "o"
    return f"gr-{b[:5]}-{b[5:]}-c{chop}-s{style}"


def test_graded_registry_and_ids():
    assert len(GRADED_AGENTS) == 70 and len(GRADED_FAMILIES) == 10
    assert not set(GRADED_AGENTS) & set(RULE_AGENTS)  # the shipped pool (manifest) is unchanged
    assert len(PROPOSED_POOL) == len(set(PROPOSED_POOL)) == 75
    for aid, s in GRADED_AGENTS.items():
        assert ID_PATTERN.match(aid) and s.id == aid and s.code == rp.CODE_GRADED
        assert len(s.params) == NUM_PARAMS and get_rule_agent(aid) is s
        # the family is the base the member was generated from: at most one reading differs
        base = s.family.removeprefix("grade-").replace("-", "")
        assert sum(x != y for x, y in zip(graded_readings(aid)[:10], base)) <= 1, aid
    for k in range(10):  # neighbouring ring families differ in 2 readings, opposite ones in all 10
        assert sum(x != y for x, y in zip(ring_base(k), ring_base((k + 1) % 10))) == 2
        assert sum(x != y for x, y in zip(ring_base(k), ring_base((k + 5) % 10))) == 10
    # any id of the grammar is an agent; the params encode it
    s = get_rule_agent("gr-nioon-ooinn-cn-s9-t2-k")
    p = s.params_array()
    assert list(p[rp.G_COL_READ : rp.G_COL_READ + 5]) == [rp.READ_NEWEST, rp.READ_INFO, 2, 2, 1]
    assert list(p[rp.G_RANK_READ : rp.G_RANK_READ + 5]) == [2, 2, rp.READ_INFO, 1, 1]
    assert p[rp.G_CHOP] == rp.CHOP_NEWEST and p[rp.P_TYPE] == 2 and p[rp.G_TRUST_LIVES] == 2
    assert p[rp.G_CAREFUL] == 1 and p[rp.G_ROBUST] == 0 and p[rp.G_GUARD] > 1 and p[rp.G_FALLBACK] == 0
    p = get_rule_agent("gr-nnnnn-ooooo-co-s1-t3-f-r").params_array()
    assert p[rp.G_TRUST_LIVES] == 3 and p[rp.G_FALLBACK] == 1 and p[rp.G_ROBUST] == 1 and p[rp.G_CAREFUL] == 0
    assert get_rule_agent("gr-nnnnn-ooooo-co-s1").params_array()[rp.G_TRUST_LIVES] == 1
    for bad in ("gr-nnnnn-ooooo-cx-s1", "gr-nnnn-ooooo-co-s1", "gr-nnnnn-ooooo-co-s1-t4", "gr-nnnnn-ooooo-co-s0"):
        with pytest.raises(KeyError):
            get_rule_agent(bad)


@pytest.mark.parametrize(
    "graded, legacy",
    [
        ("gr-nnnnn-ooooo-co-s3", "mix-cnro-03"),
        ("gr-ooooo-nnnnn-cn-s5", "mix-corn-05"),
        ("gr-nnnnn-iiiii-co-s1", "col-new-01"),
        ("gr-iiiii-ooooo-cn-s6", "rank-old-06"),
        ("gr-iiiii-nnnnn-co-s7", "rank-new-07"),
    ],
)
def test_graded_agent_with_uniform_readings_is_the_convention_agent(graded, legacy):
    """A graded agent without flags whose readings are uniform per hint type plays move for move like the
    convention agent of codes 10-17 with that convention and style: same scores and game lengths in self-play
    and with third agents over the same deals."""
    g, c = get_rule_agent(graded), get_rule_agent(legacy)
    others = [get_rule_agent(i) for i in ("piers", "rank-old-02", "col-old-04")]
    specs = [g, c] + others
    pairs = [[0, 0], [1, 1]] + [[0, k] for k in range(2, 5)] + [[1, k] for k in range(2, 5)]
    seeds, seat = standard_games(120, seed=31)
    scores, moves = play_rule_matrix(specs, pairs, seeds, seat, return_moves=True)
    assert np.array_equal(scores[0], scores[1]) and np.array_equal(moves[0], moves[1])
    assert np.array_equal(scores[2:5], scores[5:8]) and np.array_equal(moves[2:5], moves[5:8])


def test_graded_games_are_legal_and_deterministic():
    """Every graded agent with every other (a few games per pair), under truncation and keep-on-bomb too, and
    results independent of batching: the loops raise on an illegal move."""
    cp = cross_play_means(GRADED, 2, seed=12)
    assert np.isfinite(cp).all()
    seeds, seat = standard_games(30, seed=4)
    pairs = np.array([[i, (i * 11 + 5) % len(GRADED)] for i in range(len(GRADED))])
    for cfg in (GameConfig(max_moves=45), GameConfig(bomb_score="keep")):
        scores = play_rule_matrix(GRADED, pairs, seeds, seat, cfg)
        assert scores.min() >= 0 and scores.max() <= 25
    m1 = play_rule_matrix(GRADED, pairs[:6], seeds, seat)
    m2 = np.stack([play_rule_pair(GRADED[a], GRADED[b], seeds, seat) for a, b in pairs[:6]])
    assert np.array_equal(m1, m2)
    rev = play_rule_matrix(GRADED, pairs[:6], seeds[::-1].copy(), seat[::-1].copy())
    assert np.array_equal(rev, m1[:, ::-1])


def test_graded_protocol_wrapper_matches_play_rule_pair():
    a, b = GRADED[2].id, GRADED[45].id
    seeds = np.arange(60, 84, dtype=np.uint64)
    direct = play_rule_pair(get_rule_agent(a), get_rule_agent(b), seeds, np.zeros(24, np.int8))
    assert np.array_equal(run_engine_games(a, b, 60, 24), direct)


def graded_focus(aid: str, is_color: bool, value: int, reveal: int, hand_len: int):
    letter = graded_readings(aid)[(0 if is_color else 5) + value]
    return focus_of({"n": "newest", "o": "oldest", "i": None}[letter], reveal, value, hand_len)


@pytest.mark.parametrize("aid", ["gr-ooonn-nnnoo-cn-s1", "gr-noooo-oinnn-co-s7-r", "gr-oonnn-nnnoo-cn-s4-r-k"])
def test_graded_hinter_points_only_at_playable_cards(aid):
    """In self-play, every hint the agent reads as "play" (its reading of that very colour or rank) names a
    playable card, or a card partner's knowledge after the hint shows cannot be playable."""
    stats = {"play": 0, "harmless": 0}

    def rec(eng, obs, legal, acts):
        s = eng.state
        for g in range(eng.batch):
            if s.status[g] != 0:
                continue
            cur = int(s.cur[g])
            a = int(acts[g, cur])
            if a < 10:
                continue
            is_color = a < 15
            value = a - 10 if is_color else a - 15
            target = 1 - cur
            n = int(s.hand_len[g, target])
            cards = s.hand[g, target, :n]
            reveal = sum(1 << j for j in range(n) if (cards[j] // 5 if is_color else cards[j] % 5) == value)
            f = graded_focus(aid, is_color, value, reveal, n)
            if f is None:
                continue
            card = int(cards[f])
            if card % 5 == s.fireworks[g, card // 5]:
                stats["play"] += 1
                continue
            ids = plausible_ids(s, g, target, f)
            ids = {k for k in ids if (k // 5 == value if is_color else k % 5 == value) == bool((reveal >> f) & 1)}
            alive = {k for k in ids if k % 5 >= s.fireworks[g, k // 5] and s.discards[g, k] < (3, 2, 2, 2, 1)[k % 5]}
            assert not any(k % 5 == s.fireworks[g, k // 5] for k in alive), (aid, g, a)
            stats["harmless"] += 1

    run_engine_games(aid, aid, 700, 24, rec)
    assert stats["play"] >= 100


def test_graded_receiver_plays_the_focus_of_its_reading():
    """Seat 0 opens with a colour hint touching two or more of seat 1's cards; a graded agent plays the newest or
    the oldest touched card as its reading of that colour says, and none of them if it reads it as information."""
    aid = "gr-noino-ooooo-co-s1"  # R newest, Y oldest, G information, W newest, B oldest
    spec = get_rule_agent(aid)
    checked = {"n": 0, "o": 0, "i": 0}
    for seed in range(150):
        eng = HanabiEngine(CFG, 1)
        eng.reset(seed)
        hand = eng.state.hand[0, 1, :5].copy()
        vals = hand // 5
        value = int(np.bincount(vals, minlength=5).argmax())
        reveal = sum(1 << j for j in range(5) if vals[j] == value)
        if bin(reveal).count("1") < 2:
            continue
        eng.step_current(np.array([10 + value]))
        obs = eng.encode_hle_seat(0, 1)
        legal = eng.legal_mask()[0, 1].copy()
        act = rule_act(spec.code, spec.params_array(), obs, legal, np.ones(1, np.uint64))
        letter = graded_readings(aid)[value]
        want = graded_focus(aid, True, value, reveal, 5)
        if letter == "i":
            assert not (5 <= act < 10 and (reveal >> (act - 5)) & 1), (seed, act)
        else:
            assert act == 5 + want, (seed, letter, act)
        checked[letter] += 1
    assert min(checked.values()) >= 5, checked


def test_graded_self_play_bands():
    """Every graded agent is competent in self-play (>= 17 over 100 games; 19.4-22.4 on the 500 deals of
    experiments/proposed_cp.csv), and the proposed pool's Walton-Rivers agents score >= 13 (Outer and Van den Bergh
    are its weakest, 14.4-14.6)."""
    sp = self_play_means(GRADED, 100, seed=9)
    assert sp.min() >= 17.0, GRADED[int(sp.argmin())].id
    assert sp.mean() >= 20.0
    wr = self_play_means([get_rule_agent(i) for i in PROPOSED_POOL if not i.startswith("gr-")], 100, seed=9)
    assert wr.min() >= 13.0


def test_graded_cross_play_falls_with_the_number_of_differing_readings():
    """The graded property on a small sample: a plain member of ring family 0 with plain members of families
    0..5 (d = 0, 2, ..., 10 differing readings) scores less and less; two strict-trust agents (-t2) of opposite
    families never bomb out (a misread hint at 1 life costs tempo, not the game) and keep a partial score;
    d = 2 with a flagged partner stays >= 17."""
    ids = [plain_member(0)] + [plain_member(k, 1) for k in range(6)]
    ids += ["gr-ooooo-nnnnn-co-s5-t2", "gr-nnnnn-ooooo-co-s2-t2", "gr-onnnn-noooo-cn-s6-t2-r"]
    specs = [get_rule_agent(i) for i in ids]
    seeds, seat = standard_games(150, seed=123)
    pairs = [[0, k] for k in range(1, 7)] + [[8, 7], [0, 9]]
    scores, status = play_rule_matrix(specs, pairs, seeds, seat, return_status=True)
    m = scores.mean(axis=1)
    cp_by_d, cp_t2_far, cp_flag_near = m[:6], m[6], m[7]
    assert (status[6] == 1).mean() <= 0.01 and (status[5] == 1).mean() >= 0.5  # 1 = out of life tokens
    d = [sum(x != y for x, y in zip(graded_readings(ids[0])[:10], graded_readings(i)[:10])) for i in ids[1:7]]
    assert d == [0, 2, 4, 6, 8, 10]
    assert cp_by_d[0] >= 20.0 and cp_by_d[1] >= 15.0 and cp_by_d[5] <= 6.0, cp_by_d
    assert np.all(np.diff(cp_by_d) < -0.5), cp_by_d  # strictly falling, by more than the noise
    assert sum(5 <= x < 15 for x in cp_by_d) >= 2, cp_by_d  # intermediate values, not a cliff
    assert cp_t2_far >= cp_by_d[5] + 5.0, (cp_t2_far, cp_by_d[5])
    assert cp_flag_near >= 17.0, cp_flag_near


def test_cli_graded_and_proposed_pools(capsys):
    import json

    from lh_bench.cli import main

    assert main(["rule-agents", "list", "--pool", "proposed"]) == 0
    out = capsys.readouterr().out
    assert all(i in out for i in PROPOSED_POOL)
    args = ["rule-agents", "selfplay", "--pool", "graded", "--family", "grade-nnnnn-ooooo", "--games", "4", "--json"]
    assert main(args) == 0
    res = json.loads(capsys.readouterr().out)
    family = [i for i, s in GRADED_AGENTS.items() if s.family == "grade-nnnnn-ooooo"]
    assert [r["id"] for r in res["agents"]] == family and len(family) == 7
    assert main(["rule-agents", "selfplay", "--pool", "graded", "--ids", "iggi"]) == 2  # not in the graded pool
    assert "unknown rule agent iggi" in capsys.readouterr().err
