"""docs/transfer.md's section on the back-off floor against the outputs of
benchmarks/backoff_floor.py (benchmarks/backoff_floor-development.txt and -held-out.txt): each
row of its table is the summary line the script printed for that fallback and set, and the
sentence after the table quotes the same lines."""

from __future__ import annotations

import re
from pathlib import Path

from .prose import numbers

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "transfer.md").read_text(encoding="utf-8")
SECTION = DOC.split("### The back-off floor: never below uniform", 1)[1].split("\n### ", 1)[0]
SUMMARY = re.compile(r"^(development|held-out), (\S+): lowers (\d+)/(\d+) targets by more than 0\.01, largest drop "
                     r"([-+]\d\.\d+); raises (\d+)/\d+ by more than 0\.01, largest gain ([-+]\d\.\d+), "
                     r"mean change ([-+]\d\.\d+)$", re.M)


def summaries() -> dict[tuple[str, str], dict[str, float]]:
    out = {}
    for name in ("development", "held-out"):
        text = (ROOT / "benchmarks" / f"backoff_floor-{name}.txt").read_text(encoding="utf-8")
        for m in SUMMARY.finditer(text):
            out[m[1], m[2]] = {"lowered": int(m[3]), "targets": int(m[4]), "drop": float(m[5]),
                               "raised": int(m[6]), "gain": float(m[7]), "mean": float(m[8])}
    return out


def test_each_row_of_the_table_is_the_scripts_summary_line():
    data = summaries()
    assert len(data) == 6  # three fallbacks beside uniform, two sets
    for (name, fallback), s in data.items():
        n = s["targets"]
        row = (f"| {fallback} | {name.replace('-', ' ')} | {s['lowered']}/{n} | {abs(s['drop']):.4f} | "
               f"{s['raised']}/{n} | {s['mean']:+.4f} |").replace("+0.0000", "0.0000").replace("-0.0000", "0.0000")
        assert row in SECTION, row


def test_the_reading_of_the_table_quotes_the_summary_lines():
    data = summaries()
    blend = [data[s, "nearest-blend"] for s in ("development", "held-out")]
    nearest = [data[s, "nearest"] for s in ("development", "held-out")]
    sentence = " ".join(SECTION.split("`nearest-blend` meets the floor on both sets", 1)[1].split("\n\n", 1)[0].split())
    quoted = [value for _, value, _ in numbers(sentence)]
    # by up to 0.039 (blend's largest gain); up to 0.33 (nearest's); 0.6-0.7 % lowered; by up to 0.15
    assert quoted[0] == round(max(s["gain"] for s in blend), 3)
    assert quoted[1] == round(max(s["gain"] for s in nearest), 2)
    assert quoted[2:4] == sorted(round(100 * s["lowered"] / s["targets"], 1) for s in nearest)
    assert quoted[4] == round(max(abs(s["drop"]) for s in nearest), 2)
    assert all(s["raised"] / s["targets"] > 1 / 8 for s in blend)  # "about one target in seven"
    assert all(abs(s["drop"]) <= 0.01 and s["lowered"] == 0 for s in blend)
