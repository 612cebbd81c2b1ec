"""Values that do not come from a command-line option get the options' checks: configuration
files, --vary values, policy and library files, maps, cluster addresses. Each bad one is one
line naming where it was given, before any work (nothing written)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from absprob.cli import main
from tests.fuzz.inputs import VALID_POLICY

SMALL = """scale = "quick"
experiments = ["10"]
block = 3
[learning]
episodes = 20
[knowledge]
sources = ["S1", "S2", "S3"]
orderings = 1
[fig10]
targets = ["T1"]
n = 3
executions = 3
methods = ["generalized", "LG2", "no_transfer"]
[fig11]
n_values = [1, 3]
[fig12]
n = 3
[sizes]
n = 3
"""


def one_line(argv: list[str], capsys) -> str:
    assert main(argv) == 1
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err, captured.err
    return lines[0]


def config_with(tmp_path: Path, section: str, line: str) -> Path:
    """SMALL with ``line`` in place of the key's line, or else first in ``section``."""
    key = line.split("=")[0]
    lines = SMALL.splitlines()
    start = lines.index(f"[{section}]")
    same = [i for i in range(start + 1, len(lines)) if lines[i].startswith(key)][:1]
    if same and not any(lines[i].startswith("[") for i in range(start + 1, same[0])):
        lines[same[0]] = line
    else:
        lines.insert(start + 1, line)
    text = "\n".join(lines) + "\n"
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    return path


@pytest.mark.parametrize("section, line, message", [
    ("learning", "episodes = 1_000_000_000_000", "c.toml:5: learning: episodes = 1000000000000 is out of range: it must lie in [1, 1000000000]"),
    ("learning", "horizon = 1e20", "c.toml:5: learning.horizon must be an integer, got a number 1e+20"),
    ("learning", "horizon = 100000000000000000000", "c.toml:5: learning: horizon = 100000000000000000000 is out of range: it must lie in [1, 2147483647]"),
    ("knowledge", "gap_tolerance = inf", "c.toml:7: knowledge.gap_tolerance = inf must be a finite number"),
    ("knowledge", "tolerance = inf", "c.toml:7: knowledge.tolerance = inf must be a finite number"),
    ("knowledge", "max_iterations = 1_000_000_000", "c.toml:7: knowledge.max_iterations = 1000000000 is out of range: it must lie in [1, 10000000]"),
    ("knowledge", "orderings = 1_000_000_000", "c.toml:8: knowledge.orderings = 1000000000 is out of range: it must lie in [1, 10000]"),
    ("fig10", "executions = 1_000_000_000", "c.toml:12: fig10.executions = 1000000000 is out of range: it must lie in [2, 1000000]"),
    ("fig10", 'methods = ["LG1000000000000"]', "c.toml:13: fig10.methods: 'LG1000000000000' asks for more groups than the 3 source tasks"),
    ("learning", 'ties = "' + "x" * 100_000 + '"', "c.toml:5: learning: ties = 'xxxxx"),
])
def test_bad_configuration_values_are_one_line_naming_file_line_and_key(tmp_path, capsys, monkeypatch, section, line, message):
    path = config_with(tmp_path, section, line)
    monkeypatch.chdir(tmp_path)
    for argv in (["reproduce"], ["sensitivity", "--placements", "0"]):
        err = one_line(argv + ["--config", str(path), "--out", str(tmp_path / "out")], capsys)
        assert message.replace("c.toml", str(path)) in err and len(err) < 300, err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("item, message", [
    ("learning.episodes=1000000000000", "--vary learning.episodes=1000000000000: learning: episodes = 1000000000000 is out of range"),
    ("learning.horizon=1e20", "--vary learning.horizon=1e20: learning.horizon must be an integer, got a number 1e+20"),
    ("knowledge.tolerance=inf", "--vary knowledge.tolerance=inf: knowledge.tolerance = inf must be a finite number"),
    ("knowledge.gap_tolerance=nan", "--vary knowledge.gap_tolerance=nan: knowledge.gap_tolerance = nan must be a finite number"),
    ("knowledge.orderings=1000000000", "knowledge.orderings = 1000000000 is out of range"),
    ("fig10.executions=" + "9" * 5000, "... (5017 characters): fig10.executions must be an integer, got a string '999"),
    ("fig10.methods=[\"LG7\"]", "'LG7' asks for more groups than the 3 source tasks"),
])
def test_bad_vary_values_are_one_line(tmp_path, capsys, item, message):
    path = tmp_path / "c.toml"
    path.write_text(SMALL, encoding="utf-8")
    err = one_line(["sensitivity", "--config", str(path), "--vary", item, "--placements", "0", "--out", str(tmp_path / "out")], capsys)
    assert message in err and len(err) < 400, err
    assert not (tmp_path / "out").exists()


