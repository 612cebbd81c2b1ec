"""The population study: the building rule, the gap and similarity computations on hand-built
data, and a tiny run end to end."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
from scipy import stats

from absprob.domains.navigation import load_map, parse_map
from absprob.domains.navigation.generate import building
from absprob.errors import ParameterError, ResultsError
from absprob.experiments.run.cells import Cell
from absprob.experiments.stats.inference import CROSSED, NESTED, Resampling
from absprob.experiments.studies.population import (
    PopulationConfig, building_specs, building_text, check_twin, execution_values, run_population, write_buildings,
)
from absprob.experiments.studies.population_report import render_population
from absprob.experiments.studies.population_stats import (
    building_gap, choose_library, cross_evaluation, nested_mean, population_gap, rank_relations, split_halves,
    verdict,
)
from absprob.experiments.run.config import load_config
from absprob.experiments.run.runner import compiled, parsed_policy, reproduce
from absprob.experiments.run.store import CellResult
from absprob.planning.fallback import coverage
from absprob.planning.grouping import TEST_ITERATIONS

from ..conftest import files_holding, reachable

FEW = Resampling(resamples=200, seed=3, design=CROSSED)


# -- the buildings ---------------------------------------------------------------------------------


def test_thirty_buildings_seeded_varied_distinct_disjoint_andreachable():
    config = PopulationConfig()
    specs = building_specs(config)
    assert len(specs) == 30 and specs == building_specs(PopulationConfig())  # seeded: the same draw again
    assert building_specs(PopulationConfig(seed=1)) != specs
    assert all(200 <= s.cells <= 600 for s in specs) and len({s.cells for s in specs}) >= 25  # sizes vary
    assert [s.label for s in specs[:2]] == ["b01", "b02"] and len({s.layout_seed for s in specs}) == 30
    grids = set()
    for spec in specs:
        navmap = parse_map(building_text(spec, config), spec.label)
        grids.add(navmap.grid)
        sources, targets = navmap.goals_by_role("source"), navmap.goals_by_role("target")
        assert [g.name for g in sources] == [f"S{i}" for i in range(1, 21)]
        assert [g.name for g in targets] == [f"T{i}" for i in range(1, 11)]
        cells = [g.cell for g in navmap.goals]
        assert len(set(cells)) == 30  # distinct cells, so the targets are disjoint from the sources
        assert all(navmap.is_room(c) for c in cells)
        assert set(cells) <= reachable(navmap, cells[0])  # every goal reachable from every other
    assert len(grids) == 30  # 30 different layouts


def test_building_maps_are_generate_building_with_a_comment(tmp_path):
    config = PopulationConfig(buildings=2)
    spec = building_specs(config)[0]
    text = building_text(spec, config)
    assert text.endswith(building(spec.cells, spec.layout_seed, 20, 10, "population-b01"))
    assert text.startswith("; building b01 of the population study")
    paths = write_buildings(config, tmp_path)
    assert sorted(paths) == ["b01", "b02"] and paths["b01"].read_text() == text
    assert load_map(str(paths["b02"])).name == "population-b02"
    write_buildings(config, tmp_path)  # again: the same files, left as they are
    paths["b01"].write_text(text.replace("name population-b01", "name other"))
    with pytest.raises(ResultsError, match="holds another building than b01"):
        write_buildings(config, tmp_path)


@pytest.mark.parametrize("changes, message", [
    ({"buildings": 0}, r"--buildings = 0 is out of range: it must lie in \[1, 999\]"),
    ({"scale": "huge"}, "--scale 'huge' is not a population scale"),
    ({"cells_low": 500, "cells_high": 400}, "population cells_high = 400 is out of range"),
    ({"early": 2000}, "population early = 2000 is out of range"),
    ({"group_test_iterations": 50}, "--group-test-iterations sets LG's merge tests, and the quick scale has no LG"),
    ({"scale": "paper", "group_test_iterations": -1}, r"--group-test-iterations = -1 is out of range"),
])
def test_bad_configurations_are_refused(changes, message):
    with pytest.raises(ParameterError, match=message):
        PopulationConfig(**changes)


# -- the gap on hand-built data --------------------------------------------------------------------


def test_halves_by_ordering():
    """The even-indexed orderings choose, the odd-indexed ones judge, each ordering's executions whole."""
    arrays = [np.array([1.0, 2.0]), np.array([3.0, 4.0]), np.array([5.0, 6.0]), np.array([7.0, 8.0])]
    choose, judge = split_halves(arrays)
    assert [a.tolist() for a in choose] == [[1.0, 2.0], [5.0, 6.0]]
    assert [a.tolist() for a in judge] == [[3.0, 4.0], [7.0, 8.0]]
    with pytest.raises(ParameterError, match="3 ordering"):
        split_halves(arrays[:3])
    with pytest.raises(ParameterError, match="1 ordering"):
        split_halves(arrays[:1])


