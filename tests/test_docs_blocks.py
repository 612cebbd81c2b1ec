"""Every ``python`` and ``sh`` block of README.md and docs/ (its folders too) runs as written in a fresh folder.

The blocks of one file run in document order in one new empty folder, Python blocks in one
shared namespace (a later block may use what an earlier one defined, as a reader would
type them one after another), shell blocks with ``bash -e`` where ``absprob`` and ``python``
are this interpreter's. Blocks without a language (output, synopses) are not run. A line
right before a block's fence can say otherwise:

- ``<!-- docs-test: skip (reason) -->``: not run (it installs something, needs a cluster or
  a file of the reader's own, or runs for minutes);
- ``<!-- docs-test: repository -->``: run from the repository's root instead (it uses
  ``examples/`` or ``benchmarks/``).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")),
        *sorted(p for p in (ROOT / "docs").glob("*/**/*.md") if "```" in p.read_text(encoding="utf-8"))]
"""README.md, every page of docs/, and the pages of docs/'s folders that hold a fenced block."""
LANGUAGES = {"python": "python", "py": "python", "sh": "sh", "bash": "sh", "shell": "sh"}
MARKER = re.compile(r"^<!--\s*docs-test:\s*(skip|repository)\b(.*?)-->\s*$")
FENCE = re.compile(r"^(```+)\s*([\w+-]*)\s*$")


@dataclass
class Block:
    path: Path
    line: int
    language: str  # "python" or "sh"
    code: str
    marker: str | None  # None, "skip" or "repository"


def blocks(path: Path) -> list[Block]:
    """The runnable fenced blocks of a Markdown file, with the marker before each."""
    out: list[Block] = []
    lines = path.read_text(encoding="utf-8").splitlines()
    i = 0
    while i < len(lines):
        fence = FENCE.match(lines[i])
        if not fence:
            i += 1
            continue
        ticks, language, start = fence.group(1), fence.group(2).lower(), i
        i += 1
        body = []
        while i < len(lines) and lines[i].strip() != ticks:
            body.append(lines[i])
            i += 1
        i += 1
        marker = MARKER.match(lines[start - 1].strip()) if start > 0 else None
        if language in LANGUAGES:
            out.append(Block(path, start + 1, LANGUAGES[language], "\n".join(body) + "\n",
                             marker.group(1) if marker else None))
    return out


DRIVER = textwrap.dedent('''
    import json, os, subprocess, sys, traceback
    blocks = json.load(open(sys.argv[1]))
    namespace = {"__name__": "__main__"}
    for b in blocks:
        os.chdir(b["cwd"])
        where = f"{b['path']}:{b['line']}"
        if b["language"] == "python":
            try:
                exec(compile(b["code"], where, "exec"), namespace)
            except BaseException:
                traceback.print_exc()
                sys.exit(f"block {where} failed")
        else:
            done = subprocess.run(["bash", "-e", "-o", "pipefail", "-c", b["code"]])
            if done.returncode:
                sys.exit(f"block {where} failed with exit status {done.returncode}")
''')


def _shims(folder: Path) -> Path:
    """``absprob`` and ``python`` commands that run this interpreter (installed or not)."""
    bin_dir = folder / "bin"
    bin_dir.mkdir()
    for name, args in (("absprob", "-m absprob"), ("python", ""), ("python3", "")):
        shim = bin_dir / name
        shim.write_text(f'#!/bin/sh\nexec "{sys.executable}" {args} "$@"\n')
        shim.chmod(0o755)
    return bin_dir


@pytest.mark.parametrize("path", DOCS, ids=lambda p: str(p.relative_to(ROOT)))
def test_blocks_of_the_file_run_as_written(path: Path, tmp_path: Path):
    import json

    runnable = [b for b in blocks(path) if b.marker != "skip"]
    if not runnable:
        pytest.skip(f"{path.name} has no block to run")
    fresh = tmp_path / "fresh"
    fresh.mkdir()
    spec = [{"path": str(b.path.relative_to(ROOT)), "line": b.line, "language": b.language, "code": b.code,
             "cwd": str(ROOT if b.marker == "repository" else fresh)} for b in runnable]
    (tmp_path / "blocks.json").write_text(json.dumps(spec))
    (tmp_path / "driver.py").write_text(DRIVER)
    src = str(Path(__import__("absprob").__file__).resolve().parents[1])
    env = {**os.environ, "PATH": f"{_shims(tmp_path)}{os.pathsep}{os.environ.get('PATH', '')}",
           "PYTHONPATH": os.pathsep.join(p for p in (src, os.environ.get("PYTHONPATH", "")) if p),
           "MPLBACKEND": "Agg"}
    done = subprocess.run([sys.executable, str(tmp_path / "driver.py"), str(tmp_path / "blocks.json")],
                          cwd=fresh, env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, f"{done.stderr[-3000:]}\n--- stdout ---\n{done.stdout[-2000:]}"


def test_markers_are_understood_and_blocks_found(tmp_path: Path):
    page = tmp_path / "page.md"
    page.write_text("text\n\n<!-- docs-test: skip (needs a cluster) -->\n```sh\nabsprob reproduce\n```\n\n"
                    "```\noutput, not run\n```\n\n<!-- docs-test: repository -->\n```python\nprint(1)\n```\n"
                    "```bash\necho hi\n```\n")
    found = blocks(page)
    assert [(b.language, b.marker, b.line) for b in found] == [("sh", "skip", 4), ("python", "repository", 13),
                                                               ("sh", None, 16)]
    assert found[1].code == "print(1)\n"


def test_every_skip_marker_gives_a_reason():
    for path in DOCS:
        for line in path.read_text(encoding="utf-8").splitlines():
            m = MARKER.match(line.strip())
            if m and m.group(1) == "skip":
                assert re.search(r"\(.+\)", m.group(2)), f"{path.name}: {line!r} gives no reason"
