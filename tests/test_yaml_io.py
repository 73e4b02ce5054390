"""The one YAML reader (lh_bench/yaml_io.py): the same data as yaml.safe_load for ordinary files, and a one-line
refusal, in milliseconds, for bombs, deep nesting, cycles, unsafe tags and oversized files; nothing else in the
package parses YAML."""

from __future__ import annotations

import re
import time

import pytest
import yaml
from hostile_files import billion_laughs
from test_architecture import package_modules

from lh_bench.yaml_io import Limits, YamlError, load_yaml_file, load_yaml_text, parse_yaml_text


@pytest.mark.parametrize(
    "text",
    [
        "a: 1\nb: [x, y, {c: 2.5}]\n",
        "base: &b {x: 1, y: 2}\nmore: {<<: *b, z: 3}\nagain: *b\n",
        "- 2021-01-01\n- ~\n- yes\n- 0x1f\n",
        "",
        "just a string\n",
    ],
)
def test_ordinary_yaml_reads_as_safe_load_does(text):
    assert load_yaml_text(text) == yaml.safe_load(text)


def test_the_shipped_pool_manifest_reads_as_safe_load_does():
    from lh_bench.harness.pool import MANIFEST_PATH

    assert load_yaml_file(MANIFEST_PATH) == yaml.safe_load(MANIFEST_PATH.read_text())


@pytest.mark.parametrize(
    "text, problem, line",
    [
        (billion_laughs(), "expands to more than 100000 nodes", 6),
        ("a: " + "[" * 60 + "]" * 60, "nested deeper than 50 levels", 1),
        ("a: &x [1, *x]\n", "a cycle", 1),
        ("x: !!python/object/apply:os.system [echo]\n", "could not determine a constructor", 1),
        ("a: [1\n", "YAML syntax error", 2),
        ("a: 1\n---\nb: 2\n", "but found another document", 2),
        ("a: " + "7" * 5000, "cannot be read", None),
    ],
)
def test_hostile_yaml_is_one_line_at_once(text, problem, line):
    t0 = time.monotonic()
    with pytest.raises(YamlError) as info:
        load_yaml_text(text, "f.yaml")
    assert time.monotonic() - t0 < 2
    err = info.value
    assert problem in err.problem and err.line == line and err.exit_code == 2
    assert str(err).startswith("f.yaml: ") and "\n" not in str(err)


def test_limits_are_parameters():
    small = Limits(max_bytes=20, max_depth=2, max_nodes=5, max_aliases=1)
    for text, problem in (
        ("a: 123456789012345678901", "bytes"),
        ("a: {b: {c: 1}}", "nested deeper"),
        ("[1, 2, 3, 4, 5]", "expands"),
        ("- &a 1\n- *a\n- *a", "aliases"),
    ):
        with pytest.raises(YamlError, match=problem):
            parse_yaml_text(text, "s", small)


def test_files_are_read_only_as_far_as_the_limit(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("# " + "x" * 100 + "\n")
    with pytest.raises(YamlError, match="more than 50 bytes"):
        load_yaml_file(big, Limits(max_bytes=50))
    with pytest.raises(YamlError, match="file not found"):
        load_yaml_file(tmp_path / "none.yaml")
    with pytest.raises(YamlError, match="is a directory"):
        load_yaml_file(tmp_path)
    (tmp_path / "bin.yaml").write_bytes(b"a: \xff\n")
    with pytest.raises(YamlError, match="not a UTF-8 text file"):
        load_yaml_file(tmp_path / "bin.yaml")


def test_nothing_else_parses_yaml():
    parse = re.compile(r"\byaml\.(safe_load|load|compose|full_load|unsafe_load|load_all|safe_load_all)\(")
    offenders = [
        f"{path}:{i}"
        for name, path in package_modules().items()
        if name != "lh_bench.yaml_io"
        for i, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1)
        if parse.search(line)
    ]
    assert not offenders, offenders
