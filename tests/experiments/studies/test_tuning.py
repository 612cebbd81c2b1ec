"""The tuning's protocol: grids widened until their best value is bracketed, the scores on the
source tasks only, the two folds of the selectors, and the chosen values as a [baselines] table."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from absprob.errors import ParameterError
from absprob.experiments.run.cells import derived_seed
from absprob.experiments.run.config import parse_config
from absprob.experiments.run.runner import compiled
from absprob.experiments.stats.statistics import cumulative_average
from absprob.experiments.studies import tuning
from absprob.learning import run_learning

from ..conftest import tiny_config


def peaked(at: float):
    """A score whose maximum is at ``at`` on a log scale (0 scores lowest), counting its calls."""
    calls = []

    def score(v: float) -> float:
        calls.append(v)
        return -abs(np.log10(v) - np.log10(at)) if v > 0 else -100.0
    return score, calls


def test_a_grid_whose_best_is_inside_is_not_widened():
    score, calls = peaked(0.01)
    t = tuning.bracket(tuning.GRIDS["ucb"], score)
    assert calls == tuning.GRIDS["ucb"].values()  # each value once, nothing more
    assert t.chosen == 0.01 and t.place == "inside" and t.grid[0] < t.chosen < t.grid[-1]


def test_a_best_at_the_top_widens_the_grid_until_it_is_inside():
    score, calls = peaked(100.0)  # the first grid ends at 10: two more values, 31.6 and 100, then 316
    t = tuning.bracket(tuning.GRIDS["ucb"], score)
    assert calls[len(tuning.GRIDS["ucb"].values()):] == [31.6228, 100.0, 316.228]
    assert t.chosen == 100.0 and t.place == "inside" and t.grid[-1] == 316.228
    assert list(t.grid) == sorted(t.grid) and len(t.scores) == len(t.grid)


def test_a_best_at_the_bottom_widens_downwards_where_0_is_not_in_the_domain():
    score, calls = peaked(5e-5)  # Thompson's σ > 0: its grid starts at 0.0005
    t = tuning.bracket(tuning.GRIDS["thompson"], score)
    assert calls[len(tuning.GRIDS["thompson"].values()):] == [0.000158114, 5e-05, 1.58114e-05]
    assert t.chosen == 5e-05 and t.place == "inside"


def test_a_best_at_0_is_the_domains_boundary_and_stops_the_widening():
    calls = []
    t = tuning.bracket(tuning.GRIDS["count_bonus"], lambda v: calls.append(v) or -v)
    assert calls == tuning.GRIDS["count_bonus"].values()
    assert t.chosen == 0.0 and t.place == "boundary"


def test_a_grid_still_unbracketed_after_every_widening_is_an_error():
    with pytest.raises(ParameterError, match=r"ucb: the best value .* is still at the end of its grid after 6"):
        tuning.bracket(tuning.GRIDS["ucb"], lambda v: v, "ucb")


def test_equal_scores_choose_the_smaller_value():
    t = tuning.bracket(tuning.GRIDS["softmax"], lambda v: 1.0 if 0.001 < v < 0.1 else 0.0)
    assert t.chosen == 0.00158114


def test_the_grids_are_anchored_at_the_defaults_half_a_decade_apart():
    assert 0.005 in tuning.GRIDS["softmax"].values() and 1.0 in tuning.GRIDS["ucb"].values()
    assert 0.5 in tuning.GRIDS["thompson"].values() and 0.0 not in tuning.GRIDS["thompson"].values()
    for grid in tuning.GRIDS.values():
        positive = np.array([v for v in grid.values() if v > 0])
        np.testing.assert_allclose(positive[1:] / positive[:-1], np.sqrt(10), rtol=1e-5)


def test_the_folds_swap_the_halves_of_the_sources():
    sources = tuple(f"S{i}" for i in range(1, 7))
    assert tuning.folds(sources) == [(("S1", "S2", "S3"), ("S4", "S5", "S6")), (("S4", "S5", "S6"), ("S1", "S2", "S3"))]
    with pytest.raises(ParameterError, match="at least 4 source tasks"):
        tuning.folds(("S1", "S2", "S3"))


def test_an_exploration_score_is_the_mean_c_K_over_the_sources_by_hand(monkeypatch):
    config = tiny_config(learning=tiny_config().learning.replace(episodes=30))
    monkeypatch.setattr(tuning, "EXECUTIONS", 3)
    score = tuning.exploration_score(config, "optimistic", 0.5)
    learning = config.learning.replace(q_init=0.5)
    finals = [cumulative_average(run_learning(compiled("fv2006", s, 0.95, False), None, learning, 3,
                                              derived_seed(config.seed, f"tuning/optimistic/0.5/{s}")).gains,
                                 axis=1)[:, -1].mean() for s in config.knowledge.sources]
    assert score == pytest.approx(np.mean(finals), abs=1e-15)


def test_a_selectors_fold_learns_the_other_halfs_sources_with_the_value_on_both_sides(tmp_path, monkeypatch):
    base = tiny_config()
    config = base.replace(learning=base.learning.replace(episodes=20),
                          knowledge=dataclasses.replace(base.knowledge, sources=("S1", "S2", "S3", "S4")))
    monkeypatch.setattr(tuning, "EXECUTIONS", 2)
    runs = tuning.SelectorScores(config, tmp_path, jobs=1, backend="loky")
    knowledge, tasks = tuning.folds(config.knowledge.sources)[0]
    fold = tuning.fold_config(config, knowledge, tasks, ("generalized", "generalized-ucb", "L0-ucb"),
                              config.baselines.__class__(generalized_ucb_c=0.3, library_ucb_c=0.3))
    assert fold.knowledge.sources == knowledge and fold.fig10.targets == tasks and fold.fig10.n == len(knowledge)
    assert set(tasks).isdisjoint(knowledge)
    assert fold.cell_learning("L0-ucb").ucb_c == 0.3 and fold.cell_learning("generalized").selector == "softmax"
    scores = runs.scores("ucb", 0.3)
    assert set(scores) == {"generalized", "library"} and all(0.0 <= s <= 1.0 for s in scores.values())
    assert runs.scores("ucb", 0.3) is scores  # cached: a widening never runs a value twice


def test_the_chosen_values_read_back_as_a_baselines_table():
    chosen = [tuning.Tuning("count_bonus", "baselines.count_beta", (0.0, 1.0), (1.0, 0.0), 0.0, "boundary"),
              tuning.Tuning("library-ucb", "baselines.library_ucb_c", (0.1, 0.3, 1.0), (0, 1, 0), 0.316228, "inside")]
    config = parse_config(tuning.baselines_table(chosen), "t.toml")
    assert config.baselines.count_beta == 0.0 and config.baselines.library_ucb_c == 0.316228


def test_the_section_quotes_the_chosen_value_its_neighbours_and_the_boundary():
    data = {"map": "fv2006", "sources": ["S1", "S2", "S3", "S4"], "executions": 10, "episodes": 2000,
            "fold_orderings": 2, "folds": [{}, {}], "rule": "the rule", "other_maps": "another map takes these",
            "no_transfer_score": 0.31234,
            "tunings": [{"name": "count_bonus", "key": "baselines.count_beta", "grid": [0.0, 0.001, 0.01],
                         "scores": [0.3, 0.2, 0.1], "chosen": 0.0, "place": "boundary"},
                        {"name": "library-ucb", "key": "baselines.library_ucb_c", "grid": [0.1, 0.316228, 1.0],
                         "scores": [0.25, 0.33, 0.32], "chosen": 0.316228, "place": "inside"}]}
    text = tuning.section(data)
    assert "| count_bonus | `baselines.count_beta` | 3 values, 0 to 0.01 | **0**: 0.3000 | (none: 0 is the domain's end) " \
           "| 0.001: 0.2000 | boundary |" in text
    assert "| **0.316228**: 0.3300 | 0.1: 0.2500 | 1: 0.3200 | inside |" in text
    assert "For count_bonus the best value is 0" in text and "scored 0.3123 on the same sources" in text
    assert "Another map takes these." in text
