"""Every command that writes a file refuses, before any work and in one line, a destination it
did not make: a character device, a FIFO, a socket, a folder, a symbolic link, an empty name.
Each is left exactly as it was (run as root, a private device node stands for /dev/null)."""

from __future__ import annotations

import os
import stat
from pathlib import Path

import pytest

from absprob.cli import main

from ..support.test_files import kinds, special_targets

SMALL_MAP = "#######\n#.....#\n#.....#\n#######\nsource G0 1 1\ntarget T0 2 5\n"
POLICY = Path(__file__).parents[1] / "data" / "policy_without_fallback_fields.json"


def writers(tmp_path: Path, target: str) -> list[list[str]]:
    """Every (command, option) that writes a file, aimed at ``target``; the work is tiny."""
    small = tmp_path / "small.map"
    small.write_text(SMALL_MAP)
    task = ["--map", str(small)]
    return [
        ["plan", *task, "--goals", "G0", "--out", target],
        ["library", *task, "--goals", "G0", "--delta", "0.5", "--out", target],
        ["library", *task, "--goals", "G0", "--generalized", "--out", target],
        ["policy", "show", str(POLICY), "--goal", "T1", "--png", target],
        ["map", "show", str(small), "--png", target],
        ["learn", *task, "--goal", "T0", "--episodes", "3", "--executions", "2", "--save", target],
        ["learn", *task, "--goal", "T0", "--episodes", "3", "--executions", "2", "--png", target],
    ]


def test_special_destinations_are_refused_in_one_line_and_left_untouched(tmp_path, capsys):
    targets = special_targets(tmp_path)
    assert os.geteuid() != 0 or stat.S_ISCHR(os.lstat(targets["device"]).st_mode)
    before = kinds(targets)
    for path in targets.values():
        for argv in writers(tmp_path, str(path)):
            assert main(argv) == 1, argv
            err = capsys.readouterr().err
            option = argv[-2]
            assert err.count("\n") == 1 and err.startswith(f"absprob {argv[0]}: error: {option} {path} "), (argv, err)
            assert ("not a regular file" in err or "symbolic link" in err or "is a folder" in err), (argv, err)
    assert kinds(targets) == before
    assert (tmp_path / "real.json").read_text() == "kept" and not (tmp_path / "nowhere.json").exists()
    assert not list(tmp_path.glob("*.npz")) and not list(tmp_path.glob("*.png"))  # no suffixed file beside them


@pytest.mark.skipif(os.geteuid() != 0, reason="making a device node needs root")
def test_plan_out_onto_a_device_keeps_the_device(tmp_path, capsys, monkeypatch):
    device = tmp_path / "nulldev"
    os.mknod(device, 0o600 | stat.S_IFCHR, os.makedev(1, 3))
    monkeypatch.chdir(tmp_path)
    assert main(["plan", "--goals", "S1", "--out", "./nulldev"]) == 1
    assert capsys.readouterr().err == ("absprob plan: error: --out ./nulldev is a character device, not a regular "
                                       "file (absprob replaces regular files only)\n")
    assert stat.S_ISCHR(os.lstat(device).st_mode) and os.lstat(device).st_rdev == os.makedev(1, 3)


def test_empty_names_are_refused(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for argv in writers(tmp_path, ""):
        assert main(argv) == 1, argv
        err = capsys.readouterr().err
        assert err == f"absprob {argv[0]}: error: {argv[-2]} is empty; give a file name\n", (argv, err)
    for command in ("reproduce", "sensitivity"):
        assert main([command, "--out", ""]) == 1
        assert capsys.readouterr().err == (f"absprob {command}: error: --out is empty; give a folder name "
                                           "('.' for the current folder)\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["small.map"]


def test_an_output_folder_that_is_a_file_is_refused(tmp_path, capsys):
    (tmp_path / "f").write_text("mine")
    for command in ("reproduce", "sensitivity"):
        assert main([command, "--out", str(tmp_path / "f")]) == 1
        assert capsys.readouterr().err == f"absprob {command}: error: --out {tmp_path / 'f'} exists and is not a folder\n"
    assert (tmp_path / "f").read_text() == "mine"