def test_a_run_of_implied_hours_needs_allow_long(tmp_path, capsys, monkeypatch):
    path = config_with(tmp_path, "learning", "horizon = 2_000_000_000")  # 3.6e11 steps: 3 hours on 2 workers
    err = one_line(["reproduce", "--config", str(path), "--out", str(tmp_path / "out"), "--jobs", "2"], capsys)
    assert err.startswith(f"absprob reproduce: error: --config {path} (fig10: 3 methods x 1 n x 1 targets x 3 executions "
                          "x 20 episodes x horizon 2000000000; ") and "give --allow-long to run it anyway" in err, err
    err = one_line(["sensitivity", "--config", str(path), "--vary", "learning.ties=first", "--placements", "0",
                    "--out", str(tmp_path / "out")], capsys)
    assert err.startswith("absprob sensitivity: error: run baseline (fig10:") and "--allow-long" in err, err
    assert not (tmp_path / "out").exists()
    ran = []
    monkeypatch.setattr("absprob.experiments.run.runner.reproduce", lambda config, *a, **k: ran.append(config) or 1 / 0)
    with pytest.raises(ZeroDivisionError):  # past every check: the run itself starts
        main(["reproduce", "--config", str(path), "--out", str(tmp_path / "out"), "--allow-long"])
    assert ran[0].learning.horizon == 2_000_000_000


def test_learn_weighs_its_work_too(capsys):
    err = one_line(["learn", "--goal", "T1", "--executions", "1000", "--episodes", "100000", "--horizon", "100000",
                    "--threads", "2"], capsys)
    assert "--executions 1000 x --episodes 100000 x --horizon 100000 implies up to about" in err and "--allow-long" in err


def test_a_toml_file_with_a_byte_order_mark_is_read(tmp_path):
    from absprob.experiments.run.config import load_config, parse_config

    path = tmp_path / "bom.toml"
    path.write_bytes(b"\xef\xbb\xbf" + SMALL.encode("utf-8"))
    assert load_config(path) == parse_config(SMALL)


@pytest.mark.parametrize("address, message", [
    ("tcp://x:::", "--address = 'tcp://x:::' is not host:port (Port could not be cast to integer value as '::')"),
    ("x:70000", "--address = 'x:70000' is not host:port (Port out of range 0-65535)"),
])
def test_bad_addresses_are_refused_before_any_work(tmp_path, capsys, address, message):
    path = tmp_path / "c.toml"
    path.write_text(SMALL, encoding="utf-8")
    for command in ("reproduce", "sensitivity"):
        err = one_line([command, "--config", str(path), "--backend", "dask", "--address", address,
                        "--out", str(tmp_path / "out")], capsys)
        assert err == f"absprob {command}: error: {message}"
    assert not (tmp_path / "out").exists()


def test_groups_beyond_the_sources_are_refused(capsys):
    err = one_line(["library", "--generalized", "--goals", "S1,S2,S3", "--groups", "1000"], capsys)
    assert err == "absprob library: error: --groups 1000 is more than the 3 source tasks: give at most 3 groups, or 'auto'"


# -- policy and library files ---------------------------------------------------------------------


def library_file(tmp_path: Path, change) -> str:
    policy = json.loads(json.dumps(VALID_POLICY))
    policy["metadata"] = {"planner": "AbsProb-PI", "source_tasks": ["fv2006:S1"], "objective": 0.5}
    data = {"format": "absprob-library", "version": 1, "policies": [policy], "metadata": {"delta": 0.5}}
    change(data)
    path = tmp_path / "lib.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    return str(path)


def test_a_sound_library_is_shown(tmp_path, capsys):
    assert main(["library", "show", library_file(tmp_path, lambda d: None)]) == 0
    assert "fv2006:S1" in capsys.readouterr().out


