"""docs/experiments.md's run-time table of every committed study ("Every committed study") is
what benchmarks/study_costs.py computes from the committed files, and the script's model
agrees with values worked out by hand."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "experiments.md").read_text(encoding="utf-8")


def _module():
    spec = importlib.util.spec_from_file_location("study_costs", ROOT / "benchmarks" / "study_costs.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


costs = _module()


def test_the_table_in_the_docs_is_the_scripts():
    assert costs.table() in DOC


def test_the_ray_check_in_the_docs_is_the_scripts():
    assert costs.check_table() in DOC


def test_the_docs_quote_the_check_commands():
    import json

    check = json.loads((costs.RUNTIME / "ray-check.json").read_text(encoding="utf-8"))
    for run in check["runs"]:
        quoted = re.sub(r"--out \S+", "--out DIR", run["command"])
        assert quoted in DOC


def job(kind: str, cpu: float) -> dict:
    return {"kind": kind, "tasks": 1, "seconds": cpu, "cpu": cpu}


HAND = {"cpu": 20.0, "batches": [[job("own", 1.0), job("own", 3.0)],      # 4 of work, longest 3
                                 [job("cross", 1.0), job("cross", 1.0)],  # 2, longest 1
                                 [job("union", 2.0), job("union", 2.0)],  # a round: 4, longest 2
                                 [job("union", 4.0)],                     # a round: 4, longest 4
                                 [job("gen", 1.0), job("gen", 1.0)]]}     # fillers: 2
"""Jobs of 16 CPU seconds in all; the main process 20 - 16 = 4 s."""


@pytest.mark.parametrize("n, expected", [
    (1, 4 + 2 + 10 + 4),                    # everything one after the other
    (2, 3 + 1 + max(10 / 2, 2 + 4, 1) + 4),  # the own batch waits for its 3 s job; LG's rounds 2 + 4
    (10**9, 3 + 1 + (2 + 4) + 4),           # the chain alone
])
def test_planning_time_by_hand(n, expected):
    assert costs.planning_time(HAND, n) == pytest.approx(expected)


def test_dispatch_pays_a_pool_and_a_chunk_per_two_jobs_per_worker():
    over = {"call": 5.0, "chunk": 0.5}
    assert costs.dispatch(9, 2, over) == pytest.approx(5.0 + 3 * 0.5)  # chunks of 4: 3
    assert costs.dispatch(1, 128, over) == pytest.approx(5.5)


def test_a_run_by_hand():
    over = {"startup": 1.0, "call": 0.0, "chunk": 0.0, "driver_per_cell": 0.0}
    run = costs.RunCost(cells=100, seconds=30.0, planning=10.0)
    seconds, learning = costs.run_seconds(run, HAND, 8, over)
    assert learning == pytest.approx(2 * (30.0 - 10.0))
    plan = 10.0 * costs.planning_time(HAND, 8) / costs.planning_time(HAND, 2)
    assert seconds == pytest.approx(1.0 + plan + 40.0 / 8)
    # the driver's time per cell bounds learning from below
    slow = {**over, "driver_per_cell": 1.0}
    assert costs.run_seconds(run, HAND, 8, slow)[0] == pytest.approx(1.0 + plan + 100.0)


def test_the_baselines_steps_are_whole():
    import json

    data = json.loads((ROOT / "docs" / "baselines" / "data.json").read_text(encoding="utf-8"))
    for fig in data.values():
        for method in fig["values"].values():
            for per_target in method["episode_steps"].values():
                for block in per_target:
                    for mean in block:
                        assert abs(mean * fig["episodes"] - round(mean * fig["episodes"])) < 1e-6


def test_the_four_ordering_steps_are_the_reports():
    seconds, computed, reused, steps = costs.run_time("reproduction")
    assert (computed + reused, steps) == (1100, 1_808_883_828)


def test_the_models_numbers_in_the_prose_are_the_files():
    text = re.sub(r"\s+", " ", DOC)
    over, chain_of = costs.overheads(), costs.chains()
    seconds, _, reused, _ = costs.run_time("reproduction")
    fig11 = next(s for s in costs.studies() if s.name == "Fig. 11 on every target")
    for phrase in (f"Ray's start-up ({over['startup']:.1f} s)",
                   f"opens its own pool of Ray workers ({over['call']:.2f} s)",
                   f"each waiting for its last ({1000 * over['chunk']:.0f} ms a chunk)",
                   f"{1000 * over['driver_per_cell']:.1f} ms, a full resume's per cell "
                   f"(docs/reproduction/REPORT.md: {seconds:.1f} s for {reused:,} cells read back)",
                   f"LG's rounds are {len(chain_of['reproduction']['batches'])} batches at 4 orderings, "
                   f"{len(chain_of['population-reference']['batches'])} per population map",
                   f"({fig11.cells:,} cells of Fig. 11 on every target: "
                   f"{fig11.cells * over['driver_per_cell']:.0f} s)"):
        assert phrase in text, phrase


def test_the_checks_numbers_in_the_prose_are_the_files():
    import json

    text = re.sub(r"\s+", " ", DOC)
    check = json.loads((costs.RUNTIME / "ray-check.json").read_text(encoding="utf-8"))
    over, chain = costs.overheads(), costs.chains()["reproduction"]
    one, two = check["runs"]
    study = next(s for s in costs.studies() if s.name == "reproduction, 4 orderings")
    quiet = {**over, "call": 0.0, "chunk": 0.0}
    model1 = costs.run_seconds(study.runs[0], chain, 1, quiet)[0]
    model2 = costs.run_seconds(study.runs[0], chain, 2, over)[0]
    assert model2 > model1  # "the model predicts a run *slower* than with 1"
    aborted = check["aborted"][0]["overhead"]
    for phrase in (f"the {len(chain['batches'])} planning batches each start a pool of Ray workers "
                   f"({len(chain['batches']) * over['call']:.0f} s)",
                   f"took {100 * (one['run_seconds'] / model1 - 1):.0f} % more",
                   f"but {two['run_seconds'] / model2:.1f} times the prediction",
                   f"the load rose from {two['load'][0]:.1f} to {two['load'][1]:.1f}",
                   f"at load {aborted['load']:.1f}",
                   f"its pool start then took {aborted['call']:.1f} s against {over['call']:.1f} s at load "
                   f"{over['load']:.1f}",
                   f"`ray start --head --port {check['head'].split()[4]} --num-cpus 0`"):
        assert phrase in text, phrase
