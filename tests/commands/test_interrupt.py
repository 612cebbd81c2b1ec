"""Ctrl-C ends every command with one line, "interrupted", and status 130: raised in Python, or
seen by numba as a compiled loop returns (a SystemError whose cause is the KeyboardInterrupt)."""

from __future__ import annotations

import pytest

import absprob.commands.map as map_command
from absprob.cli import main


def _interrupted_in_python(args):
    raise KeyboardInterrupt


def _interrupted_in_a_compiled_loop(args):
    try:
        raise KeyboardInterrupt
    except KeyboardInterrupt as e:
        raise SystemError("<numba function> returned a result with an exception set") from e


@pytest.mark.parametrize("command", [_interrupted_in_python, _interrupted_in_a_compiled_loop])
def test_ctrl_c_is_one_line_and_status_130(monkeypatch, capsys, command):
    monkeypatch.setattr(map_command, "run_check", command)
    assert main(["map", "check", "fv2006"]) == 130
    assert capsys.readouterr().err == "absprob map: interrupted\n"


def test_another_system_error_is_not_taken_for_ctrl_c(monkeypatch):
    def broken(args):
        raise SystemError("a bug")

    monkeypatch.setattr(map_command, "run_check", broken)
    with pytest.raises(SystemError, match="a bug"):
        main(["map", "check", "fv2006"])
