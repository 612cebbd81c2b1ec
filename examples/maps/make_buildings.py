"""Draw the example buildings of examples/maps/ (docs/transfer.md): buildings written outside the
paper's two maps, whose abstract states fv2006 never shows.

    PYTHONPATH=src python examples/maps/make_buildings.py      # rewrites the three .map files

* ``enfilade.map``: rooms that open straight into other rooms (suites), a hall along them;
* ``halls.map``: corridors joined to corridors by doors, rooms off the corridors;
* ``campus.map``: a large building (more than 1,500 cells) mixing both, several corridor
  wings joined by doors.

Each building is drawn from rectangles and door positions chosen by hand (below); the goals
are one per chosen room, at a cell picked by hand too (never tuned to any result).
"""

from __future__ import annotations

from pathlib import Path

HERE = Path(__file__).resolve().parent


class Drawing:
    def __init__(self, height: int, width: int):
        self.grid = [["#"] * width for _ in range(height)]
        self.goals: list[tuple[str, int, int, str]] = []

    def room(self, r0: int, c0: int, r1: int, c1: int, kind: str = ".") -> None:
        for r in range(r0, r1 + 1):
            for c in range(c0, c1 + 1):
                self.grid[r][c] = kind

    def door(self, r: int, c: int) -> None:
        assert self.grid[r][c] == "#", (r, c)
        self.grid[r][c] = "d"

    def target(self, name: str, r: int, c: int, note: str) -> None:
        assert self.grid[r][c] == ".", (name, r, c)
        self.goals.append((name, r, c, note))

    def text(self, name: str, header: str) -> str:
        lines = [f"; {line}" if line else ";" for line in header.strip().splitlines()]
        lines += ["", f"name {name}", ""] + ["".join(row) for row in self.grid] + ["", "; target tasks"]
        lines += [f"target {n:<4} {r:>3} {c:>3}   ; {note}" for n, r, c, note in self.goals]
        return "\n".join(lines) + "\n"


def enfilade() -> Drawing:
    """Two suites of five rooms (each room opens into the next) over and under one hall."""
    d = Drawing(15, 32)
    for k in range(5):  # rooms of 5 x 5 at columns 1-5, 7-11, ...; rows 1-5 and 9-13
        c0 = 1 + 6 * k
        d.room(1, c0, 5, c0 + 4)
        d.room(9, c0, 13, c0 + 4)
        if k < 4:
            d.door(3, c0 + 5)   # north suite: room k opens into room k+1
            d.door(11, c0 + 5)  # south suite
    d.room(7, 1, 7, 30, ":")   # the hall, one cell wide
    d.door(6, 3)    # hall <-> first north room
    d.door(6, 27)   # hall <-> last north room
    d.door(8, 15)   # hall <-> middle south room
    d.target("T1", 2, 14, "north suite, middle room: reached through other rooms")
    d.target("T2", 12, 2, "south suite, west end, two rooms from the hall")
    d.target("T3", 1, 29, "north suite, east end, its corner")
    d.target("T4", 13, 28, "south suite, east end, its corner")
    d.target("T5", 5, 8, "north suite, second room")
    return d


def halls() -> Drawing:
    """Four corridors in a ring joined only by doors; rooms inside the ring, some opening
    into others."""
    d = Drawing(23, 34)
    d.room(1, 1, 2, 32, ":")    # north corridor
    d.room(20, 1, 21, 32, ":")  # south corridor
    d.room(4, 1, 18, 2, ":")    # west corridor
    d.room(4, 31, 18, 32, ":")  # east corridor
    for r, c in ((3, 1), (3, 32), (19, 2), (19, 31)):  # corridor <-> corridor
        d.door(r, c)
    for r0, c0, r1, c1 in ((4, 4, 8, 10), (4, 12, 8, 20), (4, 22, 8, 29), (10, 4, 13, 15), (10, 17, 13, 29),
                           (15, 4, 18, 12), (15, 14, 18, 29)):
        d.room(r0, c0, r1, c1)
    for r, c in ((3, 7), (3, 16), (3, 25), (6, 3), (6, 30), (12, 3), (12, 30), (19, 8), (19, 20)):  # room <-> corridor
        d.door(r, c)
    for r, c in ((9, 8), (9, 24), (11, 16), (14, 10), (14, 22), (16, 13)):  # room <-> room
        d.door(r, c)
    d.target("T1", 4, 4, "north-west room, corner")
    d.target("T2", 11, 15, "centre-west room, by the door to its neighbour")
    d.target("T3", 18, 29, "south-east room, corner")
    d.target("T4", 8, 22, "north-east room, corner")
    d.target("T5", 16, 5, "south-west room")
    return d


def campus() -> Drawing:
    """Three wings, each a corridor with six rooms north and six south (some rooms reached only
    through their neighbours); a corridor spine on the east joined to each wing's corridor by
    a door; two doors between rooms of neighbouring wings."""
    d = Drawing(41, 64)
    d.room(1, 61, 39, 62, ":")  # the spine
    for r0 in (1, 14, 27):  # a wing: rooms rows r0..r0+4, corridor r0+6..r0+7, rooms r0+9..r0+11
        d.room(r0 + 6, 1, r0 + 7, 59, ":")
        d.door(r0 + 6, 60)  # wing corridor <-> spine
        for k in range(6):
            c0 = 1 + 10 * k
            d.room(r0, c0, r0 + 4, c0 + 8)
            d.room(r0 + 9, c0, r0 + 11, c0 + 8)
            if k < 5 and k % 2 == 0:
                d.door(r0 + 2, c0 + 9)   # north suite: rooms k and k+1
            if k < 5 and k % 2 == 1:
                d.door(r0 + 10, c0 + 9)  # south suite: rooms k and k+1
            d.door(r0 + 5, c0 + 4 if k % 2 == 0 else c0 + 2)  # north room <-> corridor
            if k % 3 != 1:
                d.door(r0 + 8, c0 + 6)  # south room <-> corridor (rooms 1 and 4: only through a neighbour)
    d.door(13, 5)   # wing 1 south room <-> wing 2 north room
    d.door(26, 45)
    d.target("T1", 2, 35, "north wing, north row, fourth room")
    d.target("T2", 24, 15, "middle wing, south row, second room (no door to the corridor)")
    d.target("T3", 38, 58, "south wing, south row, east corner")
    d.target("T4", 29, 5, "south wing, north row, west room")
    d.target("T5", 11, 45, "north wing, south row, fifth room (no door to the corridor)")
    d.target("T6", 16, 52, "middle wing, north row, east room")
    return d


def main() -> None:
    header = {
        "enfilade": "enfilade: rooms that open straight into other rooms (two suites of five), one hall.\n"
                    "Written by examples/maps/make_buildings.py; not a paper map.",
        "halls": "halls: four corridors in a ring joined only by doors, rooms off them, some rooms\n"
                 "opening into others. Written by examples/maps/make_buildings.py.",
        "campus": "campus: a large building (> 1,500 cells): wings of rooms along corridors, suites of\n"
                  "rooms, corridors joined by doors. Written by examples/maps/make_buildings.py.",
    }
    for name, draw in (("enfilade", enfilade), ("halls", halls), ("campus", campus)):
        (HERE / f"{name}.map").write_text(draw().text(name, header[name]), encoding="utf-8")


if __name__ == "__main__":
    main()
