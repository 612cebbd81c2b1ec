"""docs/transfer.md's measurements against the data file benchmarks/transfer.py wrote
(docs/transfer-measurements.json): every number of the tables that script makes (W/W* per
target and per map; PRQ-learning per map and per target under each fallback; the paired
differences), and every number of the prose beside them (the run, the knowledge, "The
fallback." and the PRQ-learning section with "What it says").

Numbers are read out of the markdown and compared with the data rounded as the markdown writes
them (a percentage against 100 times a share); a table's rows and columns must be the data's,
in its order. The prose follows tests/docs/test_prose_numbers.py: each listed phrase with the
values its numbers must round to (``CONST``: a number of the design, not of the data), and a
number outside every listed phrase fails.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

from absprob.experiments.stats.inference import Resampling, paired_difference
from absprob.experiments.stats.significance import stratified_bootstrap_ci

from .prose import CONST, agrees, problems

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "transfer.md").read_text(encoding="utf-8")
DATA = json.loads((ROOT / "docs" / "transfer-measurements.json").read_text(encoding="utf-8"))
METHODS = ("generalized", "LG", "L25")
PAIRS = ("generalized - LG", "generalized - L25")
KS = [f"c_{k}" for k in DATA["settings"]["checkpoints"]]
EXACT = ["random", "best member", "gen uniform", "gen existential", "gen nearest"]
LEARNING = DATA["learning"]
MAPS = list(DATA["exact per map"])

CELL_NUMBER = re.compile(r"[-+−]?\d+(?:\.\d+)?")
def between(text: str, start: str, end: str) -> str:
    i = text.index(start)
    return text[i:text.index(end, i)]


def section(text: str) -> str:
    return between(text, "## Measurements", "\n## What is left")


# -- the tables -------------------------------------------------------------------------------------


def tables(text: str) -> dict[str, list[list[str]]]:
    """caption -> rows (the header first, the separator dropped) of every markdown table of
    ``text``; a table's caption is the nearest non-blank line above it."""
    out: dict[str, list[list[str]]] = {}
    lines = text.splitlines()
    caption = ""
    for i, line in enumerate(lines):
        if not line.startswith("|"):
            continue
        if i == 0 or not lines[i - 1].startswith("|"):
            caption = next(x for x in reversed(lines[:i]) if x.strip()).strip()
            out[caption] = []
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if not all(set(c) <= {"-"} for c in cells):
            out[caption].append(cells)
    return out


def expected_tables() -> dict[str, tuple[list[str], list[tuple[str, list[list[float]]]]]]:
    """caption -> (header, [(row name, the values of each cell)]) that the data give."""
    out = {}
    out["W/W* per target:"] = (
        ["target", "W*", "unseen σ", "unseen visits", *EXACT],
        [(name, [[t["W*"]], [CONST(t["unseen"]), CONST(t["abstract states"])], [100 * t["unseen visits"]],
                 *([t[c]] for c in EXACT)]) for name, t in DATA["exact"].items()])
    out["Mean W/W* per map:"] = (["map", *EXACT],
                                 [(name, [[m[c]] for c in EXACT]) for name, m in DATA["exact per map"].items()])
    columns = [f"{m} {k}" for m in METHODS for k in KS]
    for fb, summary in LEARNING.items():
        out[f"Fallback {fb}, per map:"] = (
            ["map", *columns],
            [(name, [[c["mean"], c["low"], c["high"]] for m in METHODS for c in (methods[m][k] for k in KS)])
             for name, methods in summary["per map"].items()])
        out[f"Per target, fallback {fb}:"] = (
            ["target", *columns],
            [(name, [[methods[m][k]] for m in METHODS for k in KS]) for name, methods in summary["per target"].items()])
    head = ["map", "fallback", "targets"]
    for pair in PAIRS:
        head += [f"{pair.replace(' - ', ' − ')} {KS[-1]}", "above 0"]
    rows = []
    for summary in LEARNING.values():
        for name, diffs in summary["differences"].items():
            cells: list[list[float]] = [[], [CONST(diffs[PAIRS[0]]["targets"])]]  # the fallback, the targets
            for pair in PAIRS:
                d = diffs[pair]
                cells += [[d["estimate"], d["low"], d["high"]], [d["positive"], CONST(d["targets"])]]
            rows.append((name, cells))
    out[f"Paired differences of {KS[-1]} per map (method minus comparator; targets resampled):"] = (head, rows)
    return out


