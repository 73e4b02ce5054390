"""Continual-learning metrics on tiny hand-checkable matrices (harness/metrics.py)."""

import math

import numpy as np
import pytest

from lh_bench.harness import metrics as m

# 4 checkpoints x (2 partners + initial self); checkpoints 0, 1 in task 0, checkpoints 2, 3 in task 1
A = np.array(
    [
        [3.0, 2.0, 3.0],
        [2.0, 1.0, 3.0],
        [0.0, 4.0, 2.0],
        [1.0, 3.0, 5.0],
    ]
)
TASK = np.array([0, 0, 1, 1])


def test_current_average_future():
    assert m.current_task_score(A, TASK).tolist() == [3.0, 2.0, 4.0, 3.0]
    assert m.average_score(A, TASK).tolist() == [3.0, 2.0, 2.0, 2.0]  # (0+4)/2, (1+3)/2
    # future includes the initial-self column; in the last task it is that column alone
    assert m.future_score(A, TASK).tolist() == [2.5, 2.0, 2.0, 5.0]


def test_forgetting_running_max_vs_end_of_task():
    # running max over task 0's checkpoints: M_0 = max(3, 2) = 3
    f = m.forgetting(A, TASK)
    assert math.isnan(f[0]) and math.isnan(f[1])
    assert f[2:].tolist() == [3.0, 2.0]
    # end of task 0 is checkpoint 1: M_0 = 2
    g = m.forgetting(A, TASK, reference="end_of_task")
    assert g[2:].tolist() == [2.0, 1.0]
    per = m.forgetting_per_partner(A, TASK)
    assert per.shape == (4, 2)
    assert per[2, 0] == 3.0 and np.isnan(per[2, 1]) and np.isnan(per[0]).all()


def test_running_max_uses_every_earlier_task_but_not_the_current_one():
    # three tasks; partner 0 peaks during task 1 (checkpoint 2), partner 1 peaks inside task 2 itself
    a = np.array(
        [
            [1.0, 0.0, 0.0, 9.0],
            [2.0, 1.0, 0.0, 9.0],
            [5.0, 2.0, 0.0, 9.0],
            [4.0, 8.0, 1.0, 9.0],
            [0.0, 6.0, 2.0, 9.0],
        ]
    )
    t = np.array([0, 1, 1, 2, 2])
    ref = m.forgetting_reference(a, t)
    # checkpoint 3 (task 2): M_0 = max(1, 2, 5) = 5, M_1 = max(0, 1, 2) = 2 (task 2's 8 does not count)
    assert ref[3, :2].tolist() == [5.0, 2.0]
    assert ref[4, :2].tolist() == [5.0, 2.0]
    f = m.forgetting(a, t)
    assert f[3] == pytest.approx(((5 - 4) + (2 - 8)) / 2)
    assert f[4] == pytest.approx(((5 - 0) + (2 - 6)) / 2)
    # checkpoint 1 (task 1): only partner 0, M_0 = 1 (task 0 has one checkpoint)
    assert f[1] == pytest.approx(1 - 2)
    end = m.forgetting_reference(a, t, reference="end_of_task")
    assert end[3, :2].tolist() == [1.0, 2.0]  # task 0 ends at checkpoint 0, task 1 at checkpoint 2


def test_scale_divides_every_metric():
    out = m.online_metrics(A, TASK, scale=25)
    raw = m.online_metrics(A, TASK)
    for key in ("current", "A", "F", "FT"):
        np.testing.assert_allclose(out[key], raw[key] / 25)
    np.testing.assert_allclose(m.normalize([25, 12.5]), [1.0, 0.5])


