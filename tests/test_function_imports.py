"""Imports inside functions are kept for two reasons only, optional dependencies and start-up
time, and each says which in a comment: on its own line, or on the line above the block of
imports it opens. An import inside a function hides an edge of the import graph from
import-linter, so one without a reason is either hoisted or explained."""

from __future__ import annotations

import ast
from pathlib import Path

import absprob

PACKAGE = Path(absprob.__file__).resolve().parent


def _unexplained(path: Path) -> list[str]:
    text = path.read_text(encoding="utf-8")
    lines = text.splitlines()
    out = []
    for function in ast.walk(ast.parse(text)):
        if not isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef)):
            continue
        imports = [n for n in ast.walk(function) if isinstance(n, (ast.Import, ast.ImportFrom))]
        spans = {i for n in imports for i in range(n.lineno, (n.end_lineno or n.lineno) + 1)}
        for node in imports:
            if "#" in lines[node.lineno - 1]:
                continue
            above = node.lineno - 1
            while above > function.lineno and (above in spans or not lines[above - 1].strip()):
                above -= 1
            if not lines[above - 1].strip().startswith("#"):
                out.append(f"{path.relative_to(PACKAGE.parent)}:{node.lineno}: {lines[node.lineno - 1].strip()}")
    return out


def test_every_import_inside_a_function_says_why():
    unexplained = [line for path in sorted(PACKAGE.rglob("*.py")) for line in _unexplained(path)]
    assert not unexplained, "imports inside functions without a reason:\n" + "\n".join(unexplained)


def test_the_check_finds_an_import_without_a_reason(tmp_path):
    sample = tmp_path / "sample.py"
    sample.write_text("def f():\n    import json\n\n\ndef g():\n    # start-up: numpy only when drawn\n"
                      "    import numpy\n    import scipy\n\n\ndef h():\n    import os  # optional\n", encoding="utf-8")
    global PACKAGE
    kept, PACKAGE = PACKAGE, tmp_path
    try:
        assert [line.split(": ", 1)[1] for line in _unexplained(sample)] == ["import json"]
    finally:
        PACKAGE = kept
