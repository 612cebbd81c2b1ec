"""The command line's contract on generated inputs: exit status 0, or 1 with lines
that each name the file (or the option); never a traceback, never a hang, never a run of
implied hours."""

from __future__ import annotations

import os
from pathlib import Path

from hypothesis import HealthCheck, given, settings

from absprob.cli import main
from tests.fuzz.inputs import (
    MARKER_MODULE, MARKER_SOURCE, MESSAGE_LINE, addresses, config_texts, configs_with_a_module, counted_seconds,
    mutated_text, policy_texts, quoted_secret, secret_files, time_bound, valid_maps, vary_items,
)

FAST = settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture,
                                                                      HealthCheck.too_slow])
SMALL_MAP = "#######\n#.....#\n#.....#\n#######\ngoal G0 1 1\n"


def run(argv: list[str], capsys) -> tuple[int, str, str]:
    with time_bound():
        status = main(argv)
    out = capsys.readouterr()
    return status, out.out, out.err


@FAST
@given(text=mutated_text(valid_maps()))
def test_map_check_names_the_file_on_every_problem(tmp_path, capsys, text):
    path = tmp_path / "m.map"
    path.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    status, out, err = run(["map", "check", str(path)], capsys)
    lines = out.strip().splitlines()
    assert err == ""
    assert (status, len(lines)) == (0, 1) and lines[0].startswith(f"{path}: ok (") or \
        status == 1 and all(line.startswith(str(path)) for line in lines)


@FAST
@given(text=secret_files())
def test_a_file_named_as_a_map_is_never_quoted(tmp_path, capsys, text):
    path = tmp_path / "m.map"
    path.write_text(text, encoding="utf-8")
    for argv in (["map", "check", str(path)], ["learn", "--domain", "terrain", "--map", str(path), "--goal", "x",
                                               "--episodes", "1", "--executions", "1"]):
        status, out, err = run(argv, capsys)
        assert not quoted_secret(out + err), (argv, out + err)


@FAST
@given(text=configs_with_a_module())
def test_a_configurations_module_never_runs_without_consent(tmp_path, capsys, text):
    (tmp_path / f"{MARKER_MODULE}.py").write_text(MARKER_SOURCE, encoding="utf-8")
    (tmp_path / "exp.toml").write_text(text, encoding="utf-8")
    status, out, err = run(["reproduce", "--config", str(tmp_path / "exp.toml"), "--out", str(tmp_path / "run"),
                            "--no-progress"], capsys)
    assert status == 1 and err.count("\n") == 1 and not (tmp_path / "ran.marker").exists(), err


@FAST
@given(text=policy_texts())
def test_policy_show_gives_a_picture_or_one_line(tmp_path, capsys, text):
    (tmp_path / "small.map").write_text(SMALL_MAP)
    path = tmp_path / "p.json"
    path.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    status, out, err = run(["policy", "show", str(path), "--map", str(tmp_path / "small.map"), "--goal", "G0"], capsys)
    assert status == 0 and "W* =" in out or status == 1 and err.count("\n") == 1 and str(path) in err


@FAST
@given(text=policy_texts())
def test_library_show_lists_or_gives_one_line(tmp_path, capsys, text):
    path = tmp_path / "l.json"
    path.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    status, out, err = run(["library", "show", str(path)], capsys)
    assert status == 0 and out.startswith(f"library {path}: 1 member") or \
        status == 1 and err.count("\n") == 1 and str(path) in err and len(err) <= MESSAGE_LINE


class Reached(Exception):
    """The command got past every check to the runner."""


def stop_at_the_runner(monkeypatch, reached: list) -> None:
    def runner(config, *args, **kwargs):
        reached.append(config)
        raise Reached

    monkeypatch.setattr("absprob.experiments.run.runner.reproduce", runner)


@FAST
@given(text=config_texts())
def test_reproduce_refuses_a_configuration_in_one_line_or_runs_within_the_hour(tmp_path, capsys, monkeypatch, text):
    path = tmp_path / "c.toml"
    path.write_bytes(text.encode("utf-8", errors="surrogatepass"))
    reached: list = []
    stop_at_the_runner(monkeypatch, reached)
    try:
        status, out, err = run(["reproduce", "--config", str(path), "--out", str(tmp_path / "out"), "--jobs", "1"], capsys)
    except Reached:
        assert counted_seconds(reached[0]) <= 3600
        return
    assert status == 1 and err.count("\n") == 1 and str(path) in err and len(err) <= MESSAGE_LINE, err[:300]


@FAST
@given(item=vary_items(), address=addresses())
def test_sensitivity_refuses_a_vary_item_or_an_address_in_one_line(tmp_path, capsys, monkeypatch, item, address):
    """A bad --vary or --address is named; a good one gets past every check (the study does not run)."""
    monkeypatch.setattr("absprob.experiments.studies.sensitivity.run_study", lambda runs, *a, **k: Path("none"))
    argv = ["sensitivity", f"--vary={item}", "--placements", "0", "--out", str(tmp_path / "out"), "--jobs", "1"]
    for extra in ([], ["--backend", "dask", f"--address={address}"]):
        status, out, err = run(argv + extra, capsys)
        named = "--vary" in err or "--address" in err
        assert status == 0 and "runs; report: none" in out or \
            status == 1 and err.count("\n") == 1 and named and len(err) <= MESSAGE_LINE, err[:300]
    assert not (tmp_path / "out").exists()


def test_special_files_on_the_command_line_end_in_one_line(tmp_path, capsys):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    for argv in (["policy", "show", str(fifo), "--goal", "T1"], ["learn", "--goal", "T1", "--library", "/dev/zero"],
                 ["reproduce", "--config", str(fifo), "--out", str(tmp_path / "out")], ["map", "show", str(tmp_path)]):
        status, out, err = run(argv, capsys)
        assert status == 1 and err.count("\n") == 1, (argv, err)
        assert "not a regular file" in err or "it is a folder" in err, (argv, err)
    assert not Path(tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
