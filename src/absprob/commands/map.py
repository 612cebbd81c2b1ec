"""``absprob map show``, ``check`` and ``import``: look at a navigation map, validate map files,
write the map of a MiniGrid layout (docs/minigrid.md).

``show`` also counts the distinct abstract states over all tasks of the map (one per goal)
under both readings of the variables, with registries of its own, so the counts describe
this map alone and show how much the abstraction compresses it.
"""

from __future__ import annotations

import argparse
from collections import Counter

from ..domains.navigation import NAVIGATION, NavMap, load_map
from ..support import files
from ..support.checks import CELL_PIXELS, check_memory, check_options, check_range, integer, picture_bytes
from ..domains.navigation.mapfile import MapCheck, check_map
from ..errors import MapError, ParameterError
from . import add_memory_option, plural
from ..domains.navigation.budget import check_cost, show_cost

ORDER = 10
IMPORT_DOMAINS = ("navigation", "objects")
OBJECTS_SEEDS = 99  # the objects import reads the team's MiniGrid seeds 0-99 only


def register(subparsers) -> None:
    parser = subparsers.add_parser("map", help="show, check or import navigation maps",
                                   description="Show a navigation map, check map files (docs/map-format.md) or "
                                               "import a MiniGrid layout as a map (docs/minigrid.md).")
    sub = parser.add_subparsers(dest="map_command", required=True, metavar="ACTION")
    show = sub.add_parser("show", help="print a map with its goals and counts",
                          description="Print a map with its goals marked (S source, T target, G goal), a "
                                      "legend of the goals, and counts of cells, places, doors, goals and "
                                      "abstract states over all its tasks.")
    show.add_argument("map", metavar="NAME|FILE", help="a shipped map name (fv2006, newdomain) or a map file")
    show.add_argument("--png", metavar="FILE", help="also write the map as a PNG picture to FILE")
    show.add_argument("--cell-pixels", type=integer, default=12, metavar="N",
                      help="pixels per cell side in the PNG picture (default 12)")
    add_memory_option(show)
    show.set_defaults(run=run_show)
    check = sub.add_parser("check", help="validate map files",
                           description="Validate map files; print 'FILE: ok (...)' or every problem as "
                                       "FILE:LINE:COLUMN: message. Exit status 1 if any file has a problem.")
    check.add_argument("files", nargs="+", metavar="FILE", help="map files to check")
    check.set_defaults(run=run_check)
    imp = sub.add_parser("import", help="write the map of a MiniGrid layout",
                         description="Write the navigation map of a MiniGrid layout by the rule of "
                                     "docs/minigrid.md, or with --domain objects the objects map of the layout "
                                     "and its mission (docs/domains.md) (needs the extra: pip install "
                                     "'absprob[minigrid]').")
    imp.add_argument("source", choices=("minigrid",), help="where the layout comes from")
    imp.add_argument("env_id", metavar="ENV_ID", help="a MiniGrid environment id, e.g. MiniGrid-FourRooms-v0")
    imp.add_argument("--seed", type=integer, default=0, metavar="N",
                     help="the seed MiniGrid's reset draws the layout with; also draws the targets (default 0)")
    imp.add_argument("--out", required=True, metavar="FILE", help="the map file to write")
    imp.add_argument("--targets", type=integer, default=0, metavar="K",
                     help="room cells drawn as targets T1..TK besides MiniGrid's goal G (default 0)")
    imp.add_argument("--corridors", action="store_true",
                     help="make hallways (3 doors or more, 3 times as long as wide) corridors")
    imp.add_argument("--domain", choices=IMPORT_DOMAINS, default="navigation",
                     help="the domain class of the map: navigation (the default; rooms, corridors, doors) or "
                          "objects (keys, balls, boxes, doors and MiniGrid's mission; seeds 0-99)")
    imp.set_defaults(run=run_import)


def run_show(args: argparse.Namespace) -> int:
    check_options(args, {"cell_pixels": CELL_PIXELS})
    if args.png is not None:
        files.check_writable(args.png, "--png")

    check_cost(show_cost(args.map), args.max_memory)
    navmap = load_map(args.map)
    picture = None
    if args.png:  # drawn before the slow counts
        # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
        from ..domains.navigation.render import GOAL_COLOURS, map_rgb

        check_memory(picture_bytes(navmap.height, navmap.width, args.cell_pixels),
                     f"a {navmap.height} x {navmap.width} map at --cell-pixels {args.cell_pixels}")
        markers = {g.cell: (GOAL_COLOURS[g.role], "square") for g in navmap.goals}
        picture = map_rgb(navmap, markers=markers, cell_pixels=args.cell_pixels)
    print(f"map {navmap.name} ({navmap.path}): {navmap.height} rows x {navmap.width} columns", flush=True)
    from ..domains.navigation.render import GOAL_CHARS, map_text, save_png  # numpy: imported once the first line is out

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


def run_import(args: argparse.Namespace) -> int:
    if args.domain == "objects":
        return run_import_objects(args)
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation.minigrid import make_minigrid, map_file, read_layout, require_minigrid

    check_range("--seed", args.seed, 0, 2**32 - 1, integer=True)
    check_range("--targets", args.targets, 0, None, integer=True)
    files.check_writable(args.out, "--out")
    require_minigrid()
    text, changes = map_file(read_layout(make_minigrid(args.env_id), args.seed), args.targets, args.corridors)
    files.atomic_write(args.out, text)
    checked = check_map(args.out)
    said = str(changes)  # what the import dropped or changed, as the map's comment says it
    print(f"{args.out}: {args.env_id} seed {args.seed} ({_summary(checked)})" + (f"; {said}" if said else ""))
    return 0


