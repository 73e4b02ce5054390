"""The shipped pool: manifest up to date, counts and cross-play structure, bit-for-bit reproducible matrix."""

from __future__ import annotations

import numpy as np
import pytest

from lh_bench.cli import main
from lh_bench.errors import LhBenchError
from lh_bench.harness.pool import cp_stats
from lh_bench.harness.pool.crossplay import compute_cp, deal_plan, load_default_cp
from lh_bench.harness.pool.manifest import load_pool


@pytest.fixture(scope="module")
def pool():
    return load_pool()


@pytest.fixture(scope="module")
def cp():
    return load_default_cp()


def test_manifest_is_up_to_date(capsys):
    assert main(["pool", "manifest", "--check"]) == 0, capsys.readouterr().err


def test_manifest_lists_every_agent_of_the_shipped_matrix(pool, cp):
    assert cp.ids == pool.ids
    for k, agent_id in enumerate(cp.ids):
        a = pool.get(agent_id)
        assert a.self_play == pytest.approx(cp.mean[k, k], abs=1e-4)
        assert a.encoding in ("hle", "sad", "sad_greedy")


def test_pool_has_at_least_60_rule_agents_in_8_families_most_competent(pool, cp):
    rule = [a for a in pool.agents.values() if a.kind == "rule"]
    families = {a.family for a in rule}
    assert len(rule) >= 60 and len(families) >= 8
    sp = {i: cp.mean[k, k] for k, i in enumerate(cp.ids)}
    competent = [a.id for a in rule if sp[a.id] >= 12]
    assert len(competent) > len(rule) / 2


def test_cross_family_play_is_at_most_70_percent_of_self_play(pool, cp):
    fam = [pool.get(i).family for i in cp.ids]
    per = cp_stats.agent_cp(cp.mean, cp.ids, fam)  # no held-out list: Inter-CP over every other family
    sp, inter, intra = per.sp.mean(), np.nanmean(per.inter), np.nanmean(per.intra)
    assert inter <= 0.7 * sp, (inter, sp)
    assert intra > inter, "members of a family should play better together than across families"


def test_shipped_matrix_reproduces_bit_for_bit(pool, cp, tmp_path, monkeypatch):
    monkeypatch.setenv("LH_BENCH_CACHE", str(tmp_path))
    ids = [cp.ids[i] for i in (1, 4, 9, 30, len(cp.ids) - 1)]
    sub = cp.sub(ids)
    again = compute_cp(pool, ids, games=cp.games, seed=cp.seed, use_cache=False, quiet=True)
    assert np.array_equal(np.round(again.mean, 4), sub.mean)
    assert np.array_equal(np.round(again.sem, 4), sub.sem)


def test_shipped_matrix_reproduces_learned_pairs(pool, cp, tmp_path, monkeypatch):
    """Pairs with learned agents go through the policy protocol (network inference), not the rule kernel."""
    monkeypatch.setenv("LH_BENCH_CACHE", str(tmp_path))
    # in the matrix's order: the agent listed first takes the deal plan's "row" seat of each game
    # the default learner's row too: its pairs with other learned agents once drifted from the code (a cached entry)
    ids = sorted(["r2d2-iql-t1-s1", "gr-oonnn-nnooo-co-s1", "r2d2-sad-t1-s1", "r2d2-iql-value-t1-s1"], key=cp.ids.index)
    again = compute_cp(pool, ids, games=cp.games, seed=cp.seed, use_cache=False, quiet=True)
    assert np.array_equal(np.round(again.mean, 4), cp.sub(ids).mean)


LEARNED_METHODS = {"IQL", "VDN", "SAD", "IQL+OP", "IQL+AUX"}


def test_learned_agents_one_per_method_and_their_self_play_is_what_the_manifest_says(pool, cp):
    """Issue 4: one shipped agent per method; each manifest SP is re-measured here on its first 200 deals
    (seeds 1..200 of the manifest's 1..1000) and on the CP matrix's diagonal (other deals): both agree."""
    from lh_bench.agents.r2d2.selfplay import evaluate_selfplay

    learned = [pool.get(i) for i in pool.ids if pool.get(i).kind == "learned"]
    assert {a.method for a in learned} >= LEARNED_METHODS
    for a in learned:
        sp = float(a.extra["self_play_greedy"])
        again = evaluate_selfplay(pool.make_policy(a.id), 200, seed0=1)
        assert abs(again["mean"] - sp) < 5 * again["sem"] + 0.1, (a.id, again["mean"], sp)
        diag = cp.mean[cp.ids.index(a.id), cp.ids.index(a.id)]
        assert abs(diag - sp) < 1.5, (a.id, diag, sp)
    assert np.mean([float(a.extra["self_play_greedy"]) for a in learned]) >= 15.0


def test_cp_is_cached_by_content_hash(pool, tmp_path, monkeypatch):
    monkeypatch.setenv("LH_BENCH_CACHE", str(tmp_path))
    ids = pool.ids[1:4]
    first = compute_cp(pool, ids, games=20, seed=3, quiet=True)
    files = list((tmp_path / "cp").glob("*.npz"))
    assert len(files) == 1 and first.key in files[0].name
    second = compute_cp(pool, ids, games=20, seed=3, quiet=True)
    assert np.array_equal(first.mean, second.mean)
    other = compute_cp(pool, ids, games=20, seed=4, quiet=True)
    assert other.key != first.key and len(list((tmp_path / "cp").glob("*.npz"))) == 2


