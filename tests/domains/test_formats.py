"""The look of the two grid formats (absprob.domains.formats) is the readers' own: its characters
and directive words equal those of navigation.mapfile and terrain.mapfile, and each reader
refuses the other's shipped maps with the one-line problem built from it."""

from __future__ import annotations

import pytest

from absprob.domains import formats
from absprob.domains.navigation import mapfile as navigation
from absprob.domains.navigation.mapfile import parse_map, shipped_maps
from absprob.domains.terrain import mapfile as terrain
from absprob.domains.terrain.mapfile import parse_terrain, shipped_terrain_maps
from absprob.errors import MapError


def test_the_characters_and_words_are_the_readers():
    assert formats.NAVIGATION_WALL == navigation.WALL
    assert formats.NAVIGATION_DIRECTIVES == navigation.DIRECTIVES
    assert (formats.TERRAIN_CORNER, formats.TERRAIN_ROW_WALL, formats.TERRAIN_COLUMN_WALL) == (
        terrain.CORNER, terrain.ROW_WALL, terrain.COLUMN_WALL)


@pytest.mark.parametrize("path", sorted(shipped_maps().values()), ids=lambda p: p.name)
def test_a_navigation_map_given_to_the_terrain_reader(path):
    with pytest.raises(MapError) as err:
        parse_terrain(path.read_text(encoding="utf-8"), "t.map")
    assert err.value.problems[0].message == (
        "this is a navigation map (walls #, rooms ., corridors :, doors d; docs/map-format.md), "
        "not a terrain map (docs/tutorial.md)")


@pytest.mark.parametrize("path", sorted(shipped_terrain_maps().values()), ids=lambda p: p.name)
def test_a_terrain_map_given_to_the_navigation_reader(path):
    with pytest.raises(MapError) as err:
        parse_map(path.read_text(encoding="utf-8"), "n.map")
    assert err.value.problems[0].message == (
        "this is a terrain map (cells d s g r between walls + - |; docs/tutorial.md), "
        "not a navigation map (docs/map-format.md)")
