"""The population's design at the paper's size: the crossed scales, the choice by ordering halves,
the c_10 twin's executions and its power computation, the families reported apart and pooled."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

from absprob.errors import ParameterError, ResultsError
from absprob.experiments.run.cells import Cell, cell_seed, experiment_cells
from absprob.experiments.run.config import load_config
from absprob.experiments.run.store import CellResult
from absprob.experiments.stats.inference import CROSSED, Resampling
from absprob.experiments.studies import population
from absprob.experiments.studies.population import (
    POPULATION_SCALES, PopulationConfig, PopulationScale, check_twin, early_twin, population_rows, run_config,
    run_population,
)
from absprob.experiments.studies.population_power import (
    PILOTS, executions_needed, half_width, variance_components,
)
from absprob.experiments.studies.population_report import render_population, summary_paragraph
from absprob.experiments.studies.population_stats import building_gap, judging_pair

FEW = Resampling(resamples=200, seed=3, design=CROSSED)
DOCS = Path(__file__).resolve().parents[3] / "docs" / "population"
PILOT_FILE = DOCS / "pilot-2026-12-24.json"
"""The quick study of 2026-12-24 (halves by position), kept as the power computation's pilot."""


# -- the scales ------------------------------------------------------------------------------------


def test_the_paper_scale_is_20_orderings_of_5_executions_and_reaches_the_runs():
    paper = POPULATION_SCALES["paper"]
    assert (paper.orderings, paper.per_ordering, paper.executions, paper.block) == (20, 5, 100, 5)
    assert [(s.orderings, s.executions) for s in (POPULATION_SCALES["quick"], POPULATION_SCALES["medium"])] == [
        (4, 8), (4, 40)]
    run = run_config(PopulationConfig(scale="paper"), "fv2006", ("T1", "T2"), tuple(f"S{i}" for i in range(1, 21)))
    assert run.knowledge.orderings == 20 and run.fig10.executions == 100 and run.block == 5
    cells = [c for c in experiment_cells(run, "10") if c.method == "generalized" and c.target == "T1"]
    # one block of 5 per ordering: every ordering serves the target with 5 executions
    assert sorted((c.ordering, c.block, c.executions) for c in cells) == [(o, 0, 5) for o in range(20)]


@pytest.mark.parametrize("args, message", [
    ((3, 2), "even number of orderings"),
    ((0, 2), "even number of orderings"),
    ((4, 5), r"the block \(2\) must divide the executions per ordering \(5\)"),
])
def test_a_scale_needs_even_orderings_and_a_dividing_block(args, message):
    with pytest.raises(ParameterError, match=message):
        PopulationScale(*args, ("generalized",), block=2)


def test_the_twins_executions_are_at_least_the_long_runs_in_whole_blocks():
    with pytest.raises(ParameterError, match="at least the long run's"):
        PopulationScale(4, 4, ("generalized",), block=2, early_per_ordering=2)
    with pytest.raises(ParameterError, match="multiple of the block"):
        PopulationScale(4, 4, ("generalized",), block=2, early_per_ordering=5)
    scale = PopulationScale(4, 4, ("generalized",), block=2, early_per_ordering=6)
    assert (scale.executions, scale.early_executions) == (16, 24)
    assert PopulationScale(4, 4, ("generalized",), block=2).early_executions == 16


def test_a_bigger_twins_first_blocks_are_the_long_runs_cells():
    """A cell's seed is its identity (ordering, target, block index) and the block size stays, so
    the twin's first block of every ordering is the long run's cell, with its seed; the further
    blocks are executions of their own."""
    long = run_config(PopulationConfig(scale="paper"), "fv2006", ("T1",), tuple(f"S{i}" for i in range(1, 21)))
    twin = early_twin(long, 10, 200)  # 10 per ordering: blocks 0 and 1
    long_cells = {c.identity: c for c in experiment_cells(long, "10")}
    twin_cells = experiment_cells(twin, "10")
    assert len(twin_cells) == 2 * len(long_cells)
    for cell in twin_cells:
        if cell.block == 0:
            same = long_cells[cell.identity]
            assert (cell.executions, cell_seed(twin, cell)) == (same.executions, cell_seed(long, same))
        else:
            assert cell.identity not in long_cells and cell.block == 1
    assert twin.learning.episodes == 10 and twin.fig10.executions == 200 and twin.block == long.block


def _cell(ordering, block, episodes=20):
    return Cell("10", "L0", 3, ordering, "T1", block, 2, episodes)


