"""Reports: Table 1 / Table 2 from runs (md, LaTeX, CSV, HTML), figures, ``compare`` and the smoke baselines.

Pure table functions are tested on small synthetic results dicts whose expected cells are worked out by hand;
the end-to-end tests run two learners (linear-Q: one run directory with two seeds; ER with SGD: two run
directories of one seed each) on a tiny task with rule-based partners, once per module.
"""

from __future__ import annotations

import copy
import csv
import io
import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from cl_helpers import LEARNER, start_cli, write_task

from lh_bench import regression as baseline_suite
from lh_bench.cli import main
from lh_bench.errors import LhBenchError
from lh_bench.reports.compare import check_metric, compare_groups, render_comparison
from lh_bench.reports.grouping import group_runs, limitations, method_of, stat_of
from lh_bench.reports.results_io import LoadedRun
from lh_bench.reports.table_formats import escape_html, escape_latex, escape_markdown, render
from lh_bench.reports.tables import adaptation_table, table1, table2
from lh_bench.reports.tolerance import Tolerance

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
SECOND = "lh_bench.agents.baselines:ERSGD"
WEIRD = "my_mod:We&ird_%Na$me#|*<x>"


# ------------------------------------------------------------------------------------------ synthetic results
def seed_result(seed: int, final: dict, group: str | None = "fam") -> dict:
    """A per-seed entry with the fields the tables and figures read (2 partners, 1 held-out, 2 checkpoints)."""
    ck = [
        {"index": 1, "task": 0, "partner": "p0", "epoch": 1, "global_epoch": 1, "end_of_task": True},
        {"index": 2, "task": 1, "partner": "p1", "epoch": 1, "global_epoch": 2, "end_of_task": True},
    ]
    block = {
        "mean": [[10.0, 5.0, 20.0], [8.0, 12.0, 19.0]],
        "sem": [[0.0] * 3] * 2,
        "perfect_rate": [[0.0] * 3] * 2,
        "metrics": {"current": [0.4, 0.48], "A": [0.4, 0.4], "F": [None, 0.08], "F_end_of_task": [None, 0.08],
                    "FT": [0.5, 0.76]},
    }  # fmt: skip
    return {
        "seed": seed, "complete": True, "checkpoints": ck,
        "before": {"mean": [9.0, 4.0, 20.0], "sem": [0.0] * 3, "perfect_rate": [0.0] * 3},
        "zero_shot": block, "few_shot": copy.deepcopy(block),
        "held_out": {"before": {"mean": [3.0], "sem": [0.0], "perfect_rate": [0.0]},
                     "end_of_task": [{"task": 0, "mean": [4.0], "sem": [0.0], "perfect_rate": [0.0]},
                                     {"task": 1, "mean": [5.0], "sem": [0.0], "perfect_rate": [0.0]}]},
        "gis": {"held_out_mean": [3.0, 4.0, 5.0], "intended": [0.04, 0.08], "full_convolution": [0.0, 0.02, 0.06]},
        "learner_cp": {"group": group, "before": {}, "after": {}},
        "train": [], "final": final,
    }  # fmt: skip


LOADED = {"learner_init": {"1": {"source": "pool"}}}  # a manifest whose learner started from the task's learner


def synthetic(agent: str, finals: dict[int, dict], task: str = "t", partners=("p0", "p1"), manifest=None):
    res = {
        "format": 1, "status": "complete", "task": {"id": task, "version": 1, "source_sha256": None},
        "agent": agent, "budget": {"name": "smoke", "epochs_per_task": 1, "updates_per_epoch": 1, "num_envs": 1,
                                   "eval_every": 1, "eval_games": 1},
        "seeds": sorted(finals), "scale": 25.0, "partners": list(partners),
        "eval_agents": [*partners, "initial_self"], "held_out": ["h"], "eval": {"games": 1, "seed": 0},
        "per_seed": [seed_result(s, f) for s, f in sorted(finals.items())], "aggregate": {},
    }  # fmt: skip
    manifest = LOADED if manifest is None else manifest
    return LoadedRun(Path(f"/synthetic/{agent}/{task}.json"), res, manifest, {"learner": "base-agent"})


