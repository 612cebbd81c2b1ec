"""Shared-memory entries of a killed run are removed by the next run on its folder, and only
those of the gone processes the folder lists."""

from __future__ import annotations

import os

import pytest

from absprob.experiments.run import leftovers
from absprob.experiments.run.store import Store

GONE = 2**22 + 12345  # above Linux's largest pid: no such process


def entries(place, pid):
    semaphore, folder = place / f"sem.loky-{pid}-0oyvyi8b", place / f"joblib_memmapping_folder_{pid}_4704_46b7"
    semaphore.write_bytes(b"\0" * 32)
    folder.mkdir()
    (folder / "array.pkl").write_bytes(b"x")
    return [semaphore, folder]


def test_the_next_run_removes_the_entries_of_the_gone_processes_it_lists(tmp_path, monkeypatch):
    place = tmp_path / "shm"
    place.mkdir()
    monkeypatch.setattr(leftovers, "SHARED", (place,))
    out = tmp_path / "out"
    out.mkdir()
    (out / ".processes").write_text(f"{GONE}\n{os.getpid()}\n")
    killed = entries(place, GONE)
    alive = entries(place, os.getpid())  # a run still alive (this process)
    unlisted = entries(place, GONE + 1)  # gone, but never a run of this folder
    other = place / "sem.mp-1234"
    other.write_text("x")
    Store(out, {"a": 1}).close()
    assert [p.exists() for p in killed] == [False, False]
    assert all(p.exists() for p in alive + unlisted) and other.exists()
    assert (out / ".processes").read_text() == f"{os.getpid()}\n"


def test_an_unreadable_list_is_replaced(tmp_path, monkeypatch):
    monkeypatch.setattr(leftovers, "SHARED", (tmp_path / "none",))
    (tmp_path / ".processes").write_bytes(b"\xff\xfe not a list")
    assert leftovers.clean_and_record(tmp_path) == 0
    assert (tmp_path / ".processes").read_text() == f"{os.getpid()}\n"


@pytest.mark.skipif(not os.path.isdir("/dev/shm"), reason="no /dev/shm")
def test_the_real_places_are_dev_shm_and_the_temporary_folder():
    import tempfile
    from pathlib import Path

    assert leftovers.SHARED == (Path("/dev/shm"), Path(tempfile.gettempdir()))