def _nested(choosing: dict[str, float], judging: dict[str, float]) -> dict[str, list[np.ndarray]]:
    """Per target four orderings of two executions: the choosing value on orderings 0 and 2, the
    judging value on orderings 1 and 3."""
    return {t: [np.array([choosing[t], choosing[t]]), np.array([judging[t]] * 2)] * 2 for t in choosing}


def test_best_library_is_chosen_on_one_half_and_judged_on_the_other():
    # on the choosing half L25 is best (0.5 > 0.4), on the judging half L50 would be (0.9)
    values = {"generalized": _nested({"T1": 0.3, "T2": 0.3}, {"T1": 0.6, "T2": 0.8}),
              "L0": _nested({"T1": 0.1, "T2": 0.1}, {"T1": 0.1, "T2": 0.1}),
              "L25": _nested({"T1": 0.5, "T2": 0.5}, {"T1": 0.5, "T2": 0.5}),
              "L50": _nested({"T1": 0.4, "T2": 0.4}, {"T1": 0.9, "T2": 0.9})}
    gap = building_gap(values, ("L0", "L25", "L50", "L100"), FEW)
    assert gap["chosen"] == "L25"
    assert gap["choosing_means"] == pytest.approx({"L0": 0.1, "L25": 0.5, "L50": 0.4})
    # generalized minus L25 on the judging half: T1 0.6 - 0.5, T2 0.8 - 0.5; no spread within a target
    assert gap["per_unit"] == pytest.approx([0.1, 0.3])
    assert gap["estimate"] == pytest.approx(0.2)
    # crossed: only the targets vary, so the moments give T - 1 = 1 degree of freedom, and the
    # resampled means of two targets drawn from {0.1, 0.3} have the standard deviation 0.1 / √2
    assert gap["df"] == pytest.approx(1.0) and gap["se"] == pytest.approx(0.1 / np.sqrt(2), rel=0.15)
    half = stats.t.ppf(0.975, 1) * gap["se"]
    assert (gap["low"], gap["high"]) == pytest.approx((0.2 - half, 0.2 + half))
    assert gap["positive"] == 2 and gap["rule"].startswith("crossed bootstrap over 2 targets")


def test_a_buildings_orderings_are_crossed_with_its_targets():
    """Each ordering's libraries serve every target of the building: an ordering that lowers the
    library on every target is drawn once for all of them, so the gap's standard error carries it."""
    assert PopulationConfig().resampling.design == CROSSED
    # orderings 0 and 2 choose; of the judging orderings 1 and 3, the library of 3 is 0.2 worse on every target
    ordering = [0.0, 0.0, 0.0, 0.2]
    gen = {t: [np.array([0.5] * 4) for _ in ordering] for t in ("T1", "T2", "T3")}
    lib = {t: [np.array([0.4 - o] * 4) for o in ordering] for t in ("T1", "T2", "T3")}
    gap = building_gap({"generalized": gen, "L25": lib}, ("L25",), FEW)
    assert gap["estimate"] == pytest.approx(0.2) and gap["df"] == pytest.approx(1.0)  # K - 1: the orderings vary
    # the mean of the two drawn orderings' gaps {0.1, 0.3}: standard deviation 0.1 / √2
    assert gap["se"] == pytest.approx(0.1 / np.sqrt(2), rel=0.15)