def final(a=0.5, f=0.1, fa=0.6, ff=0.05, sp_b=0.8, sp_a=0.6, inter_b=0.2, inter_a=0.4, intra_b=None, intra_a=None):
    return {
        "zero_shot.A": a, "zero_shot.F": f, "zero_shot.F_end_of_task": f, "zero_shot.FT": 0.3,
        "zero_shot.current": a, "few_shot.A": fa, "few_shot.F": ff, "few_shot.F_end_of_task": ff,
        "few_shot.FT": 0.3, "few_shot.current": fa, "gis.intended": 0.08, "gis.full_convolution": 0.06,
        "learner_cp.before.sp": sp_b, "learner_cp.before.intra_cp": intra_b, "learner_cp.before.inter_cp": inter_b,
        "learner_cp.after.sp": sp_a, "learner_cp.after.intra_cp": intra_a, "learner_cp.after.inter_cp": inter_a,
    }  # fmt: skip


def cells(table, row: int) -> dict[str, str]:
    """Row ``row`` of ``table`` as plain-text cells (column key -> text)."""
    from lh_bench.reports.table_formats import format_cell

    return {c.key: format_cell(table.rows[row].cells.get(c.key), "text") for c in table.columns}


# ------------------------------------------------------------------------------------------ pure: grouping, tables
def test_method_names_and_optimizer():
    assert method_of("lh_bench.agents.baselines:ERSGD") == ("ER", "SGD")
    assert method_of("x.py:EWCOnline", {"learner_init": {"3": {"cl": {"optimizer": "adam"}}}}) == ("EWCOnline", "Adam")
    assert method_of("m:NaiveSGD", {"learner_init": {"1": {"cl": {"optimizer": "sgd"}}}}) == ("Naive", "SGD")
    assert method_of("lh_bench.agents.linear_q:LinearQLearner") == ("LinearQLearner", "-")
    assert method_of("x.py:MLP", {"learner_args": {"lr": 0.1, "hidden": 8}}) == ("MLP[hidden=8,lr=0.1]", "-")


def test_seeds_of_one_method_are_pooled_across_runs():
    runs = [
        synthetic("m:ER", {1: final(a=0.5)}, manifest={"learner_init": {"1": {"cl": {"optimizer": "adam"}}}}),
        synthetic("m:ER", {2: final(a=0.7)}),
        synthetic("m:ER", {1: final(a=0.5)}),  # the same seed again, same results: kept once
        synthetic("other:LQ", {1: final(a=0.2), 2: final(a=0.4)}),
    ]
    runs[1].manifest = runs[0].manifest
    runs[2].manifest = runs[0].manifest
    groups = group_runs(runs)
    assert [(g.label, g.seed_ids) for g in groups] == [("ER Adam", [1, 2]), ("LQ", [1, 2])]
    t1 = table1(groups)
    assert [c.key for c in t1.columns][:3] == ["method", "optimizer", "seeds"]
    # two seeds 0.5 / 0.7: mean 0.6; the bootstrap means are 0.5, 0.6 or 0.7, so the 95% CI is [0.5, 0.7]
    row = cells(t1, 0)
    assert (row["method"], row["optimizer"], row["seeds"]) == ("ER", "Adam", "2")
    assert row["zero_shot.A_T"] == "0.60 ± 0.10"
    assert row["zero_shot.F_T"] == "0.10 ± 0.00"
    assert cells(t1, 1)["zero_shot.A_T"] == "0.30 ± 0.10"
    assert t1.rows[0].cells["zero_shot.A_T"].bold and not t1.rows[1].cells["zero_shot.A_T"].bold


def test_conflicting_runs_are_refused():
    a = synthetic("m:ER", {1: final(a=0.5)})
    with pytest.raises(LhBenchError, match="seed 1 .* different results"):
        group_runs([a, synthetic("m:ER", {1: final(a=0.9)})])
    with pytest.raises(LhBenchError, match="differ in partners"):
        group_runs([a, synthetic("m:ER", {2: final()}, partners=("p0", "p9"))])