def _result(mean10, final=(0.0, 0.0)):
    mean = np.zeros(20)
    mean[9] = mean10
    return CellResult(mean, np.zeros(20), np.asarray(final, dtype=float), 0, np.full(len(final), 0.5))


def test_the_twin_check_compares_the_cells_both_runs_have():
    long = {_cell(0, 0): _result(0.25)}
    twin = {_cell(0, 0, 10): _result(0.0, (0.2, 0.3)), _cell(0, 1, 10): _result(0.0, (0.9, 0.9))}
    check_twin(long, twin, 10, "here")  # block 1 is the twin's own: nothing to compare
    with pytest.raises(ResultsError, match="does not repeat the first 10 episodes"):
        check_twin(long, {**twin, _cell(0, 0, 10): _result(0.0, (0.2, 0.4))}, 10, "here")
    with pytest.raises(ResultsError, match="lacks the long run's cell"):
        check_twin({**long, _cell(1, 0): _result(0.1)}, twin, 10, "here")
    with pytest.raises(ResultsError, match="has a cell the long run lacks"):
        check_twin(long, {**twin, _cell(2, 0, 10): _result(0.0)}, 10, "here")  # an ordering the long run has not


# -- the choice by ordering halves ----------------------------------------------------------------


def test_the_choice_sees_the_even_orderings_and_the_gap_the_odd_ones():
    """L25 is lucky in orderings 0 and 2 (both of its executions there), L50 in 1 and 3. A split by
    position within each ordering would see both libraries equal (0.5) on either half; by
    ordering L25 is chosen (0.6 against 0.4) and judged where it is unlucky (0.4)."""
    targets = ("T1", "T2")

    def by_ordering(values):
        return {t: [np.array([v, v]) for v in values] for t in targets}

    values = {"generalized": by_ordering([0.5, 0.5, 0.5, 0.5]),
              "L25": by_ordering([0.6, 0.4, 0.6, 0.4]), "L50": by_ordering([0.4, 0.6, 0.4, 0.6])}
    gap = building_gap(values, ("L0", "L25", "L50", "L100"), FEW)
    assert gap["chosen"] == "L25" and gap["choosing_means"] == pytest.approx({"L25": 0.6, "L50": 0.4})
    assert gap["judging"] == pytest.approx({"generalized": 0.5, "L25": 0.4, "L50": 0.6})
    assert gap["estimate"] == pytest.approx(0.1) and gap["per_unit"] == pytest.approx([0.1, 0.1])
    judged_gen, judged_lib = judging_pair(values, "L25")
    assert [a.tolist() for a in judged_lib["T1"]] == [[0.4, 0.4], [0.4, 0.4]]  # orderings 1 and 3 only
    assert len(judged_gen["T2"]) == 2


# -- the power computation ---------------------------------------------------------------------------


def _unit(label, gaps, judging, means, chosen="L25"):
    return {"label": label, "gaps": {"c_10": {"estimate": float(np.mean(gaps)), "per_unit": gaps, "chosen": chosen,
                                              "judging": judging}},
            "means": {"c_10": means}}


def test_variance_components_by_hand():
    """Two units, two targets, 2 orderings × 2 executions (halves by position: 2 per target each)."""
    data = {"config": {"targets": 2, "orderings": 2, "executions": 4, "libraries": ["L25", "L50"]},
            "buildings": [
                # generalized judging 0.30, all 0.28: choosing 0.26, difference 0.04; L50 (not chosen) 0.20, 0.21: 0.02
                _unit("b1", [0.1, 0.3], {"generalized": 0.30, "L25": 0.1, "L50": 0.20},
                      {"generalized": 0.28, "L25": 0.1, "L50": 0.21}),
                # generalized 0.10 against choosing 0.14: -0.04; L50 0.30 against 0.26: 0.04
                _unit("b2", [0.0, 0.4], {"generalized": 0.10, "L25": 0.2, "L50": 0.30},
                      {"generalized": 0.12, "L25": 0.2, "L50": 0.28})],
            "population": {"c_10": {"low": -0.1, "high": 0.3}}}
    k = variance_components(data)
    # N = 2 targets × 2 orderings × 2 executions / 2 = 4 per half, so σ²_M = 2 · mean of the squares
    assert k["executions"] == 2
    assert k["execution"] == pytest.approx(2 * 0.04 ** 2 + 2 * (0.02 ** 2 + 0.04 ** 2) / 2)
    spread = (0.02 + 0.08) / 2  # var(0.1, 0.3) = 0.02, var(0.0, 0.4) = 0.08
    assert k["target_raw"] == pytest.approx(spread - k["execution"] / 2)
    assert k["between_raw"] == pytest.approx(np.var([0.2, 0.2], ddof=1) - spread / 2)
    assert k["between"] == 0.0 and k["target"] == pytest.approx(k["target_raw"])  # a negative part truncated
    assert k["observed_half_width"] == pytest.approx(0.2)
    assert k["split"] == "position"
    assert variance_components({**data, "config": {**data["config"], "split": "ordering"}})["split"] == "ordering"
    # one family's maps only
    families = {**data, "buildings": [{**data["buildings"][0], "family": "minigrid"}, *data["buildings"]]}
    assert variance_components(families, family="buildings") == k
    with pytest.raises(ParameterError, match="at least 2 maps of minigrid"):
        variance_components(families, family="minigrid")


