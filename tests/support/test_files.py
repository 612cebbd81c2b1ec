"""files.py and the contract every reader keeps: generated valid and mutated maps,
policy files and configurations give a result or one AbsprobError naming the file on every
line, never another exception, never a hang; odd inputs, one by one."""

from __future__ import annotations

import errno
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings

from absprob.support import files
from absprob.domains.navigation import load_map, parse_map
from absprob.errors import ConfigError, MapError, ParameterError, PolicyFileError
from absprob.experiments.run.config import load_config
from absprob.tasks.policies import AbstractPolicy, load_library
from tests.fuzz.inputs import (
    VALID_CONFIG, VALID_POLICY, config_texts, maps_with_long_coordinates, mutated_text, named_maps, outcome,
    policy_texts, valid_maps,
)

FAST = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                      HealthCheck.too_slow])


def write(tmp_path: Path, name: str, text: str | bytes) -> str:
    path = tmp_path / name
    path.write_bytes(text.encode("utf-8", errors="surrogatepass") if isinstance(text, str) else text)
    return str(path)


# -- the contract on generated inputs -----------------------------------------------------------


@FAST
@given(text=valid_maps())
def test_valid_maps_read_the_same_with_crlf_line_ends(tmp_path, text):
    navmap = load_map(write(tmp_path, "a.map", text))
    crlf = load_map(write(tmp_path, "b.map", text.replace("\n", "\r\n")))
    assert (crlf.grid, crlf.cells, crlf.goals) == (navmap.grid, navmap.cells, navmap.goals)


@FAST
@given(text=mutated_text(valid_maps()))
def test_mutated_maps_keep_the_contract(tmp_path, text):
    path = write(tmp_path, "m.map", text)
    outcome(lambda: load_map(path), path)


@FAST
@given(text=maps_with_long_coordinates())
def test_goal_coordinates_of_any_length_keep_the_contract(tmp_path, text):
    from absprob.domains.navigation.mapfile import check_map

    path = write(tmp_path, "m.map", text)
    outcome(lambda: load_map(path), path)
    outcome(lambda: check_map(path), path)


@FAST
@given(text=policy_texts())
def test_mutated_policy_files_keep_the_contract(tmp_path, text):
    path = write(tmp_path, "p.json", text)
    outcome(lambda: AbstractPolicy.load(path), path)
    outcome(lambda: load_library(path), path)


@FAST
@given(text=config_texts())
def test_mutated_configurations_keep_the_contract(tmp_path, text):
    path = write(tmp_path, "c.toml", text)
    outcome(lambda: load_config(path), path)


# -- odd inputs, one by one --------------------------------------------------------------------


def test_the_valid_policy_and_configuration_of_the_generators_load(tmp_path):
    path = write(tmp_path, "p.json", json.dumps(VALID_POLICY))
    assert len(AbstractPolicy.load(path)) == 2
    assert load_config(write(tmp_path, "c.toml", VALID_CONFIG)).knowledge.sources == ("S1", "S2", "S3")


@pytest.mark.parametrize("state, message", [
    ("inCorridor(X0,X1)", r"inCorridor\(X0,X1\) has 2 arguments, but inCorridor takes 1"),
    ("inCorridor", r"inCorridor has 0 arguments, but inCorridor takes 1"),
    ("inRoom(X0) & inCorridor(X0)", r"one location: expected exactly one atom of inRoom/inCorridor, found 2"),
    ("seeEmptySpace(X1) & closeGoal(X1)", r"one location: expected exactly one atom .* found 0"),
    ("inRoom(X0) & seeDoor(X1)", r"object X1 is observed but has 0 position atoms"),
    (" & ".join(f"seeDoor(X{i},X{j})" for i in range(9) for j in range(9) if i != j), r"takes 1"),
    ("inRoom(X0) & " + " & ".join(f"seeDoor(X{i}) & farGoal(X{i})" for i in range(1, 1100)), r"has 2199 atoms"),
])
def test_abstract_states_background_knowledge_forbids_are_refused(tmp_path, state, message):
    data = json.loads(json.dumps(VALID_POLICY))
    data["policy"] = {state: {}}
    path = write(tmp_path, "p.json", json.dumps(data))
    with pytest.raises(PolicyFileError, match=rf"p\.json: abstract state .*{message}"):
        AbstractPolicy.load(path)


@pytest.mark.parametrize("change, message", [
    (lambda d: d.pop("abstract_actions"), "missing field 'abstract_actions'"),
    (lambda d: d.update(abstract_actions="goToDoorAppGoal"), "field 'abstract_actions' must be a JSON array"),
    (lambda d: d.update(abstract_actions=["north"]), "field 'abstract_actions' is"),
])
def test_abstract_actions_are_checked(tmp_path, change, message):
    data = json.loads(json.dumps(VALID_POLICY))
    change(data)
    with pytest.raises(PolicyFileError, match=message):
        AbstractPolicy.load(write(tmp_path, "p.json", json.dumps(data)))


