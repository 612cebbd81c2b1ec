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


def test_the_power_numbers_the_pages_quote_are_the_computations(data):
    from absprob.experiments.studies.population import POPULATION_SCALES
    from absprob.experiments.studies.population_power import PILOTS, executions_needed, half_width

    paper = POPULATION_SCALES["paper"]
    m = paper.orderings // 2 * paper.early_per_ordering
    experiments = _flat((DOCS / "experiments.md").read_text(encoding="utf-8").split("## The population study")[1])
    decisions = _flat((DOCS / "decisions.md").read_text(encoding="utf-8"))
    pilot = json.loads((FOLDER / "pilot-2026-12-24.json").read_text(encoding="utf-8"))
    from absprob.experiments.studies.population_power import variance_components

    assert f"σ²_e = {variance_components(pilot)['execution']:.5f} against" in experiments
    for k in PILOTS.values():
        needed = executions_needed(k, 30, 10, paper.orderings // 2, paper.block, paper.per_ordering)
        both = [f"σ²_e = {k['execution']:.5f}", f"±{half_width(k, 30, 10, m):.4f}"]
        if needed["reachable"]:
            both += [f"m ≥ {needed['executions_per_target']:.1f}, {needed['per_ordering_needed']} "]
        else:
            both += [f"U ≥ {needed['units_needed']} layouts", f"±{1.959963984540054 * (k['between'] / 30) ** 0.5:.4f}"]
        for text in both + [f"σ²_T = {k['target']:.5f}"]:
            assert text in experiments, text
        for text in both:
            assert text in decisions, text
        predicted = f"±{half_width(k, 30, 10, k['executions']):.4f}"
        assert predicted in experiments and predicted in decisions
        assert f"±{k['observed_half_width']:.4f}" in experiments and f"±{k['observed_half_width']:.4f}" in decisions
    if "power" in data:  # the study's own record of the computation
        assert {f: p["components"] for f, p in data["power"].items()} == {f: PILOTS[f] for f in data["power"]}


def _flat(text: str) -> str:
    return " ".join(text.split())


def _gap(g: dict) -> str:
    return f"{g['estimate']:+.4f} [{g['low']:+.4f}, {g['high']:+.4f}]"


def test_experiments_page_quotes_the_quick_studys_conclusions(data):
    """Every number of the paragraphs on the quick study of both families (the committed one, or
    kept beside it) is a value of its data, or of the earlier study's kept as the pilot."""
    text = _flat((DOCS / "experiments.md").read_text(encoding="utf-8").split("## The population study")[1])
    kept = FOLDER / "quick" / "population.json"
    data = json.loads(kept.read_text(encoding="utf-8")) if kept.exists() else data
    if "families" not in data or data["config"]["scale"] != "quick":
        pytest.skip("no quick study of both families")
    pilot = json.loads((FOLDER / "pilot-2026-12-24.json").read_text(encoding="utf-8"))
    fam, pop, cfg = data["families"], data["population"], data["config"]
    rows = data["buildings"] + [data["reference"]]
    assert f"{data['seconds']:.0f} s for the 30 buildings, the 30 MiniGrid layouts and fv2006" in text
    assert f"load average {data['load'][0]:.1f} at the start and {data['load'][1]:.1f} at the end" in text
    assert f"--family both --scale {cfg['scale']}" in text
    b, m = fam["buildings"], fam["minigrid"]
    for quoted in (f"c_2000 gap {_gap(b['c_2000'])} (was {_gap(pilot['population']['c_2000'])})",
                   f"c_10 gap {_gap(b['c_10'])} (was {pilot['population']['c_10']['estimate']:+.4f})",
                   f"success rate gap {b['success']['estimate']:+.4f} (was {pilot['population']['success']['estimate']:+.4f})",
                   f"c_2000 ({_gap(m['c_2000'])}, {m['c_2000']['positive']} of 30)",
                   f"rate ({m['success']['estimate']:+.4f}, {m['success']['verdict']})",
                   f"c_10: {_gap(m['c_10'])}, {m['c_10']['verdict']} (positive on {m['c_10']['positive']} of 30)"):
        assert quoted in text, quoted
    assert b["c_2000"]["positive"] == 30 and b["c_2000"]["verdict"] == "holds" and b["c_10"]["verdict"] == "unclear"
    assert b["success"]["verdict"] == "does not hold" and m["c_2000"]["verdict"] == "holds"
    assert [pop[q]["verdict"] for q in data["quantities"]] == ["does not hold", "holds", "does not hold"]
    chosen = [r["gaps"]["c_10"]["chosen"] for r in data["buildings"] if r["family"] == "minigrid"]
    assert f"(L100 on {chosen.count('L100')} of the 30)" in text
    rho = next(r for r in data["relations"] if (r["family"], r["gap"], r["measure"]) == ("minigrid", "c_10",
                                                                                      "cross_evaluation"))
    assert f"ρ of the c_10 gap against the cross-evaluation is {rho['rho']:.3f}, BH-adjusted p {rho['p_bh']:.4f}" in text
    steps = sum(r["steps"] for r in rows)
    assert f"{steps / 1e9:.2f} billion" in text and f"10 times its {data['seconds']:.0f} s" in text
    assert f"about {round(10 * data['seconds'], -2):,.0f} s" in text
    planning = sum(r["planning_seconds"] for r in rows)
    assert f"5 times its planning ({5 * planning / 60:.0f} minutes)" in text
    assert f"{steps * 12.5 * 7 / 6 / 9.1e6 / 60:.0f} minutes" in text


QUICK = FOLDER / "quick"
"""The quick study of both families, kept beside the paper-scale one."""
NAMES = {"buildings": "buildings", "minigrid": "MiniGrid layouts", "pooled": "pooled"}


def test_the_quick_study_kept_beside_is_rendered_from_its_data():
    if not QUICK.exists():
        pytest.skip("no quick study kept beside the committed one")
    quick = json.loads((QUICK / "population.json").read_text(encoding="utf-8"))
    assert (QUICK / "POPULATION.md").read_text(encoding="utf-8") == render_population(quick)
    assert quick["config"]["scale"] == "quick" and list(quick["families"]) == ["buildings", "minigrid"]


def test_experiments_page_quotes_the_paper_studys_conclusions_against_the_quick_ones(data):
    """The paragraph on the committed paper-scale study: its command, run time and load, and each
    family's and the pooled gap with its verdict beside the quick study's."""
    if data["config"]["scale"] != "paper":
        pytest.skip("the committed study is not the paper scale")
    quick = json.loads((QUICK / "population.json").read_text(encoding="utf-8"))
    text = _flat((DOCS / "experiments.md").read_text(encoding="utf-8").split("## The population study")[1])
    assert f"{data['seconds']:.0f} s ({data['seconds'] / 60:.0f} minutes)" in text
    assert f"load average {data['load'][0]:.1f} at the start and {data['load'][1]:.1f} at the end" in text
    assert "--buildings 30 --family both --scale paper --jobs 2" in text and data["config"]["executions"] == 100

    def groups(d):
        return [*d["families"].items(), ("pooled", d["population"])]

    for (name, g), (_, q) in zip(groups(data), groups(quick)):
        parts = [f"{key} {_gap(g[key])}, {g[key]['verdict']} (quick: {_gap(q[key])}, {q[key]['verdict']})"
                 for key in data["quantities"]]
        assert f"* {NAMES[name]}: " + "; ".join(parts) + "." in text, name
    for family, p in data["power"].items():
        observed = (data["families"][family]["c_10"]["high"] - data["families"][family]["c_10"]["low"]) / 2
        assert f"{NAMES[family]} ±{observed:.4f} (predicted ±{p['half_width_at']:.4f})" in text
        assert observed < p["half_width_at"]  # "below the prediction"
    changed = [(name, key) for (name, g), (_, q) in zip(groups(data), groups(quick)) for key in data["quantities"]
               if g[key]["verdict"] != q[key]["verdict"]]
    assert changed == [("buildings", "c_10")]  # "one verdict ... every other verdict stays"
    c10 = data["families"]["buildings"]["c_10"]
    assert (quick["families"]["buildings"]["c_10"]["verdict"], c10["verdict"]) == ("unclear", "holds")
    assert f"from unclear to holds ({c10['estimate']:+.4f}, positive on {c10['positive']} of 30 buildings)" in text
    assert not data["power"]["minigrid"]["reachable"] and (
        data["families"]["minigrid"]["c_10"]["high"] - data["families"]["minigrid"]["c_10"]["low"]) / 2 > 0.005


def test_experiments_page_quotes_the_measured_paper_costs():
    costs = {r["map"]: r for r in json.loads((FOLDER / "costs.json").read_text(encoding="utf-8"))["runs"]}
    kept = FOLDER / "quick" / "population.json"
    quick = json.loads((kept if kept.exists() else FOLDER / "population.json").read_text(encoding="utf-8"))
    quick_rows = {r["label"]: r for r in quick["buildings"]}
    text = _flat((DOCS / "experiments.md").read_text(encoding="utf-8").split("## The population study")[1])
    b01, b02, m01, m07 = (costs[k] for k in ("b01", "b02", "m01", "m07"))
    for quoted in (f"b01 ({b01['states']} states, among the largest) {b01['seconds']:.0f} s",
                   f"LG's grouping {b01['planning_seconds']:.0f} s", f"m01 (FourRooms, {m01['states']} states) "
                   f"{m01['seconds']:.0f} s", f"MultiRoom-N6, {m07['states']} states) {m07['seconds']:.0f} s",
                   f"took {m01['seconds'] / quick_rows['m01']['seconds']:.1f} and "
                   f"{m07['seconds'] / quick_rows['m07']['seconds']:.1f} times",
                   f"b01's {b01['steps'] / (b01['seconds'] - b01['planning_seconds']) / 1e6:.1f} million steps",
                   f"b02 ({b02['states']} states) took {b02['seconds']:.0f} s (planning with LG "
                   f"{b02['planning_seconds']:.0f} s; learning {b02['steps'] / 1e6:.0f} million steps at "
                   f"{b02['steps'] / (b02['seconds'] - b02['planning_seconds']) / 1e6:.1f} million per second)",
                   f"load average {b02['load'][0]:.1f} at the start"):
        assert quoted in text, quoted
    assert b01["planning_seconds"] < 60 + 1  # LG at 20 orderings within about a minute: no test budget needed