def test_table1_orders_adam_sgd_then_multitask_and_marks_sections():
    runs = [
        synthetic("m:MTL", {1: final(a=0.9)}),
        synthetic("m:NaiveSGD", {1: final(a=0.4)}),
        synthetic("m:Naive", {1: final(a=0.3)}, manifest={"learner_init": {"1": {"cl": {"optimizer": "adam"}}}}),
    ]
    t1 = table1(group_runs(runs), digits=3)
    assert [cells(t1, i)["method"] for i in range(3)] == ["Naive", "Naive", "MTL"]
    assert [cells(t1, i)["optimizer"] for i in range(3)] == ["Adam", "SGD", ""]
    assert [r.rule_above for r in t1.rows] == [False, True, True]
    assert cells(t1, 2)["zero_shot.A_T"] == "0.900"  # one seed: no interval


def test_adaptation_table_per_task_and_end_of_task_scores(capsys):
    def with_adaptation(run, per_seed):
        for s in run.results["per_seed"]:
            per_task, end = per_seed[s["seed"]]
            s["adaptation"] = {"per_task": per_task, "end_of_task": end, "before": [9.0, 4.0],
                               "partner_sp": [20.0, 21.0]}  # fmt: skip
            s["final"]["adaptation.mean"] = sum(per_task) / len(per_task)
        return run

    runs = [
        with_adaptation(synthetic("m:ER", {1: final(), 2: final()}), {1: ([0.2, 0.4], [11.2, 10.8]),
                                                                      2: ([0.4, 0.6], [13.4, 14.0])}),
        with_adaptation(synthetic("m:Naive", {1: final()}), {1: ([0.5, 0.1], [14.5, 5.7])}),
    ]  # fmt: skip
    t = adaptation_table(group_runs(runs), digits=2)
    assert [c.key for c in t.columns][3:] == ["adapt.0", "adapt.1", "adapt.mean", "end.0", "end.1"]
    er, naive = cells(t, 0), cells(t, 1)
    assert er["method"] == "ER" and er["adapt.0"].startswith("0.30 ± ") and er["adapt.mean"].startswith("0.40 ± ")
    assert er["end.1"].startswith("12.40 ± ")
    assert (naive["adapt.0"], naive["adapt.1"], naive["adapt.mean"], naive["end.1"]) == ("0.50", "0.10", "0.30", "5.70")
    assert t.notes == [
        "The untrained learner's score with partner t: 9.00, 4.00 points.",
        "Partner t's self-play: 20.00, 21.00 points.",
    ]
    assert main(["report", "/nowhere.json", "--tables", "3"]) == 2
    assert "--tables: expected some of 1, 2, adapt, got '3'" in capsys.readouterr().err


def test_figure_titles_name_only_the_groups_with_another_seed_count():
    from lh_bench.reports.figures import seeds_text

    groups = group_runs([synthetic("m:ER", {1: final(), 2: final()}), synthetic("m:Naive", {1: final()}),
                         synthetic("m:EWC", {1: final(), 2: final()})])  # fmt: skip
    assert seeds_text(groups) == "2 seeds each, Naive 1"
    assert seeds_text(groups[1:2]) == "1 seed each"


