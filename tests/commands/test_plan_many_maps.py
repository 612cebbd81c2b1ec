"""absprob plan / library over the sources of several maps (docs/many-maps.md), and their errors."""

import hashlib
import json
from pathlib import Path

import pytest

from absprob.cli import main
from absprob.domains.navigation.generate import building
from absprob.domains.navigation.mapfile import shipped_maps
from absprob.experiments.studies.population import PopulationConfig, building_specs, building_text
from absprob.tasks.policies import AbstractPolicy, load_library

DATA = Path(__file__).resolve().parents[1] / "data"


def run(capsys, *argv):
    status = main(list(argv))
    out, err = capsys.readouterr()
    return status, out, err


def small_building(tmp_path, name="small.map"):
    path = tmp_path / name
    path.write_text(building(60, seed=3, sources=2, targets=1, name="small"))
    return path


def sha(path) -> str:
    return hashlib.sha256(Path(path).read_text(encoding="utf-8").encode("utf-8")).hexdigest()


def test_one_map_writes_the_policy_file_it_always_wrote(tmp_path, capsys):
    """Bit for bit the file of the code before several maps (tests/data, written by 682721b^)."""
    out_file = tmp_path / "g.json"
    status, _, err = run(capsys, "plan", "--goals", "S1,S5", "--max-iterations", "15", "--out", str(out_file))
    assert status == 0, err
    assert out_file.read_bytes() == (DATA / "plan-fv2006-S1-S5-15-iterations.json").read_bytes()


def test_two_maps_plan_each_maps_source_goals(tmp_path, capsys):
    small = small_building(tmp_path)
    out_file = tmp_path / "g.json"
    status, out, err = run(capsys, "plan", "--map", "fv2006", "--map", str(small), "--max-iterations", "3",
                           "--out", str(out_file))
    assert status == 0, err
    assert "on 22 source tasks" in out.splitlines()[0]
    meta = AbstractPolicy.load(out_file).metadata
    assert meta["source_tasks"] == [f"fv2006:S{i}" for i in range(1, 21)] + ["small:S1", "small:S2"]
    assert meta["map"] == "fv2006"  # the default map of policy show
    assert meta["maps"] == [{"name": "fv2006", "sha256": sha(shipped_maps()["fv2006"]), "goals": [f"S{i}" for i in range(1, 21)]},
                            {"name": "small", "sha256": sha(small), "goals": ["S1", "S2"]}]
    assert "buildings" not in meta


def test_a_sources_file_lists_maps_and_goals(tmp_path, capsys):
    small_building(tmp_path)
    listing = tmp_path / "sources.toml"
    listing.write_text('[[source]]\nmap = "fv2006"\ngoals = ["S3", "S1"]\n\n[[source]]\nmap = "small.map"\n')
    out_file = tmp_path / "lib.json"
    status, out, err = run(capsys, "library", "--sources", str(listing), "--delta", "0", "--max-iterations", "3",
                           "--out", str(out_file))
    assert status == 0, err
    assert "of 4 policies" in out
    data = json.loads(out_file.read_text())
    assert data["metadata"]["order"] == ["fv2006:S3", "fv2006:S1", "small:S1", "small:S2"]
    assert "map" not in data["metadata"]  # no --map: no default map to record
    assert [m["goals"] for m in data["metadata"]["maps"]] == [["S3", "S1"], ["S1", "S2"]]
    assert len(load_library(out_file)) == 1


def test_buildings_are_the_population_studys(tmp_path, capsys):
    out_file = tmp_path / "g.json"
    status, out, err = run(capsys, "plan", "--buildings", "1", "--building-seed", "7", "--max-iterations", "2",
                           "--out", str(out_file))
    assert status == 0, err
    meta = AbstractPolicy.load(out_file).metadata
    config = PopulationConfig(buildings=1, seed=7)
    text = building_text(building_specs(config)[0], config)
    assert meta["maps"] == [{"name": "population-b01", "sha256": hashlib.sha256(text.encode()).hexdigest(),
                             "goals": [f"S{i}" for i in range(1, 21)]}]
    assert meta["buildings"] == 1 and meta["building_seed"] == 7 and "map" not in meta
    assert meta["source_tasks"][0] == "population-b01:S1"


@pytest.mark.parametrize("argv, message", [
    (["--map", "fv2006", "--map", "no-such.map"], "--map: no-such.map: no such map file"),
    (["--map", "fv2006", "--map", "fv2006"], "source task fv2006:S1 is given twice"),
    (["--map", "fv2006", "--map", "newdomain", "--goals", "S1"], "--goals names goals of one map"),
    (["--buildings", "0"], "--buildings"),
    (["--buildings", "1000"], "--buildings"),
    (["--building-seed", "3"], "--building-seed seeds the draws of --buildings"),
    (["--buildings", "1", "--building-seed", "-1"], "--building-seed"),
    (["--domain", "terrain", "--map", "a", "--map", "b"], "several maps, --sources and --buildings plan navigation maps"),
    (["--sources", "no-such-sources.toml"], "no-such-sources.toml: cannot read sources file"),
])
def test_bad_sources_are_refused_in_one_line(capsys, argv, message):
    status, _, err = run(capsys, "plan", *argv)
    assert status == 1 and message in err and len(err.strip().splitlines()) == 1, err


@pytest.mark.parametrize("text, message", [
    ('[[source]]\nmap = "fv2006"\ngoals = ["S1", "T99"]\n', "entry 1: map fv2006 has no goal 'T99'"),
    ('[[source]]\nmap = "fv2006"\n[[source]]\nmap = "gone.map"\n', "entry 2: /"),  # the file beside the sources file
    ('[[source]]\nmap = "gone.map"\n', "gone.map: no such map file"),
    ('[[source]]\nmap = "fv2006"\nweight = 2\n', "entry 1: unknown key 'weight'"),
    ('[[source]]\ngoals = ["S1"]\n', "entry 1: map = None must be"),
    ('map = "fv2006"\n', "expected [[source]] entries only"),
    ('[[source]\n', "not a TOML file"),
])
def test_bad_sources_files_are_refused_in_one_line(tmp_path, capsys, text, message):
    listing = tmp_path / "sources.toml"
    listing.write_text(text)
    status, _, err = run(capsys, "plan", "--sources", str(listing))
    assert status == 1 and message in err and len(err.strip().splitlines()) == 1, err
