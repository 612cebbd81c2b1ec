"""Cells and their seeds."""

from __future__ import annotations

import subprocess
import sys

from absprob.experiments.run.cells import all_cells, cell_seed, derived_seed, experiment_cells, orderings, split_executions

from ..conftest import tiny_config


def test_split_executions_by_hand():
    # 10 executions over 4 orderings: 3, 3, 2, 2, cut into blocks of at most 2
    assert split_executions(10, 4, 2) == [(0, 0, 2), (0, 1, 1), (1, 0, 2), (1, 1, 1), (2, 0, 2), (3, 0, 2)]
    assert sum(c for *_, c in split_executions(100, 4, 25)) == 100


def test_cells_cover_the_sweep(tiny):
    cells = experiment_cells(tiny, "10")
    # 7 methods (the paper's 6 and LG) x 2 targets x 2 orderings x 1 block of 3
    assert len(cells) == 28 and {c.executions for c in cells} == {3}
    eleven = experiment_cells(tiny, "11")
    assert {c.n for c in eleven} == {1, 2, 3} and {c.episodes for c in eleven} == {30}
    assert len(all_cells(tiny.replace(experiments=("11",)))) == len(eleven)


def test_seeds_are_distinct_and_do_not_depend_on_order(tiny):
    cells = all_cells(tiny)
    seeds = [cell_seed(tiny, c) for c in cells]
    assert len(set(seeds)) == len(seeds)
    assert [cell_seed(tiny, c) for c in reversed(cells)] == seeds[::-1]
    assert cell_seed(tiny.replace(seed=8), cells[0]) != seeds[0]


def test_seeds_are_the_same_in_another_process():
    code = "from absprob.experiments.run.cells import derived_seed; print(derived_seed(7, 'fig10/L25/n3/o1/T2/b0'))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert int(out.stdout) == derived_seed(7, "fig10/L25/n3/o1/T2/b0")


def test_orderings_are_permutations_and_reproducible(tiny):
    config = tiny_config().replace(knowledge=tiny.knowledge.__class__(sources=tuple(f"S{i}" for i in range(1, 21)), orderings=4))
    first = orderings(config)
    assert first == orderings(config)
    assert all(sorted(o) == sorted(config.knowledge.sources) for o in first)
    assert len(set(first)) == 4
