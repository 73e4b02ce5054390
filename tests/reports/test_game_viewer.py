"""``lh-bench watch``: the game record, the hanab.live export (replayed by an independent interpreter) and the
HTML viewer driven in headless Chromium."""

import json
import os
import shutil
import tempfile

import numpy as np
import pytest

from lh_bench.agents.rule_games import play_rule_pair
from lh_bench.agents.rule_pool import get_rule_agent
from lh_bench.cli import main
from lh_bench.reports.game_viewer import game_page_html, hanablive_json, record_game

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"


@pytest.fixture(scope="module")
def record():
    return record_game("piers", "iggi", seed=7)


def test_record_is_the_rule_engine_game(record):
    ref = play_rule_pair(get_rule_agent("piers"), get_rule_agent("iggi"), np.array([7], np.uint64), np.array([0]))
    assert record["score"] == int(ref[0])
    assert record["moves"] == len(record["frames"]) - 1 and record["frames"][-1]["status"] == record["status"]
    f0 = record["frames"][0]
    assert [c["card"] for c in f0["hands"][0]] == record["deck"][:5]
    assert [c["card"] for c in f0["hands"][1]] == record["deck"][5:10]
    assert f0["move"] is None and f0["info"] == 8 and f0["deck_left"] == 40
    for prev, f in zip(record["frames"], record["frames"][1:]):
        assert f["turn"] == prev["turn"] + 1 and f["move"]["seat"] == prev["cur"]
        assert sum(f["fireworks"].values()) == f["score"] or f["status"] == "out_of_life_tokens"


def _replay_hanablive(game):
    """An independent reading of hanab.live's format: deal player 0's hand first, apply the actions in turn;
    returns (score, strikes, hands of card orders after each action)."""
    deck, players = game["deck"], len(game["players"])
    hand_size = 5 if players <= 3 else 4
    hands = [list(range(p * hand_size, (p + 1) * hand_size)) for p in range(players)]
    top, stacks, strikes, clues, who, seen = players * hand_size, [0] * 5, 0, 8, 0, []
    for act in game["actions"]:
        if act["type"] in (0, 1):
            hands[who].remove(act["target"])  # raises if the card is not in the hand of the player on turn
            card = deck[act["target"]]
            if act["type"] == 0 and stacks[card["suitIndex"]] == card["rank"] - 1:
                stacks[card["suitIndex"]] += 1
                clues += card["rank"] == 5 and clues < 8
            elif act["type"] == 0:
                strikes += 1
            else:
                assert clues < 8
                clues += 1
            if top < len(deck):
                hands[who].append(top)
                top += 1
        elif act["type"] in (2, 3):
            assert act["target"] != who and clues > 0
            key, value = ("suitIndex", act["value"]) if act["type"] == 2 else ("rank", act["value"])
            assert any(deck[o][key] == value for o in hands[act["target"]])  # a clue must touch a card
            clues -= 1
        seen.append([h[:] for h in hands])
        who = (who + 1) % players
    return (0 if strikes >= 3 else sum(stacks)), strikes, seen


@pytest.mark.parametrize("agents,seed", [(("piers", "iggi"), 7), (("flawed", "legal-random"), 3)])
def test_hanablive_export_replays_to_the_same_game(agents, seed):
    rec = record_game(*agents, seed=seed)
    game = hanablive_json(rec)
    assert game["players"] == rec["players"] and game["options"] == {"variant": "No Variant"}
    assert len(game["deck"]) == 50 and {d["rank"] for d in game["deck"]} == {1, 2, 3, 4, 5}
    score, strikes, hands = _replay_hanablive(game)
    assert score == rec["score"]
    assert strikes == 3 - rec["frames"][-1]["life"]
    for f, orders in zip(rec["frames"][1:], hands):
        assert [[c["order"] for c in h] for h in f["hands"]] == orders