def test_table2_before_after_in_points_with_change_and_limitations():
    runs = [
        synthetic(
            "m:ER",
            {
                1: final(sp_b=0.8, sp_a=0.6, inter_b=0.2, inter_a=0.4),
                2: final(sp_b=0.8, sp_a=0.6, inter_b=0.2, inter_a=0.4),
            },
        )
    ]
    t2 = table2(group_runs(runs))
    before, after = cells(t2, 0), cells(t2, 1)
    assert before["method"] == "base-agent (before; ER)" and after["method"] == "base-agent + ER"
    assert before["sp"] == "20.00 ± 0.00" and before["inter_cp"] == "5.00 ± 0.00"
    assert after["sp"] == "15.00 ± 0.00 (↓ 5.00)"  # 0.6 * 25, change 15 - 20
    assert after["inter_cp"] == "10.00 ± 0.00 (↑ 5.00)"
    assert before["intra_cp"] == "-" and after["intra_cp"] == "-"
    assert (before["limitations"], after["limitations"]) == ("-", "P")
    assert t2.notes  # the undefined Intra-CP is explained
    # a second method from the same initial learner (same seeds, same before-scores) shares the before-row
    two = table2(group_runs(runs + [synthetic("m:EWC", {1: final(sp_a=0.9), 2: final(sp_a=0.9)})]))
    assert [cells(two, i)["method"] for i in range(3)] == [
        "base-agent (before; ER, EWC)",
        "base-agent + ER",
        "base-agent + EWC",
    ]
    assert cells(two, 2)["sp"] == "22.50 ± 0.00 (↑ 2.50)"
    # a method on other seeds between them (ERFIFO sorts between ER and EWC) does not split their before-row
    apart = runs + [synthetic("m:ERFIFO", {1: final()}), synthetic("m:EWC", {1: final(), 2: final()})]
    assert [cells(table2(group_runs(apart)), i)["method"] for i in range(5)] == [
        "base-agent (before; ER, EWC)",
        "base-agent + ER",
        "base-agent + EWC",
        "base-agent (before; ERFIFO)",
        "base-agent + ERFIFO",
    ]
    other = table2(group_runs(runs + [synthetic("m:EWC", {1: final(sp_b=0.1), 2: final(sp_b=0.1)})]))
    assert len(other.rows) == 4 and cells(other, 3)["sp"] == "15.00 ± 0.00 (↑ 12.50)"
    own = table2(group_runs([synthetic("u.py:MyLearner", {1: final(intra_b=0.4, intra_a=0.5)}, manifest={})]))
    assert [cells(own, i)["method"] for i in range(2)] == ["MyLearner (before)", "MyLearner (after)"]
    assert cells(own, 0)["intra_cp"] == "-" and cells(own, 1)["intra_cp"] == "-"
    assert any("did not start from the task's learner" in n for n in own.notes)
    ignored = {"learner_init": {"1": {"source": "pool", "initial": "ignored"}}}
    assert not group_runs([synthetic("u.py:MyLearner", {1: final()}, manifest=ignored)])[0].initial_loaded
    mtl = group_runs([synthetic("m:MTL", {1: final()})])[0]
    mtl.learner_group = "sad_aux"
    assert limitations(mtl, "before") == "C + GA + L" and limitations(mtl, "after") == "C + GA + L + UP"


def test_escaping_for_each_format():
    assert escape_latex("a_b&c%d$e#f{g}h~i^j\\k") == (
        r"a\_b\&c\%d\$e\#f\{g\}h\textasciitilde{}i\textasciicircum{}j\textbackslash{}k"
    )
    assert escape_markdown("a|b*c_d") == r"a\|b\*c\_d"
    assert escape_html('<a href="x">&') == "&lt;a href=&quot;x&quot;&gt;&amp;"
    runs = [synthetic(WEIRD, {1: final(), 2: final(a=0.7)})]
    tables = [table1(group_runs(runs)), table2(group_runs(runs))]
    md = render(tables, "md")
    assert r"We&ird\_%Na$me\#\|\*\<x\>" in md
    for section, n_cols in zip(md.split("### ")[1:], (9, 6)):
        rows = [ln for ln in section.splitlines() if ln.startswith("|")]
        assert len(rows) >= 3 and all(len(re.findall(r"(?<!\\)\|", ln)) == n_cols + 1 for ln in rows)
    tex = render(tables, "latex")
    assert r"We\&ird\_\%Na\$me\#\textbar{}*\textless{}x\textgreater{}" in tex
    html_text = render(tables, "html")
    assert "We&amp;ird_%Na$me#|*&lt;x&gt;" in html_text and "<x>" not in html_text


