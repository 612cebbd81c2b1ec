"""A user's domain class from the command line and the configuration: --domain-module and the
``domain_module`` key, with the non-grid example class of tests/domains/test_user_domain.py."""

from __future__ import annotations

import json

import pytest

from absprob.cli import main
from absprob.domains import trusted_modules
from absprob.errors import ConfigError
from absprob.experiments.run.config import parse_config

from ..domains.test_user_domain import MODULE

# the same module under its own class name, so that it cannot meet the other test file's
# registration of "shuttle" in one test session
FERRY = MODULE.replace('"shuttle"', '"ferry"')


@pytest.fixture(scope="module")
def module_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("user") / "ferry_domain.py"
    path.write_text(FERRY, encoding="utf-8")
    return path


def run(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def test_plan_learn_and_library_of_a_registered_class(module_file, tmp_path, capsys):
    policy = tmp_path / "p.json"
    code, out, err = run(capsys, "plan", "--domain", "ferry", "--domain-module", str(module_file), "--map", "line5",
                         "--goals", "s0,s4", "--out", str(policy))
    assert code == 0, err
    assert "line5:s0" in out and "line5:s4" in out
    data = json.loads(policy.read_text(encoding="utf-8"))
    assert data["domain_class"] == "ferry" and data["metadata"]["map"] == "line5"
    # the problem comes from the policy file
    code, out, err = run(capsys, "learn", "--domain", "ferry", "--domain-module", str(module_file), "--policy",
                         str(policy), "--goal", "s2",
                         "--episodes", "30", "--executions", "2")
    assert code == 0, err
    assert "task line5:s2: map line5 (the map" in out
    code, out, err = run(capsys, "learn", "--domain", "ferry", "--domain-module", str(module_file), "--map", "line6",
                         "--goal", "s5", "--episodes", "20", "--executions", "2", "--json")
    assert code == 0, err
    summary = json.loads(out)
    # no transfer on line6 toward s5: W* of always going ahead from a uniform start (eq. 3 by hand:
    # each success 0.8 per step, so E[γ^T] = (0.8γ / (1 - 0.2γ))^k for k stations away)
    step = 0.8 * 0.95 / (1 - 0.2 * 0.95)
    assert summary["W_star"] == pytest.approx(sum(step ** k for k in range(1, 6)) / 5, rel=1e-9)
    library = tmp_path / "lib.json"
    code, out, err = run(capsys, "library", "--domain", "ferry", "--domain-module", str(module_file), "--map", "line5",
                         "--goals", "s0,s4,s2", "--delta", "0.5", "--out", str(library))
    assert code == 0, err
    assert json.loads(library.read_text(encoding="utf-8"))["policies"][0]["domain_class"] == "ferry"
    grouped = tmp_path / "grouped.json"
    code, out, err = run(capsys, "library", "--generalized", "--domain", "ferry", "--domain-module", str(module_file),
                         "--map", "line5", "--goals", "s0,s4,s2", "--out", str(grouped))
    assert code == 0, err
    code, out, err = run(capsys, "library", "show", str(grouped), "--domain-module", str(module_file))
    assert code == 0, err
    assert "line5:s0, line5:s4, line5:s2" in out
    assert f"learn with it: absprob learn --library {grouped} --domain ferry --goal GOAL" in out


@pytest.mark.parametrize("argv, message", [
    (("plan", "--domain", "ferry", "--domain-module", "{dir}/missing.py", "--map", "line5", "--goals", "s0"),
     "--domain-module = '{dir}/missing.py': no such file"),
    (("plan", "--domain", "ferry", "--domain-module", "no_such_module_here", "--map", "line5", "--goals", "s0"),
     "--domain-module = 'no_such_module_here': no module of that name is importable"),
    (("plan", "--domain", "chain", "--domain-module", "{module}", "--map", "line5", "--goals", "s0"),
     "registers no domain class 'chain' (registered: navigation, terrain"),
    (("plan", "--domain", "ferry", "--domain-module", "{module}", "--map", "line5"),
     "--goals is needed: the domain class 'ferry' has no source goals (the goals of line5: s0, s1, s2, s3, s4)"),
    (("plan", "--domain", "ferry", "--domain-module", "{module}", "--goals", "s0"),
     "--map is needed: name a problem of the domain class 'ferry'"),
    (("plan", "--domain", "ferry", "--domain-module", "{module}", "--map", "ring5", "--goals", "s0"),
     "--map 'ring5' is not a problem of the domain class 'ferry': not a line: ring5"),
    (("learn", "--domain", "ferry", "--domain-module", "{module}", "--goal", "s0"),
     "--map is needed: name a problem of the domain class 'ferry'"),
])
def test_bad_input_is_one_line(module_file, capsys, argv, message):
    fill = {"dir": str(module_file.parent), "module": str(module_file)}
    code, out, err = run(capsys, *(a.format(**fill) for a in argv))
    assert code == 1
    assert message.format(**fill) in err and err.count("\n") == 1


def test_policy_show_refuses_a_class_without_a_map_to_draw(module_file, tmp_path, capsys):
    policy = tmp_path / "p.json"
    assert run(capsys, "plan", "--domain", "ferry", "--domain-module", str(module_file), "--map", "line4",
               "--goals", "s3", "--out", str(policy))[0] == 0
    code, out, err = run(capsys, "policy", "show", str(policy), "--goal", "s1", "--domain-module", str(module_file))
    assert code == 1
    assert "is a policy of the domain class 'ferry': policy show draws the cells of a navigation map" in err


CONFIG = """scale = "quick"
domain = "ferry"
domain_module = "{module}"
experiments = ["10"]
block = 3
[learning]
episodes = 20
[knowledge]
map = "line5"
sources = ["s0", "s4"]
orderings = 1
deltas = [0.0]
max_iterations = 10
[fig10]
map = "line7"
targets = ["s6"]
n = 2
executions = 3
methods = ["generalized", "no_transfer"]
[evaluation]
resamples = 100
"""


def test_a_trusted_configuration_imports_its_domain_module_relative_to_its_folder(module_file, tmp_path, capsys):
    path = module_file.parent / "ferry.toml"
    path.write_text(CONFIG.format(module="ferry_domain.py"), encoding="utf-8")
    out_dir = tmp_path / "run"
    code, out, err = run(capsys, "reproduce", "--config", str(path), "--out", str(out_dir), "--jobs", "1",
                         "--no-progress", "--trust-config")
    assert code == 0, err
    assert "2 cells computed" in out
    saved = parse_config((out_dir / "config.toml").read_text(encoding="utf-8"))
    assert saved.domain == "ferry" and saved.domain_module == str(module_file)
    assert "domain_module" not in saved.fingerprint()
    # the run's own config.toml resumes it, from any folder (this process has imported the module)
    code, out, err = run(capsys, "reproduce", "--config", str(out_dir / "config.toml"), "--out", str(out_dir),
                         "--jobs", "1", "--no-progress")
    assert code == 0, err
    assert "0 cells computed, 2 reused" in out


def test_reproduce_takes_the_module_on_the_command_line(module_file, tmp_path, capsys):
    path = tmp_path / "ferry.toml"
    path.write_text(CONFIG.replace('domain_module = "{module}"\n', ""), encoding="utf-8")
    code, out, err = run(capsys, "reproduce", "--config", str(path), "--out", str(tmp_path / "run"), "--jobs", "1",
                         "--no-progress", "--domain-module", str(module_file))
    assert code == 0, err
    assert parse_config((tmp_path / "run" / "config.toml").read_text(encoding="utf-8")).domain_module == str(module_file)


@pytest.mark.parametrize("module, line, message", [
    ('"missing.py"', 3, "domain_module = 'missing.py': no such file"),
    ("3", 3, "domain_module must be a string, got an integer 3"),
])
def test_a_bad_domain_module_key_names_its_line(tmp_path, module, line, message):
    text = CONFIG.replace('"{module}"', module)
    with pytest.raises(ConfigError) as e:
        parse_config(text, str(tmp_path / "c.toml"))
    assert f"c.toml:{line}" in str(e.value) and message in str(e.value)


def test_a_module_that_registers_another_class_is_named(module_file, tmp_path):
    text = CONFIG.format(module=str(module_file)).replace('domain = "ferry"', 'domain = "chain"')
    with pytest.raises(ConfigError, match=r"domain_module = '.*ferry_domain.py' registers no domain class 'chain'"), \
            trusted_modules():
        parse_config(text, str(tmp_path / "c.toml"))
