"""The objects class's text maps: errors name the file and the line; text and map round-trip."""

from __future__ import annotations

import pytest

from absprob.domains import domain_record, registered_domains
from absprob.domains.objects import load_map, parse_map, to_text
from absprob.errors import MapError

GOOD = """name two
grid
######
#k#..#
#.D..#
#^#.G#
######
object k key yellow
object D door yellow locked
goal mission reach
"""


def test_round_trip_and_registry():
    m = parse_map(GOOD, "two.map")
    assert [t.name for t in m.things] == ["key1", "door1"] and m.start == (3, 1) and m.direction == 3
    assert parse_map(to_text(m)).things == m.things
    assert "objects" in registered_domains() and domain_record("objects").goals(load_map("doorkey-2room")) == ("mission",)


@pytest.mark.parametrize("text, line, words", [
    (GOOD.replace("#k#..#", "#k#..."), 4, "border must be walls"),
    (GOOD.replace("#k#..#", "#k#.."), 4, "equally long"),
    (GOOD.replace("object k key yellow", "object k key pink"), 8, "colour 'pink'"),
    (GOOD.replace("door yellow locked", "door yellow ajar"), 9, "one state of open, closed, locked"),
    (GOOD.replace("goal mission reach", "goal mission carry D"), 10, "no key or ball or box"),
    (GOOD.replace("#.D..#", "#.D.x#"), 5, "'x', which no 'object x"),
    (GOOD + "flag up\n", 11, "expected a name, grid, object or goal line"),
])
def test_errors_name_file_and_line(text, line, words):
    with pytest.raises(MapError, match=rf"^bad\.map:{line}: .*{words}"):
        parse_map(text, "bad.map")
