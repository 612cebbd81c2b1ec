"""The choice probabilities a run's cells keep, and the report's numbers of them, on a tiny run."""

from __future__ import annotations

import dataclasses
import json
import shutil

import numpy as np
import pytest

from absprob.experiments.report.document import write_report
from absprob.experiments.run.runner import cell_job_args, reproduce
from absprob.experiments.run.store import Store

from ..conftest import tiny_config


@pytest.fixture(scope="module")
def choice_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("choice")
    config = tiny_config(experiments=("10", "11"))
    run = reproduce(config, out, jobs=1, progress=False)
    write_report(run, out)
    return out, run


def test_cells_that_reuse_policies_keep_their_choice_probabilities_summed_over_executions(choice_run):
    _, run = choice_run
    for cell, result in run.results.items():
        key, _ = cell_job_args(run.config, run.knowledge, cell)
        if not run.config.method(cell.method).uses_knowledge \
                or not run.config.experiment_named(cell.experiment).kind.reads_choice:
            assert result.choice is None, cell.identity  # no transfer; Fig. 11, whose report reads none
            continue
        assert result.choice.dtype == np.float32
        assert result.choice.shape == (cell.episodes, len(key["policies"]) + 1), cell.identity
        np.testing.assert_allclose(result.choice.sum(axis=1), cell.executions, rtol=1e-6, err_msg=cell.identity)
        assert result.choice.min() >= 0


def test_the_summarys_choice_numbers_are_those_of_the_cells(choice_run):
    out, run = choice_run
    numbers = json.loads((out / "summary.json").read_text())["fig10_choice"]
    exp = run.config.fig10
    assert numbers["episodes"] == [10, 40] and numbers["last"] == 40
    assert sorted(numbers["methods"]) == sorted(m for m in exp.methods if m != "no_transfer")
    for method, got in numbers["methods"].items():
        cells = [r for c, r in run.results.items() if c.experiment == "10" and c.method == method]
        assert got["cells"] == len(cells) == 2 * len(exp.targets)  # every cell holds 3 executions
        for k in (10, 40):
            own, top, others = [], [], []
            for r in cells:  # the mean over cells of each cell's share, its member chosen by hand
                p = r.choice.astype(float) / r.count
                members = p[:, :-1]
                best = max(range(members.shape[1]), key=lambda j: (members[:, j].sum(), -j))
                own.append(p[k - 1, -1])
                top.append(members[k - 1, best])
                others.append(members[k - 1].sum() - members[k - 1, best])
            assert got["at"][str(k)] == pytest.approx({"own": np.mean(own), "most_chosen": np.mean(top),
                                                       "others": np.mean(others)}, abs=1e-9)
        assert got["uniform"] == pytest.approx(np.mean([1 / r.choice.shape[1] for r in cells]))
    text = (out / "REPORT.md").read_text(encoding="utf-8")
    assert "![Fig. 10 choice](figures/fig10_choice.png)" in text and (out / "figures" / "fig10_choice.png").is_file()
    assert "| method | m+1 | 1/(m+1) | k = 10 | k = 40 |" in text


def test_a_transfer_cell_without_choice_is_computed_again_and_a_source_count_cell_is_read(choice_run, tmp_path,
                                                                                          capsys):
    out, run = choice_run
    shutil.copytree(out, tmp_path / "copy")
    old = {}
    with Store(tmp_path / "copy", run.config.fingerprint()) as store:  # two cells of the format before 'choice'
        for experiment in ("10", "11"):
            cell = next(c for c in run.results if c.experiment == experiment and c.method == "L25")
            key, _ = cell_job_args(run.config, run.knowledge, cell)
            store.save_cell(cell, key, dataclasses.replace(run.results[cell], choice=None))
            old[experiment] = cell
    capsys.readouterr()
    again = reproduce(run.config, tmp_path / "copy", jobs=1, progress=False)
    assert again.computed == 1
    assert "without the choice probabilities of PRQ-learning" in capsys.readouterr().err
    np.testing.assert_array_equal(again.results[old["10"]].choice, run.results[old["10"]].choice)
    assert again.results[old["11"]].choice is None  # no report reads it: read as stored
    for cell, result in run.results.items():
        np.testing.assert_array_equal(again.results[cell].mean, result.mean, err_msg=cell.identity)


def test_the_report_says_so_when_a_cell_lacks_its_choice_probabilities(choice_run, tmp_path):
    _, run = choice_run
    results = {c: dataclasses.replace(r, choice=None) if c.method == "L50" and c.experiment == "10" else r
               for c, r in run.results.items()}
    write_report(dataclasses.replace(run, results=results), tmp_path)
    text = (tmp_path / "REPORT.md").read_text(encoding="utf-8")
    assert "Which policy PRQ-learning chooses: not recorded" in text
    assert "fig10_choice" not in json.loads((tmp_path / "summary.json").read_text())
