"""The Python API (lh_bench.api, docs/python-api.md): its notebook example runs, and each function works and fails
as documented."""

from __future__ import annotations

import runpy
import sys

import pytest
from cl_helpers import LEARNER, write_task
from paths import EXAMPLES

import lh_bench
from lh_bench.agents.linear_q import LinearQLearner
from lh_bench.errors import LhBenchError


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        lh_bench.nope  # noqa: B018


@pytest.mark.slow
def test_the_notebook_example_runs(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("LH_BENCH_EXAMPLE_OUT", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", list(sys.path))
    ns = runpy.run_path(str(EXAMPLES / "api_notebook.py"), run_name="__main__")
    results = ns["results"]
    assert results.status == "complete" and results.seeds == [1, 2]
    assert list(ns["final"].index) == [1, 2]
    assert set(ns["losses"].seed) == {1, 2} and len(ns["losses"]) == 2 * 2  # 2 seeds x 2 tasks x 1 epoch
    assert list(ns["scores"].index) == ["piers", "iggi"]
    assert results.manifest["learner_args"] == {"hidden": 32}
    assert r"MLPLearner\[hidden=32\] (before)" in capsys.readouterr().out  # learner arguments; Markdown escapes


def test_run_evaluate_and_load_results_in_process(tmp_path):
    task = write_task(tmp_path / "t.yaml")
    out = tmp_path / "run"
    res = lh_bench.run(task, LinearQLearner, seeds=4, out=out, overrides={"budget.epochs_per_task": 1})
    assert res.data["agent"] == LEARNER  # the class, named by its module and name
    assert res.status == "complete" and res.seeds == [4]
    df = res.to_pandas()
    assert list(df.index) == [4] and df.loc[4, "zero_shot.A"] == pytest.approx(res.final()["zero_shot.A"])
    assert "LinearQLearner (before)" in res.table(tables=(2,))
    again = lh_bench.load_results(out / "results.json")
    assert again.data == res.data
    row = lh_bench.evaluate("piers", ["iggi", "piers"], games=32)
    assert list(row.columns) == ["mean", "sem", "perfect_rate", "games"] and (row.games == 32).all()
    assert 0 <= row.loc["piers", "mean"] <= 25
    assert lh_bench.evaluate("piers", ["iggi"], games=32).loc["iggi", "mean"] == row.loc["iggi", "mean"]


def test_api_errors_are_one_line(tmp_path):
    class Local:  # not importable by name: the harness could not build copies of it
        pass

    with pytest.raises(LhBenchError, match="define the class at the top level"):
        lh_bench.run("smoke", Local, out=tmp_path / "x")
    with pytest.raises(LhBenchError, match="no shipped task of that name"):
        lh_bench.run("nope", LEARNER, out=tmp_path / "x")
    with pytest.raises(LhBenchError, match="no such run directory"):
        lh_bench.load_results(tmp_path / "missing")
    with pytest.raises(LhBenchError, match="unknown pool id"):
        lh_bench.evaluate("piers", ["nobody"], games=8)
    assert not (tmp_path / "x").exists()