def test_cli_writes_html_hanablive_and_json(tmp_path, capsys):
    page = tmp_path / "g.html"
    assert main(["watch", "--agents", "piers", "piers", "--seed", "2", "--out", str(page)]) == 0
    html = page.read_text()
    assert html.startswith("<!DOCTYPE html>") and "piers (seat 0)" in html
    assert "src=" not in html and "href=" not in html and "http" not in html  # self-contained: nothing to fetch
    assert "wrote" in capsys.readouterr().out
    hl = tmp_path / "g.json"
    assert main(["watch", "--agents", "iggi", "piers", "--format", "hanablive", "--out", str(hl)]) == 0
    assert set(json.loads(hl.read_text())) == {"players", "deck", "actions", "options"}
    assert main(["watch", "--agents", "iggi", "nope", "--out", str(tmp_path / "x.html")]) == 2
    assert main(["watch", "--agents", "iggi", "iggi", "--out", str(tmp_path / "missing" / "x.html")]) == 2


def _browser():
    webdriver = pytest.importorskip("selenium.webdriver")
    chromium = CHROMIUM if os.path.exists(CHROMIUM) else shutil.which("chromium")
    driver_path = CHROMEDRIVER if os.path.exists(CHROMEDRIVER) else shutil.which("chromedriver")
    if not chromium or not driver_path:
        pytest.skip("chromium / chromedriver not installed")
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = chromium
    profile = tempfile.mkdtemp(prefix="lh-chromium-")
    for flag in (
        "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
        "--disable-sync", "--no-first-run", f"--user-data-dir={profile}", "--window-size=1200,1000",
    ):  # fmt: skip
        opts.add_argument(flag)
    # an explicit driver path: Selenium never tries to download a driver
    return webdriver.Chrome(service=Service(driver_path), options=opts), profile


def test_html_viewer_in_headless_chromium(tmp_path, record):
    page = tmp_path / "game.html"
    page.write_text(game_page_html(record))
    driver, profile = _browser()
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    def text(css):
        return driver.find_element(By.CSS_SELECTOR, css).text

    def hand(seat):
        return [c.get_attribute("data-card") for c in driver.find_elements(By.CSS_SELECTOR, f"#seat-{seat} .card")]

    frames, n = record["frames"], record["moves"]
    try:
        driver.get(page.as_uri())
        assert text("#turn") == f"Turn 0 / {n}" and text("#score") == "Score 0" and text("#info") == "Info 8/8"
        assert hand(0) == record["deck"][:5] and hand(1) == record["deck"][5:10]
        ranks = [e.get_attribute("data-rank") for e in driver.find_elements(By.CSS_SELECTOR, "#fireworks .firework")]
        assert ranks == ["0"] * 5
        assert not driver.find_element(By.ID, "next").get_attribute("disabled")
        for _ in range(5):
            driver.find_element(By.ID, "next").click()
        assert text("#turn") == f"Turn 5 / {n}" and text("#lastmove") == frames[5]["move"]["text"]
        assert hand(0) == [c["card"] for c in frames[5]["hands"][0]]
        body = driver.find_element(By.TAG_NAME, "body")
        body.send_keys(Keys.ARROW_RIGHT)
        assert text("#turn") == f"Turn 6 / {n}"
        body.send_keys(Keys.ARROW_LEFT, Keys.ARROW_LEFT)
        assert text("#turn") == f"Turn 4 / {n}" and text("#info") == f"Info {frames[4]['info']}/8"
        # a hint: its touched cards are outlined in the receiving hand
        k = next(i for i, f in enumerate(frames) if f["move"] and f["move"]["type"] in ("colour", "rank"))
        driver.find_elements(By.CSS_SELECTOR, "#log li")[k - 1].click()
        m = frames[k]["move"]
        outlined = driver.find_elements(By.CSS_SELECTOR, f"#seat-{m['target']} .card.touched")
        assert len(outlined) == len(m["touched"]) and text("#turn") == f"Turn {k} / {n}"
        body.send_keys(Keys.END)
        last = frames[-1]
        assert text("#turn") == f"Turn {n} / {n}" and text("#score") == f"Score {record['score']}"
        shown = {e.get_attribute("data-color"): int(e.get_attribute("data-rank"))
                 for e in driver.find_elements(By.CSS_SELECTOR, "#fireworks .firework")}  # fmt: skip
        assert shown == last["fireworks"]
        assert len(driver.find_elements(By.CSS_SELECTOR, "#discards .card")) == len(last["discards"])
        assert driver.find_element(By.ID, "next").get_attribute("disabled")
        body.send_keys(Keys.HOME)
        assert text("#turn") == f"Turn 0 / {n}"
        errors = [e for e in driver.get_log("browser") if e.get("level") == "SEVERE"]
        assert not errors, errors
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)
