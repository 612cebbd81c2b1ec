"""Code runs only when the command line asks: a module a configuration names (``domain_module``),
in a file of the user's or in a received run folder's config.toml, is imported only when
``--domain-module`` names the same module or ``--trust-config`` is given; otherwise one line
names the module and the options, and nothing of it runs (a marker file it would write stays
absent). Each command runs in a fresh process, as a user's does."""

from __future__ import annotations

import hashlib
import json
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import absprob
from absprob.domains import trusted_modules
from absprob.errors import ConfigError, ParameterError
from absprob.experiments.run.config import parse_config

SRC = str(Path(absprob.__file__).resolve().parents[1])

# registers nothing; leaves a marker beside itself when it runs
HELPER = '''
from pathlib import Path
Path(__file__).with_name("ran.marker").write_text("ran")
'''

CONFIG = '''scale = "quick"
domain_module = "{module}"
experiments = ["sizes"]
block = 2
[learning]
episodes = 20
[knowledge]
sources = ["S1", "S2"]
orderings = 1
max_iterations = 5
[sizes]
n = 2
'''


def absprob_cli(cwd: Path, *argv: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "absprob", *argv], cwd=cwd, capture_output=True, text=True,
                          env={"PYTHONPATH": SRC, "PATH": ""}, timeout=300)


@pytest.fixture
def folder(tmp_path):
    (tmp_path / "helper.py").write_text(HELPER, encoding="utf-8")
    (tmp_path / "exp.toml").write_text(CONFIG.format(module="helper.py"), encoding="utf-8")
    return tmp_path


def test_a_configurations_module_is_not_imported_without_consent(folder):
    done = absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    line = done.stderr.strip()
    assert "\n" not in line and "domain_module = 'helper.py'" in line and str(folder / "helper.py") in line
    assert "--domain-module helper.py" in line and "--trust-config" in line
    assert not (folder / "run").exists()


@pytest.mark.parametrize("consent", [["--domain-module", "helper.py"], ["--trust-config"]])
def test_the_command_line_can_consent(folder, consent):
    done = absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress", *consent)
    assert done.returncode == 0, done.stderr
    assert (folder / "ran.marker").exists()


def test_another_module_on_the_command_line_is_no_consent_for_the_files(folder):
    (folder / "other.py").write_text("X = 1\n", encoding="utf-8")
    done = absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress",
                       "--domain-module", "other.py")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    assert "domain_module = 'helper.py'" in done.stderr


def test_a_received_run_folders_module_never_runs_on_resume_without_consent(folder):
    assert absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress",
                       "--trust-config").returncode == 0
    (folder / "ran.marker").unlink()
    run = folder / "run"
    done = absprob_cli(folder, "reproduce", "--config", str(run / "config.toml"), "--out", str(run), "--no-progress")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    assert "names code the configuration would run" in done.stderr and "\n" not in done.stderr.strip()


def test_a_module_name_is_not_imported_either(tmp_path):
    (tmp_path / "exp.toml").write_text(CONFIG.format(module="this"), encoding="utf-8")
    done = absprob_cli(tmp_path, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress")
    assert done.returncode == 1 and "Beautiful is better" not in done.stdout
    assert "domain_module = 'this' names code the configuration would run" in done.stderr


def test_the_sensitivity_study_never_varies_the_module(folder):
    done = absprob_cli(folder, "sensitivity", "--vary", "domain_module=helper.py", "--out", "study", "--no-progress")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    assert "--vary domain_module: the module is not varied" in done.stderr


def test_in_python_a_configuration_imports_its_module_inside_trusted_modules(tmp_path):
    (tmp_path / "marker_module.py").write_text(HELPER, encoding="utf-8")
    text = CONFIG.format(module="marker_module.py")
    with pytest.raises(ConfigError, match="names code the configuration would run"):
        parse_config(text, str(tmp_path / "c.toml"))
    assert not (tmp_path / "ran.marker").exists()
    with trusted_modules():
        config = parse_config(text, str(tmp_path / "c.toml"))
    assert (tmp_path / "ran.marker").exists() and config.domain_module == str(tmp_path / "marker_module.py")
    (tmp_path / "ran.marker").unlink()
    parse_config(text, str(tmp_path / "c.toml"))  # imported already: accepted, and nothing runs again
    assert not (tmp_path / "ran.marker").exists()
    (tmp_path / "elsewhere.py").write_text(HELPER, encoding="utf-8")
    with pytest.raises(ParameterError, match="names code the configuration would run"):
        config.replace(domain_module=str(tmp_path / "elsewhere.py"))  # a record built in Python is checked the same
    assert not (tmp_path / "ran.marker").exists()


def test_a_run_records_its_modules_hash_and_refuses_a_changed_file(folder):
    assert absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress",
                       "--domain-module", "helper.py").returncode == 0
    run = folder / "run"
    saved = tomllib.loads((run / "config.toml").read_text(encoding="utf-8"))
    assert saved["domain_module_sha256"] == hashlib.sha256(HELPER.encode()).hexdigest()
    assert "domain_module_sha256" not in json.loads((run / "run.json").read_text(encoding="utf-8"))["fingerprint"]
    again = absprob_cli(folder, "reproduce", "--config", str(run / "config.toml"), "--out", str(run), "--no-progress",
                        "--domain-module", "helper.py")
    assert again.returncode == 0 and "0 cells computed" in again.stdout
    (folder / "ran.marker").unlink()
    (folder / "helper.py").write_text(HELPER + "# changed\n", encoding="utf-8")
    changed = absprob_cli(folder, "reproduce", "--config", str(run / "config.toml"), "--out", str(run),
                          "--no-progress", "--trust-config")
    assert changed.returncode == 1 and not (folder / "ran.marker").exists()
    assert "is not the module this run was made with" in changed.stderr and "\n" not in changed.stderr.strip()


def test_with_consent_a_configuration_refused_for_a_value_runs_nothing(folder):
    text = CONFIG.format(module="helper.py").replace("episodes = 20", "episodes = -5")
    (folder / "exp.toml").write_text(text, encoding="utf-8")
    done = absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress", "--trust-config")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    assert "learning: episodes = -5 is out of range" in done.stderr and "\n" not in done.stderr.strip()


def test_a_module_name_is_not_looked_up_in_the_current_folder(folder):
    (folder / "exp.toml").write_text(CONFIG.format(module="helper"), encoding="utf-8")
    done = absprob_cli(folder, "reproduce", "--config", "exp.toml", "--out", "run", "--no-progress", "--trust-config")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    assert "the current folder is not searched: give the file, helper.py" in done.stderr
    done = absprob_cli(folder, "reproduce", "--domain-module", "helper", "--out", "run", "--no-progress")
    assert done.returncode == 1 and not (folder / "ran.marker").exists()
    assert "the current folder is not searched" in done.stderr and "\n" not in done.stderr.strip()
