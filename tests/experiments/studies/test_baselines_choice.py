"""The baselines' choice curves: kept compact in the data file, pooled as stats.choice pools
them, on cells worked out by hand and on a tiny run end to end."""

from __future__ import annotations

import json

import numpy as np
import pytest

from absprob.experiments import methods
from absprob.experiments.kinds import TransferConfig
from absprob.experiments.run.runner import reproduce
from absprob.experiments.stats.choice import pooled
from absprob.experiments.studies import baselines
from absprob.experiments.studies.baselines_choice import at, collect_choice, grid, sampled_episodes

from ..conftest import tiny_config


def test_the_curves_are_kept_at_the_first_episodes_every_tenth_and_the_quoted_ones():
    assert sampled_episodes(25) == [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 20, 25]
    assert sampled_episodes(2000)[-3:] == [1980, 1990, 2000] and 100 in sampled_episodes(2000)
    assert len(sampled_episodes(2000)) == 10 + 199


def test_the_pooled_probabilities_of_cells_worked_out_by_hand():
    # a cell of 2 executions reusing 2 policies, one of 1 execution reusing 1: sums over executions
    a = np.tile(np.array([1.0, 0.5, 0.5], dtype=np.float32), (25, 1))
    b = np.tile(np.array([0.25, 0.75], dtype=np.float32), (25, 1))
    choice = collect_choice([("L25", 2, a), ("L25", 1, b), ("no_transfer", 2, None)], ["generalized", "L25"], 25)
    assert choice is not None and list(choice["methods"]) == ["L25"]  # generalized has no cells here
    assert choice["quoted"] == [10, 25] and choice["last"] == 25
    curves = choice["methods"]["L25"]
    # π_l: (0.5 + 0.75) / 3; the most chosen member (a's first, b's only): (1 + 0.25) / 3; a's other: 0.5 / 3
    assert at(choice, "L25", 25) == {"own": 0.4167, "most_chosen": 0.4167, "others": 0.1667}
    assert (curves["uniform"], curves["options"]) == (round((2 / 3 + 1 / 2) / 3, 4), round(8 / 3, 4))
    assert (curves["cells"], curves["executions"]) == (2, 3)
    assert collect_choice([("L25", 2, a), ("L25", 1, None)], ["L25"], 25) is None  # one cell without them


def test_the_figure_has_a_row_per_policy_set_and_a_column_per_selector(monkeypatch):
    monkeypatch.setattr(methods, "SUFFIX_SELECTORS", (*methods.SUFFIX_SELECTORS, "softmax"))
    names = ["generalized", "generalized-softmax", "L0", "L0-ucb", "L25-softmax", "L25-oracle", "LG"]
    assert grid(names, [0.0, 0.25], 20) == (["generalized", "L0", "L25", "LG"], ["", "softmax", "ucb", "oracle"])


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("baselines_run")
    config = tiny_config(experiments=("10",), fig10=TransferConfig(
        targets=("T1", "T2"), n=3, executions=4, methods=("generalized", "L25", "L25-ucb", "no_transfer")))
    return out, reproduce(config, out, jobs=1, progress=False)


def test_collect_keeps_the_choice_curves_and_render_draws_them(tiny_run, tmp_path):
    _, run = tiny_run
    data = baselines.collect(run)
    choice = data["fig10"]["choice"]
    assert list(choice["methods"]) == ["generalized", "L25", "L25-ucb"]  # no_transfer reuses nothing
    cells = [(r.count, r.choice) for c, r in run.results.items() if c.method == "L25"]
    expected = pooled(cells, 40)
    k = np.array(choice["episodes"]) - 1
    np.testing.assert_allclose(choice["methods"]["L25"]["own"], expected.own[k], atol=5e-5)
    np.testing.assert_allclose(choice["methods"]["L25"]["most_chosen"], expected.top[k], atol=5e-5)
    # the orderings' lists as the runner's cells hold them: 2 orderings of 2 executions each
    assert [len(o) for o in data["fig10"]["values"]["no_transfer"]["final"]["T1"]] == [2, 2]
    baselines.write_data(tmp_path / "data.json", data)
    again = baselines.load_data(tmp_path / "data.json")
    assert json.dumps(again) == json.dumps(data)
    (tmp_path / "figures").mkdir()
    text, numbers = baselines.render(again, "", "cmd", tmp_path / "figures")
    assert (tmp_path / "figures" / "choice_fig10.png").stat().st_size > 0
    assert "![Fig. 10 choice](figures/choice_fig10.png)" in text
    row = "| L25 | {:.2f} | {:.3f} | ".format(choice["methods"]["L25"]["options"], choice["methods"]["L25"]["uniform"])
    assert row + "{own:.3f} / {most_chosen:.3f} / {others:.3f}".format(**at(choice, "L25", 10)) in text
    assert numbers["fig10"]["choice"]["L25"]["40"] == at(choice, "L25", 40)
