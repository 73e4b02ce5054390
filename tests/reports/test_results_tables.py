"""docs/results.md's generated tables are the output of `lh-bench report` on the shipped sets."""

import importlib.util

import pytest
from paths import REPO


def _module():
    spec = importlib.util.spec_from_file_location("results_tables", REPO / "sweeps" / "results_tables.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_results_page_holds_the_tables_the_published_sets_give():
    rt = _module()
    text = (REPO / "docs" / "results.md").read_text()
    _, changed = rt.regenerate(text)
    assert changed == [], f"out of date: {changed}; run python sweeps/results_tables.py"


def test_a_stale_block_is_named_and_rewritten_between_its_markers():
    rt = _module()
    text = (
        "intro\nThe generated tables, unedited:\n\nold\n\n![Figure 3 panels](x.png)\n"
        "The generated tables of the easy task, unedited:\n\n#### kept\n\n![Figure 3 panels, easy task](y.png)\n"
    )
    outputs = {"published:hard-lite": "### Table 1\n| a |", "published:easy-lite": "#### kept"}
    new, changed = rt.regenerate(text, generate=lambda args: outputs[args[0]])
    assert changed == ["hard-lite"]
    assert "\n\n#### Table 1\n| a |\n\n![Figure 3 panels](x.png)" in new
    assert "old" not in new and new.startswith("intro\n") and new.endswith("(y.png)\n")


def test_a_missing_marker_is_an_error_naming_it():
    rt = _module()
    with pytest.raises(ValueError, match="Figure 3 panels"):
        rt.splice("The generated tables, unedited:\n", "The generated tables, unedited:", "![Figure 3 panels](", "x")