def test_choose_library_breaks_ties_by_order_and_needs_a_library():
    same = {"T1": [np.array([0.5, 0.5])]}
    assert choose_library({"L50": same, "L25": same}, ("L25", "L50"))[0] == "L25"
    with pytest.raises(ParameterError, match="none of the libraries"):
        choose_library({"L50": same}, ("L0",))


def test_nested_mean_weighs_targets_then_orderings_equally():
    values = {"T1": [np.array([1.0]), np.array([0.0, 0.0, 0.0])], "T2": [np.array([0.2, 0.4])]}
    assert nested_mean(values) == pytest.approx((0.5 + 0.3) / 2)


def test_population_gap_units_are_the_buildings_gaps():
    rng = np.random.default_rng(0)
    pairs, expected = {}, []
    for b, shift in (("b1", 0.05), ("b2", -0.02), ("b3", 0.10)):
        gen = {t: [rng.random(3) + shift for _ in range(4)] for t in ("T1", "T2")}
        lib = {t: [rng.random(3) for _ in range(4)] for t in ("T1", "T2")}
        pairs[b] = (gen, lib)
        expected.append(nested_mean(gen) - nested_mean(lib))
    result = population_gap(pairs, FEW)
    assert result.per_target == pytest.approx(expected)  # equal orderings: pooling keeps their weights
    assert result.estimate == pytest.approx(np.mean(expected))
    assert result.low <= result.estimate <= result.high
    # targets are nested in buildings: the hierarchical bootstrap whatever the declared design
    nested = population_gap(pairs, Resampling(resamples=200, seed=3, design=NESTED))
    assert (result.low, result.high, result.p) == (nested.low, nested.high, nested.p)
    assert result.rule.startswith("paired by target (method minus comparator): hierarchical bootstrap over 3 targets")


def test_verdict_rule():
    assert [verdict(0.01, 0.2), verdict(-0.2, -0.01), verdict(-0.1, 0.1)] == ["holds", "does not hold", "unclear"]


# -- similarity on hand-built data ------------------------------------------------------------------


def test_cross_evaluation_by_hand():
    W = np.array([[0.9, 0.4, 0.2], [0.3, 0.8, 0.6], [0.1, 0.5, 0.5]])
    W_star = np.array([0.5, 1.0, 0.8])
    mean, per_source = cross_evaluation(W, W_star)
    # source 0 on 1 and 2: 0.4/1.0, 0.2/0.8; source 1 on 0 and 2: 0.3/0.5, 0.6/0.8; source 2: 0.1/0.5, 0.5/1.0
    assert per_source == pytest.approx([(0.4 + 0.25) / 2, (0.6 + 0.75) / 2, (0.2 + 0.5) / 2])
    assert mean == pytest.approx(np.mean([0.325, 0.675, 0.35]))
    with pytest.raises(ParameterError, match="square matrix"):
        cross_evaluation(np.ones((2, 3)), np.ones(3))


def test_rank_relations_by_hand():
    gap = [0.1, 0.3, 0.2, 0.5, 0.4]
    rows = rank_relations({"c_10": gap}, {"same": [1, 3, 2, 5, 4], "swap": [1, 2, 3, 4, 5]})
    assert rows[0]["rho"] == pytest.approx(1.0)
    # ranks 1 3 2 5 4 against 1 2 3 4 5: Σd² = 4, ρ = 1 - 6·4 / (5·24) = 0.8
    assert rows[1]["rho"] == pytest.approx(0.8)
    assert rows[1]["p"] == pytest.approx(stats.spearmanr(gap, [1, 2, 3, 4, 5]).pvalue)
    assert rows[1]["p_bh"] >= rows[1]["p"]


# -- the runs' data --------------------------------------------------------------------------------


