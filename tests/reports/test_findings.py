"""The findings table: each verdict follows the CI of its per-seed statistic, and missing runs say untested."""

from __future__ import annotations

import pytest
from paths import REPO

from lh_bench.cli import main
from lh_bench.reports import findings as fd
from lh_bench.reports.grouping import RunGroup


def seed(s: int, **final) -> dict:
    base = {"zero_shot.A": 0.4, "zero_shot.F": 0.1, "few_shot.A": 0.5, "adaptation.mean": 0.4}
    cp = {"sp": (0.7, 0.6), "intra_cp": (0.5, 0.6), "inter_cp": (0.1, 0.3)}  # before, after (/25)
    for key, (before, after) in cp.items():
        base[f"learner_cp.before.{key}"], base[f"learner_cp.after.{key}"] = before, after
    base.update(final)
    # three tasks, two checkpoints each; FT rises at task 2's start (0.2 -> 0.3) and falls within tasks 1 and 2
    # (0.3 -> 0.2); the last task's FT (the initial self alone) is not used
    ck = [{"task": k, "epoch": e} for k in (0, 1, 2) for e in (1, 20)]
    ft = [0.3, 0.2, 0.3, 0.2, 0.9, 0.1]
    return {"seed": s, "final": base, "checkpoints": ck, "zero_shot": {"metrics": {"FT": ft}}}


def group(method: str, optimizer: str, seeds: list[dict]) -> RunGroup:
    return RunGroup("hard", 2, "lite", method, optimizer, f"m:{method}", "L", "iql", ["p1", "p2"], [], [],
                    seeds=seeds)  # fmt: skip


def by_claim(groups) -> dict[str, fd.Finding]:
    return {f.claim: f for f in fd.findings(groups)}


ER_LEAST = "ER forgets least among the Adam methods"


def test_direction_verdicts_follow_the_ci():
    er_low = [seed(s, **{"zero_shot.F": 0.05 + 0.001 * s}) for s in range(5)]
    naive = [seed(s, **{"zero_shot.F": 0.30 + 0.002 * s}) for s in range(5)]
    f = by_claim([group("ER", "Adam", er_low), group("Naive", "Adam", naive)])[ER_LEAST]
    assert f.verdict == fd.REPRODUCED and f.value.mean == pytest.approx(0.25 + 0.001 * 2)
    f = by_claim([group("ER", "Adam", naive), group("Naive", "Adam", er_low)])[ER_LEAST]
    assert f.verdict == fd.CONTRADICTED
    mixed = [seed(s, **{"zero_shot.F": 0.1 + (0.2 if s % 2 else -0.2) * 0.5}) for s in range(5)]
    f = by_claim([group("ER", "Adam", mixed), group("Naive", "Adam", [seed(s) for s in range(5)])])
    assert f["ER forgets least among the Adam methods"].verdict == fd.NOT_REPRODUCED
    two = by_claim([group("ER", "Adam", er_low[:2]), group("Naive", "Adam", naive[:2])])
    assert two["ER forgets least among the Adam methods"].verdict == fd.FEW_SEEDS


def test_statistics_count_their_methods_in_words():
    one = by_claim([group("Naive", "Adam", [seed(s) for s in range(3)])])
    assert one["LLL methods reach a zero-shot A_T of 0.38-0.55"].statistic == "mean A_T of 1 method"
    assert one["few-shot A_T exceeds zero-shot A_T (Adam)"].statistic.endswith("mean of 1 Adam method")
    two = by_claim([group(m, "Adam", [seed(s) for s in range(3)]) for m in ("Naive", "ER")])
    assert two["few-shot A_T exceeds zero-shot A_T (Adam)"].statistic.endswith("mean of 2 Adam methods")


def test_methods_are_paired_on_the_seeds_they_share():
    er = [seed(s, **{"zero_shot.F": 0.0}) for s in (1, 2, 3, 4)]
    naive = [seed(s, **{"zero_shot.F": 0.2}) for s in (3, 4, 5, 6)]
    f = by_claim([group("ER", "Adam", er), group("Naive", "Adam", naive)])[ER_LEAST]
    assert f.value.n == 2 and f.verdict == fd.FEW_SEEDS


