"""The map a policy or library file records is the default --map of policy show and learn."""

from __future__ import annotations

import json
import shutil

import pytest

from absprob.cli import main
from absprob.domains.navigation import shipped_maps


def run(capsys, *argv):
    status = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return status, out, err


@pytest.fixture(scope="module")
def newdomain_policy(tmp_path_factory):
    path = tmp_path_factory.mktemp("recorded") / "nd.json"
    assert main(["plan", "--map", "newdomain", "--goals", "T1", "--max-iterations", "2", "--out", str(path)]) == 0
    return path


def test_policy_show_draws_on_the_recorded_map(newdomain_policy, capsys):
    status, out, err = run(capsys, "policy", "show", newdomain_policy, "--goal", "T2")
    assert status == 0 and err == ""
    assert "newdomain:T2: W = " in out and "fv2006" not in out


def test_another_map_is_allowed_with_a_one_line_note(newdomain_policy, capsys):
    status, out, err = run(capsys, "policy", "show", newdomain_policy, "--goal", "T1", "--map", "fv2006")
    assert status == 0 and "fv2006:T1: W = " in out
    assert err == f"absprob: note: {newdomain_policy} was planned on map newdomain, not on fv2006\n"
    # the recorded map named again: no note
    assert run(capsys, "policy", "show", newdomain_policy, "--goal", "T1", "--map", "newdomain")[2] == ""


def test_a_relative_map_path_is_found_from_here_or_beside_the_file(tmp_path, monkeypatch, capsys):
    shutil.copy(shipped_maps()["newdomain"], tmp_path / "my_building.map")
    monkeypatch.chdir(tmp_path)
    assert run(capsys, "plan", "--map", "my_building.map", "--goals", "T1", "--max-iterations", "2",
               "--out", "gen.json")[0] == 0
    assert json.loads((tmp_path / "gen.json").read_text())["metadata"]["map"] == "my_building.map"
    status, out, err = run(capsys, "policy", "show", "gen.json", "--goal", "T3")
    assert status == 0 and "newdomain:T3: W = " in out and err == ""
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    status, out, err = run(capsys, "policy", "show", "../gen.json", "--goal", "T3")
    assert status == 0 and "newdomain:T3: W = " in out
    (tmp_path / "my_building.map").unlink()
    status, out, err = run(capsys, "policy", "show", "../gen.json", "--goal", "T3")
    assert status == 1 and out == ""
    assert err == ("absprob policy: error: ../gen.json was planned on map 'my_building.map', which is not found "
                   "(neither a shipped map nor a file from here or beside ../gen.json): give the map with --map\n")
    # an explicit --map still works, with the note
    status, out, err = run(capsys, "policy", "show", "../gen.json", "--goal", "T3", "--map", "newdomain")
    assert status == 0 and "newdomain:T3" in out and "was planned on map my_building.map, not on newdomain" in err


def test_library_members_use_the_librarys_map(tmp_path, capsys):
    library = tmp_path / "lib.json"
    assert run(capsys, "library", "--map", "newdomain", "--goals", "T1,T2", "--delta", "1", "--max-iterations", "2",
               "--out", library)[0] == 0
    status, out, err = run(capsys, "policy", "show", library, "--member", "1", "--goal", "T3")
    assert status == 0 and "newdomain:T3: W = " in out and err == ""


def test_a_file_without_a_recorded_map_keeps_the_default(newdomain_policy, tmp_path, capsys):
    data = json.loads(newdomain_policy.read_text())
    del data["metadata"]["map"]
    bare = tmp_path / "bare.json"
    bare.write_text(json.dumps(data))
    status, out, err = run(capsys, "policy", "show", bare, "--goal", "T1")
    assert status == 0 and "fv2006:T1: W = " in out and err == ""


def test_learn_uses_the_recorded_map_and_names_members(newdomain_policy, tmp_path, capsys):
    status, out, err = run(capsys, "learn", "--policy", newdomain_policy, "--goal", "T2", "--episodes", "3",
                           "--executions", "1")
    assert status == 0
    assert f"task newdomain:T2: map newdomain (the map {newdomain_policy} was planned on; choose another with --map)" in out
    library = tmp_path / "lib.json"
    assert run(capsys, "library", "--map", "newdomain", "--goals", "T1,T2", "--delta", "1", "--max-iterations", "2",
               "--out", library)[0] == 0
    status, out, err = run(capsys, "learn", "--library", library, "--goal", "T3", "--episodes", "3",
                           "--executions", "1", "--json")
    assert status == 0
    coverage = json.loads(out)["coverage"]
    assert [(c["member"], c["source_tasks"], c["task"]) for c in coverage] == [
        (0, ["newdomain:T1"], "newdomain:T3"), (1, ["newdomain:T2"], "newdomain:T3")]
    status, out, err = run(capsys, "learn", "--library", library, "--goal", "T3", "--episodes", "3",
                           "--executions", "1", "--map", "fv2006")
    assert status == 0 and "task fv2006:T3: map fv2006, goal T3" in out
    assert f"absprob: note: {library} was planned on map newdomain, not on fv2006" in err
    assert "member 1 (newdomain:T2): " in out