def test_compare_rule_uses_the_seed_standard_error():
    base, new = stat_of([0.5, 0.6]), stat_of([0.45, 0.55])  # se = 0.05 each, combined 0.0707
    status, delta, tol = check_metric(base, new, abs_tol=0.02, k=2.0, lower_better=False)
    assert status == "ok" and delta == pytest.approx(-0.05) and tol == pytest.approx(2 * np.sqrt(2) * 0.05)
    assert check_metric(base, new, abs_tol=0.02, k=0.0, lower_better=False)[0] == "regressed"
    assert check_metric(base, new, abs_tol=0.02, k=0.0, lower_better=True)[0] == "improved"  # e.g. forgetting
    assert check_metric(base, new, abs_tol=0.02, k=0.0, lower_better=True, two_sided=True)[0] == "changed"
    assert check_metric(base, stat_of([None]), 0.02, 2.0, False)[0] == "missing"
    one, other = stat_of([0.5]), stat_of([0.49])  # a single seed: only abs_tol
    assert check_metric(one, other, 0.02, 2.0, False)[:1] == ("ok",)
    assert check_metric(one, stat_of([0.47]), 0.02, 2.0, False)[0] == "regressed"


def test_compare_groups_finds_missing_runs_and_per_metric_tolerances():
    base = group_runs([synthetic("m:ER", {1: final(a=0.5), 2: final(a=0.5)}), synthetic("m:LQ", {1: final()})])
    new = group_runs([synthetic("m:ER", {1: final(a=0.45), 2: final(a=0.45)})])
    cmp = compare_groups(new, base, ["zero_shot.A"])
    assert cmp.failed and cmp.missing_groups == ["LQ @ t (smoke)"]
    assert [c.status for c in cmp.checks] == ["regressed"]
    loose = compare_groups(new, base[:1], ["zero_shot.A"], Tolerance(per_metric={"zero_shot.*": 0.1}))
    assert not loose.failed and "PASS" in render_comparison(loose)
    gone = group_runs([synthetic("m:ER", {1: final(a=0.5, inter_a=None), 2: final(a=0.5, inter_a=None)})])
    cmp = compare_groups(gone, base[:1], ["zero_shot.A", "learner_cp.after.inter_cp"])
    assert [c.status for c in cmp.checks] == ["ok", "missing"]
    assert "FAIL: 1 problem(s) (1 metric(s) missing in NEW)" in render_comparison(cmp)


def test_compare_refuses_other_tasks_unless_forced():
    base = group_runs([synthetic("m:ER", {1: final(a=0.5)})])
    other = group_runs([synthetic("m:ER", {1: final(a=0.5)}, task="u")])
    with pytest.raises(LhBenchError, match="different tasks or budgets; --force compares them anyway"):
        compare_groups(other, base, ["zero_shot.A"])
    forced = compare_groups(other, base, ["zero_shot.A"], force=True)
    assert not forced.failed and forced.notes == ["comparing ER @ u (smoke) against ER @ t (smoke)"]
    renamed = group_runs([synthetic("m:ERCopy", {1: final(a=0.5)})])  # one group each side: another method is fine
    assert not compare_groups(renamed, base, ["zero_shot.A"]).failed


# ------------------------------------------------------------------------------------------ end to end
@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    """Two learners x two seeds on the smoke budget: linear-Q in one run dir, ER (SGD) in two."""
    root = tmp_path_factory.mktemp("reports")
    task = write_task(root / "task.yaml", partners=("piers", "iggi"), held_out=("outer",), smoke={"runs": 2})
    out = {"lq": root / "lq", "er3": root / "er3", "er4": root / "er4", "root": root}
    jobs = [
        ("run", str(task), "--agent", LEARNER, "--out", str(out["lq"]), "--quiet"),
        ("run", str(task), "--agent", SECOND, "--seed", "3", "--out", str(out["er3"]), "--quiet"),
        ("run", str(task), "--agent", SECOND, "--seed", "4", "--out", str(out["er4"]), "--quiet"),
    ]
    procs = [start_cli(*job) for job in jobs]  # concurrently: each is mostly one core
    for job, proc in zip(jobs, procs):
        _, err = proc.communicate(timeout=600)
        assert proc.returncode == 0, f"{job}: {err}"
    return out


