"""Every weights file that ships under harness/pool/ matches the sha256 its learned.yaml records."""

import pytest

from lh_bench.files import sha256_file
from lh_bench.harness.pool.manifest import POOL_DIR
from lh_bench.yaml_io import load_yaml_file

FOLDERS = ("pool_weights", "value_weights")


def _entries() -> list[tuple[str, dict]]:
    return [(f, e) for f in FOLDERS for e in load_yaml_file(POOL_DIR / f / "learned.yaml")["agents"]]


@pytest.mark.parametrize("entry", [pytest.param(e, id=f"{f}/{e['id']}") for f, e in _entries()])
def test_shipped_weights_match_their_recorded_sha256(entry):
    path = POOL_DIR / entry["weights"]
    assert path.is_file(), f"{entry['id']}: {entry['weights']} is missing"
    assert sha256_file(path) == entry["sha256"], f"{entry['id']}: {entry['weights']} does not match its sha256"


def test_every_shipped_weights_file_has_an_entry():
    listed = {(POOL_DIR / e["weights"]).resolve() for _, e in _entries()}
    files = {p.resolve() for f in FOLDERS for p in (POOL_DIR / f).glob("*.pt")}
    assert files <= listed, f"weights without a learned.yaml entry: {sorted(str(p) for p in files - listed)}"


WEIGHTS = "r2d2-iql-gr-t1-s2.pt"  # a value_weights file: a learned agent that is not a pool agent


def test_a_weights_file_is_an_agent_spec_checked_against_the_manifest_beside_it(tmp_path):
    import shutil

    from lh_bench.errors import LhBenchError
    from lh_bench.harness.pool import load_agent

    shipped = POOL_DIR / "value_weights" / WEIGHTS
    policy = load_agent(str(shipped))  # listed in value_weights/learned.yaml: its sha256 is checked and matches
    assert policy.encoding == "sad"
    alone = tmp_path / "alone" / WEIGHTS
    alone.parent.mkdir()
    shutil.copy(shipped, alone)
    load_agent(str(alone))  # no manifest beside it: loaded as it is
    listed = tmp_path / "listed" / WEIGHTS
    listed.parent.mkdir()
    shutil.copy(shipped, listed)
    (listed.parent / "learned.yaml").write_text(f"agents:\n- id: x\n  weights: {WEIGHTS}\n  sha256: '{'0' * 64}'\n")
    with pytest.raises(LhBenchError, match="sha256 mismatch"):
        load_agent(str(listed))
    with pytest.raises(LhBenchError, match="weights file not found"):
        load_agent(str(tmp_path / "missing.pt"))


def test_the_noop_command_checks_a_weights_file_against_the_manifest_beside_it(tmp_path):
    import shutil

    from lh_bench.commands.pool_noop import resolve_learner
    from lh_bench.errors import LhBenchError
    from lh_bench.harness.pool.manifest import recorded_sha256

    shipped = POOL_DIR / "value_weights" / WEIGHTS
    entry = next(
        e for e in load_yaml_file(shipped.parent / "learned.yaml")["agents"] if e["weights"].endswith("/" + WEIGHTS)
    )
    assert resolve_learner(str(shipped), None) == (shipped, entry["sha256"])
    assert resolve_learner(str(shipped), "f" * 64)[1] == "f" * 64  # --sha256 given: that one is checked
    alone = tmp_path / WEIGHTS
    shutil.copy(shipped, alone)
    assert recorded_sha256(alone) is None and resolve_learner(str(alone), None) == (alone, None)
    with pytest.raises(LhBenchError, match="weights file not found"):
        resolve_learner(str(tmp_path / "missing.pt"), None)
