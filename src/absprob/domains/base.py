"""What a domain class hands to the compiler: a ground model of one task, as readable data.

A domain (map + goal) is turned into ground states (sets of atoms), the ground action atoms
available in each with the primitive move each one means, and the outcome distribution of
every primitive move. :mod:`absprob.tasks` compiles it into arrays.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Hashable

from ..support import files
from ..support.checks import cut
from ..errors import MapError
from ..relational import Atom, DomainClass

Outcomes = tuple[tuple[int, float], ...]

Cell = tuple[int, int]
"""(row, column) of a cell of a grid map."""
MOVES = ("N", "E", "S", "W")
"""The primitive moves of the grid domain classes, by index."""
DELTAS: tuple[Cell, ...] = ((-1, 0), (0, 1), (1, 0), (0, -1))
"""The (row, column) step of each move of MOVES."""


@dataclass(frozen=True, eq=False)
class GroundModel:
    """One task's ground RMDP ⟨Σ, B, S, {A_s}, T, R, G, b0⟩ before compilation.

    ``outcomes[s][m]`` is empty when move m is not available in s or s is a goal (goals are
    absorbing: no transition leaves them). ``b0`` None means uniform over the non-goal states.
    """

    domain_class: DomainClass
    name: str
    labels: tuple[Hashable, ...]
    state_atoms: tuple[frozenset[Atom], ...]
    actions: tuple[tuple[tuple[Atom, int], ...], ...]
    outcomes: tuple[tuple[Outcomes, ...], ...]
    goals: tuple[int, ...]
    b0: tuple[float, ...] | None = None

    @property
    def n_states(self) -> int:
        return len(self.labels)


def shipped_files(package: str, folder: str = "maps", suffix: str = ".map") -> dict[str, Path]:
    """The data files shipped in a package's folder, by name (the file stem)."""
    root = resources.files(package) / folder
    return {Path(e.name).stem: Path(str(e)) for e in sorted(root.iterdir(), key=lambda e: e.name)
            if e.name.endswith(suffix)}


def file_label(name_or_path: str | os.PathLike, shipped: dict[str, Path]) -> str:
    """The name a map goes by when its text names none: a shipped map's name, else the file's
    absolute path without its suffix (``/home/me/runs/a/seed0``). Unique per file, as the
    parsed maps are cached (the same relative path read from two folders is two files)."""
    if isinstance(name_or_path, str) and name_or_path in shipped:
        return name_or_path
    return os.path.splitext(os.path.abspath(str(name_or_path)))[0]


def read_map_text(name_or_path: str | os.PathLike, shipped: dict[str, Path], kind: str = "map") -> tuple[str, Path]:
    """The text of a shipped map (by name) or of a map file (by path); a shipped name wins over
    a file of the same name in the working directory. Errors name the file."""
    if isinstance(name_or_path, str) and name_or_path in shipped:
        path = shipped[name_or_path]
    else:
        path = Path(name_or_path)
        name = cut(str(name_or_path).replace("\0", "\\0"))  # a NUL shown, not printed
        if "\0" in str(name_or_path):
            raise MapError(f"cannot read the {kind} file: its name holds a NUL character", name)
        try:
            exists = path.exists()
        except OSError as e:  # a name too long for the file system
            raise MapError(f"cannot read the {kind} file: {e.strerror or e}", name) from None
        if not exists:  # a folder or a pipe: refused by files.read_text, naming it
            raise MapError(f"no such {kind} file or shipped {kind} name: {name} "
                           f"(shipped {kind}s: {', '.join(shipped)})", name)
    return files.read_text(path, MapError, f"the {kind} file", bom=True), path
