"""The rliable aggregates of ``lh-bench report --rliable``: the score matrices they take, and (with the optional
rliable extra installed) the numbers against hand computations; without it, the one-line install hint."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from paths import REPO

from lh_bench.cli import main
from lh_bench.errors import LhBenchError
from lh_bench.harness import metrics
from lh_bench.reports import rliable_tables as rt
from lh_bench.reports.grouping import group_runs
from lh_bench.reports.results_io import load_sources

PUBLISHED = REPO / "docs" / "results" / "table1-lite"


def _rliable_available() -> bool:
    try:
        rt._rliable()
    except LhBenchError:
        return False
    return True


HAVE_RLIABLE = _rliable_available()


@pytest.fixture(scope="module")
def groups():
    gs = [g for g in group_runs(load_sources([str(PUBLISHED)])) if g.n]
    assert {g.label for g in gs} >= {"Naive Adam", "ER Adam", "EWC Adam"}
    return gs


def test_score_matrices_hold_the_numbers_behind_the_table(groups):
    for g in groups:
        final = rt.score_matrix(g, "final")
        assert final.shape == (g.n, len(g.partners)) and final.dtype == np.float64
        # the final zero-shot row's mean over the partners is Table 1's A_T
        for row, s in zip(final, g.seeds):
            assert row.mean() == pytest.approx(s["final"]["zero_shot.A"], abs=1e-9)
            assert rt.score_matrix(g, "final_few_shot")[0].mean() == pytest.approx(
                g.seeds[0]["final"]["few_shot.A"], abs=1e-9
            )
        eot = rt.score_matrix(g, "end_of_task")
        assert np.allclose(eot * metrics.MAX_SCORE, [s["adaptation"]["end_of_task"] for s in g.seeds])
        adapt = rt.score_matrix(g, "adaptation")
        assert adapt.mean(axis=1) == pytest.approx([s["final"]["adaptation.mean"] for s in g.seeds])
    with pytest.raises(ValueError, match="scores must be one of"):
        rt.score_matrix(groups[0], "best")


def test_a_seed_with_missing_scores_is_named(groups):
    g = copy.deepcopy(groups[0])
    g.seeds[0]["adaptation"]["per_task"] = g.seeds[0]["adaptation"]["per_task"][:-1]
    with pytest.raises(LhBenchError, match=rf"{g.label} on hard, seed {g.seeds[0]['seed']}: adaptation scores"):
        rt.score_matrix(g, "adaptation")


@pytest.mark.skipif(HAVE_RLIABLE, reason="rliable is installed; the hint is for when it is not")
def test_without_rliable_the_report_says_which_extra_to_install(capsys):
    assert main(["report", str(PUBLISHED), "--rliable", "--tables", ""]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install -e '.[rliable]'" in err[0] and "Traceback" not in err[0]


@pytest.mark.skipif(not HAVE_RLIABLE, reason="needs the rliable extra: pip install -e '.[rliable]'")
def test_aggregates_and_improvement_match_hand_computations(groups, tmp_path, capsys):
    table = rt.aggregate_table(groups, reps=500)
    by_label = {f"{r.meta['method']} {r.meta['optimizer']}": r for r in table.rows}
    for g in groups:
        m = rt.score_matrix(g, "final")
        flat = np.sort(m.ravel())
        cut = int(0.25 * flat.size)
        cells = by_label[g.label].cells
        assert cells["iqm"].stat.mean == pytest.approx(flat[cut : flat.size - cut].mean())
        assert cells["mean"].stat.mean == pytest.approx(m.mean())
        assert cells["optimality_gap"].stat.mean == pytest.approx(np.mean(1 - np.minimum(m, 1)))
        assert cells["iqm"].stat.low <= cells["iqm"].stat.mean <= cells["iqm"].stat.high
    (poi,) = rt.improvement_table(groups, reps=500)
    labels = [g.label for g in groups]
    mats = {g.label: rt.score_matrix(g, "final") for g in groups}
    for row in poi.rows:
        x = row.cells["method"].text
        for y in labels:
            if y == x:
                continue
            # one seed each: P(X > Y) is the fraction of partners on which X scored higher (ties count a half)
            gt = (mats[x] > mats[y]).mean() + 0.5 * (mats[x] == mats[y]).mean()
            assert row.cells[f"vs:{y}"].stat.mean == pytest.approx(gt)
    prof = rt.performance_profiles(groups, np.array([0.0, 0.4, 1.0]), reps=200)
    for label, (curve, ci) in prof.items():
        assert curve.tolist() == pytest.approx([(mats[label] > t).mean() for t in (0.0, 0.4, 1.0)])
        assert ci.shape == (2, 3)
    out = tmp_path / "t.md"
    assert main(["report", str(PUBLISHED), "--rliable", "--rliable-reps", "200", "--out", str(out)]) == 0
    text = out.read_text()
    assert "Aggregate scores (rliable)" in text and "Probability of improvement" in text
    assert main(["report", str(PUBLISHED), "--rliable", "--rliable-reps", "5"]) == 2
    assert "--rliable-reps must be >= 100" in capsys.readouterr().err
