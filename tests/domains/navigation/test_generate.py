"""The seeded building generator: valid maps of the requested size, the same text for the
same seed, and clear errors."""

import pytest

from absprob.domains.navigation import parse_map
from absprob.domains.navigation.generate import building
from absprob.errors import ParameterError


@pytest.mark.parametrize("cells", [40, 300, 2000])
def test_buildings_are_valid_maps_of_at_least_the_size(cells):
    navmap = parse_map(building(cells, seed=3, sources=4, targets=2))
    assert len(navmap.cells) >= cells
    assert [g.name for g in navmap.goals_by_role("source")] == ["S1", "S2", "S3", "S4"]
    assert [g.name for g in navmap.goals_by_role("target")] == ["T1", "T2"]
    assert navmap.rooms and navmap.corridors and navmap.doors
    assert all(navmap.is_room(g.cell) for g in navmap.goals)


def test_same_seed_same_building_other_seed_other_building():
    assert building(500, seed=1) == building(500, seed=1)
    assert building(500, seed=1) != building(500, seed=2)


def test_rooms_hang_off_corridors():
    navmap = parse_map(building(1000, seed=0, sources=1, targets=0))
    corridor_cells = {c for p in navmap.corridors for c in p.cells}
    for room in navmap.rooms:  # every room has a door onto a corridor
        assert any(set(d.approach) & set(room.cells) and set(d.approach) & corridor_cells for d in navmap.doors)


@pytest.mark.parametrize("args, match", [((10,), "cells = 10"), ((300.5,), "cells"), ((100, 0, -1), "sources"),
                                         ((40, 0, 200, 0), "too few")])
def test_bad_arguments(args, match):
    with pytest.raises(ParameterError, match=match):
        building(*args)
