"""The committed population study: its document is its data, formatted, and the numbers other
pages quote from it agree with the data."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from absprob.domains.navigation import parse_map
from absprob.experiments.studies.population import PopulationConfig, building_specs, building_text
from absprob.experiments.studies.population_report import render_population, summary_paragraph

DOCS = Path(__file__).resolve().parents[3] / "docs"
FOLDER = DOCS / "population"


@pytest.fixture(scope="module")
def data() -> dict:
    return json.loads((FOLDER / "population.json").read_text(encoding="utf-8"))


def test_the_document_is_rendered_from_the_data(data):
    assert (FOLDER / "POPULATION.md").read_text(encoding="utf-8") == render_population(data)
    for name in ("population_gaps.png", "population_similarity.png"):
        assert (FOLDER / "figures" / name).stat().st_size > 0


def test_at_least_30_buildings_and_their_maps_are_the_rules(data):
    assert len(data["buildings"]) >= 30 and data["reference"]["label"] == "fv2006"
    config = PopulationConfig(buildings=data["config"]["buildings"], scale=data["config"]["scale"])
    for spec, row in zip(building_specs(config), data["buildings"]):
        text = (FOLDER / "maps" / f"{spec.label}.map").read_text(encoding="utf-8")
        assert text == building_text(spec, config)
        navmap = parse_map(text, spec.label)
        assert (row["label"], row["rows"], row["columns"], row["rooms"]) == (
            spec.label, len(navmap.grid), len(navmap.grid[0]), len(navmap.rooms))


def test_the_populations_units_are_the_buildings_gaps(data):
    for q in data["quantities"]:
        population = data["population"][q]
        assert population["per_unit"] == pytest.approx([b["gaps"][q]["estimate"] for b in data["buildings"]])
        assert population["estimate"] == pytest.approx(sum(population["per_unit"]) / len(population["per_unit"]))
        assert population["positive"] == sum(v > 0 for v in population["per_unit"])


def test_experiments_page_quotes_the_studys_run_time(data):
    text = (DOCS / "experiments.md").read_text(encoding="utf-8")
    assert f"{data['seconds']:.0f} s" in text.split("## The population study")[1]


def test_readme_paragraph_is_generated_from_the_data(data):
    readme = " ".join((DOCS.parent / "README.md").read_text(encoding="utf-8").split())
    assert summary_paragraph(data) in readme


def test_the_families_units_are_their_maps_gaps(data):
    for family, gaps in data.get("families", {}).items():
        rows = [b for b in data["buildings"] if b["family"] == family]
        for q in data["quantities"]:
            assert gaps[q]["per_unit"] == pytest.approx([b["gaps"][q]["estimate"] for b in rows])
            assert gaps[q]["positive"] == sum(v > 0 for v in gaps[q]["per_unit"])


def test_the_minigrid_maps_are_the_rules(data):
    if "minigrid" not in data["config"].get("families", []):
        pytest.skip("the committed study has no MiniGrid family")
    pytest.importorskip("minigrid")
    from absprob.experiments.studies.population_layouts import layout_specs, layout_text

    c = data["config"]
    specs = layout_specs(c["seed"], [tuple(g) for g in c["generators"]], c["sources"] + c["targets"])
    rows = [b for b in data["buildings"] if b["family"] == "minigrid"]
    assert [s.label for s in specs] == [r["label"] for r in rows] and all(s.seed < 100 for s in specs)
    for spec, row in zip(specs, rows):
        text = (FOLDER / "maps" / f"{spec.label}.map").read_text(encoding="utf-8")
        assert text == layout_text(spec, c["seed"], c["sources"], c["targets"])
        navmap = parse_map(text, spec.label)
        assert (row["rows"], row["columns"], row["rooms"]) == (len(navmap.grid), len(navmap.grid[0]), len(navmap.rooms))


def test_the_power_numbers_the_pages_quote_are_the_computations():
    from absprob.experiments.studies.population import POPULATION_SCALES
    from absprob.experiments.studies.population_power import PILOT, executions_needed, half_width

    paper = POPULATION_SCALES["paper"]
    needed = executions_needed(PILOT, 30, 10, paper.orderings // 2, paper.block, paper.per_ordering)
    quoted = [f"σ²_e = {PILOT['execution']:.5f}", f"σ²_T = {PILOT['target']:.5f}",
              f"−{-PILOT['between_raw']:.6f}", f"±{half_width(PILOT, 30, 10, PILOT['executions']):.4f} at",
              f"±{PILOT['observed_half_width']:.4f}", f"m ≥ {needed['executions_per_target']:.1f}",
              f"m = {paper.orderings // 2 * paper.early_per_ordering}, predicted",
              f"±{half_width(PILOT, 30, 10, paper.orderings // 2 * paper.early_per_ordering):.4f})"]
    experiments = (DOCS / "experiments.md").read_text(encoding="utf-8").split("## The population study")[1]
    for text in quoted:
        assert text in " ".join(experiments.split()), text
    decisions = " ".join((DOCS / "decisions.md").read_text(encoding="utf-8").split())
    for text in (f"σ²_e = {PILOT['execution']:.5f}", f"m ≥ {needed['executions_per_target']:.1f}",
                 f"(±{half_width(PILOT, 30, 10, 50):.4f} predicted)"):
        assert text in decisions, text