def _results(path: Path) -> dict:
    return json.loads((path / "results.json").read_text())


def _expected_a(result_dicts: list[dict]) -> float:
    """Final zero-shot A from the raw score matrices: last checkpoint, mean over the partners' columns, / 25."""
    vals = []
    for res in result_dicts:
        n = len(res["partners"])
        for s in res["per_seed"]:
            vals.append(np.mean(s["zero_shot"]["mean"][-1][:n]) / 25.0)
    return float(np.mean(vals))


def test_report_markdown_has_both_tables_with_pooled_seeds(runs, tmp_path):
    out = tmp_path / "report.md"
    assert (
        main(["report", str(runs["lq"]), str(runs["er3"]), str(runs["er4"]), "--out", str(out), "--digits", "4"]) == 0
    )
    md = out.read_text()
    assert "Table 1" in md and "Table 2" in md
    t1 = md.split("### Table 2")[0]
    lines = {ln.split("|")[1].strip(): ln for ln in t1.splitlines() if ln.startswith("| ") and "Method" not in ln}
    assert set(lines) == {"ER", "LinearQLearner"}
    er_cells = [c.strip() for c in lines["ER"].split("|")[1:-1]]
    assert er_cells[1:3] == ["SGD", "2"]  # optimizer from the manifest, seeds 3 and 4 pooled from two run dirs
    assert [c.strip() for c in lines["LinearQLearner"].split("|")[1:-1]][2] == "2"  # one dir holding two seeds
    expect = _expected_a([_results(runs["er3"]), _results(runs["er4"])])
    assert er_cells[3].strip("*").split(" ± ")[0] == f"{expect:.4f}"
    expect_lq = _expected_a([_results(runs["lq"])])
    assert [c.strip() for c in lines["LinearQLearner"].split("|")[1:-1]][3].strip("*").startswith(f"{expect_lq:.4f}")
    # the task's learner is a rule agent: neither learner started from it, so no row names it
    assert "ER SGD (after)" in md and "LinearQLearner (after)" in md and "van-den-bergh +" not in md


def _latex_structure_ok(tex: str) -> None:
    begins = re.findall(r"\\begin\{(\w+)\}", tex)
    ends = re.findall(r"\\end\{(\w+)\}", tex)
    assert sorted(begins) == sorted(ends) and begins.count("tabular") == 2
    for body in re.findall(r"\\begin\{tabular\}.*?\\end\{tabular\}", tex, re.S):
        assert body.count(r"\toprule") == 1 and body.count(r"\bottomrule") == 1 and r"\midrule" in body
        assert body.index(r"\toprule") < body.index(r"\midrule") < body.index(r"\bottomrule")
    assert r"\usepackage{booktabs}" in tex
    for body, n_cols in zip(re.findall(r"\\begin\{tabular\}\{([\w{}.]+)\}(.*?)\\end\{tabular\}", tex, re.S), (9, 6)):
        spec, rows = body
        assert len(re.sub(r"\{[^}]*\}", "", spec)) == n_cols, spec
        for line in rows.splitlines():
            if line.endswith(r"\\"):
                assert len(re.findall(r"(?<!\\)&", line)) == n_cols - 1 - ("multicolumn" in line) * 2, line