def cell_agrees(written: str, expected: float) -> bool:
    """A table cell's number ``written`` is ``expected`` rounded to as many decimals as it has."""
    written = written.replace("−", "-")
    return agrees(float(written), len(written.split(".")[1]) if "." in written else 0, expected)


def table_problems(text: str) -> list[str]:
    """What in the tables of ``text``'s measurements disagrees with the data."""
    found, out = tables(section(text)), []
    for caption, (header, rows) in expected_tables().items():
        if caption not in found:
            out.append(f"no table captioned {caption!r}")
            continue
        table = found[caption]
        if table[0] != header:
            out.append(f"{caption} the header is {table[0]}, the data's columns are {header}")
            continue
        names = [r[0] for r in table[1:]]
        if names != [name for name, _ in rows]:
            out.append(f"{caption} the rows are {names}, the data's are {[name for name, _ in rows]}")
            continue
        for cells, (name, values) in zip(table[1:], rows):
            for column, cell, expected in zip(header[1:], cells[1:], values):
                written = CELL_NUMBER.findall(cell)
                if len(written) != len(expected):
                    out.append(f"{caption} {name}, {column}: {cell!r} has {len(written)} numbers, the data {len(expected)}")
                    continue
                for w, e in zip(written, expected):
                    if not cell_agrees(w, e):
                        out.append(f"{caption} {name}, {column}: {cell!r} writes {w}, the data give {float(e):.6g}")
    return out


def test_every_table_the_benchmark_makes_agrees_with_its_data():
    assert table_problems(DOC) == []


def test_the_doc_gives_the_command_that_wrote_the_data():
    assert f"```sh\n{DATA['command']}\n```" in section(DOC)


def test_the_paired_table_names_each_rows_fallback():
    rows = tables(section(DOC))[f"Paired differences of {KS[-1]} per map (method minus comparator; targets resampled):"]
    assert [(r[0], r[1]) for r in rows[1:]] == [(m, fb) for fb in LEARNING for m in LEARNING[fb]["differences"]]


def test_a_changed_cell_or_a_missing_row_fails():
    row = next(line for line in DOC.splitlines() if line.startswith("| halls:T3 | 0.3159 |"))
    changed = DOC.replace(row, row.replace("13.7 %", "13.8 %"))
    found = table_problems(changed)
    assert len(found) == 1 and "writes 13.8, the data give 13.7" in found[0]
    per_map = DOC.index("Fallback nearest, per map:")
    halls = DOC.index("| halls |", per_map)
    dropped = DOC[:halls] + DOC[DOC.index("\n", halls) + 1:]
    assert any("the rows are ['newdomain', 'campus', 'enfilade']" in p for p in table_problems(dropped))
    interval = DOC.replace("+0.0014 [-0.0006, +0.0033]", "+0.0014 [+0.0006, +0.0033]")
    assert any("writes +0.0006, the data give -0.000" in p for p in table_problems(interval))


# -- the data's own numbers -----------------------------------------------------------------------


def test_the_summaries_are_those_of_the_stored_executions():
    """Per-target means, per-map intervals and paired differences computed again from each
    execution's c_k, as the benchmark computes them."""
    for summary in LEARNING.values():
        runs = summary["executions"]
        for target, methods in runs.items():
            for m in METHODS:
                for k in KS:
                    assert len(methods[m][k]) == DATA["settings"]["executions"]
                    assert summary["per target"][target][m][k] == pytest.approx(np.mean(methods[m][k]), abs=1e-15)
        for name in MAPS:
            members = [t for t in runs if t.split(":")[0] == name]
            for m in METHODS:
                cell = summary["per map"][name][m][KS[-1]]
                assert (cell["mean"], cell["low"], cell["high"]) == pytest.approx(
                    stratified_bootstrap_ci([np.array(runs[t][m][KS[-1]]) for t in members]), abs=1e-15)
            for pair in PAIRS:
                a, b = pair.split(" - ")
                d = paired_difference({t: [np.array(runs[t][a][KS[-1]])] for t in members},
                                      {t: [np.array(runs[t][b][KS[-1]])] for t in members}, Resampling())
                stored = summary["differences"][name][pair]
                assert (stored["estimate"], stored["low"], stored["high"]) == pytest.approx((d.estimate, d.low, d.high),
                                                                                         abs=1e-15)
                assert (stored["positive"], stored["targets"]) == (d.positive, len(members))


# -- the prose --------------------------------------------------------------------------------------


def c(fb: str, name: str, method: str, k: str = "c_2000") -> float:
    return LEARNING[fb]["per map"][name][method][k]["mean"]


def diff(fb: str, name: str, pair: str) -> dict:
    return LEARNING[fb]["differences"][name][pair]


