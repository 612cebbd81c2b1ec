"""The memory bound of the commands that compile a map: the estimate read off the map's text,
the refusal before anything is built, and --max-memory."""

from __future__ import annotations

import time
import tracemalloc

import pytest

from absprob.domains.navigation import budget
from absprob.cli import main
from absprob.domains.navigation import load_map
from absprob.domains.navigation.generate import building
from absprob.domains.navigation.mapfile import map_size
from absprob.errors import ParameterError
from absprob.tasks.compiled import Task, compile_task


@pytest.fixture(scope="module")
def big_map(tmp_path_factory):
    """A 2,000 x 2,000 grid: one room of 3,992,004 cells (written directly: no generator)."""
    path = tmp_path_factory.mktemp("big") / "big.map"
    inner = "#" + "." * 1998 + "#\n"
    path.write_text("#" * 2000 + "\n" + inner * 1998 + "#" * 2000 + "\n" + "goal G 1 1\nsource S1 5 5\n")
    return path


@pytest.fixture()
def machine_of_8_gib(monkeypatch):
    """The same bound on every machine: 4 GiB, half of 8."""
    monkeypatch.setattr(budget, "physical_memory", lambda: 8 * 2**30)


@pytest.fixture()
def never_parsed(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the map was parsed before the bound was checked")

    monkeypatch.setattr("absprob.domains.navigation.mapfile.parse_map", refuse)


def test_map_size_counts_what_the_parser_finds(tmp_path):
    path = tmp_path / "b.map"
    path.write_text(building(3000, seed=4, sources=7, targets=3) + "; a comment with dots ... and colons ::\n")
    size, navmap = map_size(path), load_map(path)
    assert size.cells == len(navmap.cells)
    assert size.goals == {"source": 7, "target": 3, "goal": 0}
    assert map_size("fv2006").cells == len(load_map("fv2006").cells)


@pytest.mark.parametrize("argv", [
    ["map", "show", "{map}"],
    ["learn", "--map", "{map}", "--goal", "G"],
    ["plan", "--map", "{map}"],
    ["library", "--map", "{map}", "--delta", "0.5"],
    ["policy", "show", "{policy}", "--map", "{map}", "--goal", "G"],
])
def test_a_2000_by_2000_map_is_refused_at_once_in_one_line(argv, big_map, never_parsed, machine_of_8_gib, tmp_path,
                                                           capsys):
    policy = tmp_path / "p.json"
    policy.write_text("{}")
    start = time.perf_counter()
    assert main([a.format(map=big_map, policy=policy) for a in argv]) == 1
    assert time.perf_counter() - start < 0.5
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert "3,992,004 room and corridor cells" in err and "more than the bound of half of this machine's 8.0 GiB" in err
    assert "--max-memory" in err


def test_max_memory_sets_the_bound_both_ways(tmp_path, capsys):
    assert main(["map", "show", "fv2006", "--max-memory", "100K"]) == 1
    assert "more than the bound of the 100.0 KiB of --max-memory" in capsys.readouterr().err
    assert main(["map", "show", "fv2006", "--max-memory", "1G"]) == 0
    assert main(["map", "show", "fv2006", "--max-memory", "lots"]) == 1
    assert "--max-memory 'lots' must be a positive size" in capsys.readouterr().err


@pytest.mark.parametrize("text, expected", [("800M", 800 * 2**20), ("16G", 16 * 2**30), ("1.5 GiB", 3 * 2**29),
                                            ("123456", 123456), ("2t", 2 * 2**40), ("4kB", 4096)])
def test_parse_size(text, expected):
    assert budget.parse_size(text) == expected


@pytest.mark.parametrize("text", ["", "0", "-1G", "1X", "G", "1e9", "nan"])
def test_parse_size_refuses(text):
    with pytest.raises(ParameterError, match="must be a positive size"):
        budget.parse_size(text)


def test_the_default_bound_is_half_of_the_machine(monkeypatch):
    monkeypatch.setattr(budget, "physical_memory", lambda: 8 * 2**30)
    assert budget.memory_bound() == (4 * 2**30, "half of this machine's 8.0 GiB (raise it with --max-memory SIZE)")
    monkeypatch.setattr(budget, "physical_memory", lambda: 0)
    assert budget.memory_bound()[0] == float("inf")


def test_the_estimate_of_compiling_is_not_below_what_compiling_allocates(tmp_path):
    path = tmp_path / "b.map"
    path.write_text(building(2000, seed=1, sources=1, targets=0))
    estimate = budget.compile_cost(path).bytes
    compile_task(Task("fv2006", "S1"))  # the imports compiling needs: not the map's
    tracemalloc.start()
    try:
        compile_task(Task(str(path), "S1"))
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert peak <= estimate <= 4 * peak