def test_ranges_sp_cp_and_ft():
    seeds = [seed(s, **{"zero_shot.A": 0.45}) for s in range(4)]
    f = by_claim([group("ER", "Adam", seeds)])
    assert f["LLL methods reach a zero-shot A_T of 0.38-0.55"].verdict == fd.REPRODUCED
    sp = f["the learner keeps its self-play (SP falls 1.5-3 points)"]
    assert sp.value.mean == pytest.approx(-2.5) and sp.verdict == fd.REPRODUCED  # 0.7 -> 0.6 of 25 points
    assert f["continual training raises the learner's Inter-CP"].value.mean == pytest.approx(5.0)
    assert f["continual training raises the learner's Inter-CP"].verdict == fd.REPRODUCED
    rise = f["FT rises when a new partner starts, then falls (rise)"]
    fall = f["FT rises when a new partner starts, then falls (fall)"]
    assert rise.value.mean == pytest.approx(0.1) and rise.verdict == fd.REPRODUCED
    assert fall.value.mean == pytest.approx(-0.1) and fall.verdict == fd.REPRODUCED
    low = by_claim([group("ER", "Adam", [seed(s, **{"zero_shot.A": 0.2}) for s in range(4)])])
    assert low["LLL methods reach a zero-shot A_T of 0.38-0.55"].verdict == fd.NOT_REPRODUCED
    # SGD, MTL and the ablations are untested without their runs
    assert f["multi-task Adam has the highest zero-shot A_T"].verdict == fd.UNTESTED
    assert f["SGD forgets less than Adam"].verdict == fd.UNTESTED
    assert f["50 few-shot updates help much more than 10"].verdict == fd.UNTESTED


def test_adam_vs_sgd_pairs_each_method_with_its_sgd_twin():
    adam = [seed(s, **{"zero_shot.F": 0.3, "adaptation.mean": 0.5}) for s in range(3)]
    sgd = [seed(s, **{"zero_shot.F": 0.1, "adaptation.mean": 0.2}) for s in range(3)]
    f = by_claim([group("Naive", "Adam", adam), group("Naive", "SGD", sgd)])
    assert f["SGD forgets less than Adam"].value.mean == pytest.approx(0.2)
    assert f["Adam adapts more than SGD"].value.mean == pytest.approx(0.3)
    assert f["SGD forgets less than Adam"].verdict == f["Adam adapts more than SGD"].verdict == fd.REPRODUCED


def test_the_replay_ablation_compares_er_with_its_fifo_and_reward_variants():
    claim = "prioritised ER beats FIFO and Reward replay"
    assert by_claim([group("ER", "Adam", [seed(s) for s in range(3)])])[claim].verdict == fd.UNTESTED
    er = [seed(s, **{"zero_shot.A": 0.45 + 0.01 * s}) for s in range(3)]
    fifo = [seed(s, **{"zero_shot.A": 0.40}) for s in range(3)]
    reward = [seed(s, **{"zero_shot.A": 0.42}) for s in range(3)]
    f = by_claim([group("ER", "Adam", er), group("ERFIFO", "Adam", fifo), group("ERReward", "Adam", reward)])[claim]
    assert f.value.mean == pytest.approx(0.04) and f.verdict == fd.REPRODUCED


def test_the_few_shot_ablation_reads_lh_bench_fewshot_results():
    claim = "50 few-shot updates help much more than 10"
    plain = by_claim([group("Naive", "Adam", [seed(s) for s in range(3)])])[claim]
    assert plain.verdict == fd.UNTESTED and "lh-bench fewshot" in plain.statistic
    seeds = [{**seed(s), "few_shot_ablation": {10: 0.40, 50: 0.46 + 0.01 * s}} for s in range(3)]
    f = by_claim([group("Naive", "Adam", seeds)])[claim]
    assert f.value.mean == pytest.approx(0.07) and f.verdict == fd.REPRODUCED


def test_report_prints_the_findings_of_the_published_runs(capsys):
    assert main(["report", str(REPO / "docs" / "results" / "table1-lite"), "--findings", "--tables", ""]) == 0
    out = capsys.readouterr().out
    assert "Findings of the paper" in out and "ER forgets least among the Adam methods" in out
    assert fd.UNTESTED in out
