"""``absprob population``: bad input refused in one line before any work."""

from __future__ import annotations

import os

import pytest

from absprob.cli import main


def _error(capsys, argv) -> str:
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1, err  # one line, no traceback
    return err


@pytest.mark.parametrize("argv, message", [
    (["--buildings", "0"], "absprob population: error: --buildings = 0 is out of range: it must lie in [1, 999]"),
    (["--buildings", "-3"], "--buildings = -3 is out of range"),
    (["--scale", "huge"], "absprob population: error: --scale 'huge' is not a population scale (choose from quick, "
                          "medium, paper)"),
    (["--workers", "0"], "--jobs = 0 is out of range"),
    (["--family", "mazes"], "absprob population: error: --family 'mazes' is not a population family (choose from "
                            "buildings, minigrid, both)"),
    (["--group-test-iterations", "50"], "absprob population: error: --group-test-iterations sets LG's merge tests, "
                                        "and the quick scale has no LG: give --scale paper, or leave it out"),
    (["--scale", "paper", "--group-test-iterations", "-1"], "--group-test-iterations = -1 is out of range"),
])
def test_bad_options(tmp_path, capsys, argv, message):
    out = tmp_path / "out"
    assert message in _error(capsys, ["population", *argv, "--out", str(out), "--no-progress"])
    assert not out.exists()  # refused before any work


def test_out_that_is_a_file(tmp_path, capsys):
    (tmp_path / "f").write_text("mine")
    err = _error(capsys, ["population", "--out", str(tmp_path / "f"), "--no-progress"])
    assert f"--out {tmp_path / 'f'} exists and is not a folder" in err
    assert (tmp_path / "f").read_text() == "mine"


def test_out_whose_report_is_a_link(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (tmp_path / "elsewhere.md").write_text("not ours")
    os.symlink(tmp_path / "elsewhere.md", out / "POPULATION.md")
    err = _error(capsys, ["population", "--buildings", "1", "--out", str(out), "--no-progress"])
    assert "POPULATION.md: it is a symbolic link" in err
    assert (tmp_path / "elsewhere.md").read_text() == "not ours" and not (out / "maps").exists()


def test_out_whose_maps_folder_is_a_link(tmp_path, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (tmp_path / "other").mkdir()
    os.symlink(tmp_path / "other", out / "maps")
    err = _error(capsys, ["population", "--buildings", "1", "--out", str(out), "--no-progress"])
    assert "maps: it is a symbolic link" in err and not os.listdir(tmp_path / "other")


def test_a_study_beyond_an_hour_needs_allow_long(tmp_path, capsys):
    out = tmp_path / "out"
    err = _error(capsys, ["population", "--buildings", "200", "--scale", "paper", "--workers", "1", "--out", str(out),
                          "--no-progress"])
    assert "the population study (200 buildings and fv2006 at the paper scale) implies up to about" in err
    assert "give --allow-long to run it anyway" in err


def test_the_minigrid_family_without_minigrid_says_how_to_install_it(tmp_path, capsys, monkeypatch):
    import sys

    monkeypatch.setitem(sys.modules, "minigrid", None)  # import minigrid now raises ImportError
    out = tmp_path / "out"
    err = _error(capsys, ["population", "--family", "minigrid", "--out", str(out), "--no-progress"])
    assert "MiniGrid is not installed: install it with pip install 'absprob[minigrid]'" in err
    assert not out.exists()
