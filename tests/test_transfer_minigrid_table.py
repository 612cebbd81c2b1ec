"""docs/transfer.md's table of imported MiniGrid layouts agrees with its summary lines and
with the prose beside it (the table is the output of benchmarks/bench_fallback.py --minigrid)."""

from __future__ import annotations

import re
from pathlib import Path

DOC = (Path(__file__).resolve().parents[1] / "docs" / "transfer.md").read_text(encoding="utf-8")


def _table() -> list[list[str]]:
    return [[c.strip() for c in line.strip("|").split("|")] for line in DOC.splitlines()
            if line.startswith("| MiniGrid-")]


def test_the_summary_lines_are_the_tables_totals():
    rows = _table()
    assert len(rows) == 10
    total = sum(int(r[1]) for r in rows)
    for k, fallback in ((0, "existential"), (1, "nearest")):
        lowered = sum(int(r[5 + k].split("/")[0]) for r in rows)
        assert all(r[5 + k].split("/")[1] == r[1] for r in rows)
        drop = max(float(r[7 + k]) for r in rows)
        line = (f"* MiniGrid layouts, {fallback}: lowers {lowered}/{total} targets by more than 0.01 "
                f"({100 * lowered / total:.0f} %), largest drop {drop:+.4f}")
        assert line in DOC


def test_the_prose_counts_follow_from_the_table():
    rows = _table()
    raised = {fb: sum(float(r[2 + k]) > float(r[2]) for r in rows) for k, fb in ((1, "existential"), (2, "nearest"))}
    text = re.sub(r"\s+", " ", DOC)
    assert f"`nearest` raises the mean W/W* on {raised['nearest']} of the 10 layouts and `existential` on " \
           f"{raised['existential']}" in text
    worst = {fb: max(rows, key=lambda r: float(r[7 + k])) for k, fb in ((0, "existential"), (1, "nearest"))}
    assert f"the largest drops against `uniform` are {float(worst['existential'][7]):.4f} (`existential`, FourRooms seed 1)" in text
    assert worst["existential"][0] == "MiniGrid-FourRooms-v0 seed 1" == worst["nearest"][0]
    assert f"and {float(worst['nearest'][8]):.4f} (`nearest`, the same layout)" in text
    multiroom = [r for r in rows if r[0].startswith("MiniGrid-MultiRoom-N6")]
    assert all(float(r[3]) > float(r[4]) for r in multiroom)
