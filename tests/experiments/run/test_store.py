"""The results store: atomic, keyed, checksummed; another configuration is refused."""

from __future__ import annotations

import dataclasses
import json
import os
import shutil

import numpy as np
import pytest

from absprob.errors import ResultsError
from absprob.experiments.run.cells import Cell
from absprob.experiments.run.store import CellResult, Store, _array_hash, sha256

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
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == [".lock", ".processes", "run.json"]  # the run lock, no records


def _npz_with_mean_header(root, shape):
    """A stored cell whose ``mean.npy`` header declares ``shape`` over its real 4 values."""
    import io
    import zipfile

    with Store(root, {"a": 1}) as store:
        path = store.save_cell(CELL, KEY, result())
    good = path.read_bytes()
    with zipfile.ZipFile(io.BytesIO(good)) as old, zipfile.ZipFile(path, "w") as new:
        for info in old.infolist():
            data = old.read(info)
            if info.filename == "mean.npy":
                forged = io.BytesIO()
                np.lib.format.write_array_header_1_0(forged, {"descr": "<f8", "fortran_order": False, "shape": shape})
                data = forged.getvalue() + result().mean.tobytes()
            new.writestr(info, data)
    return path


def test_an_npy_header_declaring_a_huge_shape_is_refused_in_one_line(tmp_path, capsys):
    path = _npz_with_mean_header(tmp_path, (10**15,))
    assert Store(tmp_path, {"a": 1}).load_cell(CELL, KEY) is None  # refused before any allocation; recomputed
    assert capsys.readouterr().err.splitlines() == [
        f"absprob: warning: {path}: unreadable (mean.npy declares shape (1000000000000000,) of 8-byte items "
        "(8000000000000000 bytes) but holds 32 bytes); the cell is computed again"]


def test_an_npy_header_declaring_its_true_size_reads(tmp_path):
    _npz_with_mean_header(tmp_path, (4,))
    np.testing.assert_array_equal(Store(tmp_path, {"a": 1}).load_cell(CELL, KEY).mean, result().mean)


@pytest.mark.parametrize("name", ["cells", "planning", "figures"])
def test_a_file_where_a_folder_belongs_is_refused_when_the_store_opens(tmp_path, name):
    (tmp_path / name).write_text("not a folder")
    with pytest.raises(ResultsError) as caught:
        Store(tmp_path, {"a": 1})
    assert str(caught.value) == (f"{tmp_path / name}: a file stands where absprob keeps a folder: move it away, "
                                 "or choose another --out")
    Store(tmp_path / "other", {"a": 1}).close()  # the lock was released on the way out


@pytest.mark.parametrize("change", ["delete", "rename", "replace by a file"])
def test_a_run_folder_changed_mid_run_stops_the_writes(tmp_path, change):
    out = tmp_path / "out"
    store = Store(out, {"a": 1})
    store.save_json("own", "S1", {"k": 1}, {"p": 1})
    if change == "delete":
        shutil.rmtree(out)
    elif change == "rename":
        out.rename(tmp_path / "moved")
    else:
        shutil.rmtree(out)
        out.write_text("x")
    with pytest.raises(ResultsError, match="deleted, renamed or replaced during the run") as caught:
        store.save_cell(CELL, KEY, result())
    assert "\n" not in str(caught.value)
    with pytest.raises(ResultsError, match="deleted, renamed or replaced during the run"):
        store.save_json("own", "S2", {"k": 2}, {"p": 2})
    assert change == "replace by a file" or not out.exists()  # no new folder of the same name
    if change == "rename":  # nothing more went into the moved folder
        assert sorted(p.name for p in (tmp_path / "moved").rglob("*") if p.is_file()) == [
            ".lock", ".processes", store.json_path("own", "S1", {"k": 1}).name, "run.json"]
    store.close()


def test_a_records_folder_deleted_mid_run_stops_the_writes(tmp_path):
    store = Store(tmp_path / "out", {"a": 1}, records=tmp_path / "records")
    shutil.rmtree(tmp_path / "records")
    with pytest.raises(ResultsError, match=f"the records folder {tmp_path / 'records'} was deleted"):
        store.save_cell(CELL, KEY, result())
    assert not (tmp_path / "records").exists()
    store.close()


