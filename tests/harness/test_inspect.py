"""``lh-bench inspect``: fingerprints that tell convention families apart, and consistency with evaluation."""

import json

import numpy as np
import pytest

from lh_bench.cli import main
from lh_bench.harness.evaluate import eval_deals, evaluate_pair
from lh_bench.harness.inspect_agent import fingerprint_markdown, inspect_agent, response_distance, write_report
from lh_bench.harness.pool import load_agent

GAMES = 300


@pytest.fixture(scope="module")
def prints():
    return {a: inspect_agent(a, games=GAMES, seed=1) for a in ("col-new-01", "col-old-01", "rank-new-01")}


def test_fingerprints_follow_the_family_conventions(prints):
    """Predictions from the families' definitions (agents/rule_pool.py), not from measured numbers:
    col-* families play on colour hints and rank-new on rank hints, so each hints mostly in its play-hint type;
    *-new plays the newest touched card and *-old the oldest; col-new's chop is the oldest unhinted card and
    col-old's the newest, so their discards sit at opposite ends of the hand."""
    cn, co, rn = (prints[a]["fingerprint"] for a in ("col-new-01", "col-old-01", "rank-new-01"))
    assert cn["colour_hint_share"] > 0.5 > rn["colour_hint_share"]
    assert cn["play_after_colour_hint_rate"] > 0.8 > 0.2 > cn["play_after_rank_hint_rate"]
    assert rn["play_after_rank_hint_rate"] > 0.8 > 0.2 > rn["play_after_colour_hint_rate"]
    assert cn["newest_touched_share"] > 0.9 and rn["newest_touched_share"] > 0.9
    assert co["newest_touched_share"] < 0.1
    slots = np.arange(5)
    assert np.dot(cn["discard_slots"], slots) < 2.0 < np.dot(co["discard_slots"], slots)
    for fp in (cn, co, rn):  # cautious conventions never misplay in self-play
        assert fp["misplay_rate"] == 0.0 and fp["bomb_rate"] == 0.0


def test_per_colour_readings_follow_a_graded_agents_id():
    """A graded agent reads each hint colour and rank by its own letter of the id (agents/rule_pool.py): in
    ``gr-oonnn-nnooo`` red and yellow hints ask for the oldest touched card, green, white and blue ones for the
    newest, rank 1-2 hints for the newest and 3-5 for the oldest. The per-hint shares must say so letter by
    letter (a play can also follow from other knowledge, hence not exactly 0 or 1); a colour-symmetric
    family reads every colour alike (spread 0)."""
    from lh_bench.agents.rule_pool import graded_readings

    agent = "gr-oonnn-nnooo-co-s1"
    fp = inspect_agent(agent, games=GAMES, seed=1)["fingerprint"]
    letters = graded_readings(agent)
    shares = fp["newest_touched_share_by_colour"] + fp["newest_touched_share_by_rank"]
    assert sum(x is not None for x in shares[:5]) == 5
    for letter, share, n in zip(
        letters, shares, fp["plays_after_multi_touch_by_colour"] + fp["plays_after_multi_touch_by_rank"]
    ):
        assert (share is None) == (n < 20)
        if share is not None:
            assert share > 0.9 if letter == "n" else share < 0.1, (letter, share)
    assert fp["colour_reading_spread"] > 0.9


def test_colour_symmetric_family_has_no_colour_spread(prints):
    fp = prints["col-new-01"]["fingerprint"]
    assert fp["colour_reading_spread"] is not None and fp["colour_reading_spread"] < 0.1
    assert (
        sum(fp["plays_after_multi_touch_by_colour"]) + sum(fp["plays_after_multi_touch_by_rank"]) <= fp["agent_moves"]
    )


