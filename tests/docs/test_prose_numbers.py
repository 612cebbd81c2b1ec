"""Every number quoted in docs/reproduction/why.md and in the README's "What the reproduction
finds" is checked against the committed data (docs/reproduction/summary.json and
docs/sensitivity/sensitivity.json): each quoted phrase is listed below with the values its
numbers must round to, and a number of the prose outside every listed phrase fails the test.

A phrase's numbers are compared in their order of appearance with the listed values, each
rounded as the prose writes it (a percentage against 100 times a share); ``CONST`` marks a
number of the design (a count of runs, a parameter), checked equal to the value given.
"""

from __future__ import annotations

import itertools
import json
import re
from pathlib import Path

import pytest

from absprob.experiments.claims import read_claims
from absprob.experiments.claims_table import verdicts_digest
from absprob.experiments.population_report import summary_paragraph

ROOT = Path(__file__).resolve().parents[2]
WHY = ROOT / "docs" / "reproduction" / "why.md"
README = ROOT / "README.md"
POPULATION = ROOT / "docs" / "population" / "population.json"
SUMMARY = json.loads((ROOT / "docs" / "reproduction" / "summary.json").read_text(encoding="utf-8"))
STUDY = json.loads((ROOT / "docs" / "sensitivity" / "sensitivity.json").read_text(encoding="utf-8"))
RUNS = {r["name"]: r["numbers"] for r in STUDY["runs"]}
BASE = RUNS["baseline"]
PLACEMENTS = [r["numbers"] for r in STUDY["runs"] if r["kind"] == "placement"]
VARIANTS = [r["numbers"] for r in STUDY["runs"] if r["kind"] == "variant"]
LIBRARIES = ("L0", "L25", "L50", "L100")
TRANSFER = ("generalized", *LIBRARIES)

NUMBER = re.compile(r"(?<![\w.|=])(?<!Fig\. )(?<!\*\*)[-−]?\d(?:[\d,]*\d)?(?:\.\d+)?(?![\w])")
"""A number of the prose: not part of a name (L25, c_2000, T1, v10), of a figure's name (Fig. 10),
of a library size's bars (|L50|), a numbered paragraph (**1.) or a switch's value
(`learning.q_init=1.0`, whose names tests/experiments/test_sensitivity_prose.py checks)."""


def mean(run: dict, fig: str, method: str) -> float:
    return run[fig][method]["mean"]


def success(run: dict, fig: str, method: str) -> float:
    return 100 * run[fig][method]["success"]


def verdicts(claim: str, runs=None) -> list[str]:
    out = []
    for numbers in runs if runs is not None else RUNS.values():
        for c in numbers["claims"]:
            text, verdict = (c[0], c[2]) if isinstance(c, list) else (c["text"], c["verdict"])
            if text == claim and (isinstance(c, list) or c["reading"] == "discounted gain"):
                out.append(verdict)
    return out


def shares(run: dict) -> list[float]:
    """The shares of significant episodes after the 10th of each library pair (Fig. 10)."""
    claim = next(c for c in run["claims"] if c[0] == "Fig. 10: L25, L50, L100 cannot be told apart after episode 10")
    return [float(x) for x in re.findall(r"(\d+)% of episodes", claim[1])]


def gaps(run: dict, fig: str) -> list[float]:
    return [abs(mean(run, fig, a) - mean(run, fig, b)) for a, b in itertools.combinations(("L25", "L50", "L100"), 2)]


def moved(name: str) -> float:
    return max(abs(mean(RUNS[name], f, m) - mean(BASE, f, m)) for f in ("fig10", "fig12") for m in BASE[f])


TIES, DTAU, QINIT = RUNS["learning.ties=first"], RUNS["learning.delta_tau=0.05"], RUNS["learning.q_init=1.0"]
UNDISC, EXIST = RUNS["learning.reuse_score=undiscounted"], RUNS["knowledge.existential=true"]
FIG11 = {"generalized best": "Fig. 11: generalized best for every n", "rises": "Fig. 11: every method rises with n to a maximum"}
BEST_12 = "Fig. 12: the generalized policy is best on average (c_2000)"
BEST_10 = "Fig. 10: the generalized policy is best on average (c_2000)"
EARLY = ("Fig. 10: every transfer method beats no transfer early (c_10)", "Fig. 12: every transfer method beats no transfer early (c_10)")
ALIKE = "Fig. 10: L25, L50, L100 cannot be told apart after episode 10"
AVERAGE_12 = "Fig. 12: every transfer method beats no transfer on average (c_2000)"


