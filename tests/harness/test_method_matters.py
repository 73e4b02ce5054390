"""The pool's other-play experiment: one start, two methods, measurably different agents (docs/pool.md).

``r2d2-iql-gr-t1-s1`` (IQL) and ``r2d2-iql-op-gr-t1-s1`` (IQL+OP) both continue the same value learner, taught by
the colour-asymmetric graded agent ``gr-oonnn-nnooo-co-s1`` (red and yellow hints ask for the oldest touched
card, green, white and blue ones for the newest), for the same 3,000 self-play updates. Other-play permutes the
colours between the seats, so a reading that depends on the colour cannot be relied on: the OP agent must read
the colours more alike than the IQL agent does, and score more with a partner that reads every colour the same
way. Predictions from what OP is, checked on the shipped matrix and on the agents' play. The second seed of
both arms (``harness/pool/value_weights/``, not pool agents) must show the same difference in play.
"""

import numpy as np
import pytest

from lh_bench.agents.r2d2.agent import load_r2d2_policy
from lh_bench.harness.inspect_agent import inspect_agent
from lh_bench.harness.pool import cp_bands
from lh_bench.harness.pool.crossplay import load_default_cp
from lh_bench.harness.pool.manifest import POOL_DIR
from lh_bench.yaml_io import load_yaml_file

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


def _value_weights_policy(agent_id: str):
    entries = load_yaml_file(POOL_DIR / "value_weights" / "learned.yaml")["agents"]
    e = next(e for e in entries if e["id"] == agent_id)
    return load_r2d2_policy(POOL_DIR / e["weights"], e["sha256"])


def _colour_spread_fingerprint(agent):
    if agent.endswith("-s2"):  # the second seed's arms ship in value_weights/, not in the pool
        return inspect_agent(_value_weights_policy(agent), _value_weights_policy(agent), games=300, seed=1)
    return inspect_agent(agent, games=300, seed=1)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_op_arm_reads_colours_more_alike_than_iql_arm(seed):
    spread = {}
    for agent in (IQL[:-1] + str(seed), OP[:-1] + str(seed)):
        fp = _colour_spread_fingerprint(agent)["fingerprint"]
        assert fp["mean_score"] >= 15.0, (agent, fp["mean_score"])
        spread[agent] = fp["colour_reading_spread"]
    iql, op = spread.values()
    assert iql > 0.9, spread  # the IQL arm keeps its teacher's colour-dependent reading
    assert op < iql - 0.3, spread