@pytest.mark.parametrize("name", ["../../../ESCAPED", "/abs/ESCAPED"])
def test_records_never_leave_the_records_folder(tmp_path, name):
    from absprob.support.files import WriteError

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
    (lambda run: (run / "maps").write_text(""), "maps: a file stands where absprob keeps a folder"),
])
def test_a_run_folder_whose_fixed_files_are_not_ours_is_refused_before_any_work(tmp_path, make, message):
    from absprob.errors import AbsprobError as WriteError  # WriteError, or ResultsError for a file in a folder's place

    run = tmp_path / "run"
    run.mkdir()
    make(run)
    before = sorted(p.name for p in run.iterdir())
    with pytest.raises(WriteError, match=message):
        Store(run, {"a": 1})
    assert sorted(p.name for p in run.iterdir()) == before and not (tmp_path / "elsewhere.md").exists()


WINDOWS = ((1, 2), (3, 4))


def windowed() -> CellResult:
    return dataclasses.replace(result(), windows=np.array(WINDOWS, dtype=np.int64),
                               window_gain=np.array([[0.1, 0.2], [0.3, 0.4], [0.5, 0.6]]),
                               window_success=np.array([[0.0, 1.0], [0.5, 1.0], [1.0, 1.0]]))


def test_per_window_means_round_trip_and_other_windows_are_recomputed(tmp_path, capsys):
    store = Store(tmp_path, {"a": 1})
    store.save_cell(CELL, KEY, windowed())
    back = store.load_cell(CELL, KEY, WINDOWS)
    np.testing.assert_array_equal(back.window_gain, windowed().window_gain)
    np.testing.assert_array_equal(back.window_success, windowed().window_success)
    assert store.load_cell(CELL, KEY, ((1, 4),)) is None
    assert "its windows [[1, 2], [3, 4]] are not [evaluation] windows [[1, 4]]; the cell is computed again" \
        in capsys.readouterr().err


def test_cell_stored_before_the_per_window_means_is_recomputed_with_a_message(tmp_path, capsys):
    store = Store(tmp_path, {"a": 1})
    arrays = {n: a for n, a in windowed().arrays().items() if not n.startswith("window")}
    header = {"format": "absprob-results", "version": 1, "kind": "cell", "cell": CELL.identity, "key": KEY,
              "key_sha256": sha256(KEY), "checksums": {n: _array_hash(a) for n, a in arrays.items()}}
    path = store.cell_path(CELL, KEY)
    path.parent.mkdir(parents=True)
    np.savez(path, header=np.array(json.dumps(header)), **arrays)
    assert store.load_cell(CELL, KEY, WINDOWS) is None
    assert "stored without the per-window means of [evaluation] windows (an older format); the cell is computed " \
        "again" in capsys.readouterr().err
def test_read_arrays_equals_numpy_for_every_header_it_reads_itself_or_hands_to_numpy():
    import io
    import zipfile

    from absprob.experiments.run.store import read_arrays

    arrays = {"scalar": np.array(3.5), "curve": np.arange(7.0), "grid": np.asfortranarray(np.arange(6.0).reshape(2, 3)),
              "text": np.array('{"a": 1}'), "counts": np.array([4], dtype=np.int64)}
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    got = read_arrays(buffer.getvalue(), tuple(arrays))
    for name, array in arrays.items():
        assert got[name].dtype == array.dtype and got[name].shape == array.shape
        np.testing.assert_array_equal(got[name], array)
        assert got[name].flags.writeable
    # a header numpy reads but did not write this way (keys in another order) goes to numpy's reader
    header = "{'shape': (2,), 'descr': '<f8', 'fortran_order': False}"
    header += " " * (-(10 + len(header) + 1) % 64) + "\n"
    member = io.BytesIO(b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode("latin1"))
    member.seek(0, 2)
    member.write(np.array([1.0, 2.0]).tobytes())
    odd = io.BytesIO()
    with zipfile.ZipFile(odd, "w") as archive:
        archive.writestr("x.npy", member.getvalue())
    np.testing.assert_array_equal(read_arrays(odd.getvalue(), ("x",))["x"], [1.0, 2.0])


