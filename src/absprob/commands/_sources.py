"""Where the source tasks of ``absprob plan`` and ``absprob library`` come from (docs/many-maps.md).

One map (``--map``, default fv2006) with its source goals or the goals of ``--goals``; or
several maps: ``--map`` given again and again, a sources file (``--sources FILE``, TOML) and
``--buildings N`` generated buildings drawn by the population study's rule. With several maps
each map gives its own source goals, or the goals its sources-file entry lists: ``--goals``
names goals of one map and is refused beside another map. Every map is read by the one domain
class of ``--domain``, so one command line cannot mix domain classes; several maps are navigation
maps (another class's problems have no source goals to default to).

A sources file::

    # every entry a map: a shipped name, or a file relative to this file's folder
    [[source]]
    map = "fv2006"                  # its source goals
    [[source]]
    map = "my-building.map"
    goals = ["S1", "S4"]            # or these goals of it
"""

from __future__ import annotations

import os
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError, MapError, ParameterError
from ..support import files
from ..support.checks import shown

SOURCES_KEYS = ("map", "goals")


@dataclass(frozen=True)
class SourceMap:
    """One map of the sources: how it is read (``ref``) and the goals planned on it."""

    ref: str
    goals: tuple[str, ...] | None  # None: the map's source goals
    given_as: str  # the option that named it, for messages: "--map", "--sources FILE entry 2", "--buildings"


def several(args) -> bool:
    """Whether the sources come from more than the one map of ``--map``."""
    return len(args.map or []) > 1 or args.sources is not None or args.buildings is not None


def source_maps(args) -> list[SourceMap]:
    """The maps of ``--map`` (each given once) and of ``--sources``, in that order; the buildings
    are added by :func:`building_maps` once their folder exists."""
    maps = [SourceMap(ref, None, "--map") for ref in args.map or []]
    if args.sources is not None:
        maps += sources_file(args.sources)
    return maps


def sources_file(path: str) -> list[SourceMap]:
    """The entries of a sources file, each checked for its keys and their types."""
    text = files.read_text(path, ConfigError, "sources file")
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise ParameterError(f"--sources {path}: not a TOML file ({e})") from None
    unknown = [k for k in data if k != "source"]
    entries = data.get("source")
    if unknown or not isinstance(entries, list) or not entries:
        raise ParameterError(f"--sources {path}: expected [[source]] entries only (each with map = \"...\" and "
                             f"optionally goals = [...])" + (f", not {shown(unknown[0])}" if unknown else ""))
    folder = Path(path).parent
    maps = []
    for k, entry in enumerate(entries, 1):
        where = f"--sources {path} entry {k}"
        extra = [key for key in entry if key not in SOURCES_KEYS]
        if extra:
            raise ParameterError(f"{where}: unknown key {shown(extra[0])} (known: {', '.join(SOURCES_KEYS)})")
        ref = entry.get("map")
        if not isinstance(ref, str) or not ref:
            raise ParameterError(f"{where}: map = {shown(ref)} must be a shipped map name or a map file")
        goals = entry.get("goals")
        if goals is not None and (not isinstance(goals, list) or not goals
                                  or not all(isinstance(g, str) and g for g in goals)):
            raise ParameterError(f"{where}: goals = {shown(goals)} must be a list of goal names")
        if len(set(goals or [])) != len(goals or []):
            raise ParameterError(f"{where}: goals = {shown(goals)} names a goal twice")
        maps.append(SourceMap(_located(ref, folder), tuple(goals) if goals else None, where))
    return maps


def _located(ref: str, folder: Path) -> str:
    """A sources file's map: a shipped name as given, a file relative to the sources file's folder."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation.mapfile import shipped_maps

    if ref in shipped_maps() or Path(ref).is_absolute():
        return ref
    return os.path.normpath(folder / ref)


def building_maps(count: int, seed: int, folder: Path) -> list[SourceMap]:
    """The ``count`` buildings of the population study of root ``seed`` (its rule, its code:
    ``population.building_specs`` and ``building_text``), written as map files in ``folder``."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..experiments.studies.population import PopulationConfig, building_specs, building_text

    config = PopulationConfig(buildings=count, seed=seed)  # refuses an N or a seed out of range
    maps = []
    for spec in building_specs(config):
        path = folder / f"{spec.label}.map"
        files.atomic_write(path, building_text(spec, config), sync=False)
        maps.append(SourceMap(str(path), None, "--buildings"))
    return maps


def source_pairs(maps: list[SourceMap]) -> list[tuple[str, str]]:
    """(map, goal) of every source task: each map's listed goals, else its source goals; a
    missing map, a goal it lacks or a map without source goals is refused in one line."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation import load_map

    pairs = []
    for m in maps:
        try:
            navmap = load_map(m.ref)
        except MapError as e:
            raise MapError(f"{m.given_as}: {e}") from None
        if m.goals is None:
            names = [g.name for g in navmap.goals_by_role("source")]
            if not names:
                raise ParameterError(f"{m.given_as}: map {navmap.name} has no source goals; list its goals in a "
                                     "--sources file")
        else:
            known = {g.name for g in navmap.goals}
            missing = [g for g in m.goals if g not in known]
            if missing:
                raise ParameterError(f"{m.given_as}: map {navmap.name} has no goal {shown(missing[0])}")
            names = list(m.goals)
        pairs += [(m.ref, n) for n in names]
    return pairs


def map_records(pairs: list[tuple[str, str]], domain: str) -> list[dict[str, Any]]:
    """The ``maps`` of a policy file's metadata: per map its name, the SHA-256 of its text and
    its goals planned, in the order of the sources."""
    # start-up: loaded when the command runs, not when the parser is built (--help imports no numpy)
    from ..domains.navigation import load_map
    from ..experiments.run.maps import map_sha256

    records: dict[str, dict[str, Any]] = {}
    for ref, goal in pairs:
        if ref not in records:
            records[ref] = {"name": load_map(ref).name, "sha256": map_sha256(ref, domain), "goals": []}
        records[ref]["goals"].append(goal)
    return list(records.values())