def test_deep_nesting_and_long_integers_are_located(tmp_path):
    deep = write(tmp_path, "deep.json", '{"a": ' + "[" * 100_000 + "]" * 100_000 + "}")
    with pytest.raises(PolicyFileError, match=rf"deep\.json:1:{7 + files.MAX_JSON_DEPTH - 1}: JSON nested more than"):
        AbstractPolicy.load(deep)
    digits = write(tmp_path, "digits.json", '{\n "a": ' + "7" * 5001 + "}")
    with pytest.raises(PolicyFileError, match=r"digits\.json:2:7: an integer literal of 5001 digits"):
        AbstractPolicy.load(digits)


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs FIFOs")
def test_fifo_device_folder_and_oversized_files_are_refused_without_reading(tmp_path):
    fifo = str(tmp_path / "fifo.json")
    os.mkfifo(fifo)  # nobody writes it: reading would block forever
    for read, error in ((AbstractPolicy.load, PolicyFileError), (load_config, ConfigError), (load_map, MapError)):
        with pytest.raises(error, match="not a regular file"):
            read(fifo)
    with pytest.raises(PolicyFileError, match="/dev/zero: cannot read policy file: it is not a regular file"):
        AbstractPolicy.load("/dev/zero")
    with pytest.raises(PolicyFileError, match="it is a folder"):
        AbstractPolicy.load(str(tmp_path))
    big = write(tmp_path, "big.toml", b"#" * (files.MAX_CONFIG_BYTES + 1))
    with pytest.raises(ConfigError, match="more than the 1048576 bytes"):
        load_config(big)


def test_binary_configuration_is_located(tmp_path):
    path = write(tmp_path, "c.toml", b'seed = 1\nscale = "\xff"\n')
    with pytest.raises(ConfigError, match=r"c\.toml:2:10: the configuration file is not UTF-8 text: byte 0xff"):
        load_config(path)


def test_empty_experiments_and_arrays_of_tables_are_refused_with_a_line(tmp_path):
    with pytest.raises(ConfigError, match=r"c\.toml:2: experiments is empty"):
        load_config(write(tmp_path, "c.toml", 'seed = 1\nexperiments = []\n'))
    with pytest.raises(ConfigError, match=r"d\.toml:2: fig10 must be a table"):
        load_config(write(tmp_path, "d.toml", 'seed = 1\n[[fig10]]\nn = 3\n'))


@pytest.mark.parametrize("odd", ["\x85", "\u2028", "\x0c", "\x0b", "\x1c"])
def test_odd_line_breaks_are_control_characters_at_their_place(odd):
    text = "#####\n#...#\n#####\n; x" + odd + "here\ngoal G 1 2\nbad\n"
    with pytest.raises(MapError) as info:
        parse_map(text, "m.map")
    found = [(p.where.line, p.where.column, p.message.split(":")[0].split(" (")[0]) for p in info.value.problems]
    assert found == [(4, 4, f"control character U+{ord(odd):04X}"), (6, 1, "unknown directive 'bad'")]


def test_lone_carriage_return_is_not_a_line_break():
    with pytest.raises(MapError, match=r"m\.map:1:6: control character U\+000D"):
        parse_map("#####\r#...#\n", "m.map")


def test_split_lines():
    assert files.split_lines("a\r\nb\n\nc\x85d\x0ce\rf") == ["a", "b", "", "c\x85d\x0ce\rf"]
    assert files.split_lines("") == [] and files.split_lines("x\n") == ["x"]