def moved(name: str, method: str) -> float:
    return c("nearest", name, method) - c("uniform", name, method)


def gen(name: str, fb: str) -> float:
    return DATA["exact per map"][name][f"gen {fb}"]


LOADS = DATA["load average"]
UNSEEN = [100 * t["unseen visits"] for t in DATA["exact"].values()]
TARGETS = [d[PAIRS[0]]["targets"] for d in LEARNING["uniform"]["differences"].values()]
LARGEST = max(((n, m) for n in MAPS for m in METHODS), key=lambda nm: abs(moved(*nm)))

QUOTES: list[tuple[str, list[float]]] = [
    ("The\nrun took 35 s under a load average of 3.2-3.6 on the shared 2-core machine",
     [DATA["seconds"], min(LOADS.values()), max(LOADS.values()), CONST(2)]),
    ("--executions 20 --episodes 2000", [DATA["settings"]["executions"], DATA["settings"]["episodes"]]),
    ("Knowledge: the 20 fv2006 sources in file order", [len(DATA["knowledge"]["sources"])]),
    ("the generalized\npolicy (all 20), L25 (δ = 0.25, 3 policies in this order) and LG (auto, 6 groups)",
     [len(DATA["knowledge"]["sources"]), CONST(0.25), DATA["knowledge"]["L25"], len(DATA["knowledge"]["LG groups"])]),
    ('"best member": the best of the\n20 own policies', [len(DATA["knowledge"]["sources"])]),
    # "The fallback."
    ("the largest decrease against\n`uniform` is 0", [max(t["gen uniform"] - t["gen nearest"] for t in DATA["exact"].values())]),
    ("from 0.2476 to 0.2498 (existential:\n0.2495)", [gen("newdomain", "uniform"), gen("newdomain", "nearest"),
                                                     gen("newdomain", "existential")]),
    ("(0-14 %)", [min(UNSEEN), max(UNSEEN)]),
    ("a mean above 0.25 on newdomain, is not\nreached**: 0.2498 is above uniform's 0.2476 but below 0.25",
     [CONST(0.25), gen("newdomain", "nearest"), gen("newdomain", "uniform"), CONST(0.25)]),
    # PRQ-learning
    ("Mean over 20 executions per target (seed 0,", [DATA["settings"]["executions"], DATA["settings"]["seed"]]),
    ("a stratified bootstrap 95 % interval", [CONST(95)]),
    ("how much these 20 executions vary", [DATA["settings"]["executions"]]),
    ("two methods' mean c_2000, averaged over the map's targets, with the 95 % percentile interval",
     [100 * Resampling().level]),
    ("(2,000 resamples,\nseed 2014)", [Resampling().resamples, Resampling().seed]),
    ('"above 0": the targets whose difference is positive', [CONST(0)]),
    ("with 5 to 10 targets per map", [min(TARGETS), max(TARGETS)]),
    # What it says
    ("(newdomain 0.1991 / 0.2007 under uniform / nearest, against 0.1717 / 0.1717 for LG and\n  0.1713 / 0.1718 for L25)",
     [c(fb, "newdomain", m) for m in METHODS for fb in LEARNING]),
    ("its interval above 0 on every map", [CONST(0)]),
    ("+0.0014\n  [−0.0006, +0.0033] under uniform and +0.0008 [−0.0018, +0.0032] under nearest, positive on 4\n"
     "  of its 6 targets",
     [diff(fb, "campus", PAIRS[0])[k] for fb in LEARNING for k in ("estimate", "low", "high")]
     + [diff("uniform", "campus", PAIRS[0])["positive"], diff("uniform", "campus", PAIRS[0])["targets"]]),
    ("(newdomain 0.0509 / 0.0485 against 0.0425 / 0.0444 for the generalized policy and\n"
     "  0.0376 / 0.0397 for L25; halls 0.0808 / 0.0777 against 0.0765 and 0.0609 / 0.0628)",
     [c(fb, "newdomain", m, "c_100") for m in ("LG", "generalized", "L25") for fb in LEARNING]
     + [c(fb, "halls", "LG", "c_100") for fb in LEARNING] + [c("uniform", "halls", "generalized", "c_100")]
     + [c(fb, "halls", "L25", "c_100") for fb in LEARNING]),
    ("on\n  enfilade it is 0.1184 / 0.1169 against the generalized policy's 0.1185, on campus\n"
     "  0.0194 / 0.0206 against 0.0214",
     [c(fb, "enfilade", "LG", "c_100") for fb in LEARNING] + [c("uniform", "enfilade", "generalized", "c_100")]
     + [c(fb, "campus", "LG", "c_100") for fb in LEARNING] + [c("uniform", "campus", "generalized", "c_100")]),
    ("above it on campus (0.0425 / 0.0431 against 0.0370 / 0.0378) and below it on enfilade\n"
     "  (0.2326 / 0.2336 against 0.2390 / 0.2370) and halls (0.2347 / 0.2348 against\n  0.2377 / 0.2373)",
     [c(fb, name, m) for name in ("campus", "enfilade", "halls") for m in ("LG", "L25") for fb in LEARNING]),
    ("moves no method's mean c_2000 on a map by more than 0.002\n  (the largest change: L25 on enfilade, 0.2390 → 0.2370)",
     [abs(moved(*LARGEST)), c("uniform", *LARGEST), c("nearest", *LARGEST)]),
    ("(0.1991 → 0.2007)", [c("uniform", "newdomain", "generalized"), c("nearest", "newdomain", "generalized")]),
]


