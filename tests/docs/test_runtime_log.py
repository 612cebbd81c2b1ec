"""docs/experiments.md's measurements of 2026-12-25 against the files that hold them: every
number of the side-by-side row of "Run time" is in docs/runtime/bench-2026-12-25.log (the
benchmarks' own output), and every number of the paragraph on the kept pool of workers is
docs/runtime/dispatch.json's, as the paragraph rounds it."""

from __future__ import annotations

import json
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "experiments.md").read_text(encoding="utf-8")
LOG = (ROOT / "docs" / "runtime" / "bench-2026-12-25.log").read_text(encoding="utf-8")
NUMBER = re.compile(r"\d+(?:\.\d+)?")
DESIGN = {"2", "20", "4", "150", "60", "2026", "12", "25", "02", "38", "45", "81", "1", "0", "5"}
"""Numbers of the row that are not measurements: dates, commit prefixes, options, counts of the design."""


def test_every_number_of_the_side_by_side_row_is_in_the_benchmarks_log():
    row = next(line for line in DOC.splitlines() if line.startswith("| 2026-12-25 02:38-02:45, side by side"))
    logged = set(NUMBER.findall(LOG))
    missing = [n for n in NUMBER.findall(re.sub(r"`[^`]*`", "", row)) if n not in logged and n not in DESIGN]
    assert not missing, missing
    assert "1.68 x the paper scale's run" in LOG and "**20 orderings 113.9 s, 1.68 × the 4-ordering run**" in row


def test_the_kept_pool_paragraph_is_the_dispatch_files():
    data = json.loads((ROOT / "docs" / "runtime" / "dispatch.json").read_text(encoding="utf-8"))
    text = " ".join(DOC[DOC.index("Since 2026-12-25 the runner keeps one pool"):].split())[:700]
    for phrase in (f"load average {data['load'][0]:.2f} at the start and {data['load'][1]:.2f} at the end",
                   f"took {data['one_job_kept']:.3f} s for a call of one job with the pool kept and "
                   f"{data['one_job_per_call']:.3f} s with a pool per call",
                   f"{data['many_jobs_kept']:.3f} s for a call of {data['many_jobs']} jobs",
                   f"({data['workers']} local Ray workers"):
        assert phrase in text, phrase


def test_the_planning_paragraphs_measurement_is_in_the_benchmarks_log():
    text = " ".join(DOC[DOC.index("Measured side by side (\"Run time\","):].split())[:420]
    numbers = NUMBER.findall(text.split("so there was")[0])
    assert numbers[:3] == ["2026", "12", "25"]
    logged = set(NUMBER.findall(LOG))
    assert numbers[3:] and all(n in logged for n in numbers[3:]), numbers