class CONST(float):
    """A number of the design, not of the data."""


def rises() -> list[int]:
    v = verdicts(FIG11["rises"], PLACEMENTS)
    return [v.count("holds"), len(v), v.count("does not hold"), v.count("unclear")]


L100_BEST = sum(all(max(n[f], key=lambda m: n[f][m]["success"]) == "L100" for f in ("fig10", "fig12"))
                for n in RUNS.values())

WHY_QUOTES: list[tuple[str, list[float]]] = [
    ("once for each of 10 unforced choices", [CONST(len(VARIANTS))]),
    ("Q starts at 0, and only the goal gives a reward", [CONST(0)]),
    ("the exception is `q_init = 1` on Fig. 10", [CONST(1)]),
    ("Optimistic Q (`q_init = 1`)", [CONST(1)]),
    ("for 10 random goal placements", [CONST(len(PLACEMENTS))]),
    ("It took 22 minutes on 2 idle cores, for 21 runs and 20,103 cells",
     [STUDY["seconds"] / 60, CONST(2), len(RUNS), sum(r["computed"] for r in STUDY["runs"])]),
    ("L25, L50 and L100 end 0.03-0.06 below no transfer",
     [min(mean(BASE, "fig10", "no_transfer") - mean(BASE, "fig10", m) for m in ("L25", "L50", "L100")),
      max(mean(BASE, "fig10", "no_transfer") - mean(BASE, "fig10", m) for m in ("L25", "L50", "L100"))]),
    ("It reaches the goal in 82 % of its 2,000 episodes, and its c_2000 is 0.305",
     [success(BASE, "fig10", "no_transfer"), CONST(2000), mean(BASE, "fig10", "no_transfer")]),
    ("It reaches the goal in 6.8 % of its episodes, and its c_2000 is 0.042",
     [success(TIES, "fig10", "no_transfer"), mean(TIES, "fig10", "no_transfer")]),
    ("by at least 0.13 on Fig. 10", [min(mean(TIES, "fig10", m) for m in TRANSFER) - mean(TIES, "fig10", "no_transfer")]),
    ("(0.172, against 0.211 to 0.229 for the others)",
     [mean(TIES, "fig10", "L0"), min(mean(TIES, "fig10", m) for m in TRANSFER if m != "L0"),
      max(mean(TIES, "fig10", m) for m in TRANSFER if m != "L0")]),
    ("The generalized policy stays the best (0.229)", [mean(TIES, "fig10", "generalized")]),
    ("L25 0.103 is now below L50 0.107 and\n    L100 0.109", [mean(TIES, "fig12", m) for m in ("L25", "L50", "L100")]),
    ("to c_2000 ≈ 0.1", [max(mean(QINIT, "fig10", m) for m in QINIT["fig10"])]),
    ("m + 1 policies", [CONST(1)]),
    ("Δτ = 0.005 per episode. At episode 2000,\nτ = 10, so two policies whose W differ by 0.1 are chosen in the ratio e^1 ≈ 2.7",
     [CONST(0.005), CONST(2000), CONST(10), CONST(0.1), CONST(1), CONST(2.718)]),
    ("(L0 0.303 > L25 0.273 > L50 0.255 > L100 0.249)", [mean(BASE, "fig10", m) for m in LIBRARIES]),
    ("so it shows Δτ = 0.05 sufficient for the flips below", [CONST(0.05)]),
    ("With Δτ = 0.05, every transfer method beats no transfer (L25 0.345)", [CONST(0.05), mean(DTAU, "fig10", "L25")]),
    ("(L100 0.317 is)", [mean(DTAU, "fig10", "L100")]),
    ("0.346 against L25 0.345", [mean(DTAU, "fig10", "generalized"), mean(DTAU, "fig10", "L25")]),
    ('"Δτ = 0.005" is what', [CONST(0.005)]),
    ("With the reward 1 at the goal\nand 0 elsewhere, the rewards of an episode add up to 1",
     [CONST(1), CONST(0), CONST(1)]),
    ("(90-94 % against 82 %)", [min(success(BASE, "fig10", m) for m in TRANSFER),
                                 max(success(BASE, "fig10", m) for m in TRANSFER), success(BASE, "fig10", "no_transfer")]),
    ("the weakest transfer method (90.1 %)", [success(BASE, "fig10", "L0")]),
    ("(94.3 % against the generalized policy's\n  92.5 %)", [success(BASE, "fig10", "L100"), success(BASE, "fig10", "generalized")]),
    ("The same holds in 20 of the 21 runs", [L100_BEST, len(RUNS)]),
    ("holds\n  in all 21 runs on Fig. 12", [verdicts(BEST_12).count("holds")]),
    ("On Fig. 10 it holds in 20 of them", [verdicts(BEST_10).count("holds")]),
    ("with Δτ = 0.05 it becomes too\n  close to call", [CONST(0.05)]),
    ("holds in all 21 runs on\n  both maps", [min(verdicts(EARLY[0]).count("holds"), verdicts(EARLY[1]).count("holds"))]),
    ("fails in every run,\n  the ten placements included: 96-100 % of the episodes after the 10th",
     [min(max(shares(n)) for n in RUNS.values()), max(max(shares(n)) for n in RUNS.values())]),
    ("With 15 targets × 100 executions the libraries' c_2000 differences, 0.003-0.024,",
     [CONST(15), CONST(100), min(min(gaps(BASE, f)) for f in ("fig10", "fig12")),
      max(max(gaps(BASE, f)) for f in ("fig10", "fig12"))]),
    ("(1000 instead of 200) and\n  its ε (0.01)", [CONST(1000), CONST(200), CONST(0.01)]),
    ("Each moves c_2000 by at most 0.002",
     [max(moved(n) for n in ("knowledge.ties=reverse", "knowledge.own_iterations=1000", "knowledge.epsilon=0.01"))]),
    ("moves c_2000 by at most 0.0004 and changes no verdict", [moved("knowledge.step=line-search")]),
    ("after 200 iterations", [CONST(200)]),
    ("lowers the libraries' c_2000 on Fig. 10 by 0.032, 0.027, 0.016 and 0.010 (L0, L25, L50, L100)",
     [mean(BASE, "fig10", m) - mean(UNDISC, "fig10", m) for m in LIBRARIES]),
    ("and on Fig. 12 by 0.022, 0.015, 0.008 and 0.004", [mean(BASE, "fig12", m) - mean(UNDISC, "fig12", m) for m in LIBRARIES]),
    ("raises the Fig. 10 c_2000 of L25, L50 and L100 by 0.01-0.02",
     [min(mean(EXIST, "fig10", m) - mean(BASE, "fig10", m) for m in ("L25", "L50", "L100")),
      max(mean(EXIST, "fig10", m) - mean(BASE, "fig10", m) for m in ("L25", "L50", "L100"))]),
    ("(|L50| = 5.5)", [EXIST["sizes"]["L50"]]),
    ("Over 10 random placements", [CONST(len(PLACEMENTS))]),
    ("in\n9 of the 10", [verdicts(AVERAGE_12, PLACEMENTS).count("holds"), len(PLACEMENTS)]),
    ("|L25| = 1.75-3.75 and |L50| = 8.75-11, against the paper's 5 and 11. Our shipped goals give\n  4.25 and 10.25",
     [min(n["sizes"]["L25"] for n in PLACEMENTS), max(n["sizes"]["L25"] for n in PLACEMENTS),
      min(n["sizes"]["L50"] for n in PLACEMENTS), max(n["sizes"]["L50"] for n in PLACEMENTS), CONST(5), CONST(11),
      BASE["sizes"]["L25"], BASE["sizes"]["L50"]]),
    ("margins of 0.01 or less", [max(abs(c[4]) for c in BASE["claims"] if c[0] in FIG11.values())]),
    ('"generalized best for every n" holds in 1 of 10', [verdicts(FIG11["generalized best"], PLACEMENTS).count("holds"),
                                                       len(PLACEMENTS)]),
    ("holds in 2 of 10 (5 do not hold, 3 unclear)", rises()),
]