def _cell(method, target, ordering, block, episodes=20):
    return Cell("10", method, 3, ordering, target, block, 2, episodes)


def _result(final, mean10=None):
    mean = np.zeros(20)
    if mean10 is not None:
        mean[9] = mean10
    final = np.asarray(final, dtype=float)
    return CellResult(mean, np.zeros(20), final, 0, np.full(len(final), 0.5))


def test_execution_values_orders_blocks_and_orderings():
    results = {_cell("L0", "T1", 0, 1): _result([3.0, 4.0]), _cell("L0", "T1", 0, 0): _result([1.0, 2.0]),
               _cell("L0", "T1", 1, 0): _result([5.0, 6.0])}
    values = execution_values(results)
    assert [a.tolist() for a in values["L0"]["T1"]] == [[1.0, 2.0, 3.0, 4.0], [5.0, 6.0]]
    assert execution_values(results, "success")["L0"]["T1"][1].tolist() == [0.5, 0.5]


def test_the_early_twin_must_repeat_the_long_runs_first_episodes():
    long = {_cell("L0", "T1", 0, 0): _result([0.0, 0.0], mean10=0.25)}
    check_twin(long, {_cell("L0", "T1", 0, 0, episodes=10): _result([0.2, 0.3])}, 10, "here")
    with pytest.raises(ResultsError, match="does not repeat the first 10 episodes"):
        check_twin(long, {_cell("L0", "T1", 0, 0, episodes=10): _result([0.2, 0.4])}, 10, "here")


# -- end to end --------------------------------------------------------------------------------------


TINY = dict(buildings=2, sources=3, targets=2, episodes=20, early=5, cells_low=50, cells_high=70, reference=False,
            resampling=FEW)


def test_tiny_study_end_to_end(tmp_path):
    config = PopulationConfig(**TINY)
    out = tmp_path / "study"
    report = run_population(config, out, jobs=1, progress=False, command="absprob population (test)")
    data = json.loads((out / "population.json").read_text())
    assert report.read_text() == render_population(data)  # the document is the data, formatted
    assert (out / "figures" / "population_gaps.png").stat().st_size > 0
    assert (out / "figures" / "population_similarity.png").stat().st_size > 0
    assert data["quantities"] == ["c_5", "c_20", "success"]
    assert [b["label"] for b in data["buildings"]] == ["b01", "b02"]
    for b in data["buildings"]:
        assert 0.0 <= b["unseen_share_mean"] <= 1.0 and 0.0 < b["cross_evaluation"] <= 1.0 + 1e-9
        for q in data["quantities"]:
            gap = b["gaps"][q]
            assert gap["chosen"] in ("L0", "L25", "L50", "L100")
            assert gap["estimate"] == pytest.approx(gap["judging"]["generalized"] - gap["judging"][gap["chosen"]])
    for q in data["quantities"]:  # the population's units are the buildings' gaps
        assert data["population"][q]["per_unit"] == pytest.approx([b["gaps"][q]["estimate"] for b in data["buildings"]])
        assert "hierarchical bootstrap" in data["population"][q]["rule"]
        assert all(b["gaps"][q]["rule"].startswith("crossed bootstrap") for b in data["buildings"])
    assert data["config"]["resampling"]["design"] == "crossed"
    assert "per building the crossed bootstrap" in report.read_text()
    # data without a design (a study made before it was recorded) say the nested rule within buildings
    del data["config"]["resampling"]["design"]
    assert "per building over targets, orderings (paired) and executions" in render_population(data)
    data = json.loads((out / "population.json").read_text())
    assert "| c_20 |" in report.read_text() and "Run time:" in report.read_text()
    assert "group_test_iterations" not in data["config"] and "merge tests" not in report.read_text()
    other = 30 if TEST_ITERATIONS != 30 else 20
    budget = render_population({**data, "config": {**data["config"], "group_test_iterations": other}})
    assert f"LG's merge tests were planned on {other} iterations (an option: LG's rule tests on {TEST_ITERATIONS}" in budget
    full = render_population({**data, "config": {**data["config"], "group_test_iterations": 0}})
    assert "Each of LG's merge tests was the union's full plan (an option" in full
    # "abstract states no source has" are those outside the generalized policy's table: it covers every source
    run = reproduce(load_config(out / "runs" / "b01" / "config.toml"), out / "runs" / "b01", jobs=1, progress=False,
                    records=out / "records")
    k = run.config.knowledge
    policy = parsed_policy(run.knowledge.generalized[(0, 3)])
    assert [coverage(policy, compiled(k.map, s, 0.95, False)).unseen for s in k.sources] == [0, 0, 0]
    # again: every cell read back, the same numbers
    run_population(config, out, jobs=1, progress=False, command="absprob population (test)")
    again = json.loads((out / "population.json").read_text())
    assert all(b["computed"] == 0 for b in again["buildings"])
    assert again["population"] == data["population"]
    # the same folder with another seed is refused before any work
    with pytest.raises(ResultsError, match="holds another building"):
        run_population(PopulationConfig(**{**TINY, "seed": 5}), out, jobs=1, progress=False)


