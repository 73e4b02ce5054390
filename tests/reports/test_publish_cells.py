"""sweeps/publish_cells.py copies finished cells into a published set and never overwrites one."""

import importlib.util
import json

from paths import REPO


def _module():
    spec = importlib.util.spec_from_file_location("publish_cells", REPO / "sweeps" / "publish_cells.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _cell(root, name, seed, last_event, few_shot=True, results="{}"):
    cell = root / "cells" / name
    cell.mkdir(parents=True)
    manifest = {"task": "hard", "budget": "lite", "agent": "lh_bench.agents.baselines:ER", "seeds": [seed]}
    (cell / "manifest.json").write_text(json.dumps(manifest))
    (cell / "events.jsonl").write_text(json.dumps({"event": "epoch"}) + "\n" + json.dumps({"event": last_event}))
    (cell / "results.json").write_text(results)
    (cell / "spec.yaml").write_text("id: hard\n")
    if few_shot:
        (cell / "few_shot_ablation.json").write_text("{}")
    return cell


def test_finished_cells_with_their_few_shot_ablation_are_published_once(tmp_path, capsys):
    pc = _module()
    sweep, published = tmp_path / "sweep", tmp_path / "published"
    _cell(sweep, "a", 10, "run_end")
    _cell(sweep, "b", 11, "epoch")  # still running
    _cell(sweep, "c", 12, "run_end", few_shot=False)
    assert pc.publish(sweep / "cells", published) == 0
    assert sorted(p.name for p in (published / "hard-lite").iterdir()) == ["ER-seed10"]
    assert sorted(p.name for p in (published / "hard-lite" / "ER-seed10").iterdir()) == sorted(pc.FILES)
    assert "no few_shot_ablation.json" in capsys.readouterr().out
    assert pc.publish(sweep / "cells", published) == 0  # again: nothing new, nothing rewritten
    assert capsys.readouterr().out.count("->") == 0


def test_a_published_run_that_differs_is_reported_and_left_intact(tmp_path, capsys):
    pc = _module()
    sweep, published = tmp_path / "sweep", tmp_path / "published"
    _cell(sweep, "a", 10, "run_end", results='{"A": 1}')
    dest = published / "hard-lite" / "ER-seed10"
    dest.mkdir(parents=True)
    (dest / "results.json").write_text('{"A": 2}')
    assert pc.publish(sweep / "cells", published) == 1
    assert (dest / "results.json").read_text() == '{"A": 2}'
    assert not (dest / "manifest.json").exists()
    assert "already holds other results.json" in capsys.readouterr().err
