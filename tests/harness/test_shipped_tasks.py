"""The shipped task specs are valid and their difficulty follows the cross-play matrix."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from paths import TASKS as REPO_TASKS

from lh_bench.cli import main
from lh_bench.harness.pool.crossplay import load_default_cp
from lh_bench.harness.pool.manifest import load_pool
from lh_bench.harness.task_spec import load_task

TASKS = REPO_TASKS
NAMES = ["easy", "hard", "ten", "smoke", "validation"]


@pytest.fixture(scope="module")
def specs():
    ids = set(load_pool().ids)
    return {n: load_task(TASKS / f"{n}.yaml", ids) for n in NAMES}


def test_shipped_tasks_validate(capsys):
    assert main(["validate", *(str(TASKS / f"{n}.yaml") for n in NAMES)]) == 0
    assert f"{len(NAMES)} task(s) valid" in capsys.readouterr().out


def test_partner_counts_and_no_overlap(specs):
    counts = {"easy": 5, "hard": 5, "ten": 10, "smoke": 2, "validation": 3}
    for name, spec in specs.items():
        d = spec.resolved()
        partners, held = d["partners"], d["held_out"]
        assert len(partners) == counts[name]
        assert not set(partners) & set(held)
        assert d["learner"] not in partners
        kin = {"r2d2-iql-t1-s1", "r2d2-iql-op-t1-s1", "r2d2-iql-aux-t1-s1"}  # the learner's starting point and its kin
        assert not kin & set(partners + held)


def test_partners_start_in_the_band_and_hard_ones_are_mutually_incompatible(specs):
    """The paper's definitions: every partner starts the learner at a moderate CP (the 3-12 band); hard partners
    are much less compatible with each other than easy ones, at about the same CP with the learner."""
    cp = load_default_cp()
    S = (cp.mean + cp.mean.T) / 2

    def cps(spec):
        d = spec.resolved()
        li, pi = cp.ids.index(d["learner"]), [cp.ids.index(p) for p in d["partners"]]
        with_learner = S[li, pi]
        between = [S[a, b] for k, a in enumerate(pi) for b in pi[k + 1 :]]
        return with_learner, float(np.mean(between))

    for name, spec in specs.items():
        with_learner, _ = cps(spec)
        assert ((with_learner >= 3) & (with_learner < 12)).all(), name
    (easy_l, easy_pp), (hard_l, hard_pp) = cps(specs["easy"]), cps(specs["hard"])
    assert hard_pp < easy_pp - 5
    assert abs(easy_l.mean() - hard_l.mean()) < 2


def test_shipped_tasks_are_found_by_name_from_any_directory(tmp_path, monkeypatch, capsys):
    from lh_bench.harness.task_spec import TaskSpecError, find_task, shipped_tasks

    monkeypatch.chdir(tmp_path)
    assert sorted(shipped_tasks()) == sorted(NAMES)
    for name in ("hard", "hard.yaml", "tasks/hard.yaml"):
        assert find_task(name).resolve() == (TASKS / "hard.yaml").resolve()
    (tmp_path / "hard").write_text("a user's own file wins\n")
    assert find_task("hard") == tmp_path.joinpath("hard").relative_to(tmp_path)
    with pytest.raises(TaskSpecError, match="no shipped task of that name .shipped: easy, hard, smoke, ten"):
        find_task("harder")
    assert find_task("other/hard.yaml") == Path("other/hard.yaml")  # a path elsewhere is a path, not a name
    assert main(["validate", "easy", "smoke.yaml"]) == 0
    assert main(["tasks", "list"]) == 0
    out = capsys.readouterr().out
    assert all(f"{n} " in out for n in NAMES) and load_pool().default_learner in out
    assert main(["validate", "harder"]) == 2
    assert "harder: <root>: file not found, and no shipped task" in capsys.readouterr().err


def test_every_shipped_task_defines_the_learners_intra_cp(specs):
    """A seen-group held-out agent shares the learner's pool group, so the report's Intra-CP is a number."""
    from lh_bench.harness.continual import agent_groups

    for name, spec in specs.items():
        d = spec.resolved()
        groups = agent_groups([d["learner"], *d["partners"], *d["held_out"], *d["held_out_seen"]])
        mates = [a for a in d["partners"] + d["held_out"] + d["held_out_seen"] if groups[a] == groups[d["learner"]]]
        assert groups[d["learner"]] is not None and mates, name
        assert spec.version == 2, name
