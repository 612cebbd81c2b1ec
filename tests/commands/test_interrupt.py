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


def test_ctrl_c_stops_a_long_learn_within_a_block_of_episodes():
    """SIGINT to ``absprob learn`` on a run of billions of steps (2,000,000 random walks to the
    goal, minutes of work): every execution stops within a block of episodes (4 of these walks
    with H = 10^6), so the command ends soon after with its one line and status 130. The kernels are made ready first, and the signal is
    sent two seconds after the command starts: by then it is inside the compiled loop."""
    import signal
    import subprocess
    import sys
    import time
    from pathlib import Path

    import absprob

    script = (
        "import sys\n"
        "from absprob.cli import main\n"
        "from absprob.learning import LearningConfig, run_learning\n"
        "from absprob.tasks.compiled import Task, compile_task\n"
        "run_learning(compile_task(Task('fv2006', 'S1')), None, LearningConfig(episodes=1))  # compiled or loaded\n"
        "print('ready', flush=True)\n"
        "sys.exit(main(['learn', '--goal', 'S1', '--executions', '1', '--threads', '1', '--episodes', '2000000',\n"
        "               '--epsilon', '1', '--horizon', '1000000', '--allow-long']))\n")
    child = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             env={"PYTHONPATH": str(Path(absprob.__file__).resolve().parents[1]), "PATH": ""})
    try:
        assert child.stdout is not None and child.stdout.readline() == "ready\n"
        time.sleep(2.0)
        child.send_signal(signal.SIGINT)
        sent = time.monotonic()
        out, err = child.communicate(timeout=60)
    finally:
        child.kill()
    assert time.monotonic() - sent < 30
    assert child.returncode == 130, err[-2000:]
    assert err == "absprob learn: interrupted\n" and out == ""
