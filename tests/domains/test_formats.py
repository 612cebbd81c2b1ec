"""The look of the two grid formats (absprob.domains.formats) is the readers' own: its characters
and directive words are those of navigation.mapfile and terrain.mapfile, and each reader
refuses the other's shipped maps in one line."""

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


NAVIGATION_TO_TERRAIN = ("this is a navigation map (walls #, rooms ., corridors :, doors d; docs/map-format.md), "
                         "not a terrain map (docs/tutorial.md)")
TERRAIN_TO_NAVIGATION = ("this is a terrain map (cells d s g r between walls + - |; docs/tutorial.md), "
                         "not a navigation map (docs/map-format.md)")
CASES = ([(path, parse_terrain, NAVIGATION_TO_TERRAIN) for path in sorted(shipped_maps().values())]
         + [(path, parse_map, TERRAIN_TO_NAVIGATION) for path in sorted(shipped_terrain_maps().values())])


@pytest.mark.parametrize("path, reader, problem", CASES, ids=lambda case: getattr(case, "name", ""))
def test_a_map_given_to_the_other_reader_is_refused_in_one_line(path, reader, problem):
    with pytest.raises(MapError) as err:
        reader(path.read_text(encoding="utf-8"), "x.map")
    assert err.value.problems[0].message == problem
