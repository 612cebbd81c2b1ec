"""Recorded numbers of the defaults, compared so that a new library version does not break them.

A guard of the defaults compares today's results with numbers that code printed once. Planning
goes through LAPACK (banded LU) and NumPy's reductions, whose last bits may change with a new
NumPy, SciPy or OpenBLAS release even when nothing in this package changed. So:

- numbers recorded on other library versions are compared with a relative tolerance of
  ``REL`` (1e-12, a thousand times looser than one rounding of a double, far tighter than any
  change a bug would make);
- numbers recorded in the locked environment of ``constraints.txt`` (the versions that made the
  committed reports) are compared bit for bit whenever the installed versions are those.

Comparisons that compute both sides in the same process or environment (two worker layouts, a
resume, a kernel against its reference) stay exact and do not use this module.
"""

from __future__ import annotations

from functools import cache
from importlib import metadata
from pathlib import Path

import pytest

REL = 1e-12

# the packages whose versions decide the last bits of a floating-point result here
NUMERIC = ("numpy", "scipy", "numba", "llvmlite")

CONSTRAINTS = Path(__file__).resolve().parents[1] / "constraints.txt"


def pinned() -> dict[str, str]:
    """Package name -> version pinned in constraints.txt (empty if the file is missing)."""
    if not CONSTRAINTS.is_file():
        return {}
    versions = {}
    for line in CONSTRAINTS.read_text(encoding="utf-8").splitlines():
        line = line.split("#", 1)[0].strip()
        if "==" in line:
            name, version = line.split("==", 1)
            versions[name.strip().lower().replace("_", "-")] = version.strip()
    return versions


@cache
def locked_environment() -> bool:
    """True when the installed numeric packages are exactly the versions of constraints.txt."""
    pins = pinned()
    try:
        return all(metadata.version(name) == pins.get(name) for name in NUMERIC)
    except metadata.PackageNotFoundError:
        return False


def close(actual: float, recorded: float) -> None:
    """``actual`` equals a number recorded on other library versions, to a relative REL."""
    assert actual == pytest.approx(recorded, rel=REL, abs=0.0)


def exact_when_locked(actual: object, recorded: object) -> None:
    """``actual`` equals a number (or digest) recorded in the locked environment, bit for bit.

    Outside that environment the comparison is not made: the caller also checks the same
    quantity against a number it holds to REL (``close``), which runs everywhere.
    """
    if locked_environment():
        assert actual == recorded