def test_a_cell_whose_member_inflates_far_beyond_its_bytes_is_refused_unread(tmp_path, capsys, monkeypatch):
    """A bomb: 200 MB of zeros deflated to a few hundred kB. Refused on the sizes the members
    declare, before any is inflated (zipfile.ZipFile.read is never called), and computed again."""
    import io
    import zipfile

    from absprob.experiments.run import store as store_module

    with Store(tmp_path, {"a": 1}) as store:
        path = store.save_cell(CELL, KEY, result())
    with zipfile.ZipFile(io.BytesIO(path.read_bytes())) as old, \
            zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as new:
        for info in old.infolist():
            data = old.read(info)
            if info.filename == "m2.npy":
                header = io.BytesIO()
                np.lib.format.write_array_header_1_0(header, {"descr": "<f8", "fortran_order": False,
                                                               "shape": (25_000_000,)})
                data = header.getvalue() + bytes(200_000_000)
            new.writestr(info.filename, data)
    stored = path.stat().st_size
    assert stored < 2_000_000
    monkeypatch.setattr(zipfile.ZipFile, "read", lambda *a, **k: pytest.fail("a member was inflated"))
    assert Store(tmp_path, {"a": 1}).load_cell(CELL, KEY) is None
    [line] = capsys.readouterr().err.splitlines()
    assert f"once inflated, from {stored} bytes stored (at most {16 * stored}): refused unread" in line
    assert store_module.MAX_INFLATION == 16



def test_a_cell_whose_zip_directory_points_before_the_file_is_computed_again(tmp_path, capsys):
    # six bytes of the cell overwritten (found by tests/fuzz/run_fuzz.py) make zipfile place a
    # member before the archive's start: the member reader's struct.error was not caught
    with Store(tmp_path, {"a": 1}) as store:
        path = store.save_cell(CELL, KEY, result())
    data = bytearray(path.read_bytes())
    assert len(data) == 5764  # the cell the fuzz run broke
    for at, byte in [(1508, 250), (4570, 54), (100, 32), (913, 7), (5761, 79), (96, 120)]:
        data[at] = byte
    path.write_bytes(bytes(data))
    assert Store(tmp_path, {"a": 1}).load_cell(CELL, KEY) is None
    [line] = capsys.readouterr().err.splitlines()
    assert str(path) in line and "unreadable (negative seek value" in line


def chosen() -> CellResult:
    """result() of a cell reusing m = 2 policies (4 episodes, 3 executions: each row sums to 3)."""
    rows = np.array([[1.0, 1.0, 1.0], [0.5, 1.5, 1.0], [0.25, 2.0, 0.75], [0.0, 2.5, 0.5]], dtype=np.float32)
    return dataclasses.replace(result(), choice=rows)


def test_choice_probabilities_round_trip_as_float32(tmp_path):
    store = Store(tmp_path, {"a": 1})
    store.save_cell(CELL, KEY, chosen())
    back = store.load_cell(CELL, KEY, options=3, need_choice=True)
    assert back.choice.dtype == np.float32
    np.testing.assert_array_equal(back.choice, chosen().choice)


def test_a_cell_stored_without_choice_probabilities_is_read_unless_they_are_needed(tmp_path, capsys):
    store = Store(tmp_path, {"a": 1})
    store.save_cell(CELL, KEY, result())  # what a cell of the format before 'choice' holds
    back = store.load_cell(CELL, KEY, options=3)
    assert back is not None and back.choice is None and back.steps == 99
    assert capsys.readouterr().err == ""
    assert store.load_cell(CELL, KEY, options=3, need_choice=True) is None
    assert "stored without the choice probabilities of PRQ-learning (an older format); the cell is computed again" \
        in capsys.readouterr().err


@pytest.mark.parametrize("options, rows", [(4, 4), (3, 5), (None, 3)])
def test_choice_probabilities_of_the_wrong_shape_are_recomputed(tmp_path, capsys, options, rows):
    store = Store(tmp_path, {"a": 1})
    choice = np.ones((rows, 3), dtype=np.float32)  # the cell has 4 episodes; options None: m is not checked
    store.save_cell(CELL, KEY, dataclasses.replace(result(), choice=choice))
    assert store.load_cell(CELL, KEY, options=options) is None
    assert "its choice probabilities have the shape" in capsys.readouterr().err
