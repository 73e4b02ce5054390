"""Task specs: every kind of malformed spec gives one readable ``FILE: FIELD: message`` line and exit code 2."""

from __future__ import annotations

import hashlib
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lh_bench.cli import main
from lh_bench.harness import task_spec
from lh_bench.harness.task_spec import (
    PoolInfo,
    TaskSpecError,
    load_task,
    validate_task_file,
    validate_task_text,
)

FAKE_IDS = frozenset({"piers", "iggi", "outer", "flawed", "random", "vdn_a", "sad_b"})
FAKE_GROUPS = {"piers": "IQL", "iggi": "IQL", "outer": "VDN", "flawed": "VDN+OP", "random": "SAD+OP"}
# a 5-agent CP matrix (ids in header and first column). CP with the learner piers: iggi 4, outer 5, flawed 6,
# random 7 (all inside the default 3-12 band); between partners iggi-outer 15 (compatible), iggi-flawed 2
# (incompatible), outer-flawed 9, random 5 with everyone
CP_CSV = """\
,piers,iggi,outer,flawed,random
piers,20,4,5,6,7
iggi,4,20,15,2,5
outer,5,15,20,9,5
flawed,6,2,9,20,5
random,7,5,5,5,20
"""
WEIGHTS = b"not really a network"
WEIGHTS_SHA = hashlib.sha256(WEIGHTS).hexdigest()

GOOD = """\
id: hard-3
version: 1
learner: piers
partners: [iggi, outer, flawed]
held_out: [random]
"""


@pytest.fixture
def fake_pool(monkeypatch):
    """Make the CLI see a pool with FAKE_IDS (so tests don't depend on the real pool module)."""
    monkeypatch.setattr(task_spec, "pool_info", lambda: PoolInfo(ids=FAKE_IDS, groups=dict(FAKE_GROUPS)))


def write_spec(tmp_path: Path, text: str, name: str = "task.yaml") -> Path:
    (tmp_path / "cp.csv").write_text(CP_CSV)
    (tmp_path / "w.pt").write_bytes(WEIGHTS)
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def run_validate(capsys, *paths) -> tuple[int, str, str]:
    code = main(["validate", *map(str, paths)])
    out, err = capsys.readouterr()
    assert "Traceback" not in err and "Traceback" not in out
    return code, out, err