def test_cp_cache_and_reuse_follow_the_game_code(pool, tmp_path, monkeypatch):
    """A change of the code that plays the games (engine, agents) misses the cache and is not reused from an
    earlier matrix; the same code reuses every pair of unchanged agents."""
    from lh_bench.harness.pool import crossplay

    monkeypatch.setenv("LH_BENCH_CACHE", str(tmp_path))
    ids = ["piers", "van-den-bergh"]
    first = compute_cp(pool, ids, games=10, seed=3, quiet=True)
    assert first.code == crossplay.game_code_hash() and len(first.code) == 16
    first.to_csv(tmp_path / "m.csv", tmp_path / "m_sem.csv")
    kept = crossplay.load_cp_csv(tmp_path / "m.csv", tmp_path / "m_sem.csv")
    assert kept.code == first.code
    kept.mean[:] = -1.0  # marks every reused pair
    same = compute_cp(pool, ids, games=10, seed=3, use_cache=False, quiet=True, reuse=kept)
    assert (same.mean == -1.0).all()
    monkeypatch.setattr(crossplay, "game_code_hash", lambda: "0" * 16)
    changed = compute_cp(pool, ids, games=10, seed=3, quiet=True, reuse=kept)
    assert changed.key != first.key and changed.code == "0" * 16
    assert np.array_equal(changed.mean, first.mean)  # replayed, not copied from ``kept``
    assert len(list((tmp_path / "cp").glob("*.npz"))) == 2


def test_cp_precision_is_part_of_the_key_and_the_metadata(pool, tmp_path, monkeypatch, capsys):
    from lh_bench.harness.pool import crossplay

    monkeypatch.setenv("LH_BENCH_CACHE", str(tmp_path))
    ids = ["r2d2-iql-t1-s1", "piers"]
    fp32 = compute_cp(pool, ids, games=8, seed=1, quiet=True)
    bf16 = compute_cp(pool, ids, games=8, seed=1, quiet=True, precision="bf16")
    assert (fp32.precision, bf16.precision) == ("fp32", "bf16") and fp32.key != bf16.key
    assert bf16.mean[1, 1] == fp32.mean[1, 1]  # rule self-play has no network
    bf16.to_csv(tmp_path / "b.csv")
    assert crossplay.load_cp_csv(tmp_path / "b.csv").precision == "bf16"
    part = bf16.sub(["piers"])
    assert (part.precision, part.code, part.mean[0, 0]) == ("bf16", bf16.code, bf16.mean[1, 1])
    with pytest.raises(LhBenchError, match="precision must be one of fp32, bf16"):
        compute_cp(pool, ids, games=8, seed=1, quiet=True, precision="fp16")
    from lh_bench.agents.r2d2.net import PRECISIONS

    assert crossplay.PRECISION_NAMES == tuple(PRECISIONS)  # the torch-free names are the network's
    assert main(["pool", "cp", "--ship", "--precision", "bf16"]) == 2
    assert "--precision bf16 is for the pool's own agents, not for --ship" in capsys.readouterr().err


def test_deal_plan_is_fixed_and_balanced():
    seeds, seat = deal_plan(1000, 0)
    seeds2, seat2 = deal_plan(1000, 0)
    assert np.array_equal(seeds, seeds2) and np.array_equal(seat, seat2)
    assert 400 < seat.sum() < 600
    assert not np.array_equal(deal_plan(1000, 1)[0], seeds)


def test_unknown_agent_is_one_clear_error(pool, capsys):
    with pytest.raises(LhBenchError, match="unknown pool agent 'piers-x'"):
        pool.get("piers-x")
    assert main(["pool", "show", "piers-x"]) == 2
    assert "unknown pool agent 'piers-x'" in capsys.readouterr().err


def test_pool_cli_list_show_stats_heatmap(tmp_path, capsys):
    assert main(["pool", "list"]) == 0
    out = capsys.readouterr().out
    assert "piers" in out and "walton-rivers" in out
    assert main(["pool", "show", "piers"]) == 0
    assert "family: walton-rivers" in capsys.readouterr().out
    assert main(["pool", "stats"]) == 0
    assert "Intra-CP" in capsys.readouterr().out
    pytest.importorskip("matplotlib")
    png = tmp_path / "cp.png"
    assert main(["pool", "heatmap", "--out", str(png)]) == 0
    assert png.stat().st_size > 10_000


def test_pool_stats_on_the_paper_matrix(capsys):
    import json

    assert main(["pool", "stats", "--paper", "--json"]) == 0
    res = json.loads(capsys.readouterr().out)
    rows = {g["group"]: g for g in res["groups"]}
    assert rows["IQL"]["sp"] == pytest.approx(23.73, abs=0.005)
    assert rows["SAD"]["intra"] == pytest.approx(3.12, abs=0.005)