def test_a_copied_study_resumes_with_nothing_computed(tmp_path):
    config = PopulationConfig(**TINY)
    first, second = tmp_path / "first", tmp_path / "second"
    run_population(config, first, jobs=1, progress=False)
    data = json.loads((first / "population.json").read_text())
    shutil.copytree(first, second)
    shutil.rmtree(first)
    run_population(config, second, jobs=1, progress=False)  # the resume: the same command on the copied folder
    again = json.loads((second / "population.json").read_text())
    assert [b["computed"] for b in data["buildings"]] == [96, 96] and [b["computed"] for b in again["buildings"]] == [0, 0]
    assert again["buildings"][0]["means"] == data["buildings"][0]["means"] and again["population"] == data["population"]
    assert files_holding(second, str(first)) == []
    # only the runs' config.toml name a path: the buildings' files where the study now is (each invocation writes them)
    assert files_holding(second, str(second)) == ["runs/b01-c5/config.toml", "runs/b01/config.toml",
                                                  "runs/b02-c5/config.toml", "runs/b02/config.toml"]


def test_lgs_test_budget_reaches_every_buildings_knowledge_only_when_set():
    from absprob.experiments.studies.population import run_config

    sources, targets = ("S1", "S2"), ("T1",)
    plain = run_config(PopulationConfig(scale="paper"), "fv2006", targets, sources)
    assert plain.knowledge.group_test_iterations == TEST_ITERATIONS  # unset: LG's rule
    # unset, it is not in the runs' fingerprint: the population's stores keep theirs
    assert "group_test_iterations" not in json.dumps(plain.fingerprint())
    for option in (0, 50):
        budget = run_config(PopulationConfig(scale="paper", group_test_iterations=option), "fv2006", targets, sources)
        assert budget.knowledge.group_test_iterations == option
        assert (f'"group_test_iterations": {option}' in json.dumps(budget.fingerprint())) == (option != TEST_ITERATIONS)


def test_a_budget_equal_to_lgs_rule_or_beyond_every_plan_is_that_rule_s_key():
    # LG's own budget given explicitly is the unset option (one study folder, no "merge tests" words),
    # and a cap at or past max_iterations is the full-plan tests (planning.grouping.test_budget)
    from absprob.experiments.run.config import scale_config
    from absprob.planning.grouping import FULL_TESTS

    cap = scale_config("paper").knowledge.max_iterations
    assert PopulationConfig(scale="paper", group_test_iterations=TEST_ITERATIONS).group_test_iterations is None
    assert PopulationConfig(scale="paper", group_test_iterations=TEST_ITERATIONS) == PopulationConfig(scale="paper")
    for beyond in (cap, cap + 1):
        assert PopulationConfig(scale="paper", group_test_iterations=beyond).group_test_iterations == FULL_TESTS
    assert PopulationConfig(scale="paper", group_test_iterations=cap - 1).group_test_iterations == cap - 1