# (kind, spec text, expected "FIELD: message" -- the whole line after the file name unless it ends with "...")
MALFORMED = [
    ("yaml syntax", "id: x\nversion: 1\n  learner: a\n", "line 3, column 10: YAML syntax error: mapping values ..."),
    ("empty file", "# only a comment\n", "<root>: the file is empty ..."),
    ("top level not a mapping", "- piers\n- iggi\n", "<root>: expected a mapping at the top level, got a list"),
    ("missing key", "id: x\nversion: 1\npartners: [iggi]\n", "learner: required key missing"),
    ("unknown key", GOOD + "colour: red\n", "colour: unknown key (allowed: id, version, ..."),
    ("wrong type", GOOD.replace("version: 1", "version: one"), "version: expected an integer >= 1, got 'one'"),
    (
        "negative budget",
        GOOD + "budgets: {smoke: {epochs_per_task: -3}}\n",
        "budgets.smoke.epochs_per_task: expected an integer >= 1, got -3",
    ),
    ("unknown budget key", GOOD + "budgets: {small: {gpus: 8}}\n", "budgets.small.gpus: unknown key ..."),
    (
        "unknown budget preset",
        GOOD + "budgets: {huge: {}}\n",
        "budgets.huge: unknown key (allowed: smoke, small, lite, paper)",
    ),
    ("unknown agent", GOOD.replace("flawed]", "piers-x]"), "partners[2]: unknown agent 'piers-x'"),
    ("duplicate partner", GOOD.replace("flawed]", "iggi]"), "partners[2]: duplicate of partners[0] ('iggi')"),
    (
        "held-out overlaps partners",
        GOOD.replace("[random]", "[outer]"),
        "held_out[0]: 'outer' is also a partner (partners[1])",
    ),
    ("learner held out", GOOD.replace("[random]", "[random, piers]"), "held_out[1]: 'piers' is the learner"),
    ("empty partner list", GOOD.replace("[iggi, outer, flawed]", "[]"), "partners: expected at least 1 entry, ..."),
    (
        "partners wrong type",
        GOOD.replace("[iggi, outer, flawed]", "iggi"),
        "partners: expected a list of pool ids or a mapping {derive: {...}}, got 'iggi'",
    ),
    ("learner wrong type", GOOD.replace("learner: piers", "learner: [piers]"), "learner: expected a pool id or ..."),
    (
        "count larger than available",
        GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: hard, count: 9, cp: cp.csv}}"),
        "partners.derive.count: 9 partners requested but only 3 candidates have CP 3-12 with the learner"
        " after exclusions",
    ),
    (
        "unknown difficulty",
        GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: medium, count: 2, cp: cp.csv}}"),
        "partners.derive.difficulty: expected one of 'easy', 'hard', got 'medium'",
    ),
    (
        "unknown exclusion",
        GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: easy, count: 2, cp: cp.csv, exclude: [NOPE]}}"),
        "partners.derive.exclude[0]: unknown agent or group 'NOPE' (no agent groups were given)",
    ),
    (
        "cp path escapes",
        GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: easy, count: 2, cp: ../cp.csv}}"),
        "partners.derive.cp: path '../cp.csv' escapes the spec's directory",
    ),
    (
        "cp path absolute",
        GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: easy, count: 2, cp: /etc/cp.csv}}"),
        "partners.derive.cp: expected a path relative to the spec's directory, got '/etc/cp.csv'",
    ),
    (
        "weights path escapes",
        GOOD.replace("learner: piers", f"learner: {{weights: ../w.pt, sha256: '{WEIGHTS_SHA}'}}"),
        "learner.weights: path '../w.pt' escapes the spec's directory",
    ),
    (
        "weights missing",
        GOOD.replace("learner: piers", f"learner: {{weights: gone.pt, sha256: '{WEIGHTS_SHA}'}}"),
        "learner.weights: weights file not found: 'gone.pt'",
    ),
    (
        "sha256 mismatch",
        GOOD.replace("learner: piers", f"learner: {{weights: w.pt, sha256: '{'ab' * 32}'}}"),
        f"learner.sha256: does not match the weights file (its sha256 is {WEIGHTS_SHA})",
    ),
    (
        "sha256 read as a number",
        GOOD.replace("learner: piers", f"learner: {{weights: w.pt, sha256: {'1' * 64}}}"),
        f"learner.sha256: expected 64 hexadecimal characters, got {'1' * 64} "
        "(YAML read a number: put the value in quotes)",
    ),
    (
        "bad enum",
        GOOD + "scoring: {bomb_score: half}\n",
        "scoring.bomb_score: expected one of 'zero', 'keep', got 'half'",
    ),
    ("players", GOOD + "players: 3\n", "players: expected 2 (only 2-player tasks are supported for now), got 3"),
    ("bad id", GOOD.replace("id: hard-3", "id: Hard 3"), "id: expected an id of 1-64 characters ..."),
    ("duplicate yaml key", GOOD + "learner: outer\n", "learner: duplicate key (lines 3 and 6)"),
    (
        "burn-in over buffer",
        GOOD + "budgets: {smoke: {burn_in: 600}}\n",
        "budgets.smoke.burn_in: 600 exceeds replay_buffer_size (512)",
    ),
    (
        "too few seeds",
        GOOD + "seeds: {train: [7]}\n",
        "seeds.train: lists 1 seed(s) but budget 'paper' (the default preset: the file sets no budgets.paper) "
        "has 5 runs",
    ),
    (
        "nothing evaluated",
        GOOD + "evaluation: {zero_shot: {enabled: false}, few_shot: {enabled: false}}\n",
        "evaluation: zero_shot and few_shot are both disabled: nothing would be evaluated",
    ),
    (
        "python tag",
        GOOD.replace("learner: piers", "learner: !!python/object/apply:os.system [ls]"),
        "line 3, column 10: YAML syntax error: could not determine a constructor ...",
    ),
]


def _matches(line: str, expected: str) -> bool:
    return line.startswith(expected[:-3]) if expected.endswith("...") else line == expected


