"""The run folder's lock: odd lock files and a full disk are refused in one line, and a folder
deleted, renamed or replaced under the lock is noticed."""

from __future__ import annotations

import errno
import os
import shutil

import pytest

from absprob.errors import ResultsError
from absprob.experiments.run import lock as lock_module
from absprob.experiments.run.lock import FolderLock


def one_line(error: pytest.ExceptionInfo) -> str:
    text = str(error.value)
    assert "\n" not in text
    return text


def test_a_fifo_as_the_lock_file_is_refused_in_one_line(tmp_path):
    os.mkfifo(tmp_path / ".lock")
    with pytest.raises(ResultsError) as caught:
        FolderLock(tmp_path)
    assert one_line(caught) == (f"{tmp_path / '.lock'}: the lock file {tmp_path / '.lock'} is a pipe, device or "
                                "socket, not a regular file: remove it, and start the run again")
    assert (tmp_path / ".lock").exists()  # left alone


def test_a_character_device_or_folder_as_the_lock_file_is_refused(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / ".lock").symlink_to("/dev/null")  # followed: the device itself is the lock path
    with pytest.raises(ResultsError, match="the lock file /dev/null is a pipe, device or socket"):
        FolderLock(tmp_path / "a")
    (tmp_path / "b" / ".lock").mkdir(parents=True)
    with pytest.raises(ResultsError, match=r"\.lock is a folder, not a regular file"):
        FolderLock(tmp_path / "b")


def test_a_full_disk_while_locking_is_one_line(tmp_path, monkeypatch):
    def full(*args):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(lock_module.os, "pwrite", full)
    with pytest.raises(ResultsError) as caught:
        FolderLock(tmp_path)
    assert one_line(caught).endswith(f"cannot lock the output folder {tmp_path}: the disk is full (the lock file "
                                     f"{tmp_path / '.lock'} holds the process id of the run)")
    monkeypatch.undo()
    FolderLock(tmp_path).release()  # the failed attempt left the folder free


@pytest.mark.parametrize("change", ["delete", "rename", "replace by a file", "delete the lock file"])
def test_a_folder_changed_under_the_lock_is_noticed(tmp_path, change):
    out = tmp_path / "out"
    held = FolderLock(out)
    held.check()
    if change == "delete":
        shutil.rmtree(out)
    elif change == "rename":
        out.rename(tmp_path / "moved")
    elif change == "replace by a file":
        shutil.rmtree(out)
        out.write_text("x")
    else:
        (out / ".lock").unlink()
    with pytest.raises(ResultsError) as caught:
        held.check()
    expected = "lock file" if change == "delete the lock file" else "deleted, renamed or replaced during the run"
    assert expected in one_line(caught) and f"absprob reproduce --out {out}" in str(caught.value)
    held.release()


def test_a_folder_deleted_and_made_again_is_noticed_through_the_lock_file(tmp_path):
    out = tmp_path / "out"
    held = FolderLock(out)
    shutil.rmtree(out)
    out.mkdir()  # may even get the old inode number: the lock file, still open, cannot
    (out / ".lock").write_text("")
    with pytest.raises(ResultsError, match="deleted, renamed or replaced|lock file"):
        held.check()
    held.release()
