"""The results store: atomic, keyed, checksummed; another configuration is refused."""

from __future__ import annotations

import json
import os

import numpy as np
import pytest

from absprob.errors import ResultsError
from absprob.experiments.cells import Cell
from absprob.experiments.store import CellResult, Store, _array_hash, sha256

CELL = Cell("10", "L25", 3, 1, "T2", 0, 3, 4)
KEY = {"cell": "x", "seed": 5}


def result() -> CellResult:
    return CellResult(np.array([0.1, 0.2, 0.3, 0.4]), np.array([0.0, 0.01, 0.02, 0.03]), np.array([0.3, 0.4, 0.5]), 99,
                      np.array([1.0, 0.75, 0.5]))


def test_cell_round_trip(tmp_path):
    store = Store(tmp_path, {"a": 1})
    path = store.save_cell(CELL, KEY, result())
    back = store.load_cell(CELL, KEY)
    np.testing.assert_array_equal(back.mean, result().mean)
    np.testing.assert_array_equal(back.final, result().final)
    assert back.steps == 99 and path.exists()
    assert not list(tmp_path.rglob("*.tmp"))


def test_another_key_is_not_read(tmp_path):
    store = Store(tmp_path, {"a": 1})
    store.save_cell(CELL, KEY, result())
    assert store.load_cell(CELL, {**KEY, "seed": 6}) is None


@pytest.mark.parametrize("damage", ["truncate", "flip", "empty"])
def test_corrupt_cell_is_detected(tmp_path, damage):
    store = Store(tmp_path, {"a": 1})
    path = store.save_cell(CELL, KEY, result())
    data = bytearray(path.read_bytes())
    if damage == "truncate":
        data = data[: len(data) // 2]
    elif damage == "flip":  # inside the stored 'mean' array: zip CRC or our checksum catches it
        i = data.find(np.array([0.1, 0.2]).tobytes())
        data[i] ^= 0xFF
    else:
        data = bytearray()
    path.write_bytes(bytes(data))
    assert store.load_cell(CELL, KEY) is None


def test_json_records(tmp_path):
    store = Store(tmp_path, {"a": 1})
    store.save_json("own", "S1", {"k": 1}, {"policy": [1, 2]})
    assert store.load_json("own", "S1", {"k": 1}) == {"policy": [1, 2]}
    assert store.load_json("own", "S1", {"k": 2}) is None
    path = store.json_path("own", "S1", {"k": 1})
    path.write_text(path.read_text().replace("[", "[3, ", 1).replace("1,\n", "7,\n"))
    assert store.load_json("own", "S1", {"k": 1}) is None


def test_folder_of_another_configuration_is_refused(tmp_path):
    Store(tmp_path, {"fig10": {"executions": 100}, "seed": 1})
    Store(tmp_path, {"fig10": {"executions": 100}, "seed": 1})  # the same: fine
    with pytest.raises(ResultsError) as info:
        Store(tmp_path, {"fig10": {"executions": 20}, "seed": 1})
    assert "fig10.executions: 20 here, 100 there" in str(info.value)
    assert str(tmp_path) in str(info.value)


def test_output_path_that_is_a_file_is_a_clear_error(tmp_path):
    target = tmp_path / "a-file"
    target.write_text("not a folder")
    with pytest.raises(ResultsError, match=f"{target}"):
        Store(target, {"a": 1})


def test_cell_of_the_format_without_success_rates_is_recomputed(tmp_path):
    # what save_cell wrote before cells kept their success rates: the same header, no "success"
    store = Store(tmp_path, {"a": 1})
    arrays = {n: a for n, a in result().arrays().items() if n != "success"}
    header = {"format": "absprob-results", "version": 1, "kind": "cell", "cell": CELL.identity, "key": KEY,
              "key_sha256": sha256(KEY), "checksums": {n: _array_hash(a) for n, a in arrays.items()}}
    path = store.cell_path(CELL, KEY)
    path.parent.mkdir(parents=True)
    np.savez(path, header=np.array(json.dumps(header)), **arrays)
    assert store.load_cell(CELL, KEY) is None
    store.save_cell(CELL, KEY, result())
    np.testing.assert_array_equal(store.load_cell(CELL, KEY).success, [1.0, 0.75, 0.5])


def test_records_folder_shared_by_two_configurations(tmp_path):
    first = Store(tmp_path / "a", {"a": 1}, records=tmp_path / "records")
    first.save_cell(CELL, KEY, result())
    first.save_json("own", "S1", {"k": 1}, {"p": 2})
    second = Store(tmp_path / "b", {"a": 2}, records=tmp_path / "records")
    assert second.load_cell(CELL, KEY).steps == 99 and second.load_json("own", "S1", {"k": 1}) == {"p": 2}
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == [".lock", "run.json"]  # the run lock (issue 12), no records


@pytest.mark.parametrize("name", ["../../../ESCAPED", "/abs/ESCAPED"])
def test_records_never_leave_the_records_folder(tmp_path, name):
    from absprob.files import WriteError

    run = tmp_path / "run"
    store = Store(run, {"a": 1})
    with pytest.raises(WriteError, match=f"it is outside the output folder {run}"):
        store.save_json("own", name, KEY, {"x": 1})
    with pytest.raises(WriteError, match=f"it is outside the output folder {run}"):
        store.load_json("own", name, KEY)
    cell = store.save_cell(Cell("10", "..", 3, 1, name, 0, 3, 4), KEY, result())  # a cell's name joins with "_"
    assert cell.parent == run / "cells" / "fig10" and cell.name.startswith("fig10_.._n3_o1_")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"] and not (run / "planning").exists()


@pytest.mark.parametrize(("make", "message"), [
    (lambda run: (run / "REPORT.md").symlink_to(run.parent / "elsewhere.md"), "REPORT.md: it is a symbolic link"),
    (lambda run: os.mkfifo(run / "summary.json"), "summary.json: it is a FIFO, not a regular file"),
    (lambda run: (run / "figures").symlink_to(run.parent), "into .*figures: it is a symbolic link"),
    (lambda run: (run / "maps").write_text(""), "into .*maps: it is not a folder"),
])
def test_a_run_folder_whose_fixed_files_are_not_ours_is_refused_before_any_work(tmp_path, make, message):
    from absprob.files import WriteError

    run = tmp_path / "run"
    run.mkdir()
    make(run)
    before = sorted(p.name for p in run.iterdir())
    with pytest.raises(WriteError, match=message):
        Store(run, {"a": 1})
    assert sorted(p.name for p in run.iterdir()) == before and not (tmp_path / "elsewhere.md").exists()