@pytest.mark.parametrize(("kind", "text", "expected"), MALFORMED, ids=[m[0] for m in MALFORMED])
def test_malformed_spec_is_reported_with_its_field_path(tmp_path, capsys, fake_pool, kind, text, expected):
    path = write_spec(tmp_path, text)
    code, out, err = run_validate(capsys, path)
    assert code == 2, kind
    assert "ok:" not in out
    lines = err.splitlines()
    assert any(_matches(line, f"{path}: {expected}") for line in lines), f"{kind}: {expected!r} not in\n{err}"
    # every reported error is one "FILE: FIELD: message" line
    for line in lines:
        assert line.startswith(f"{path}: ") or line.startswith("lh-bench: "), line


def test_distinct_kinds_are_many():
    assert len({m[0] for m in MALFORMED}) >= 15
    assert len({m[2] for m in MALFORMED}) == len(MALFORMED)  # no two cases check the same message


def test_all_errors_are_reported_at_once(tmp_path):
    text = """\
    id: Bad Id
    version: 0
    learner: piers
    partners: [iggi, ghost, iggi]
    held_out: [iggi]
    budgets: {smoke: {epochs_per_task: -3, batch_size: 0}}
    """
    path = write_spec(tmp_path, text)
    errors = validate_task_file(path, known_agents=FAKE_IDS)
    fields = [line.split(": ")[1] for line in errors]
    assert fields == [
        "id",
        "version",
        "partners[1]",
        "partners[2]",
        "held_out[0]",
        "budgets.smoke.batch_size",
        "budgets.smoke.epochs_per_task",
    ]
    with pytest.raises(TaskSpecError) as info:
        load_task(path, known_agents=FAKE_IDS)
    assert info.value.exit_code == 2 and info.value.errors == errors
    assert "(and 6 more)" in str(info.value)


def test_errors_in_several_files(tmp_path, capsys, fake_pool):
    good = write_spec(tmp_path, GOOD, "good.yaml")
    bad = write_spec(tmp_path, GOOD.replace("flawed]", "nobody]"), "bad.yaml")
    code, out, err = run_validate(capsys, good, bad, tmp_path / "missing.yaml")
    assert code == 2
    assert f"{bad}: partners[2]: unknown agent 'nobody'" in err.splitlines()
    assert f"{tmp_path / 'missing.yaml'}: <root>: file not found" in err.splitlines()
    assert str(good) + ":" not in err


def test_valid_spec_cli_ok(tmp_path, capsys, fake_pool):
    a, b = write_spec(tmp_path, GOOD, "a.yaml"), write_spec(tmp_path, GOOD.replace("hard-3", "other"), "b.yaml")
    code, out, err = run_validate(capsys, a, b)
    assert (code, out.strip(), err) == (0, "ok: 2 task(s) valid", "")