@pytest.mark.parametrize("change, message", [
    (lambda d: d["policies"][0]["metadata"].update(source_tasks=3), "policies[0]: field 'metadata.source_tasks' must be an array of strings, got 3"),
    (lambda d: d["policies"][0]["metadata"].update(source_tasks=[1, 2]), "field 'metadata.source_tasks' must be an array of strings, got [1, 2]"),
    (lambda d: d["policies"][0]["metadata"].update(source_tasks=None), "field 'metadata.source_tasks' must be an array of strings, got null"),
    (lambda d: d["policies"][0]["metadata"].update(objective="high"), "field 'metadata.objective' must be a number, got \"high\""),
    (lambda d: d["metadata"].update(order="S1"), "lib.json: field 'metadata.order' must be an array of strings"),
    (lambda d: d["policies"][0].pop("metadata"), "policies[0]: missing field 'metadata' in the policy"),
    (lambda d: d.pop("metadata"), "lib.json: missing field 'metadata' in the file"),
    (lambda d: d["policies"][0]["metadata"].update(planner="\ud800"),
     "the string at policies[0].metadata.planner holds a lone surrogate (\\ud800): it is not Unicode text"),
    (lambda d: d["policies"][0]["metadata"].update({"\udc00": 1}),
     "the string at policies[0].metadata.\\udc00 (a key) holds a lone surrogate (\\udc00)"),
])
def test_bad_policy_metadata_is_one_line(tmp_path, capsys, change, message):
    path = library_file(tmp_path, change)
    err = one_line(["library", "show", path], capsys)
    assert err.startswith(f"absprob library: error: {path}") and message in err, err
    assert one_line(["learn", "--goal", "T1", "--library", path], capsys).startswith(f"absprob learn: error: {path}")


def test_a_pair_of_surrogate_escapes_is_one_character_and_is_read(tmp_path, capsys):
    path = library_file(tmp_path, lambda d: d["policies"][0]["metadata"].update(note="\U0001F600"))
    assert "\\ud83d\\ude00" in Path(path).read_text()
    assert main(["library", "show", path]) == 0


def test_a_megabyte_abstract_state_key_gives_a_short_message(tmp_path, capsys):
    policy = json.loads(json.dumps(VALID_POLICY))
    policy["policy"]["inRoom(X0) & " + "x" * 1_000_000] = {}
    path = tmp_path / "p.json"
    path.write_text(json.dumps(policy), encoding="utf-8")
    err = one_line(["learn", "--goal", "T1", "--policy", str(path)], capsys)
    assert len(err) < 600 and "(1000013 characters)" in err and "is not a state predicate" in err, err


# -- maps ------------------------------------------------------------------------------------------


def test_a_goal_coordinate_of_5000_digits_is_one_line_at_its_column(tmp_path, capsys):
    path = tmp_path / "m.map"
    path.write_text("#####\n#...#\n#####\ngoal G0 1 " + "1" * 5000 + "\n", encoding="utf-8")
    expected = f"{path}:4:11: COL of goal G0 has 5000 digits, beyond the size of any map (at most 9)"
    assert one_line(["map", "show", str(path)], capsys) == f"absprob map: error: {expected}"
    assert main(["map", "check", str(path)]) == 1
    assert capsys.readouterr().out.splitlines()[1] == expected


@pytest.mark.parametrize("name", ["x" * 5000, "a\x00b"], ids=["5000 characters", "NUL"])
def test_a_map_name_the_file_system_cannot_take_is_one_line(capsys, name):
    for argv in (["map", "show", name], ["learn", "--goal", "T1", "--map", name]):
        err = one_line(argv, capsys)
        assert "cannot read the map file" in err and len(err) < 300, err


def test_a_megabyte_directive_word_is_cut(tmp_path, capsys):
    path = tmp_path / "m.map"
    path.write_text("#####\n#...#\n#####\n" + "x" * 1_000_000 + "\ngoal G0 1 1\n", encoding="utf-8")
    assert main(["map", "check", str(path)]) == 1
    out = capsys.readouterr().out
    assert "unknown directive 'xxxx" in out and "(1000000 characters)" in out and len(out) < 600


@pytest.mark.parametrize("name", ["x" * 5000, "a\x00b"], ids=["5000 characters", "NUL"])
def test_terrain_maps_share_the_check_of_the_name(name):
    from absprob.domains.terrain.mapfile import load_terrain
    from absprob.errors import MapError

    with pytest.raises(MapError, match="cannot read the terrain map file") as caught:
        load_terrain(name)
    assert len(str(caught.value)) < 300 and "\x00" not in str(caught.value)


def test_planning_weighs_its_work_too(capsys):
    err = one_line(["plan", "--max-iterations", "10000000"], capsys)
    assert err.startswith("absprob plan: error: --max-iterations 10000000 on 20 source tasks implies up to about") \
        and "--allow-long" in err, err
    err = one_line(["library", "--delta", "0.5", "--goals", "S1,S2", "--max-iterations", "10000000"], capsys)
    assert "--max-iterations 10000000 on 2 source tasks implies up to about" in err
