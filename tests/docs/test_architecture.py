"""docs/architecture.md names only code that exists, and names every package.

Every backticked ``src/absprob/...`` path must exist; every backticked dotted name starting
with ``absprob.`` must resolve: its longest prefix that is a module is found (imported only when
an attribute follows, so ``absprob.__main__`` is not run), and the rest is read with getattr.
Every package under src/absprob (a folder with ``__init__.py``) must be named on the page, by
its dotted name or its path.
"""

from __future__ import annotations

import importlib
import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGE = ROOT / "docs" / "architecture.md"
SOURCE = ROOT / "src" / "absprob"
SPANS = re.findall(r"`([^`\n]+)`", PAGE.read_text(encoding="utf-8"))
PATHS = {s for s in SPANS if s.startswith("src/absprob/")}
NAMES = {s for s in SPANS if s.startswith("absprob.")}


def resolves(name: str) -> bool:
    """Whether the dotted name is a module, or a module's attribute (attributes of attributes)."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        module = ".".join(parts[:i])
        try:
            spec = importlib.util.find_spec(module)
        except (ImportError, ValueError):  # a prefix's parent is a module, not a package
            spec = None
        if spec is None:
            continue
        if i == len(parts):
            return True
        value: object = importlib.import_module(module)
        for attribute in parts[i:]:
            if not hasattr(value, attribute):
                return False
            value = getattr(value, attribute)
        return True
    return False


def test_the_page_names_paths_and_names():
    assert PATHS and NAMES, "the page names no src/absprob/ path or no absprob. name"


def test_every_path_exists():
    missing = sorted(p for p in PATHS if not (ROOT / p).exists())
    assert not missing, f"docs/architecture.md names paths that do not exist: {', '.join(missing)}"


def test_every_dotted_name_resolves():
    malformed = sorted(n for n in NAMES if not re.fullmatch(r"absprob(\.\w+)+", n))
    assert not malformed, f"docs/architecture.md: not dotted names: {', '.join(malformed)}"
    missing = sorted(n for n in NAMES if not resolves(n))
    assert not missing, f"docs/architecture.md names what does not resolve: {', '.join(missing)}"


def test_every_package_is_named():
    named = NAMES | {p.rstrip("/") for p in PATHS}
    unnamed = []
    for init in sorted(SOURCE.rglob("__init__.py")):
        folder = init.parent.relative_to(ROOT.joinpath("src"))
        if folder == Path("absprob"):
            continue  # the root package: the page is about its parts
        dotted, path = ".".join(folder.parts), f"src/{folder.as_posix()}"
        if dotted not in named and path not in named:
            unnamed.append(dotted)
    assert not unnamed, f"docs/architecture.md does not name the packages: {', '.join(unnamed)}"