def test_report_latex_compiles_with_escaped_names(runs, tmp_path):
    weird = tmp_path / "weird"
    weird.mkdir()
    res = _results(runs["lq"])
    res["agent"] = WEIRD
    (weird / "results.json").write_text(json.dumps(res))
    out = tmp_path / "tables.tex"
    assert main(["report", str(runs["er3"]), str(runs["er4"]), str(weird), "--out", str(out)]) == 0
    tex = out.read_text()
    assert r"We\&ird\_\%Na\$me\#\textbar{}*\textless{}x\textgreater{}" in tex
    assert r"\cmidrule(lr){4-5}" in tex and r"\multicolumn{2}{c}{Zero-shot}" in tex
    _latex_structure_ok(tex)
    if shutil.which("pdflatex"):
        r = subprocess.run(
            ["pdflatex", "-interaction=nonstopmode", "-halt-on-error", out.name], cwd=tmp_path,
            capture_output=True, text=True, timeout=120,
        )  # fmt: skip
        assert r.returncode == 0, r.stdout[-2000:]
        assert (tmp_path / "tables.pdf").read_bytes().startswith(b"%PDF")
    frag = tmp_path / "frag.tex"
    assert main(["report", str(runs["er3"]), "--format", "latex", "--fragment", "--out", str(frag)]) == 0
    assert r"\documentclass" not in frag.read_text() and r"\begin{table}" in frag.read_text()


def test_report_csv_and_html(runs, tmp_path):
    out = tmp_path / "t.csv"
    assert main(["report", str(runs["er3"]), str(runs["er4"]), "--out", str(out)]) == 0
    rows = list(csv.DictReader(io.StringIO(out.read_text())))
    a = [r for r in rows if r["table"] == "table1" and r["column"] == "zero_shot.A_T"]
    assert len(a) == 1 and a[0]["n"] == "2" and a[0]["optimizer"] == "SGD"
    assert float(a[0]["mean"]) == pytest.approx(_expected_a([_results(runs["er3"]), _results(runs["er4"])]))
    assert float(a[0]["ci_low"]) <= float(a[0]["mean"]) <= float(a[0]["ci_high"])
    sp = [r for r in rows if r["table"] == "table2" and r["column"] == "sp" and r["when"] == "before"]
    seeds = [s["final"]["learner_cp.before.sp"] for d in ("er3", "er4") for s in _results(runs[d])["per_seed"]]
    assert float(sp[0]["mean"]) == pytest.approx(25 * np.mean(seeds))
    page = tmp_path / "t.html"
    assert main(["report", str(runs["lq"]), "--out", str(page)]) == 0
    text = page.read_text()
    assert text.startswith("<!DOCTYPE html>") and text.count("<table") == 2 and "A<sub>T</sub>" in text


def test_figures(runs, tmp_path):
    d = tmp_path / "figs"
    assert (
        main(["report", str(runs["lq"]), str(runs["er3"]), str(runs["er4"]), "--tables", "", "--figures", str(d)]) == 0
    )
    stems = {"online_t-cl-smoke", "gis_t-cl-smoke", "cp_t-cl-smoke_LinearQLearner", "cp_t-cl-smoke_ER-SGD",
             "train_t-cl-smoke_LinearQLearner", "train_t-cl-smoke_ER-SGD"}  # fmt: skip
    for stem in stems:
        png, pdf = d / f"{stem}.png", d / f"{stem}.pdf"
        assert png.read_bytes().startswith(PNG_MAGIC) and png.stat().st_size > 5000
        assert pdf.read_bytes().startswith(b"%PDF") and pdf.stat().st_size > 1000
    assert len(list(d.iterdir())) == 2 * len(stems)


def test_training_curves_hold_every_value_of_every_seed(runs):
    from lh_bench.reports.figures import training_curves
    from lh_bench.reports.results_io import load_sources

    er = next(g for g in group_runs(load_sources([runs["er3"], runs["er4"]])) if g.method == "ER")
    curves = training_curves(er)
    assert list(curves)[0] == "score" and "loss" in curves
    first = er.seeds[0]["train"]
    assert curves["loss"].shape == (er.n, len(first)) and list(curves["loss"][0]) == [e["loss"] for e in first]