README_QUOTES: list[tuple[str, list[float]]] = [
    ("fv2006 (c_2000 0.327 against at most 0.303) and on the new map (0.200 against 0.180)",
     [mean(SUMMARY, "fig10", "generalized"), max(mean(SUMMARY, "fig10", m) for m in LIBRARIES),
      mean(SUMMARY, "fig12", "generalized"), max(mean(SUMMARY, "fig12", m) for m in LIBRARIES)]),
    ("10 implementation choices changed one at a time, and 10 random goal placements", [CONST(len(VARIANTS)),
                                                                                         CONST(len(PLACEMENTS))]),
    ("The one\nexception is Δτ = 0.05", [CONST(0.05)]),
    ("in each of those 21 paper-scale runs", [min(verdicts(EARLY[0]).count("holds"), verdicts(EARLY[1]).count("holds"))]),
    ("(100 executions per point)", [CONST(100)]),
    ("after episode 10 the most different pair", [CONST(10)]),
    ("20 executions per point", [CONST(20)]),
    ("(it reaches the goal in 82 % of its episodes)", [success(SUMMARY, "fig10", "no_transfer")]),
    ("(it\n  reaches the goal in 7 % of its episodes)", [success(TIES, "fig10", "no_transfer")]),
    ("is told apart at 96-100 % of the episodes (every pair at 90 % or more at our\ndefaults)",
     [min(max(shares(n)) for n in RUNS.values()), max(max(shares(n)) for n in RUNS.values()), min(shares(BASE))]),
]