def test_defaults_and_budget_overrides(tmp_path):
    text = GOOD + "evaluation: {games: 2000}\nbudgets: {small: {eval_games: 77, runs: 2}}\n"
    spec = load_task(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    assert spec.partners == ("iggi", "outer", "flawed") and spec.held_out == ("random",)
    assert spec.scoring.bomb_score == "zero" and spec.encoding == "sad" and spec.players == 2
    assert spec.evaluation.games == 2000 and spec.evaluation.few_shot_updates == 50
    # the paper preset follows the evaluation section; smoke keeps its own scaled-down value; overrides win
    assert spec.budget("paper").eval_games == 2000 and spec.budget("paper").epochs_per_task == 500
    assert spec.budget("smoke").eval_games == task_spec.DEFAULT_BUDGETS["smoke"]["eval_games"]
    assert spec.budget("small").eval_games == 77 and spec.budget("small").runs == 2
    assert spec.budget("small").batch_size == task_spec.DEFAULT_BUDGETS["small"]["batch_size"]
    with pytest.raises(task_spec.LhBenchError):
        spec.budget("huge")


def test_every_budget_has_the_same_keys():
    keys = set(task_spec.BUDGET_KEYS)
    for name, preset in task_spec.DEFAULT_BUDGETS.items():
        # paper takes eval_every / eval_games / few_shot_updates from the evaluation section
        assert (set(preset) - {"protocol"}) | set(task_spec.EVAL_LINKED) == keys, name
    paper = task_spec.DEFAULT_BUDGETS["paper"]  # docs/paper-protocol.md#hyperparameters-of-the-released-scripts
    assert (paper["epochs_per_task"], paper["updates_per_epoch"], paper["batch_size"]) == (500, 200, 32)
    assert (paper["replay_buffer_size"], paper["burn_in"]) == (32768, 10000)


def test_a_budget_presets_protocol_overrides_the_tasks_for_its_runs(tmp_path):
    spec = load_task(write_spec(tmp_path, GOOD), known_agents=FAKE_IDS)
    assert spec.protocol_for("paper") == spec.protocol == task_spec.Protocol()  # the paper's code
    assert spec.protocol_for("lite") == task_spec.Protocol(partner_experience=False)  # the tier's deviation
    assert spec.resolved()["budgets"]["lite"]["protocol"] == {"partner_experience": False}
    text = GOOD + "budgets: {lite: {runs: 1, protocol: {partner_experience: true}}, small: {protocol: {}}}\n"
    own = load_task(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    assert own.protocol_for("lite") == task_spec.Protocol() and own.budget("lite").runs == 1
    assert own.protocol_for("small") == own.protocol
    bad = GOOD + "budgets: {lite: {protocol: {partner_experience: maybe}}}\n"
    with pytest.raises(task_spec.LhBenchError, match="budgets.lite.protocol.partner_experience"):
        load_task(write_spec(tmp_path, bad), known_agents=FAKE_IDS)


def test_round_trip_of_resolved_spec(tmp_path):
    text = GOOD.replace("learner: piers", f"learner: {{weights: w.pt, sha256: '{WEIGHTS_SHA}', id: piers}}")
    text += "scoring: {bomb_score: keep, max_moves: 300}\nencoding: hle\nseeds: {train: [1, 2, 3, 4, 5], eval: 3}\n"
    first = load_task(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    assert first.learner.weights == (tmp_path / "w.pt").resolve() and first.learner.id == "piers"
    resolved = first.resolved()
    again_path = tmp_path / "again.yaml"
    again_path.write_text(yaml.safe_dump(resolved, sort_keys=False))
    again = load_task(again_path, known_agents=FAKE_IDS)
    assert again == first and again.resolved() == resolved
    assert again.source_sha256 != first.source_sha256  # a different file, the same task
    cfg = again.game_config()
    assert (cfg.players, cfg.bomb_score, cfg.max_moves) == (2, "keep", 300)


def test_derived_partners_resolve_and_round_trip(tmp_path):
    text = GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: easy, count: 2, cp: cp.csv}}")
    spec = load_task(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    # random is held out; of iggi, outer, flawed the most compatible pair is iggi-outer (CP 15)
    assert set(spec.partners) == {"iggi", "outer"}
    assert spec.derived_from["difficulty"] == "easy" and spec.derived_from["cp"] == "cp.csv"
    assert spec.derived_from["mean_cp"] == pytest.approx(4.5)
    resolved = spec.resolved()
    assert resolved["partners"] == list(spec.partners)
    (tmp_path / "cp.csv").unlink()  # the resolved form no longer needs the matrix
    errors = validate_task_text(yaml.safe_dump(resolved), "r.yaml", tmp_path, known_agents=FAKE_IDS)
    assert errors == []


def test_hard_partners_are_those_least_compatible_with_each_other(tmp_path):
    text = GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: hard, count: 2, cp: cp.csv}}")
    spec = load_task(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    assert set(spec.partners) == {"iggi", "flawed"}  # CP 2 between them; each 4-6 with the learner


def test_the_learner_may_be_its_own_partner(tmp_path):
    text = GOOD.replace("[iggi, outer, flawed]", "[piers]")
    assert validate_task_file(write_spec(tmp_path, text), known_agents=FAKE_IDS) == []


def test_group_exclusion_in_spec(tmp_path, monkeypatch):
    monkeypatch.setattr(task_spec, "pool_info", lambda: PoolInfo(ids=FAKE_IDS, groups=dict(FAKE_GROUPS)))
    text = GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: easy, count: 2, cp: cp.csv, groups: default}}")
    text = text.replace("count: 2,", "count: 2, exclude: [has:OP],").replace("[random]", "[]")
    spec = load_task(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    # has:OP drops flawed (VDN+OP) and random (SAD+OP), the two closest to piers; easy takes the rest by CP
    assert spec.partners == ("outer", "iggi")


def test_known_agents_as_predicate(tmp_path):
    path = write_spec(tmp_path, GOOD)
    assert validate_task_file(path, known_agents=lambda a: a != "outer") == [
        f"{path}: partners[1]: unknown agent 'outer'"
    ]


def test_a_corrupt_pool_manifest_is_an_error_not_a_skipped_check(tmp_path, monkeypatch):
    from lh_bench.harness.pool import manifest

    bad = tmp_path / "pool.yaml"
    bad.write_text("agents: [unclosed\n")
    monkeypatch.setattr(manifest, "MANIFEST_PATH", bad)
    path = write_spec(tmp_path, GOOD)
    with pytest.raises(task_spec.LhBenchError, match="not valid YAML"):
        validate_task_file(path)


def test_internal_error_has_no_traceback_unless_debug(tmp_path, capsys, monkeypatch, fake_pool):
    path = write_spec(tmp_path, GOOD)

    def boom(*args, **kwargs):
        raise RuntimeError("kaput")

    monkeypatch.setattr(task_spec, "_analyse", boom)
    code, out, err = run_validate(capsys, path)
    assert code == 2 and f"{path}: <root>: internal error while validating (RuntimeError: kaput)" in err
    with pytest.raises(RuntimeError):
        main(["--debug", "validate", str(path)])


def test_schema_is_valid_draft_2020_12():
    import jsonschema

    schema = task_spec.task_schema()
    assert schema["$schema"].endswith("draft/2020-12/schema")
    jsonschema.Draft202012Validator.check_schema(schema)
    assert set(schema["$defs"]["budget"]["properties"]) == {*task_spec.BUDGET_KEYS, "protocol"}


def test_default_cp_matrix_from_the_pool(tmp_path, monkeypatch, fake_pool):
    text = GOOD.replace("[iggi, outer, flawed]", "{derive: {difficulty: easy, count: 2, exclude: [has:OP]}}")
    path = write_spec(tmp_path, text.replace("[random]", "[]"))

    def missing():
        raise task_spec.LhBenchError("nothing shipped")

    monkeypatch.setattr(task_spec, "default_cp_matrix", missing)
    expected = f"{path}: partners.derive.cp: no default CP matrix: nothing shipped; give a CSV path relative to the "
    expected += "spec"
    assert validate_task_file(path) == [expected]
    ids = ["piers", "iggi", "outer", "flawed", "random"]
    M = np.array([[float(v) for v in row.split(",")[1:]] for row in CP_CSV.splitlines()[1:]])
    monkeypatch.setattr(task_spec, "default_cp_matrix", lambda: (M, ids))
    spec = load_task(path)  # groups come from the (fake) pool: has:OP drops flawed and random
    assert spec.partners == ("outer", "iggi") and spec.derived_from["cp"] == "default"


def test_indices_are_those_of_the_file(tmp_path):
    text = GOOD.replace("[iggi, outer, flawed]", "[3, iggi, piers]").replace("[random]", "[{a: 1}, iggi]")
    errors = validate_task_file(write_spec(tmp_path, text), known_agents=FAKE_IDS)
    fields = [line.split(": ")[1] for line in errors]
    assert fields == ["partners[0]", "held_out[0]", "held_out[1]"]
    assert errors[2].endswith("held_out[1]: 'iggi' is also a partner (partners[1])")


json_values = st.recursive(
    st.none() | st.booleans() | st.integers(-5, 10**6) | st.floats(allow_nan=False) | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=6), inner, max_size=3),
    max_leaves=8,
)


@settings(max_examples=100, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(key=st.sampled_from([*task_spec.TOP_ORDER, "extra"]), value=json_values)
def test_any_value_anywhere_gives_lines_not_exceptions(tmp_path, key, value):
    data = yaml.safe_load(GOOD)
    data[key] = value
    errors = validate_task_text(yaml.safe_dump(data), "t.yaml", tmp_path, known_agents=FAKE_IDS)
    for line in errors:
        assert line.startswith("t.yaml: ") and len(line.split(": ", 2)) == 3 and "\n" not in line, line


def test_every_budget_preset_is_a_results_budget_name():
    import json

    from lh_bench.harness.task_spec import BUDGET_NAMES

    schema = json.loads((Path(task_spec.__file__).parent / "results_schema.json").read_text())
    assert schema["properties"]["budget"]["properties"]["name"]["enum"] == list(BUDGET_NAMES)