def test_response_distance_separates_conventions_from_noise(prints):
    cn, co, rn = (prints[a] for a in ("col-new-01", "col-old-01", "rank-new-01"))
    assert response_distance(cn, cn) == 0.0
    again = inspect_agent("col-new-01", games=GAMES, seed=2)  # the same agent on other deals
    noise = response_distance(cn, again)
    assert 0.0 < noise < 0.1
    assert response_distance(cn, rn) > 3 * noise and response_distance(cn, co) > 3 * noise
    assert response_distance(cn, rn) == pytest.approx(response_distance(rn, cn))
    disjoint = {"action_matrix": {"counts": np.eye(3)}}
    assert response_distance(disjoint, {"action_matrix": {"counts": np.eye(3)[[1, 2, 0]]}}) == 1.0
    with pytest.raises(ValueError, match="different games"):
        response_distance(disjoint, {"action_matrix": {"counts": np.eye(4)}})


def test_counts_are_consistent(prints):
    r = prints["col-new-01"]
    fp, am = r["fingerprint"], r["action_matrix"]
    assert fp["play_rate"] + fp["discard_rate"] + fp["hint_rate"] == pytest.approx(1.0)
    assert sum(fp["discard_slots"]) == pytest.approx(1.0) and sum(fp["play_slots"]) == pytest.approx(1.0)
    # every agent move is in the matrix except its opening move in the games where it sits first
    _, seat_a = eval_deals(GAMES, 1)
    assert am["counts"].sum() == fp["agent_moves"] - int((seat_a == 0).sum())
    # about half of all moves are the agent's
    assert abs(fp["agent_moves"] - fp["mean_moves"] * GAMES / 2) <= GAMES
    rows = am["counts"].sum(axis=1) > 0
    np.testing.assert_allclose(np.nansum(am["probabilities"][rows], axis=1), 1.0)
    assert np.isnan(am["probabilities"][~rows]).all()


def test_random_agent_misplays_and_bombs():
    fp = inspect_agent("legal-random", games=60, seed=0)["fingerprint"]
    assert fp["misplay_rate"] > 0.5 and fp["bomb_rate"] > 0.9 and fp["mean_score"] < 3


def test_scores_match_evaluate_pair():
    """inspect plays evaluate_pair's games (same deals, seats and seeds), in a separate game loop."""
    r = inspect_agent("piers", "iggi", games=70, seed=4, batch=32)
    ev = evaluate_pair(load_agent("piers"), load_agent("iggi"), 70, 4, batch=32)
    np.testing.assert_array_equal(r["scores"], ev["scores"])
    assert r["fingerprint"]["mean_score"] == pytest.approx(ev["mean"])


def test_report_files_and_cli(tmp_path, prints, capsys):
    paths = write_report(prints["rank-new-01"], tmp_path / "rep")
    assert paths["png"].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    data = json.loads(paths["json"].read_text())
    assert data["agent"] == "rank-new-01" and len(data["action_matrix"]["counts"]) == 20
    assert "| colour share of hints |" in paths["markdown"].read_text()
    assert fingerprint_markdown(prints["rank-new-01"]) == paths["markdown"].read_text()
    out = tmp_path / "cli"
    assert main(["inspect", "iggi", "--partner", "piers", "--games", "20", "--out", str(out)]) == 0
    assert (out / "action_matrix.png").exists() and json.loads((out / "fingerprint.json").read_text())["games"] == 20
    assert "iggi with piers" in capsys.readouterr().out
    assert main(["inspect", "iggi", "--games", "40", "--out", str(out), "--compare", "iggi", "col-new-01"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = {
        line.split()[1]: float(line.split()[0])
        for line in lines[lines.index(next(x for x in lines if x.startswith("response distance"))) + 1 :]
    }
    assert rows["iggi"] == 0.0 and rows["col-new-01"] > rows["iggi"] and "iggi (seed 1: the noise)" in "\n".join(lines)
    assert main(["inspect", "no-such-agent", "--games", "5", "--out", str(out)]) == 2
    assert main(["inspect", "iggi", "--games", "0"]) == 2
