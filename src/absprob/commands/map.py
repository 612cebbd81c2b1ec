"""``absprob map show`` and ``absprob map check``: look at a navigation map, validate map files.

``show`` also counts the distinct abstract states over all tasks of the map (one per goal)
under both readings of the variables, with registries of its own, so the counts describe
this map alone and show how much the abstraction compresses it.
"""

from __future__ import annotations

import argparse
from collections import Counter

from ..domains.navigation import NAVIGATION, NavMap, ground_model, load_map
from .. import files
from ..arguments import CELL_PIXELS, check_memory, check_options, picture_bytes
from ..domains.navigation.mapfile import MapCheck, check_map
from ..errors import MapError
from . import add_memory_option, plural

ORDER = 10


def register(subparsers) -> None:
    parser = subparsers.add_parser("map", help="show a navigation map or check map files",
                                   description="Show a navigation map or check map files (docs/map-format.md).")
    sub = parser.add_subparsers(dest="map_command", required=True, metavar="ACTION")
    show = sub.add_parser("show", help="print a map with its goals and counts",
                          description="Print a map with its goals marked (S source, T target, G goal), a "
                                      "legend of the goals, and counts of cells, places, doors, goals and "
                                      "abstract states over all its tasks.")
    show.add_argument("map", metavar="NAME|FILE", help="a shipped map name (fv2006, newdomain) or a map file")
    show.add_argument("--png", metavar="FILE", help="also write the map as a PNG picture to FILE")
    show.add_argument("--cell-pixels", type=int, default=12, metavar="N",
                      help="pixels per cell side in the PNG picture (default 12)")
    add_memory_option(show)
    show.set_defaults(run=run_show)
    check = sub.add_parser("check", help="validate map files",
                           description="Validate map files; print 'FILE: ok (...)' or every problem as "
                                       "FILE:LINE:COLUMN: message. Exit status 1 if any file has a problem.")
    check.add_argument("files", nargs="+", metavar="FILE", help="map files to check")
    check.set_defaults(run=run_check)


def run_show(args: argparse.Namespace) -> int:
    check_options(args, {"cell_pixels": CELL_PIXELS})
    if args.png:
        files.check_writable(args.png, "--png")
    from ..budget import check_cost, show_cost

    check_cost(show_cost(args.map), args.max_memory)
    navmap = load_map(args.map)
    picture = None
    if args.png:  # drawn before the slow counts
        from ..render import GOAL_COLOURS, map_rgb

        check_memory(picture_bytes(navmap.height, navmap.width, args.cell_pixels),
                     f"a {navmap.height} x {navmap.width} map at --cell-pixels {args.cell_pixels}")
        markers = {g.cell: (GOAL_COLOURS[g.role], "square") for g in navmap.goals}
        picture = map_rgb(navmap, markers=markers, cell_pixels=args.cell_pixels)
    print(f"map {navmap.name} ({navmap.path}): {navmap.height} rows x {navmap.width} columns", flush=True)
    from ..render import GOAL_CHARS, map_text, save_png  # numpy: imported once the first line is out

    print()
    print(map_text(navmap, {g.cell: GOAL_CHARS[g.role] for g in navmap.goals}))
    print()
    print(_legend(navmap))
    print()
    print(_counts(navmap))
    if picture is not None:
        save_png(picture, args.png)
        print(f"picture written to {args.png}")
    return 0


def run_check(args: argparse.Namespace) -> int:
    bad = 0
    for path in args.files:
        try:
            checked = check_map(path)  # linear in the map's size: no NavMap is built
        except MapError as error:
            bad += 1
            n = len(error.problems)
            print(f"{path}: {n} problem{'s' if n != 1 else ''}")
            print(error)
            continue
        print(f"{path}: ok ({_summary(checked)})")
    if len(args.files) > 1:
        print(f"{len(args.files) - bad} of {len(args.files)} maps ok")
    return 1 if bad else 0


def _summary(checked: MapCheck) -> str:
    return (f"{plural(checked.states, 'state')}, {plural(checked.rooms, 'room')}, "
            f"{plural(checked.corridors, 'corridor')}, {plural(checked.doors, 'door')}, "
            f"{plural(checked.goals, 'goal')}")


def _legend(navmap: NavMap) -> str:
    from ..render import GOAL_CHARS

    if not navmap.goals:
        return "goals: none"
    lines = ["goals (mark, name, role, cell, room):"]
    for g in navmap.goals:
        room = navmap.place_of(g.cell).index
        cell = f"({g.row}, {g.col})"
        lines.append(f"  {GOAL_CHARS[g.role]}  {g.name:<8} {g.role:<7} {cell:<9} room {room}")
    return "\n".join(lines)


def _counts(navmap: NavMap) -> str:
    from ..render import GOAL_CHARS

    roles = Counter(g.role for g in navmap.goals)
    by_role = ", ".join(f"{roles[r]} {r}" for r in GOAL_CHARS if roles[r])
    lines = [
        f"ground states:   {len(navmap.cells)}",
        f"rooms:           {len(navmap.rooms)}",
        f"corridors:       {len(navmap.corridors)}",
        f"doors:           {len(navmap.doors)}",
        f"goals:           {len(navmap.goals)}" + (f" ({by_role})" if by_role else ""),
    ]
    if not navmap.goals:
        lines.append("abstract states: not counted (the map has no goals, hence no tasks)")
        return "\n".join(lines)
    lines.append(f"abstract states over its {plural(len(navmap.goals), 'task')} (one per goal):")
    counts = abstract_state_counts(navmap)
    for existential, reading in ((False, "object identity"), (True, "existential")):
        total, per_role = counts[existential]
        detail = ", ".join(f"{per_role[r]} in {r} tasks" for r in GOAL_CHARS if r in per_role)
        lines.append(f"  {reading + ':':<17}{total}" + (f" ({detail})" if len(per_role) > 1 else ""))
    return "\n".join(lines)


def abstract_state_counts(navmap: NavMap) -> dict[bool, tuple[int, dict[str, int]]]:
    """Distinct abstract states over the tasks of every goal of the map, under each reading
    (existential False, True), and how many of them occur in the tasks of each goal role.
    Each task's ground model is built once; each state is checked against B and abstracted
    under both readings once per shape (states alike up to a renaming of constants, as in
    ``compile_task``)."""
    keys: dict[bool, dict[str, set[tuple]]] = {False: {}, True: {}}
    known: dict[object, tuple[tuple, tuple]] = {}
    for goal in navmap.goals:
        model = ground_model(navmap, goal)
        found: set[tuple[tuple, tuple]] = set()
        for s, (atoms, acts) in enumerate(zip(model.state_atoms, model.actions)):
            actions = [a for a, _ in acts]
            shape = NAVIGATION.shape(atoms, actions)
            pair = known.get(shape) if shape is not None else None
            if pair is None:
                NAVIGATION.check(atoms, actions, f"{model.name} #{s} {model.labels[s]}")
                pair = (NAVIGATION.abstract(atoms, False).key, NAVIGATION.abstract(atoms, True).key)
                if shape is not None:
                    known[shape] = pair
            found.add(pair)
        for existential, by_role in keys.items():
            by_role.setdefault(goal.role, set()).update(pair[existential] for pair in found)
    return {existential: (len(set().union(*by_role.values())), {role: len(k) for role, k in by_role.items()})
            for existential, by_role in keys.items()}
