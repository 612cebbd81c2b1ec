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
