"""The one reader of each cross-play file format: CP-matrix CSVs and agent tables, and the shipped paper data."""

import pytest

from lh_bench.errors import LhBenchError
from lh_bench.harness.pool import cp_io


def _error(path) -> str:
    with pytest.raises(LhBenchError) as info:
        cp_io.read_cp_csv(path)
    assert info.value.exit_code == 2 and "\n" not in str(info.value) and str(path) in str(info.value)
    return str(info.value)


def test_cp_csv_round_trip_and_every_kind_of_bad_file(tmp_path):
    f = tmp_path / "cp.csv"
    f.write_text(",x,y\nx,1.5,2\ny,3,4.25\n")
    M, ids = cp_io.read_cp_csv(f)
    assert ids == ["x", "y"] and M.tolist() == [[1.5, 2], [3, 4.25]]
    f.write_text(",x,y\nx,1,2\nz,2,1\n")
    assert "row 2 is 'z', expected 'y'" in _error(f)
    f.write_text(",x,y\nx,1,2\n")
    assert "2 columns but 1 rows" in _error(f)
    f.write_text(",x,y\nx,1\ny,3,4\n")
    assert "row 'x' has 1 values, expected 2" in _error(f)
    f.write_text(",x,y\nx,1,oops\ny,2,1\n")
    assert "non-numeric" in _error(f)
    f.write_text(",x,x\nx,1,2\nx,2,1\n")
    assert "duplicate ids" in _error(f)
    f.write_text(",x,y\nx,1,nan\ny,2,1\n")
    assert "NaN or inf" in _error(f)
    assert "cannot read" in _error(tmp_path / "absent.csv")


def test_method_labels():
    assert cp_io.method_label("vdn", "1", "1", "0.25") == "SAD+AUX+OP"
    assert cp_io.method_label("iql", 0, 1, 0.0) == "IQL+OP"
    assert cp_io.method_label("vdn", 0, 0, 0.25) == "VDN+AUX"
    with pytest.raises(ValueError, match="unknown train_method"):
        cp_io.method_label("mappo", 0, 0, 0.0)


def test_agent_table_errors_name_the_file(tmp_path):
    f = tmp_path / "agents.csv"
    f.write_text("agent_id,train_method\na,iql\n")
    with pytest.raises(LhBenchError, match="lacks column"):
        cp_io.read_agent_table(f)
    f.write_text("agent_id,train_method,sad,other_play,aux_pred_weight\na,iql,zero,0,0\n")
    with pytest.raises(LhBenchError, match="bad row for 'a'"):
        cp_io.read_method_groups(f)


def test_the_paper_data_ships_with_the_package():
    M, ids = cp_io.read_cp_csv(cp_io.PAPER_CP)
    sem, sem_ids = cp_io.read_cp_csv(cp_io.PAPER_SEM)
    table = cp_io.read_agent_table(cp_io.PAPER_AGENTS)
    assert M.shape == (100, 100) and sem_ids == ids and set(table) == set(ids)
    assert len(cp_io.agents_with_role(table)) == 20
    roles = cp_io.task_roles(table)
    assert len(roles["easy"]) == 5 and len(roles["hard"]) == 5
