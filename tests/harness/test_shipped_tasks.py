"""The shipped task specs are valid and their difficulty follows the cross-play matrix."""

from __future__ import annotations

import numpy as np
import pytest
from paths import TASKS as REPO_TASKS

from lh_bench.cli import main
from lh_bench.harness.pool.crossplay import load_default_cp
from lh_bench.harness.pool.manifest import load_pool
from lh_bench.harness.task_spec import load_task

TASKS = REPO_TASKS
NAMES = ["easy", "hard", "ten", "smoke"]


@pytest.fixture(scope="module")
def specs():
    ids = set(load_pool().ids)
    return {n: load_task(TASKS / f"{n}.yaml", ids) for n in NAMES}


def test_shipped_tasks_validate(capsys):
    assert main(["validate", *(str(TASKS / f"{n}.yaml") for n in NAMES)]) == 0
    assert "4 task(s) valid" in capsys.readouterr().out


def test_partner_counts_and_no_overlap(specs):
    counts = {"easy": 5, "hard": 5, "ten": 10, "smoke": 2}
    for name, spec in specs.items():
        d = spec.resolved()
        partners, held = d["partners"], d["held_out"]
        assert len(partners) == counts[name]
        assert not set(partners) & set(held)
        assert d["learner"] not in partners
        assert not {"legal-random", "flawed"} & set(partners + held)


def test_hard_partners_are_further_from_the_learner_than_easy_ones(specs):
    cp = load_default_cp()
    S = (cp.mean + cp.mean.T) / 2

    def mean_cp(spec):
        d = spec.resolved()
        li = cp.ids.index(d["learner"])
        return float(np.mean([S[li, cp.ids.index(p)] for p in d["partners"]]))

    assert mean_cp(specs["hard"]) < mean_cp(specs["easy"]) - 5
    assert mean_cp(specs["ten"]) <= mean_cp(specs["hard"]) + 1
