"""The baselines' choice curves: kept compact in the data file, pooled as stats.choice pools
them, on cells worked out by hand."""

from __future__ import annotations

import numpy as np

from absprob.experiments import methods
from absprob.experiments.studies.baselines_choice import at, collect_choice, grid, sampled_episodes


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