def prose() -> str:
    """The prose of the measurements that this benchmark's data speak of (the MiniGrid and
    generated-building parts have their own commands; the list of nearest's versions and the
    quick reproduction quote other runs)."""
    measurements = section(DOC)
    parts = [between(measurements, "## Measurements", "### Exact"),
             between(measurements, "### Exact W/W* (eq. 3)\n", "W/W* per target:").split("\n", 1)[1],
             between(measurements, "**The fallback.**", "How `nearest` came to be"),
             between(measurements, "### PRQ-learning", "In the quick reproduction")]
    return "\n".join(re.sub(r"^\|.*\n", "", p, flags=re.M) for p in parts)


def test_every_number_of_the_prose_agrees_with_the_data():
    assert problems(prose(), QUOTES) == []


def test_a_wrong_or_unchecked_prose_number_fails():
    text = prose()
    edited = text.replace("0.0509 / 0.0485", "0.0509 / 0.0486")
    found = problems(edited, QUOTES)
    assert found[0].startswith("the phrase '(newdomain 0.0509 / 0.0485") and "0.0486" in found[-1]
    quotes = [(q.replace("0.0485", "0.0486"), v) if "0.0485" in q else (q, v) for q, v in QUOTES]
    found = problems(edited, quotes)
    assert len(found) == 1 and f"quotes 0.0486, the data give {c('nearest', 'newdomain', 'LG', 'c_100'):.6g}" in found[0]
    assert problems(text + "\nA new sentence says 0.5.\n", QUOTES) == [
        "numbers quoted without a check against the data: ['0.5']"]


def test_the_words_of_what_it_says_follow_from_the_data():
    for fb in LEARNING:
        for name in MAPS:
            # the generalized policy has the highest mean c_2000 on every map under either fallback
            assert c(fb, name, "generalized") == max(c(fb, name, m) for m in METHODS)
            # generalized − L25: positive on every target, its interval above 0
            d = diff(fb, name, PAIRS[1])
            assert d["low"] > 0 and d["positive"] == d["targets"]
            # generalized − LG likewise except on campus, where the interval holds 0
            d = diff(fb, name, PAIRS[0])
            if name == "campus":
                assert d["low"] < 0 < d["high"] and d["positive"] < d["targets"]
            else:
                assert d["low"] > 0 and d["positive"] == d["targets"]
        # LG's c_100 is the highest on newdomain and halls; LG's c_2000 above L25's on campus, below on enfilade and halls
        for name in ("newdomain", "halls"):
            assert c(fb, name, "LG", "c_100") == max(c(fb, name, m, "c_100") for m in METHODS)
        assert c(fb, "campus", "LG") > c(fb, "campus", "L25")
        assert c(fb, "enfilade", "LG") < c(fb, "enfilade", "L25") and c(fb, "halls", "LG") < c(fb, "halls", "L25")
    # "against 0.0765" and "against the generalized policy's 0.1185" / "0.0214": one value under both fallbacks
    for name in ("halls", "enfilade", "campus"):
        assert c("uniform", name, "generalized", "c_100") == c("nearest", name, "generalized", "c_100")
    # nearest changes the generalized policy's c_2000 only on newdomain; L25 on enfilade changes most
    assert [n for n in MAPS if moved(n, "generalized") != 0] == ["newdomain"]
    assert LARGEST == ("enfilade", "L25")
    # "on campus, enfilade and halls nothing changes" (W/W*, The fallback.)
    for name in MAPS[1:]:
        assert len({round(gen(name, fb), 4) for fb in ("uniform", "existential", "nearest")}) == 1
