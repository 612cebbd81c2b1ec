"""``import absprob`` registers the Gymnasium ids cheaply (fresh interpreters), ``python -m
absprob`` is the command line, and render_mode="human" works without pygame."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

import absprob
from absprob.registration import ENV_IDS, optional_ids

SRC = str(Path(absprob.__file__).resolve().parents[1])


def _fresh(code: str) -> str:
    """Run ``code`` in a new interpreter from an empty folder; return its standard output."""
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([SRC, os.environ.get("PYTHONPATH", "")])}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=os.path.dirname(SRC),
                         timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout


def test_import_absprob_imports_neither_gymnasium_nor_numba_nor_matplotlib():
    out = _fresh("import sys, absprob; print(sorted(m for m in ('gymnasium', 'numpy', 'numba', 'matplotlib') "
                 "if m in sys.modules))")
    assert out.strip() == "[]"


def test_import_absprob_then_gymnasium_registers_every_id_and_make_works():
    out = _fresh("import sys, absprob, gymnasium as gym\n"
                 "print(sorted(i for i in gym.registry if i.startswith('absprob/')))\n"
                 "env = gym.make('absprob/Navigation-v0', map='fv2006', goal='T1')\n"
                 "print(env.observation_space.n, 'numba' in sys.modules, 'matplotlib' in sys.modules)")
    ids, made = out.splitlines()
    assert ids == str(sorted({**ENV_IDS, **optional_ids()}))
    assert made == "286 False False"  # an environment needs neither numba nor matplotlib


def test_gymnasium_first_then_absprob_registers_at_once():
    out = _fresh("import gymnasium as gym, absprob\nprint(gym.make('absprob/Terrain-v0', map='task3').observation_space.n)")
    assert out.strip() == "8"


def test_python_dash_m_absprob_is_the_command_line():
    out = subprocess.run([sys.executable, "-m", "absprob", "--version"], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": SRC}, timeout=120)
    assert out.returncode == 0 and out.stdout.strip() == f"absprob {absprob.__version__}"


def test_an_optional_id_is_left_out_when_its_package_cannot_be_imported():
    # sys.modules[name] = None is how Python marks a module as not importable
    out = _fresh("import sys\nsys.modules['minigrid'] = None\nimport absprob, gymnasium as gym\n"
                 "print(sorted(i for i in gym.registry if i.startswith('absprob/')))")
    assert out.strip() == str(sorted(ENV_IDS))


def test_every_id_is_registered_in_this_process():
    for env_id in ENV_IDS:
        assert env_id in gym.registry


@pytest.mark.parametrize("env_id", ["absprob/Navigation-v0", "absprob/Terrain-v0"])
def test_human_render_mode_prints_the_text_picture(env_id, capsys):
    env = gym.make(env_id, render_mode="human")
    env.reset(seed=0)
    env.step(1)
    assert env.render() is None
    printed = capsys.readouterr().out
    assert printed.count("agent A at") == 3 and "last move E" in printed