def run_import_objects(args: argparse.Namespace) -> int:
    """``--domain objects``: the objects map of the layout, its mission the goal ``mission``."""
    # start-up: loaded when the command runs, not when the parser is built
    from ..domains.objects.minigrid import import_map

    if args.targets or args.corridors:
        raise ParameterError("--targets and --corridors are navigation's: the objects map's goal is MiniGrid's "
                             "mission, and it has no rooms or corridors")
    check_range("--seed", args.seed, 0, OBJECTS_SEEDS, integer=True)
    files.check_writable(args.out, "--out")
    text, said = import_map(args.env_id, args.seed)
    files.atomic_write(args.out, text)
    print(f"{args.out}: {args.env_id} seed {args.seed} ({said})")
    return 0


def _summary(checked: MapCheck) -> str:
    return (f"{plural(checked.states, 'state')}, {plural(checked.rooms, 'room')}, "
            f"{plural(checked.corridors, 'corridor')}, {plural(checked.doors, 'door')}, "
            f"{plural(checked.goals, 'goal')}")


def _legend(navmap: NavMap) -> str:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation.render import GOAL_CHARS

    if not navmap.goals:
        return "goals: none"
    lines = ["goals (mark, name, role, cell, room):"]
    for g in navmap.goals:
        room = navmap.place_of(g.cell).index
        cell = f"({g.row}, {g.col})"
        lines.append(f"  {GOAL_CHARS[g.role]}  {g.name:<8} {g.role:<7} {cell:<9} room {room}")
    return "\n".join(lines)


def _counts(navmap: NavMap) -> str:
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation.render import GOAL_CHARS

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

    A cell's ground state under a goal is fixed, up to a renaming of its constants, by the
    cell's *type* (its location and what it observes, with which observations share an object:
    goal-independent) and by the goal's *bits* (for each observation, whether its object is
    closer to the goal than the cell; whether the cell is near the goal). So each cell gets a
    type once, each goal's bits of every cell are array operations, and each distinct
    (type, bits) code is checked against B and abstracted once, on the first cell and goal
    that show it. The same counts as building every task's ground model and abstracting each
    shape (tests/commands/test_map_command.py compares them), in time linear in cells x goals
    with a small constant."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    import numpy as np

    from ..domains.navigation.model import NEAR_GOAL_DISTANCE, cell_atoms, marker, observations

    types: dict[tuple, int] = {}
    type_of, positions = [], []
    for cell in navmap.cells:
        slots = {marker(cell): 0}  # which observations are about one object
        seen = list(observations(navmap, cell))
        shape = tuple((predicate, slots.setdefault(obj, len(slots)), stem) for predicate, obj, _, stem, _ in seen)
        type_of.append(types.setdefault((navmap.place_of(cell).kind, shape), len(types)))
        positions.append([position for _, _, position, _, _ in seen])
    S, K = len(navmap.cells), max(map(len, positions), default=0)
    rows, cols = (np.array([c[k] for c in navmap.cells], dtype=np.int32) for k in (0, 1))
    seen_rows, seen_cols = np.zeros((S, K), dtype=np.int32), np.zeros((S, K), dtype=np.int32)
    valid = np.zeros((S, K), dtype=bool)
    for s, where in enumerate(positions):
        valid[s, :len(where)] = True
        for k, (r, c) in enumerate(where):
            seen_rows[s, k], seen_cols[s, k] = r, c
    del positions
    # bit 0: near the goal; bit k+1: observation k is closer. A cell sees at most 4 neighbours
    # and 3 doors beyond each (K <= 16), so the codes of 2^40 types still fit an int64
    weights = 2 ** np.arange(1, K + 1, dtype=np.int64)
    base = np.asarray(type_of, dtype=np.int64) << (K + 1)
    found: dict[str, list[np.ndarray]] = {}  # goal role -> the codes of each of its goals
    first: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = []  # (codes, cell, goal) of their first cells
    for k, goal in enumerate(navmap.goals):
        here = np.abs(rows - goal.row) + np.abs(cols - goal.col)
        there = np.abs(seen_rows - goal.row) + np.abs(seen_cols - goal.col)
        closer = (there < here[:, None]) & valid  # ties count as far
        codes, at = np.unique(base + closer.astype(np.int64) @ weights + (here < NEAR_GOAL_DISTANCE), return_index=True)
        found.setdefault(goal.role, []).append(codes)
        first.append((codes, at, np.full(len(codes), k)))
    if not first:
        return {False: (0, {}), True: (0, {})}
    codes, at = np.unique(np.concatenate([c for c, _, _ in first]), return_index=True)
    cell_of, goal_of = np.concatenate([a for _, a, _ in first])[at], np.concatenate([g for _, _, g in first])[at]
    abstract: dict[int, tuple[tuple, tuple]] = {}  # code -> (object identity key, existential key)
    for code, s, k in zip(codes.tolist(), cell_of.tolist(), goal_of.tolist()):
        cell, goal = navmap.cells[s], navmap.goals[k]
        atoms, acts = cell_atoms(navmap, cell, goal.cell)
        NAVIGATION.check(atoms, [a for a, _ in acts], f"{navmap.name}:{goal.name} #{s} {cell}")
        abstract[code] = (NAVIGATION.abstract(atoms, False).key, NAVIGATION.abstract(atoms, True).key)
    by_role = {role: [abstract[c] for c in np.unique(np.concatenate(arrays)).tolist()] for role, arrays in found.items()}
    return {existential: (len({pair[existential] for pairs in by_role.values() for pair in pairs}),
                          {role: len({pair[existential] for pair in pairs}) for role, pairs in by_role.items()})
            for existential in (False, True)}
