"""The population's MiniGrid family: the seed rule (0-99 only, deterministic, a seed passed over
when its map cannot hold the goals) and the 30 layouts' maps."""

from __future__ import annotations

import pytest

from absprob.domains.navigation import parse_map
from absprob.errors import ParameterError, ResultsError
from absprob.experiments.studies.population import PopulationConfig, write_layouts
from absprob.experiments.studies.population_layouts import (
    MINIGRID_GENERATORS, SEEDS, layout_specs, layout_text, room_cells, room_grid, seed_order,
)

from ..conftest import reachable

pytest.importorskip("minigrid")


def test_the_seed_order_is_a_permutation_of_0_to_99_the_same_every_time():
    for generator, _ in MINIGRID_GENERATORS:
        order = seed_order(2014, generator)
        assert sorted(order) == list(range(100)) and order == seed_order(2014, generator)
        assert max(order) < 100 and SEEDS == 100
    assert seed_order(2014, "MiniGrid-FourRooms-v0") != seed_order(2014, "MiniGrid-LockedRoom-v0")
    assert seed_order(2014, "MiniGrid-FourRooms-v0") != seed_order(1, "MiniGrid-FourRooms-v0")


def test_the_thirty_layouts_follow_the_rule():
    specs = layout_specs(2014, MINIGRID_GENERATORS, 30)
    assert specs == layout_specs(2014, MINIGRID_GENERATORS, 30)  # deterministic
    assert len(specs) == 30 and [s.label for s in specs[:2]] == ["m01", "m02"]
    assert [s.generator for s in specs] == [g for g, n in MINIGRID_GENERATORS for _ in range(n)]
    assert all(0 <= s.seed < 100 for s in specs)  # never a held-out seed
    for generator, _ in MINIGRID_GENERATORS:
        taken = [s.seed for s in specs if s.generator == generator]
        order = seed_order(2014, generator)
        # the first seeds of the order whose map has 30 room cells, in that order
        fits = [s for s in order if len(room_cells(room_grid(generator, s))) >= 30]
        assert taken == fits[:len(taken)]


def test_a_seed_that_cannot_hold_the_goals_is_passed_over():
    generator = "MiniGrid-MultiRoom-N4-S5-v1"  # 18-33 room cells: 30 goals fit some seeds only
    order = seed_order(2014, generator)
    sizes = {s: len(room_cells(room_grid(generator, s))) for s in order[:40]}
    specs = layout_specs(2014, ((generator, 3),), 30)
    assert [s.seed for s in specs] == [s for s in order if sizes.get(s, 0) >= 30][:3]
    assert [sizes[s] >= 30 for s in order[:order.index(specs[-1].seed) + 1]] == [
        True, False, False, False, False, True, True]  # the 2nd to 5th seeds of the order passed over
    with pytest.raises(ParameterError, match="only 0 of its seeds 0-99 give 500 room cells"):
        layout_specs(2014, ((generator, 1),), 500)


def test_every_layouts_map_holds_20_sources_and_10_targets_on_distinct_room_cells():
    for spec in layout_specs(2014, MINIGRID_GENERATORS, 30):
        text = layout_text(spec, 2014, 20, 10)
        navmap = parse_map(text, spec.label)
        assert navmap.name == f"population-{spec.label}" and len(navmap.rooms) >= 2 and navmap.doors
        assert [g.name for g in navmap.goals_by_role("source")] == [f"S{i}" for i in range(1, 21)]
        assert [g.name for g in navmap.goals_by_role("target")] == [f"T{i}" for i in range(1, 11)]
        cells = [g.cell for g in navmap.goals]
        assert len(set(cells)) == 30 and all(navmap.is_room(c) for c in cells)
        assert set(cells) <= reachable(navmap, cells[0])
        assert [row for row in navmap.grid] == room_grid(spec.generator, spec.seed)  # the import's walls
        assert text == layout_text(spec, 2014, 20, 10)


def test_layout_files_are_written_once_and_another_text_is_refused(tmp_path):
    config = PopulationConfig(family="minigrid", generators=(("MiniGrid-FourRooms-v0", 2),))
    paths = write_layouts(config, tmp_path)
    assert sorted(paths) == ["m01", "m02"]
    write_layouts(config, tmp_path)  # the same files, left
    paths["m02"].write_text(paths["m02"].read_text() + "\n")
    with pytest.raises(ResultsError, match="holds another layout than m02"):
        write_layouts(config, tmp_path)
