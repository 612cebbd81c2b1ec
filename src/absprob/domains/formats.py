"""How the two shipped grid formats look at a glance, so that each reader can say it was handed
the other one in one line (instead of a problem for every character it does not know).

Navigation and terrain stay independent of each other: each reader asks here, never the other
class. The characters and words below are the readers' own: ``navigation.mapfile`` and
``terrain.mapfile`` take them from here.
"""

from __future__ import annotations

NAVIGATION_WALL = "#"
NAVIGATION_GOAL_ROLES = ("source", "target", "goal")
NAVIGATION_DIRECTIVES = NAVIGATION_GOAL_ROLES + ("name",)
TERRAIN_CORNER, TERRAIN_ROW_WALL, TERRAIN_COLUMN_WALL = "+", "-", "|"

TERRAIN_NOT_NAVIGATION = ("this is a terrain map (cells d s g r between walls + - |; docs/tutorial.md), "
                          "not a navigation map (docs/map-format.md)")
NAVIGATION_NOT_TERRAIN = ("this is a navigation map (walls #, rooms ., corridors :, doors d; docs/map-format.md), "
                          "not a terrain map (docs/tutorial.md)")


def looks_like_navigation(lines: list[str]) -> bool:
    """Do these lines (comments and blank lines left out) look like a navigation map: a goal or
    name directive, or a first line of walls with a '#' in it? Tells a terrain map's reader
    that it was handed the other format."""
    first_words = {line.split(None, 1)[0] for line in lines if line.strip()}
    return bool(first_words & set(NAVIGATION_DIRECTIVES)) or (
        bool(lines) and NAVIGATION_WALL in lines[0] and set(lines[0].strip()) <= {NAVIGATION_WALL, "-"})


def looks_like_terrain(lines: list[str]) -> bool:
    """Do these grid lines (comments and blank lines left out) start like a terrain map: a
    border line of corners and walls (+-+-+) above a line of cells between walls (|d s R|)?
    Tells a navigation map's reader that it was handed the other format."""
    return (len(lines) >= 2 and len(lines[0]) >= 3 and lines[0].startswith(TERRAIN_CORNER)
            and set(lines[0]) <= {TERRAIN_CORNER, TERRAIN_ROW_WALL} and lines[1].startswith(TERRAIN_COLUMN_WALL))
