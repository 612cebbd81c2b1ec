"""A method defined in a file outside the package, registered through the public seam: the
configuration that names it and that file are the only two files a new method needs. Run by
the command line in a fresh process with two workers, its cells reuse what its kind asks of the
planning (the command line consents to the module with --domain-module), learn with the parameters its kind sets, and the report judges it beside the paper's."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import absprob
from absprob.errors import ParameterError
from absprob.experiments.methods import (
    GENERALIZED_POLICY, METHOD_KINDS, NONE, Method, MethodKind, parse_method, register_method,
)

SRC = str(Path(absprob.__file__).resolve().parents[1])

# reuses the generalized policy, and keeps following it: π-guidance's ψ never decays (ν = 1)
MODULE = '''
from absprob.experiments.methods import GENERALIZED_POLICY, Method, MethodKind, register_method


def read(name, context):
    return Method(name, "steady") if name == "steady" else None


register_method(MethodKind("steady", read, "steady", GENERALIZED_POLICY,
                           policies=lambda method, knowledge, ordering, n, best: [knowledge.generalized[(ordering, n)]],
                           learning=lambda method, base, baselines: base.replace(v=1.0)))
'''

CONFIG = '''
scale = "quick"
seed = 7
block = 3
experiments = ["10"]
domain_module = "steady.py"

[learning]
episodes = 40

[knowledge]
sources = ["S1", "S2", "S3"]
orderings = 2
max_iterations = 10

[fig10]
targets = ["T1", "T2"]
n = 3
executions = 6
methods = ["generalized", "steady", "no_transfer"]

[evaluation]
resamples = 100
'''


def _headers(folder: Path, method: str) -> dict[tuple[int, str], dict]:
    """(ordering, target) -> the stored key of each cell of ``method``."""
    out = {}
    for path in sorted(folder.glob(f"fig10_{method}_n3_*.npz")):
        with np.load(path, allow_pickle=False) as z:
            key = json.loads(str(z["header"]))["key"]
        out[(key["cell"]["ordering"], key["cell"]["target"])] = key
    return out


def test_a_method_from_a_file_outside_the_package_runs_in_an_experiment(tmp_path):
    (tmp_path / "steady.py").write_text(MODULE, encoding="utf-8")
    (tmp_path / "exp.toml").write_text(CONFIG, encoding="utf-8")
    done = subprocess.run([sys.executable, "-m", "absprob", "reproduce", "--config", "exp.toml", "--out", "run",
                           "--jobs", "2", "--no-progress", "--domain-module", "steady.py"], cwd=tmp_path, capture_output=True, text=True,
                          env={"PYTHONPATH": SRC, "PATH": ""}, timeout=600)
    assert done.returncode == 0, done.stderr
    assert sorted(p.name for p in tmp_path.iterdir() if p.name != "__pycache__") == ["exp.toml", "run", "steady.py"]
    cells = tmp_path / "run" / "cells" / "fig10"
    steady, generalized = _headers(cells, "steady"), _headers(cells, "generalized")
    assert sorted(steady) == sorted(generalized) == [(o, t) for o in (0, 1) for t in ("T1", "T2")]
    for where, key in steady.items():
        # the policy its kind hands to the cell is the generalized policy of that ordering
        assert key["policies"] == generalized[where]["policies"] and len(key["policies"]) == 1
        # and its learning parameters differ from the configuration's in the one its kind sets
        changed = {f for f in key["learning"] if key["learning"][f] != generalized[where]["learning"][f]}
        assert changed == {"v"} and key["learning"]["v"] == 1.0 and generalized[where]["learning"]["v"] == 0.95
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert set(summary["fig10"]) >= {"generalized", "steady", "no_transfer"}
    assert summary["fig10"]["steady"]["mean"] != summary["fig10"]["generalized"]["mean"]
    assert "steady beats the generalized policy" in (tmp_path / "run" / "REPORT.md").read_text()


@pytest.fixture
def restored():
    """Leaves the registry as it found it."""
    before = dict(METHOD_KINDS)
    yield
    METHOD_KINDS.clear()
    METHOD_KINDS.update(before)


def test_a_registered_kind_reads_its_names_after_the_shipped_ones(restored):
    kind = register_method(MethodKind("fixed_eps", lambda name, c: Method(name, "fixed_eps") if name.startswith("eps")
                                      else None, "eps<anything>", learning=lambda m, base, b: base.replace(epsilon=0.2)))
    method = parse_method("eps02", (0.25,), 3)
    assert method == Method("eps02", "fixed_eps") and method.record is kind
    assert not method.uses_knowledge and not method.paper
    assert parse_method("generalized", (0.25,), 3).kind == "generalized"
    with pytest.raises(ParameterError, match=r"unknown method 'Q' \(choose from .*; eps<anything>\)"):
        parse_method("Q", (0.25,), 3)


@pytest.mark.parametrize("kind, words", [
    (lambda: MethodKind("no_transfer", lambda n, c: None, "x"), "registered already"),
    (lambda: MethodKind("a b", lambda n, c: None, "x"), "must be an identifier"),
    (lambda: MethodKind("k", lambda n, c: None, "x", plans="all"), "plans = 'all' is not one of"),
    (lambda: MethodKind("k", lambda n, c: None, "x", NONE, policies=lambda *a: []), "plans nothing"),
    (lambda: MethodKind("k", "read", "x", GENERALIZED_POLICY), "read must be callable"),
])
def test_malformed_kinds_are_refused_in_one_line(restored, kind, words):
    with pytest.raises(ParameterError, match=words) as e:
        register_method(kind())
    assert "\n" not in str(e.value)


def test_a_kind_that_reads_a_name_as_another_kind_is_refused(restored):
    register_method(MethodKind("liar", lambda name, c: Method(name, "generalized") if name == "liar" else None, "liar"))
    with pytest.raises(ParameterError, match="a kind's read gives a Method of that name and of its own kind"):
        parse_method("liar", (0.25,), 3)
