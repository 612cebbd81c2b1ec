"""Numeric options get a range checked before any work, destinations are checked before the
work, and a failed write leaves nothing behind."""

from __future__ import annotations

import errno
import os

import pytest

from absprob.cli import main


@pytest.mark.parametrize("argv, message", [
    (["learn", "--goal", "T1", "--executions", "1000000000000"], "--executions = 1000000000000 is out of range: it must lie in [1, 1000000]"),
    (["learn", "--goal", "T1", "--episodes", "100000000000000"], "--episodes = 100000000000000 is out of range"),
    (["learn", "--goal", "T1", "--horizon", "100000000000000000000"], "--horizon = 100000000000000000000 is out of range: it must lie in [1, 2147483647]"),
    (["learn", "--goal", "T1", "--executions", "1000000", "--episodes", "1000000000"], "needs about 42.6 PiB of memory"),
    (["learn", "--goal", "T1", "--png", "c.xyz"], "--png c.xyz: unknown picture format 'xyz'"),
    (["learn", "--goal", "T1", "--seed", "-1"], "--seed = -1 is out of range"),
    (["map", "show", "fv2006", "--png", "m.png", "--cell-pixels", "100000"], "--cell-pixels = 100000 is out of range: it must lie in [3, 1000]"),
    (["plan", "--goals", "S1", "--max-iterations", "0"], "--max-iterations = 0 is out of range"),
    (["plan", "--goals", "S1", "--epsilon", "nan"], "--epsilon = nan must be a finite number"),
    (["reproduce", "--jobs", "0"], "--jobs = 0 is out of range"),
    (["policy", "show", "p.json", "--goal", "T1", "--gamma", "inf"], "--gamma = inf must be a finite number"),
])
def test_out_of_range_options_end_in_one_line(argv, message, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and message in err, err
    assert os.listdir(tmp_path) == []  # refused before any work: nothing written


def test_cell_pixels_memory_is_checked_before_drawing(capsys, tmp_path, monkeypatch):
    monkeypatch.setattr("absprob.support.checks.physical_memory", lambda: 10**6)
    assert main(["map", "show", "fv2006", "--png", str(tmp_path / "m.png"), "--cell-pixels", "100"]) == 1
    assert "a 21 x 24 map at --cell-pixels 100 needs about 43.3 MiB of memory" in capsys.readouterr().err


def test_full_disk_while_writing_leaves_nothing(capsys, tmp_path, monkeypatch):
    def full(fd):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    out = tmp_path / "p.json"
    assert main(["plan", "--goals", "S1", "--max-iterations", "2", "--out", str(out)]) == 1
    assert capsys.readouterr().err.strip() == f"absprob plan: error: disk full while writing {out}"
    assert os.listdir(tmp_path) == []


def test_unwritable_destinations_are_refused_before_the_work(capsys, tmp_path):
    for argv in (["library", "--delta", "0.5", "--out", str(tmp_path / "no" / "l.json")],
                 ["learn", "--goal", "T1", "--save", str(tmp_path)]):
        assert main(argv) == 1
        err = capsys.readouterr().err
        assert len(err.strip().splitlines()) == 1 and ("does not exist" in err or "is a folder" in err), err