def test_executions_needed_by_hand():
    k = {"between": 1e-6, "target": 2e-5, "execution": 4e-3}
    z = stats.norm.ppf(0.975)
    # z²(1e-6/30 + 2·2e-5/300 + 3·4e-3/(300 m)) = 0.005² at m = 3·4e-3 / (300 (0.005²/z² - 1e-6/30 - 4e-5/300))
    room = 0.005 ** 2 / z ** 2 - 1e-6 / 30 - 4e-5 / 300
    m = 3 * 4e-3 / (300 * room)
    out = executions_needed(k, 30, 10, 10, 5, 5)
    assert out["reachable"] and out["executions_per_target"] == pytest.approx(m)
    assert out["per_ordering_needed"] == math.ceil(m / 10) and out["per_ordering"] == 5
    assert half_width(k, 30, 10, m) == pytest.approx(0.005)
    # 200 executions per target asked: 20 per judging ordering, in blocks of 5 (and above the minimum)
    big = executions_needed({**k, "execution": 4e-3 * 200 / m}, 30, 10, 10, 5, 5)
    assert big["per_ordering_needed"] == 20 and big["per_ordering"] == 20
    # a between-unit part that alone passes the half-width: no m does it, the units needed are said
    far = executions_needed({**k, "between": 3e-4}, 30, 10, 10, 5, 5)
    assert not far["reachable"] and far["executions_per_target"] is None
    assert far["units_needed"] == math.ceil(z ** 2 * (3e-4 + 2 * 2e-5 / 10) / 0.005 ** 2)


def test_the_declared_components_and_the_paper_twin_come_from_the_quick_study():
    committed = json.loads((DOCS / "population.json").read_text(encoding="utf-8"))
    kept = DOCS / "quick" / "population.json"  # the quick study, once a later one is the committed study
    quick = json.loads(kept.read_text(encoding="utf-8")) if kept.exists() else committed
    assert quick["config"]["scale"] == "quick"
    for family, pilot in PILOTS.items():
        k = variance_components(quick, family=family)
        assert k == pytest.approx({key: pilot[key] for key in k})
        assert committed["power"][family]["components"] == pilot  # the study records what it was declared by
        # the formula reproduces the pilot's own interval within 10 %
        assert half_width(pilot, 30, 10, pilot["executions"]) == pytest.approx(pilot["observed_half_width"], rel=0.1)
    buildings = executions_needed(PILOTS["buildings"], 30, 10, 10, 5, 5)
    assert buildings["reachable"] and math.ceil(buildings["executions_per_target"]) == 13
    assert buildings["per_ordering_needed"] == 2
    minigrid = executions_needed(PILOTS["minigrid"], 30, 10, 10, 5, 5)
    assert not minigrid["reachable"] and minigrid["units_needed"] == 164  # no number of executions does it
    paper = POPULATION_SCALES["paper"]
    assert paper.early_per_ordering == max(paper.per_ordering, buildings["per_ordering"]) == 5


def test_the_earlier_position_split_study_gives_the_buildings_executions_spread():
    """Its halves share every (target, ordering) cell, so its σ²_e has no ordering effects: the
    committed study's (halves by ordering) is within 10 % of it, so the ordering effects add little."""
    k = variance_components(json.loads(PILOT_FILE.read_text(encoding="utf-8")))
    assert k["split"] == "position" and k["execution"] == pytest.approx(0.0042604242236706285)
    assert PILOTS["buildings"]["execution"] == pytest.approx(k["execution"], rel=0.1)
    assert half_width(k, 30, 10, 4) == pytest.approx(k["observed_half_width"], rel=0.05)


# -- families -----------------------------------------------------------------------------------------