def test_compare_identical_passes_and_perturbed_fails(runs, tmp_path, capsys):
    assert main(["compare", str(runs["lq"]), str(runs["lq"]), "--exact"]) == 0
    assert "PASS" in capsys.readouterr().out
    res = _results(runs["lq"])
    low = copy.deepcopy(res)
    for s in low["per_seed"]:
        for key in ("zero_shot.A", "zero_shot.current", "few_shot.A"):
            s["final"][key] -= 0.1  # 2.5 points lower on every seed
    (tmp_path / "low.json").write_text(json.dumps(low))
    assert main(["compare", str(tmp_path / "low.json"), str(runs["lq"])]) == 1
    out = capsys.readouterr().out
    assert "REGRESSED" in out and "FAIL" in out and "zero_shot.A" in out
    assert main(["compare", str(tmp_path / "low.json"), str(runs["lq"]), "--tolerance", "0.5"]) == 0
    capsys.readouterr()
    high_f = copy.deepcopy(res)
    for s in high_f["per_seed"]:
        s["final"]["zero_shot.F"] = (s["final"]["zero_shot.F"] or 0.0) + 0.2  # more forgetting is worse
    (tmp_path / "f.json").write_text(json.dumps(high_f))
    assert main(["compare", str(tmp_path / "f.json"), str(runs["lq"]), "--metrics", "zero_shot.F"]) == 1
    better = copy.deepcopy(res)
    for s in better["per_seed"]:
        s["final"]["zero_shot.A"] += 0.2
    (tmp_path / "hi.json").write_text(json.dumps(better))
    assert main(["compare", str(tmp_path / "hi.json"), str(runs["lq"]), "--metrics", "zero_shot.*"]) == 0
    assert main(["compare", str(tmp_path / "hi.json"), str(runs["lq"]), "--two-sided"]) == 1
    capsys.readouterr()
    with pytest.raises(SystemExit):
        main(["compare", str(runs["lq"])])
    assert main(["compare", str(runs["lq"]), str(tmp_path / "nowhere")]) == 2


# ------------------------------------------------------------------------------------------ baselines
def _mini_suite(tmp_path: Path) -> Path:
    """A copy of the committed suite holding only the linear-Q learner (fast)."""
    src = baseline_suite.BASELINE_DIR
    d = tmp_path / "suite"
    (d / "results").mkdir(parents=True)
    shutil.copyfile(src / "smoke_task.yaml", d / "smoke_task.yaml")
    suite = yaml.safe_load((src / "suite.yaml").read_text())
    suite["agents"] = [LEARNER]
    (d / "suite.yaml").write_text(yaml.safe_dump(suite))
    shutil.copytree(src / "results" / "LinearQLearner", d / "results" / "LinearQLearner")
    shutil.copyfile(src / "fingerprint.json", d / "fingerprint.json")
    return d


def test_baseline_check_fails_on_a_changed_baseline_and_update_repairs_it(tmp_path, capsys):
    d = _mini_suite(tmp_path)
    res_path = d / "results" / "LinearQLearner" / "results.json"
    res = json.loads(res_path.read_text())
    for s in res["per_seed"]:
        s["zero_shot"]["mean"][-1][0] += 0.5  # one score changed by half a point: within any statistical tolerance
    res_path.write_text(json.dumps(res))
    assert main(["baseline", "check", "--dir", str(d), "--mode", "exact"]) == 1
    out = capsys.readouterr().out
    assert "EXACT" in out and "zero_shot.mean[" in out
    assert main(["baseline", "update", "--dir", str(d)]) == 0
    capsys.readouterr()
    assert main(["baseline", "check", "--dir", str(d), "--mode", "exact"]) == 0
    assert "mode exact" in capsys.readouterr().out


@pytest.mark.slow
def test_committed_baselines_still_hold(tmp_path, capsys):
    """The CI gate: the whole smoke suite, re-run, matches lh_bench/baselines (exact on the baseline's machine)."""
    code = main(["baseline", "check", "--keep", str(tmp_path / "runs"), "--failures-only"])
    out = capsys.readouterr().out
    assert code == 0, out
    assert len(list((tmp_path / "runs").iterdir())) == len(baseline_suite.load_suite().agents)
