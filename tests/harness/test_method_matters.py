"""The pool's other-play experiment: one start, two methods, measurably different agents (docs/pool.md).

``r2d2-iql-gr-t1-s1`` (IQL) and ``r2d2-iql-op-gr-t1-s1`` (IQL+OP) both continue the same value learner, taught by
the colour-asymmetric graded agent ``gr-oonnn-nnooo-co-s1`` (red and yellow hints ask for the oldest touched
card, green, white and blue ones for the newest), for the same 3,000 self-play updates. Other-play permutes the
colours between the seats, so a reading that depends on the colour cannot be relied on: the OP agent must read
the colours more alike than the IQL agent does, and score more with a partner that reads every colour the same
way. Predictions from what OP is, checked on the shipped matrix and on the agents' play.
"""

import numpy as np
import pytest

from lh_bench.harness.inspect_agent import inspect_agent
from lh_bench.harness.pool import cp_bands
from lh_bench.harness.pool.crossplay import load_default_cp

IQL, OP = "r2d2-iql-gr-t1-s1", "r2d2-iql-op-gr-t1-s1"
TEACHER = "gr-oonnn-nnooo-co-s1"
UNIFORM = "gr-nnnnn-ooooo-co-s1"  # every colour hint asks for the newest touched card


def test_op_arm_differs_from_iql_arm_in_cp_profile():
    m = load_default_cp()
    mean, sem = cp_bands.symmetrised(m.mean), m.sem  # each pair is played once and mirrored: one s.e.m. per pair
    i, o = m.ids.index(IQL), m.ids.index(OP)
    others = [k for k in range(len(m.ids)) if k not in (i, o)]
    diff = mean[o, others] - mean[i, others]
    noise = np.sqrt(sem[o, others] ** 2 + sem[i, others] ** 2)
    assert (np.abs(diff) > 3 * noise).sum() >= 5, "OP and IQL arms of one start have the same CP profile"
    u = m.ids.index(UNIFORM)
    assert mean[o, u] - mean[i, u] > 3 * np.hypot(sem[o, u], sem[i, u]), "OP does not score more with a uniform reader"


@pytest.mark.slow
def test_op_arm_reads_colours_more_alike_than_iql_arm():
    spread = {}
    for agent in (IQL, OP):
        fp = inspect_agent(agent, games=300, seed=1)["fingerprint"]
        assert fp["mean_score"] >= 15.0, (agent, fp["mean_score"])
        spread[agent] = fp["colour_reading_spread"]
    assert spread[IQL] > 0.9, spread  # the IQL arm keeps its teacher's colour-dependent reading
    assert spread[OP] < spread[IQL] - 0.3, spread