# -- writes ---------------------------------------------------------------------------------------


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")

    def fail(f):
        f.write(b"half")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(files.WriteError, match=r"disk full while writing .*out\.json"):
        files.atomic_write(target, fail)
    assert target.read_text() == "old" and sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]

    def interrupted(f):
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        files.atomic_write(target, interrupted)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_read_only_folder_is_refused_before_the_work(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(ParameterError, match="cannot write in folder"):
            files.check_writable(folder / "x.json", "--out")
    finally:
        folder.chmod(0o700)


def test_check_writable_names_the_problem(tmp_path):
    with pytest.raises(ParameterError, match="is a folder"):
        files.check_writable(tmp_path, "--out")
    with pytest.raises(ParameterError, match="does not exist"):
        files.check_writable(tmp_path / "no" / "x.json", "--out")
    files.check_writable(tmp_path / "x.json", "--out")
    assert list(tmp_path.iterdir()) == []  # the probe is gone


def test_remove_temporaries_touches_only_its_own_names(tmp_path):
    (tmp_path / "cells").mkdir()
    gone = 2**22 + 12345  # above Linux's largest pid: no such process
    ours = [tmp_path / f".a.json.{gone}.345.tmp", tmp_path / "cells" / f".c.npz.{gone + 1}.2.tmp"]
    live = [tmp_path / f".b.json.{os.getpid()}.7.tmp", tmp_path / "cells" / ".d.npz.1.2.tmp"]  # 1: init, alive
    theirs = [tmp_path / "notes.tmp", tmp_path / ".notes.tmp", tmp_path / "cells" / "c.npz", *live]
    for p in ours + theirs:
        p.write_text("x")
    assert files.remove_temporaries(tmp_path) == 2
    assert all(not p.exists() for p in ours) and all(p.exists() for p in theirs)


def test_atomic_write_into_a_folder_renamed_meanwhile_leaves_the_whole_file_there(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()

    def rename_then_write(f):
        folder.rename(tmp_path / "moved")  # the folder moves while the temporary is being written
        f.write(b"all of it")

    files.atomic_write(folder / "x.json", rename_then_write)
    assert not folder.exists()
    assert [p.name for p in (tmp_path / "moved").iterdir()] == ["x.json"]
    assert (tmp_path / "moved" / "x.json").read_bytes() == b"all of it"


def test_make_folder_names_the_file_in_the_way(tmp_path):
    (tmp_path / "cells").write_text("x")
    with pytest.raises(ConfigError) as caught:
        files.make_folder(tmp_path / "cells" / "fig10", ConfigError, "the records folder")
    assert str(caught.value) == (f"{tmp_path / 'cells'}: cannot use the records folder {tmp_path / 'cells' / 'fig10'}: "
                                 f"{tmp_path / 'cells'} is a file, not a folder (move it away)")
    assert files.make_folder(tmp_path / "a" / "b").is_dir()


def test_folder_identity_changes_when_the_folder_is_replaced(tmp_path):
    folder = tmp_path / "run"
    folder.mkdir()
    before = files.folder_identity(folder)
    (folder / "x").write_text("x")  # writing inside keeps it
    assert files.folder_identity(folder) == before is not None
    folder.rename(tmp_path / "moved")
    assert files.folder_identity(folder) is None
    folder.write_text("a file now")
    assert files.folder_identity(folder) is None


# -- what is not ours is never replaced -------------------------------------------------------------


def special_targets(folder: Path) -> dict[str, Path]:
    """A private character device (the numbers of /dev/null: root makes it), a FIFO, a socket,
    a folder, a symbolic link to a regular file and a dangling one, all in ``folder``."""
    import socket
    import stat

    made = {"fifo": folder / "fifo", "socket": folder / "sock", "folder": folder / "dir",
            "link": folder / "link", "dangling": folder / "dangling"}
    os.mkfifo(made["fifo"])
    server = socket.socket(socket.AF_UNIX)
    server.bind(str(made["socket"]))
    server.close()
    made["folder"].mkdir()
    (folder / "real.json").write_text("kept")
    made["link"].symlink_to(folder / "real.json")
    made["dangling"].symlink_to(folder / "nowhere.json")
    if os.geteuid() == 0:
        made["device"] = folder / "nulldev"
        os.mknod(made["device"], 0o600 | stat.S_IFCHR, os.makedev(1, 3))
    return made


def kinds(paths: dict[str, Path]) -> dict[str, int]:
    """The file type of each path, not following links."""
    import stat

    return {name: stat.S_IFMT(os.lstat(p).st_mode) for name, p in paths.items()}


def test_special_targets_are_refused_and_left_as_they_were(tmp_path):
    targets = special_targets(tmp_path)
    before = kinds(targets)
    for path in targets.values():
        with pytest.raises(ParameterError, match=f"--out {re.escape(str(path))} is "):
            files.check_writable(path, "--out")
        with pytest.raises(files.WriteError, match=f"cannot write {re.escape(str(path))}: it is "):
            files.atomic_write(path, b"data")
    assert kinds(targets) == before and (tmp_path / "real.json").read_text() == "kept"
    assert not (tmp_path / "nowhere.json").exists() and not list(tmp_path.glob(".*.tmp"))
    with pytest.raises(ParameterError, match="--png is empty"):
        files.check_writable("", "--png")
    with pytest.raises(files.WriteError, match="empty name"):
        files.atomic_write("", b"data")


def test_a_special_file_made_during_the_work_is_still_not_replaced(tmp_path):
    target = tmp_path / "out.json"

    def writer(f):
        os.mkfifo(target)  # appears after the first check, before the replace
        f.write(b"data")

    with pytest.raises(files.WriteError, match="is a FIFO"):
        files.atomic_write(target, writer)
    assert stat_kind(target) == "fifo" and sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]


def stat_kind(path: Path) -> str:
    import stat

    mode = os.lstat(path).st_mode
    return "fifo" if stat.S_ISFIFO(mode) else "regular" if stat.S_ISREG(mode) else "other"


def test_a_regular_file_is_still_replaced_at_once(tmp_path):
    target = tmp_path / "out.json"
    target.write_text("old")
    files.check_writable(target, "--out")
    files.atomic_write(target, "new")
    assert target.read_text() == "new" and stat_kind(target) == "regular"


@pytest.mark.parametrize(("name", "ok"), [
    ("fv2006", True), ("newdomain-placement10", True), ("house", True), ("a.b_c-1", True), ("1st", True),
    ("x" * 64, True), ("x" * 65, False), ("../x", False), ("/abs", False), ("a/b", False), ("a\\b", False),
    (".hidden", False), ("..", False), ("-rf", False), ("", False), ("caf\u00e9", False), ("a\u200bb", False),
    ("a b", False),
])
def test_safe_names(name, ok):
    problem = files.name_problem(name)
    assert (problem is None) == ok, problem
    if not ok:
        assert problem.startswith(f"name {name[:80]!r} is not a safe file name (")


def test_inside_refuses_what_leaves_the_folder(tmp_path):
    root = tmp_path / "run"
    assert files.inside(root, root / "maps" / "a.map") == root / "maps" / "a.map"
    assert files.inside(root, root / "maps" / ".." / "a.map") == root / "maps" / ".." / "a.map"
    for escaping in (root / ".." / "ESCAPED", root / "maps" / ".." / ".." / "x", Path("/abs"), tmp_path / "run2" / "x"):
        with pytest.raises(files.WriteError, match=f"refusing to write .*: it is outside the output folder {re.escape(str(root))}"):
            files.inside(root, escaping)


def test_check_folder(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(ParameterError, match=r"--out is empty; give a folder name \('\.' for the current folder\)"):
        files.check_folder("", "--out")
    with pytest.raises(ParameterError, match="exists and is not a folder"):
        files.check_folder(tmp_path / "f", "--out")
    files.check_folder(tmp_path, "--out")
    files.check_folder(tmp_path / "new", "--out")


@pytest.mark.parametrize(("line", "columns"), [
    ("name\u00a0fv2006", [(5, "U+00A0 (NO-BREAK SPACE)")]), ("goal\u3000T1 1 1", [(5, "U+3000 (IDEOGRAPHIC SPACE)")]),
    ("a\u200bb", [(2, "U+200B (ZERO WIDTH SPACE)")]), ("plain words\tand tab", []), ("caf\u00e9", []),
])
def test_invisible_characters(line, columns):
    found = list(files.invisible_characters(line))
    assert [(c, re.search(r"U\+[0-9A-F]{4} \([A-Z -]+\)", m).group()) for c, m in found] == columns
    assert all(m.endswith("only spaces and tabs separate words") for _, m in found)


@settings(max_examples=60, deadline=None)
@given(case=named_maps())
def test_a_map_is_read_only_under_a_safe_name(case):
    text, name = case
    try:
        navmap = parse_map(text, "m.map")
    except MapError as e:
        assert files.name_problem(name) is not None or ";" in name, (name, str(e))
        assert all(line.startswith("m.map:1:") for line in str(e).splitlines()), str(e)
        return
    assert files.name_problem(navmap.name) is None
    assert navmap.name == name or ";" in name
def test_process_alive_tells_a_finished_child_from_running_processes():
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()  # reaped: its pid names no process now
    assert files.process_alive(child.pid) is False
    assert files.process_alive(os.getpid()) is True
    assert files.process_alive(os.getppid()) is True


@pytest.mark.parametrize("name, words", [
    ("out/", "ends with a slash, so it names a folder: give a file name"),
    ("-", "absprob writes files, not standard output; give a file name (./- for a file named '-')"),
])
def test_a_file_option_that_names_a_folder_or_standard_output_is_refused(tmp_path, monkeypatch, name, words):
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ParameterError, match=re.escape(f"--out {name}")) as e:
        files.check_writable(name, "--out")
    assert words in str(e.value) and not any(tmp_path.iterdir())
    files.check_writable("./-", "--out")  # a file named '-', asked for as one


def test_a_files_error_lists_a_bounded_number_of_problems():
    from absprob.errors import MAX_LISTED, FileFormatError, Location, Problem

    error = FileFormatError([Problem(Location("f.toml", i + 1), f"problem {i}") for i in range(500)], "f.toml")
    lines = str(error).splitlines()
    assert len(error.problems) == 500 and len(lines) == MAX_LISTED + 1
    assert lines[0] == "f.toml:1: problem 0" and lines[-1] == f"... and {500 - MAX_LISTED} more problems, not listed"
