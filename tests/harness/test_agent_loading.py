"""load_policy: every spec form, and one clear LhBenchError line (exit code 2) for every way of failing."""

import sys
import textwrap

import bad_agents
import pytest
from paths import EXAMPLES, HELPERS

from lh_bench.errors import LhBenchError
from lh_bench.harness.agent_loading import load_policy
from lh_bench.harness.pool import load_agent

BAD = HELPERS / "bad_agents.py"
EXAMPLE = EXAMPLES / "random_agent.py"

GOOD_SRC = textwrap.dedent(
    """
    import numpy as np

    class Agent:
        encoding = "hle"

        def __init__(self, temperature=1.0):
            self.temperature = temperature

        def reset(self, batch_size, seed):
            pass

        def act(self, obs, legal, first):
            return legal.argmax(axis=1)
    """
)


def _error(spec, **kw) -> LhBenchError:
    with pytest.raises(LhBenchError) as info:
        load_policy(spec, **kw)
    err = info.value
    assert err.exit_code == 2
    assert "\n" not in str(err), str(err)
    assert repr(spec.strip())[1:-1] in str(err)  # names the spec
    return err


def test_file_spec_loads_the_example():
    pol = load_policy(f"{EXAMPLE}:RandomAgent")
    assert pol.encoding == "hle" and type(pol).__name__ == "RandomAgent"


def test_relative_file_spec_and_kwargs(tmp_path, monkeypatch):
    (tmp_path / "mine.py").write_text(GOOD_SRC)
    monkeypatch.chdir(tmp_path)
    pol = load_policy("mine.py:Agent", temperature=0.5)
    assert pol.temperature == 0.5


def test_dotted_module_from_the_current_directory(tmp_path, monkeypatch):
    pkg = tmp_path / "lhb_test_pkg"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "agents.py").write_text(GOOD_SRC)
    monkeypatch.chdir(tmp_path)
    monkeypatch.setattr(sys, "path", [p for p in sys.path if p not in ("", str(tmp_path))])
    monkeypatch.delitem(sys.modules, "lhb_test_pkg", raising=False)
    pol = load_policy("lhb_test_pkg.agents:Agent")
    assert type(pol).__name__ == "Agent"


def test_bad_objects_are_rejected_with_their_reason():
    for attr, phrase in bad_agents.LOAD_ERRORS.items():
        err = _error(f"{BAD}:{attr}")
        assert phrase in str(err), (attr, str(err))


def test_missing_module_and_file():
    err = _error("lhb_no_such_module_xyz:Agent")
    assert "module 'lhb_no_such_module_xyz' not found" in str(err)
    err = _error("does/not/exist.py:Agent")
    assert "file does/not/exist.py not found" in str(err)


def test_syntax_error_names_file_and_line(tmp_path):
    f = tmp_path / "broken.py"
    f.write_text("x = 1\ndef oops(:\n    pass\n")
    err = _error(f"{f}:Agent")
    assert "syntax error" in str(err) and "line 2" in str(err)


def test_import_error_inside_module_is_not_reported_as_missing_module(tmp_path, monkeypatch):
    (tmp_path / "needs_dep_mod.py").write_text("import lhb_definitely_missing_dep\n")
    monkeypatch.chdir(tmp_path)
    monkeypatch.delitem(sys.modules, "needs_dep_mod", raising=False)
    err = _error("needs_dep_mod:Agent")
    assert "importing module 'needs_dep_mod' failed" in str(err)
    assert "lhb_definitely_missing_dep" in str(err)
    (tmp_path / "raises_mod.py").write_text("raise RuntimeError('bad config\\nmore')\n")
    err = _error(f"{tmp_path / 'raises_mod.py'}:Agent")
    assert "RuntimeError: bad config | more" in str(err)


def test_malformed_specs():
    for spec in ("", "   ", "mod:", ":Agent"):
        with pytest.raises(LhBenchError) as info:
            load_policy(spec)
        assert info.value.exit_code == 2 and "\n" not in str(info.value)


def test_pool_ids_are_not_code_specs():
    err = _error("piers")
    assert "expected MODULE:CLASS or FILE.py:CLASS" in str(err)


def test_load_agent_builds_pool_ids_and_code_specs():
    pol = load_agent("piers")
    assert pol.encoding == "hle" and type(pol).__name__ == "RuleBasedPolicy"
    assert type(load_agent(f"{EXAMPLE}:RandomAgent")).__name__ == "RandomAgent"
    with pytest.raises(LhBenchError) as info:
        load_agent("nobody")
    assert info.value.exit_code == 2 and "'nobody': unknown pool id" in str(info.value)


def test_a_non_policy_is_rejected(tmp_path):
    (tmp_path / "not_policy.py").write_text("class Thing:\n    pass\n")
    err = _error(f"{tmp_path / 'not_policy.py'}:Thing")
    assert "missing encoding, reset, act" in str(err)