def test_gis_intended_and_full_convolution():
    held = np.array([8.0, 10.0, 9.0, 13.0])  # before, end of tasks 1..3
    np.testing.assert_allclose(m.gis(held), np.array([2.0, 1.0, 5.0]) / 25)
    # full convolution: y = [4, 9, 9.5, 11] -> y - y0 = [0, 5, 5.5, 7]
    np.testing.assert_allclose(m.gis(held, "full_convolution"), np.array([0.0, 5.0, 5.5, 7.0]) / 25)
    # against the 2-point-smoothed intended curve ((m[t-1] + m[t]) / 2 - m[0]) it is offset by m[0] / 2
    smooth = (held[:-1] + held[1:]) / 2 - held[0]
    np.testing.assert_allclose(m.gis(held, "full_convolution")[1:] * 25 - smooth, held[0] / 2)
    with pytest.raises(ValueError):
        m.gis(held, "bogus")


def test_learner_cp_helpers():
    assert m.learner_inter_cp([10.0, 14.0]) == 12.0
    assert m.learner_inter_cp([10.0, 14.0], scale=25) == pytest.approx(12 / 25)
    assert math.isnan(m.learner_inter_cp([]))
    assert m.learner_intra_cp([1.0, 5.0, 9.0], [True, False, True]) == 5.0
    assert math.isnan(m.learner_intra_cp([1.0], [False]))
    assert m.self_play_score(20.0, scale=25) == 0.8
    assert m.sem([0.0, 2.0]) == pytest.approx(1 / math.sqrt(2))  # std 1 (ddof 0), two games


def test_bootstrap_ci():
    assert m.bootstrap_ci([4.0, 4.0, 4.0]) == (4.0, 4.0, 4.0)
    assert m.bootstrap_ci([7.0]) == (7.0, 7.0, 7.0)
    v = [0.0, 1.0, 2.0, 3.0, 10.0]
    mean, lo, hi = m.bootstrap_ci(v, seed=3)
    assert mean == 3.2
    assert 0.0 <= lo < mean < hi <= 10.0
    assert m.bootstrap_ci(v, seed=3) == (mean, lo, hi)  # seeded
    # a two-point sample: the bootstrap means lie on the grid k/2 of {0, 1}, so the 95% interval is [0, 1]
    assert m.bootstrap_ci([0.0, 1.0], reps=4000)[1:] == (0.0, 1.0)
    assert all(math.isnan(x) for x in m.bootstrap_ci([1.0, float("nan")]))


def test_across_seeds_shapes():
    per_seed = np.array([[1.0, 2.0], [3.0, 2.0]])  # S=2 seeds x 2 checkpoints
    out = m.across_seeds(per_seed)
    assert out["mean"].tolist() == [2.0, 2.0]
    assert out["ci_low"].shape == (2,)
    assert out["ci_low"][1] == out["ci_high"][1] == 2.0
    assert out["ci_low"][0] >= 1.0 and out["ci_high"][0] <= 3.0


def test_bad_shapes_are_rejected():
    with pytest.raises(ValueError):
        m.average_score(np.zeros(3), [0, 0, 0])
    with pytest.raises(ValueError):
        m.average_score(A, [0, 0, 1])  # wrong length
    with pytest.raises(ValueError):
        m.average_score(A, [0, 1, 0, 1])  # not in time order
    with pytest.raises(ValueError):
        m.average_score(A, [0, 0, 2, 2])  # task 2 does not exist with N = 2
    assert m.end_of_task_rows(TASK).tolist() == [1, 3]


def test_adaptation_is_the_share_of_the_gap_closed():
    # partner SP 20, start 5: ending at 12.5 closes half the gap; no gap (start 19.8) is undefined
    got = m.adaptation([12.5, 20.0, 4.0, 19.9], [5.0, 5.0, 6.0, 19.8], [20.0, 20.0, 16.0, 20.0])
    assert got[:3].tolist() == pytest.approx([0.5, 1.0, -0.2]) and math.isnan(got[3])
    with pytest.raises(ValueError, match="one score per task"):
        m.adaptation([1.0], [1.0, 2.0], [3.0])
    assert m.sp_retention(20.0, 18.0) == pytest.approx(0.9) and math.isnan(m.sp_retention(0.0, 3.0))