def test_each_family_apart_and_pooled():
    rng = np.random.default_rng(1)
    rows, pairs = [], {"c_10": {}}
    for label, family, shift in (("b1", "buildings", 0.1), ("b2", "buildings", 0.2), ("m1", "minigrid", -0.3),
                                 ("m2", "minigrid", -0.1)):
        gen = {t: [np.full(2, 0.5 + shift) + 0.01 * rng.random(2) for _ in range(2)] for t in ("T1", "T2")}
        lib = {t: [np.full(2, 0.5) for _ in range(2)] for t in ("T1", "T2")}
        pairs["c_10"][label] = (gen, lib)
        estimate = float(np.mean([np.mean(np.concatenate(gen[t])) - 0.5 for t in gen]))
        rows.append({"label": label, "family": family, "gaps": {"c_10": {"estimate": estimate, "low": estimate - 0.01,
                                                                         "high": estimate + 0.01}}})
    buildings = population_rows(rows[:2], pairs, ["c_10"], FEW)["c_10"]
    minigrid = population_rows(rows[2:], pairs, ["c_10"], FEW)["c_10"]
    pooled = population_rows(rows, pairs, ["c_10"], FEW)["c_10"]
    assert buildings["per_unit"] == pytest.approx([r["gaps"]["c_10"]["estimate"] for r in rows[:2]])
    assert minigrid["per_unit"] == pytest.approx([r["gaps"]["c_10"]["estimate"] for r in rows[2:]])
    assert pooled["units"] == 4 and pooled["estimate"] == pytest.approx(np.mean(buildings["per_unit"]
                                                                                + minigrid["per_unit"]))
    assert (buildings["verdict"], minigrid["verdict"], buildings["above"], minigrid["below"]) == (
        "holds", "does not hold", 2, 2)


def test_a_family_outside_the_choice_is_refused():
    with pytest.raises(ParameterError, match="--family 'mazes' is not a population family"):
        PopulationConfig(family="mazes")
    assert PopulationConfig().families == ("buildings",)
    assert PopulationConfig(family="both").families == ("buildings", "minigrid")


TINY = dict(buildings=1, sources=3, targets=2, episodes=20, early=5, cells_low=50, cells_high=70, reference=False,
            resampling=FEW, generators=(("MiniGrid-MultiRoom-N4-S5-v1", 1),))


def test_tiny_study_of_both_families_with_a_bigger_twin(tmp_path, monkeypatch):
    """One building and one MiniGrid layout, the twin at 4 executions per ordering against the long
    run's 2 (its first blocks checked against the long run's)."""
    pytest.importorskip("minigrid")
    monkeypatch.setitem(population.POPULATION_SCALES, "quick",
                        PopulationScale(4, 2, population.PAPER_METHODS, block=2, early_per_ordering=4))
    config = PopulationConfig(**TINY, family="both")
    out = tmp_path / "study"
    report = run_population(config, out, jobs=1, progress=False, command="absprob population (test)")
    data = json.loads((out / "population.json").read_text())
    assert report.read_text() == render_population(data)
    assert sorted(p.name for p in (out / "maps").iterdir()) == ["b01.map", "m01.map"]
    assert [(b["label"], b["family"]) for b in data["buildings"]] == [("b01", "buildings"), ("m01", "minigrid")]
    assert list(data["families"]) == ["buildings", "minigrid"]
    assert (data["config"]["early_executions"], data["config"]["executions"], data["config"]["split"]) == (
        16, 8, "ordering")
    for q in data["quantities"]:
        assert data["families"]["buildings"][q]["per_unit"] == pytest.approx([data["buildings"][0]["gaps"][q]["estimate"]])
        assert data["families"]["minigrid"][q]["per_unit"] == pytest.approx([data["buildings"][1]["gaps"][q]["estimate"]])
        assert data["population"][q]["units"] == 2
    text = report.read_text()
    assert "| MiniGrid layouts | c_20 |" in text and "| pooled | c_5 |" in text
    assert "seeds from 100 on never used" in text and "**Power at c_10**" in text
    # the twin's executions: 4 per ordering of 4 orderings, the first 2 the long run's (check_twin ran)
    for label in ("b01", "m01"):
        assert load_config(out / "runs" / f"{label}-c5" / "config.toml").fig10.executions == 16
        assert load_config(out / "runs" / label / "config.toml").fig10.executions == 8
    assert summary_paragraph(data).startswith("Beyond fv2006, on 1 buildings and 1 MiniGrid layouts")