def findings() -> str:
    """The README's findings, without the population study's paragraph: that one is generated
    from docs/population/population.json (tests/experiments/test_population_doc.py)."""
    text = README.read_text(encoding="utf-8")
    start = text.index("## What the reproduction finds")
    section = flat(text[start + len("## What the reproduction finds"):text.index("\n## ", start + 1)])
    population = summary_paragraph(json.loads(POPULATION.read_text(encoding="utf-8")))
    assert population in section, "the population paragraph is not the one its data give"
    return section.replace(population, " ").replace(flat(digest()), " ")


def digest() -> str:
    """The README's table of verdicts: generated from summary.json's claims."""
    text = README.read_text(encoding="utf-8")
    start = text.index("<!-- verdicts: generated from docs/reproduction/summary.json -->\n")
    return text[start:text.index("<!-- end of verdicts -->", start)].split("\n", 1)[1]


def test_the_readmes_verdicts_are_those_of_the_committed_summary():
    assert digest() == verdicts_digest(read_claims(SUMMARY))


def numbers(text: str) -> list[tuple[str, float, int]]:
    """(as written, value, decimals) of each number of ``text``."""
    out = []
    for m in NUMBER.finditer(text):
        written = m.group().replace(",", "").replace("−", "-")
        decimals = len(written.split(".")[1]) if "." in written else 0
        out.append((m.group(), float(written), decimals))
    return out


def flat(text: str) -> str:
    return " ".join(text.split())


def problems(text: str, quotes: list[tuple[str, list[float]]]) -> list[str]:
    """What in ``text`` disagrees with the data: a listed phrase missing, a quoted number the data
    do not give, a number outside every listed phrase."""
    prose, out = flat(text), []
    covered = prose
    for phrase, values in quotes:
        phrase = flat(phrase)
        if phrase not in prose:
            out.append(f"the phrase {phrase!r} is not in the prose")
            continue
        quoted = numbers(phrase)
        if len(quoted) != len(values):
            out.append(f"{phrase!r} quotes {len(quoted)} numbers, {len(values)} are checked")
        for (written, value, decimals), expected in zip(quoted, values):
            if isinstance(expected, CONST):
                ok = abs(value - float(expected)) <= 0.5 * 10 ** -decimals
            else:  # the data's value, rounded as the prose writes it
                ok = abs(round(float(expected), decimals) - value) < 1e-9
            if not ok:
                out.append(f"{phrase!r} quotes {written}, the data give {float(expected):.6g}")
        covered = covered.replace(phrase, " ")
    unchecked = [w for w, _, _ in numbers(covered)]
    if unchecked:
        out.append(f"numbers quoted without a check against the data: {unchecked}")
    return out


@pytest.mark.parametrize("name, text, quotes", [("why.md", WHY.read_text(encoding="utf-8"), WHY_QUOTES),
                                                ("README findings", findings(), README_QUOTES)])
def test_every_number_quoted_in_the_prose_agrees_with_the_data(name, text, quotes):
    assert problems(text, quotes) == [], name


def test_a_wrong_or_unchecked_number_fails():
    text = WHY.read_text(encoding="utf-8")
    phrase = "It reaches the goal in 82 % of its 2,000 episodes, and its c_2000 is 0.305"
    edited = text.replace("its c_2000 is 0.305", "its c_2000 is 0.306")
    assert problems(edited, WHY_QUOTES) == [f"the phrase {phrase!r} is not in the prose",
                                            "numbers quoted without a check against the data: ['82', '2,000', '0.306']"]
    # the phrase and the prose agree, but not with the data
    quotes = [(q.replace("0.305", "0.306"), v) if q == phrase else (q, v) for q, v in WHY_QUOTES]
    found = problems(edited, quotes)
    assert len(found) == 1 and "quotes 0.306, the data give 0.305" in found[0]
    added = text + "\nA new sentence says 0.5.\n"
    assert problems(added, WHY_QUOTES) == ["numbers quoted without a check against the data: ['0.5']"]
