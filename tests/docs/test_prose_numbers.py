"""Every number quoted in docs/reproduction/why.md and in the README's "What the reproduction
finds" is checked against the committed data (docs/reproduction/summary.json, the one-at-a-time
study's docs/sensitivity/sensitivity.json and the factorial study's
docs/sensitivity/factorial/sensitivity.json): each quoted phrase is listed below with the values
its numbers must round to, and a number of the prose outside every listed phrase fails the test.

A phrase's numbers are compared in their order of appearance with the listed values, each
rounded as the prose writes it (a percentage against 100 times a share); ``CONST`` marks a
number of the design (a count of runs, a parameter), checked equal to the value given.
"""

from __future__ import annotations

import functools
import itertools
import json
import tomllib
from pathlib import Path
from typing import Any

import pytest

from absprob.experiments.claims.record import GAIN, READINGS, SUCCESS, read_claims
from absprob.experiments.claims.claims_table import verdicts_digest
from absprob.experiments.claims.deciding import decisive, pair_name
from absprob.experiments.studies import effects
from absprob.experiments.studies.factorial_study import STUDY_RESAMPLING, design_runs, pooled_placements
from absprob.experiments.studies.population_report import summary_paragraph
from absprob.experiments.studies.sensitivity import PLACEMENT_FIG11_N

from .prose import CONST, flat, problems

ROOT = Path(__file__).resolve().parents[2]
WHY = ROOT / "docs" / "reproduction" / "why.md"
README = ROOT / "README.md"
POPULATION = ROOT / "docs" / "population" / "population.json"
SUMMARY = json.loads((ROOT / "docs" / "reproduction" / "summary.json").read_text(encoding="utf-8"))
STUDY = json.loads((ROOT / "docs" / "sensitivity" / "sensitivity.json").read_text(encoding="utf-8"))
FACTORIAL = json.loads((ROOT / "docs" / "sensitivity" / "factorial" / "sensitivity.json").read_text(encoding="utf-8"))
RUNS = {r["name"]: r["numbers"] for r in STUDY["runs"]}
BASE = RUNS["baseline"]
PLACEMENT_RUNS = [r for r in STUDY["runs"] if r["kind"] == "placement"]
PLACEMENTS = [r["numbers"] for r in PLACEMENT_RUNS]
SHIPPED = [r["numbers"] for r in STUDY["runs"] if r["kind"] != "placement"]
"""The runs with the shipped goals: the baseline and the variants."""
VARIANTS = [r["numbers"] for r in STUDY["runs"] if r["kind"] == "variant"]
LIBRARIES = ("L0", "L25", "L50", "L100")
TRANSFER = ("generalized", *LIBRARIES)

def mean(run: dict, fig: str, method: str) -> float:
    return run[fig][method]["mean"]


def success(run: dict, fig: str, method: str) -> float:
    return 100 * run[fig][method]["success"]


def claim(run: dict, text: str, reading: str = GAIN):
    return next(c for c in read_claims(run) if c.text == text and c.reading == reading)


def verdicts(text: str, runs, reading: str = GAIN) -> list[str]:
    return [claim(numbers, text, reading).verdict for numbers in runs]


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
AVERAGE_10 = "Fig. 10: every transfer method beats no transfer on average (c_2000)"
AVERAGE_12 = "Fig. 12: every transfer method beats no transfer on average (c_2000)"
WEAKEST = "Fig. 10: L0 is the weakest transfer method (c_2000)"
LEVELS = FACTORIAL["factorial"]["levels"]
DESIGN = design_runs(FACTORIAL["runs"], LEVELS)
STUDY_BY_NAME = {r["name"]: r for r in STUDY["runs"]}


def _evaluation(folder: Path) -> Any:
    """The [evaluation] margins and alpha of a study's baseline (the defaults where it declares none)."""
    from absprob.experiments.run.config import load_config

    return load_config(folder / "runs" / "baseline" / "config.toml").evaluation


STUDY_EVALUATION = _evaluation(ROOT / "docs" / "sensitivity")
FACTORIAL_EVALUATION = _evaluation(ROOT / "docs" / "sensitivity" / "factorial")


def decisive_pair(run: dict, text: str) -> str:
    """The pair the run's verdict of ``text`` turns on (its smallest)."""
    return pair_name(decisive(run["deciding"][text]))


@functools.cache
def factorial_table(text: str) -> list[effects.Change]:
    """The factorial design's table of the claim (every effect on every pair), as SENSITIVITY.md's."""
    return effects.factorial_changes(LEVELS, DESIGN, text, effects.thresholds(text, FACTORIAL_EVALUATION))


@functools.cache
def variant_table(text: str) -> list[effects.Change]:
    """The one-at-a-time study's table of the claim (every variant's change of every pair)."""
    variants = [r for r in STUDY["runs"] if r["kind"] == "variant"]
    return effects.variant_changes(STUDY_BY_NAME["baseline"], variants, text, effects.thresholds(text, STUDY_EVALUATION))


def effect(text: str, name: str, pair: str | None = None) -> effects.Change:
    """The factorial design's effect ``name`` (a main effect or an interaction, as SENSITIVITY.md
    names it) on ``pair`` of the claim (by default the pair its baseline verdict turns on)."""
    pair = pair or decisive_pair(DESIGN[0], text)
    return next(c for c in factorial_table(text) if c.what == name and c.pair == pair)


def factorial_mean(point: dict[str, str], fig: str, method: str) -> float:
    full = {f: v[0] for f, v in LEVELS.items()} | point
    return next(mean(r["numbers"], fig, method) for r in DESIGN if r["point"] == full)


def shipped_holding(text: str, reading: str = GAIN) -> list[float]:
    v = verdicts(text, SHIPPED, reading)
    return [v.count("holds"), len(v)]


def pooled(text: str, pair: str) -> list[float]:
    """``pair`` of the claim pooled over the placements: estimate, interval, how many placements
    are above 0 (SENSITIVITY.md's pooled table)."""
    est = pooled_placements(PLACEMENT_RUNS, text, STUDY_RESAMPLING)[pair]
    return [est.estimate, est.low, est.high, est.positive]


def counts(text: str) -> list[int]:
    """holds, placements, does not hold, unclear."""
    v = verdicts(text, PLACEMENTS)
    return [v.count("holds"), len(v), v.count("does not hold"), v.count("unclear")]


SIZES = "library sizes after 20 tasks are 1, 5, 11, 20"
TIES_ALONE = effect(AVERAGE_10, "learning.ties=first")
TIES_WEAKEST = effect(WEAKEST, "learning.ties=first")
TIES_QINIT = effect(AVERAGE_10, "learning.ties=first × learning.q_init=1.0")
DTAU_ALONE = effect(AVERAGE_10, "learning.delta_tau=0.05")
DTAU_WEAKEST = effect(WEAKEST, "learning.delta_tau=0.05")
QINIT_ALONE = effect(AVERAGE_10, "learning.q_init=1.0")
QINIT_WEAKEST = effect(WEAKEST, "learning.q_init=1.0")
DTAU_BY_LIBRARY = {m: effect(AVERAGE_10, "learning.delta_tau=0.05", f"{m} − no_transfer") for m in LIBRARIES}


PLANNER = ("knowledge.ties=reverse", "knowledge.own_iterations=1000", "knowledge.epsilon=0.01", "knowledge.step=line-search")


def quiet_claims(variant: str) -> int:
    """Of the claims with pairs, on how many the variant moves nothing on every pair (TOST, Holm)."""
    return sum(all(c.outcome == effects.NOTHING for c in variant_table(text) if c.what == variant)
               for text in STUDY_BY_NAME["baseline"]["deciding"])


def moves_any(variant: str) -> bool:
    """Whether the variant raises or lowers any pair of any claim (Holm)."""
    return any(c.what == variant and c.outcome in (effects.RAISES, effects.LOWERS)
               for text in STUDY_BY_NAME["baseline"]["deciding"] for c in variant_table(text))


def est(change: effects.Change) -> list[float]:
    """A change's estimate and interval."""
    return [change.estimate.estimate, change.estimate.low, change.estimate.high]


def table_size(text: str) -> int:
    """How many effects the factorial table of the claim has (every effect on every pair)."""
    return len(factorial_table(text))

WEAKEST_EARLY = "Fig. 10: L0 is the weakest transfer method (c_10)"
DIFFERS = "Fig. 10: generalized differs from every library after episode 10 at >99.9% (BH)"


def choice(method: str, what: str, episode: str = "2000") -> float:
    """Fig. 10's pooled choice probability of ``method`` at ``episode`` (summary.json's fig10_choice)."""
    return SUMMARY["fig10_choice"]["methods"][method]["at"][episode][what]


def interval(text: str, reading: str = GAIN) -> list[float]:
    c = claim(SUMMARY, text, reading)
    return [c.estimate, c.low, c.high]


WHY_QUOTES: list[tuple[str, list[float]]] = [
    ("lead is +0.0074 [-0.0111, +0.0259] on the gain and +0.0227 [-0.0034, +0.0489] on the success\n  rate",
     [*interval(WEAKEST_EARLY), *interval(WEAKEST_EARLY, SUCCESS)]),
    ("(c_2000)\" on the success rate is unclear: +0.0240 [-0.0004,\n  +0.0483]", [*interval(WEAKEST, SUCCESS)]),
    ("on the success rate is unclear: +0.0693 [-0.0193,\n  +0.1578] on Fig. 11's one target",
     [*interval(FIG11["rises"], SUCCESS)]),
    ("\"Generalized differs from every library after episode 10 at >99.9%\"", [CONST(10), CONST(99.9)]),
    ("in episodes 101-1000,\n  -0.0345 [-0.0449, -0.0241]", [CONST(101), CONST(1000), *interval(DIFFERS, SUCCESS)]),
    ("each of 10 unforced choices changed alone, and 30 random goal placements",
     [CONST(len(VARIANTS)), CONST(len(PLACEMENTS))]),
    ("run\nagain from nothing on 2026-12-24", [CONST(2026), CONST(12), CONST(24)]),
    ("It took 52 minutes on 2 cores, for 41\n  runs and 37,303 cells",
     [STUDY["seconds"] / 60, CONST(2), len(RUNS), sum(r["computed"] for r in STUDY["runs"])]),
    ("all 16 combinations, with 20 library orderings\n  instead of the paper's 4. It took 31 minutes, for 88,000 cells",
     [len(DESIGN), CONST(20), CONST(4), FACTORIAL["seconds"] / 60, sum(r["computed"] for r in FACTORIAL["runs"])]),
    ("L25, L50 and L100 end 0.03-0.06 below no transfer",
     [min(mean(SUMMARY, "fig10", "no_transfer") - mean(SUMMARY, "fig10", m) for m in ("L25", "L50", "L100")),
      max(mean(SUMMARY, "fig10", "no_transfer") - mean(SUMMARY, "fig10", m) for m in ("L25", "L50", "L100"))]),
    ("Over the 16 combinations, the main effect of `ties = \"first\"` on L100 minus no transfer is +0.108 [+0.090, "
     "+0.125], positive on 15 of 15 targets, and on L100 minus L0 +0.033 [+0.027, +0.039]",
     [len(DESIGN), *est(TIES_ALONE), TIES_ALONE.estimate.positive, len(TIES_ALONE.estimate.per_target), *est(TIES_WEAKEST)]),
    ("Δτ = 0.05 raises them by +0.016 [+0.013, +0.019] and +0.016 [+0.013, +0.020]",
     [CONST(0.05), *est(DTAU_ALONE), *est(DTAU_WEAKEST)]),
    ("`q_init = 1` lowers the first by -0.047 [-0.062, -0.032] and leaves the second unclear (+0.0047 [-0.0027, "
     "+0.0121])", [CONST(1), *est(QINIT_ALONE), *est(QINIT_WEAKEST)]),
    ("over each claim's table (50 and 40 effects: every effect on every pair)",
     [table_size(AVERAGE_10), table_size(WEAKEST)]),
    ("The interaction of `ties = \"first\"` with `q_init = 1` on L100 minus no transfer is -0.108 [-0.125, -0.090], "
     "positive on 0 of 15 targets",
     [CONST(1), *est(TIES_QINIT), TIES_QINIT.estimate.positive, len(TIES_QINIT.estimate.per_target)]),
    ("no transfer's c_2000 is 0.084 under either rule",
     [factorial_mean({"learning.q_init": "1.0"}, "fig10", "no_transfer")]),
    ("Q starts at 0, and only the goal gives a reward", [CONST(0)]),
    ("Ties matter only when Q starts at 0", [CONST(0)]),
    ("It reaches the goal in 82 % of its 2,000 episodes, and its c_2000 is 0.305",
     [success(BASE, "fig10", "no_transfer"), CONST(2000), mean(BASE, "fig10", "no_transfer")]),
    ("It reaches the goal in 6.8 % of its episodes, and its c_2000 is 0.042",
     [success(TIES, "fig10", "no_transfer"), mean(TIES, "fig10", "no_transfer")]),
    ("by at least 0.13 on Fig. 10", [min(mean(TIES, "fig10", m) for m in TRANSFER) - mean(TIES, "fig10", "no_transfer")]),
    ("though at the paper's 4\n  orderings", [CONST(4)]),
    ("its smallest lead, L25's, has BH p = 0.051", [claim(TIES, WEAKEST).p]),
    ("(0.172, against 0.211 to 0.229 for the others)",
     [mean(TIES, "fig10", "L0"), min(mean(TIES, "fig10", m) for m in TRANSFER if m != "L0"),
      max(mean(TIES, "fig10", m) for m in TRANSFER if m != "L0")]),
    ("L25 0.103 is now below L50 0.107 and L100 0.109", [mean(TIES, "fig12", m) for m in ("L25", "L50", "L100")]),
    ("Optimistic Q (`q_init = 1`)", [CONST(1)]),
    ("to c_2000 ≈ 0.1", [max(mean(QINIT, "fig10", m) for m in QINIT["fig10"])]),
    ("m + 1 policies", [CONST(1)]),
    ("Δτ = 0.005 per episode. At episode 2000,\nτ = 10, so two policies whose W differ by 0.1 are chosen in the ratio e^1 ≈ 2.7",
     [CONST(0.005), CONST(2000), CONST(10), CONST(0.1), CONST(1), CONST(2.718)]),
    ("(L0 0.303 > L25 0.273 > L50 0.255 > L100 0.249)", [mean(BASE, "fig10", m) for m in LIBRARIES]),
    ("at episode 2000 L100 still puts 0.762 of its\nchoice probability on members other than its most chosen one, whose probability is 0.059\n"
     "against the uniform 0.048, and 0.179 on Q-learning's own policy π_l; L25 puts 0.339 on its\nother members",
     [CONST(2000), choice("L100", "others"), choice("L100", "most_chosen"), SUMMARY["fig10_choice"]["methods"]["L100"]["uniform"],
      choice("L100", "own"), choice("L25", "others")]),
    ("With Δτ = 0.05 alone, every transfer method beats no transfer (L25 0.345)", [CONST(0.05), mean(DTAU, "fig10", "L25")]),
    ("(L100 0.317 is)", [mean(DTAU, "fig10", "L100")]),
    ("(0.346 against L25 0.345)", [mean(DTAU, "fig10", "generalized"), mean(DTAU, "fig10", "L25")]),
    ("Δτ = 0.05 raises the c_2000 lead over no transfer of the large libraries (L50 +0.016 [+0.013, +0.020], L100 "
     "+0.016 [+0.013, +0.019]) more than L25's (+0.011 [+0.008, +0.013]), and leaves L0's inside the margin: -0.0005 "
     "[-0.0019, +0.0009]", [CONST(0.05), *est(DTAU_BY_LIBRARY["L50"]), *est(DTAU_BY_LIBRARY["L100"]),
                           *est(DTAU_BY_LIBRARY["L25"]), *est(DTAU_BY_LIBRARY["L0"])]),
    ('"Δτ = 0.005" is what', [CONST(0.005)]),
    ("With the reward 1 at the goal\nand 0 elsewhere, the rewards of an episode add up to 1",
     [CONST(1), CONST(0), CONST(1)]),
    ("(90-94 % against 82 %)", [min(success(BASE, "fig10", m) for m in TRANSFER),
                                 max(success(BASE, "fig10", m) for m in TRANSFER), success(BASE, "fig10", "no_transfer")]),
    ("the lowest success rate of the transfer methods (90.1 %)", [success(BASE, "fig10", "L0")]),
    ("(94.3 % against the generalized policy's\n  92.5 %)", [success(BASE, "fig10", "L100"), success(BASE, "fig10", "generalized")]),
    ("holds in none of the\n  11 runs with the shipped goals, on either map", [len(SHIPPED)]),
    ("**4. Over the 11 runs with the shipped goals** (the baseline and the 10 choices)", [len(SHIPPED), CONST(len(VARIANTS))]),
    ("holds in all 11 on both\n  maps and on both readings",
     [min(shipped_holding(t, r)[0] for t in EARLY for r in READINGS)]),
    ("holds in 7 of the\n  11 on Fig. 10 and 9 of the 11 on Fig. 12", [*shipped_holding(BEST_10), *shipped_holding(BEST_12)]),
    ("declared margin of 0.01 on the gain over the declared windows after episode 10",
     [claim(BASE, ALIKE).margin, CONST(10)]),
    ("(the largest TOST p-value is 1.0) and in 9 of the 11 runs",
     [claim(BASE, ALIKE).value, verdicts(ALIKE, SHIPPED).count("does not hold"), len(SHIPPED)]),
    ("the libraries' c_2000 are within\n  0.0057 of each other", [max(gaps(QINIT, "fig10"))]),
    ("the libraries' own iteration budget (1000 instead of 200), its ε (0.01)", [CONST(1000), CONST(200), CONST(0.01)]),
    ("Each moves c_2000 by at most 0.002, the line-search step by at most 0.0004",
     [max(moved(n) for n in PLANNER[:3]), moved(PLANNER[3])]),
    ("for 9, 13, 4 and 13 of the 18 claims with pairs", [*(quiet_claims(n) for n in PLANNER), len(STUDY_BY_NAME["baseline"]["deciding"])]),
    ("after 200 iterations is shown not to matter here for 13 of the 18 claims",
     [CONST(200), quiet_claims("knowledge.step=line-search"), len(STUDY_BY_NAME["baseline"]["deciding"])]),
    ("lowers the libraries' c_2000 on Fig. 10 by 0.032, 0.027, 0.016 and 0.010 (L0, L25, L50,\n  L100)",
     [mean(BASE, "fig10", m) - mean(UNDISC, "fig10", m) for m in LIBRARIES]),
    ("and on Fig. 12 by 0.022, 0.015, 0.008 and 0.004", [mean(BASE, "fig12", m) - mean(UNDISC, "fig12", m) for m in LIBRARIES]),
    ("raises the Fig. 10 c_2000 of L25, L50 and L100\n  by 0.01-0.02",
     [min(mean(EXIST, "fig10", m) - mean(BASE, "fig10", m) for m in ("L25", "L50", "L100")),
      max(mean(EXIST, "fig10", m) - mean(BASE, "fig10", m) for m in ("L25", "L50", "L100"))]),
    ("(|L50| = 5.5)", [EXIST["sizes"]["L50"]]),
    ("Over the 30 random placements", [len(PLACEMENTS)]),
    ("holds on the gain in 28 of the 30 placements on each map* (unclear in\n  the other 2)",
     [verdicts(BEST_10, PLACEMENTS).count("holds"), len(PLACEMENTS), verdicts(BEST_10, PLACEMENTS).count("unclear")]),
    ("defaults, is +0.0185 [+0.0158, +0.0215] on fv2006 and +0.0223 [+0.0193, +0.0255] on\n  newdomain, positive in 30 "
     "of 30 placements on both maps",
     [*pooled(BEST_10, "generalized − L0")[:3], *pooled(BEST_12, "generalized − L0")[:3],
      min(pooled(BEST_10, "generalized − L0")[3], pooled(BEST_12, "generalized − L0")[3]), len(PLACEMENTS)]),
    ("the first turns on at our defaults) is -0.0524 [-0.0550, -0.0497], and L100 minus\n  L0 -0.0565 [-0.0595, -0.0530]",
     [*pooled(AVERAGE_10, "L100 − no_transfer")[:3], *pooled(WEAKEST, "L100 − L0")[:3]]),
    ("pooled, L100 minus no transfer is +0.0073 [+0.0047, +0.0100] (positive in 26 of 30\n  placements; the claim holds "
     "in 9 of the 30 alone", [*pooled(AVERAGE_12, "L100 − no_transfer"), len(PLACEMENTS),
                              verdicts(AVERAGE_12, PLACEMENTS).count("holds"), len(PLACEMENTS)]),
    ("|L25| = 2-4.25 and\n  |L50| = 7-11.5, against the paper's 5 and 11; our shipped goals give 4.25 and 10.25",
     [min(n["sizes"]["L25"] for n in PLACEMENTS), max(n["sizes"]["L25"] for n in PLACEMENTS),
      min(n["sizes"]["L50"] for n in PLACEMENTS), max(n["sizes"]["L50"] for n in PLACEMENTS), CONST(5), CONST(11),
      BASE["sizes"]["L25"], BASE["sizes"]["L50"]]),
    ("the sizes claim holds in 2 of the 30 placements",
     [verdicts(SIZES, PLACEMENTS).count("holds"), len(PLACEMENTS)]),
    ("margins of 0.01 or less", [max(abs(claim(BASE, t).value) for t in FIG11.values())]),
    ('"generalized best for every n" holds in 1 of\n  30 (29 unclear)',
     [counts(FIG11["generalized best"])[0], counts(FIG11["generalized best"])[1], counts(FIG11["generalized best"])[3]]),
    ("does not hold in 1 and is\n  unclear in 29", [counts(FIG11["rises"])[2], counts(FIG11["rises"])[3]]),
    ("at n = 1, 2, 3, 5, 8,\n  12, 16 and 20 only", [*PLACEMENT_FIG11_N]),
    ("declared tests on 25\n  targets", [CONST(25)]),
]

SUMMARY_20 = json.loads((ROOT / "docs" / "reproduction-20" / "summary.json").read_text(encoding="utf-8"))
CONFIG_20 = tomllib.loads((ROOT / "docs" / "reproduction-20" / "config.toml").read_text(encoding="utf-8"))
CONFIG_4 = tomllib.loads((ROOT / "docs" / "reproduction" / "config.toml").read_text(encoding="utf-8"))
BASELINES_CONFIG = tomllib.loads((ROOT / "docs" / "baselines" / "config.toml").read_text(encoding="utf-8"))
BASELINES = {k: v["explanation"] for k, v in
             json.loads((ROOT / "docs" / "baselines" / "numbers.json").read_text(encoding="utf-8")).items()}
TUNED = {t["name"]: t["chosen"] for t in
         json.loads((ROOT / "docs" / "baselines" / "tuning.json").read_text(encoding="utf-8"))["tunings"]}


def interval(e: dict) -> list[float]:
    return [e["estimate"], e["low"], e["high"]]

README_QUOTES: list[tuple[str, list[float]]] = [
    ("20 orderings × 5 executions", [BASELINES_CONFIG["knowledge"]["orderings"],
                                     BASELINES_CONFIG["fig10"]["executions"] / BASELINES_CONFIG["knowledge"]["orderings"]]),
    ("by +0.0215\n[+0.0127, +0.0303] on fv2006 and +0.0202 [+0.0129, +0.0275] on the new map",
     [*interval(BASELINES["fig10"]["lead"]), *interval(BASELINES["fig12"]["lead"])]),
    ("libraries' (L50-ucb) is +0.0003 [-0.0025, +0.0030] on fv2006 and +0.0031 [-0.0026, +0.0088] on",
     [*interval(BASELINES["fig10"]["families"]["library"]["residual"]),
      *interval(BASELINES["fig12"]["families"]["library"]["residual"])]),
    ("(β = 0, Q0 = 0)", [TUNED["count_bonus"], TUNED["optimistic"]]),
    ("The verdicts to cite are those at 20 library orderings: the paper's 4",
     [CONFIG_20["knowledge"]["orderings"], CONFIG_4["knowledge"]["orderings"]]),
    ("[docs/reproduction-20/REPORT.md](docs/reproduction-20/REPORT.md) is the paper scale with 20\norderings",
     [CONST(20), CONST(20), CONFIG_20["knowledge"]["orderings"]]),
    ("(5 per ordering instead of 25)", [CONFIG_20["fig10"]["executions"] / CONFIG_20["knowledge"]["orderings"],
                                        CONFIG_4["fig10"]["executions"] / CONFIG_4["knowledge"]["orderings"]]),
    ("Where the two designs differ, the 20 orderings decide what the paper's 4 leave open",
     [CONFIG_20["knowledge"]["orderings"], CONFIG_4["knowledge"]["orderings"]]),
    ("in every one of the 20 orderings", [CONFIG_20["knowledge"]["orderings"]]),
    ("(|L25| 3.7 and |L50| 9.25 on average, against the\n  paper's 5 and 11)",
     [SUMMARY_20["sizes"]["L25"], SUMMARY_20["sizes"]["L50"], CONST(5), CONST(11)]),
    ("At the paper's design, 4 orderings", [CONFIG_4["knowledge"]["orderings"]]),
    ("its intervals reach below 0 (unclear)", [CONST(0)]),
    ("Fig. 11 rests on one target in the paper", []),
    ("<!-- verdicts: generated from docs/fig11-every-target/summary.json -->", []),
    ("<!-- verdicts: generated from docs/reproduction-20/summary.json -->", [CONST(20)]),
    ("fv2006 (c_2000 0.327 against at most 0.303) and on the new map (0.200\nagainst 0.180)",
     [mean(SUMMARY, "fig10", "generalized"), max(mean(SUMMARY, "fig10", m) for m in LIBRARIES),
      mean(SUMMARY, "fig12", "generalized"), max(mean(SUMMARY, "fig12", m) for m in LIBRARIES)]),
    ("10 implementation choices\nchanged one at a time, and 30 random goal placements", [CONST(len(VARIANTS)),
                                                                                        CONST(len(PLACEMENTS))]),
    ("(16 runs with 20 library orderings,", [len(DESIGN), CONST(20)]),
    ("holds in 7 of the 11 runs on\nfv2006 and in 9 of the 11 on the new map",
     [*shipped_holding(BEST_10), *shipped_holding(BEST_12)]),
    ("(c_10) in all 11, on both maps and both readings (100\nexecutions per point)",
     [min(shipped_holding(t, r)[0] for t in EARLY for r in READINGS), CONST(100)]),
    ("20 executions per point", [CONST(20)]),
    ("only when Q starts at 0", [CONST(0)]),
    ("Over the 30 placements", [len(PLACEMENTS)]),
    ("with the paper's 4 orderings", [CONST(4)]),
    ("(in 30 of 30 placements; the claim holds in 28 of the 30 on each)",
     [min(pooled(BEST_10, "generalized − L0")[3], pooled(BEST_12, "generalized − L0")[3]), len(PLACEMENTS),
      min(verdicts(BEST_10, PLACEMENTS).count("holds"), verdicts(BEST_12, PLACEMENTS).count("holds")), len(PLACEMENTS)]),
    ("(it reaches the goal in 82 % of its episodes)", [success(SUMMARY, "fig10", "no_transfer")]),
    ("(it\n  reaches the goal in 7 % of its episodes)", [success(TIES, "fig10", "no_transfer")]),
    ("L100 minus no transfer by +0.108 [+0.090, +0.125] and L100 minus L0 by +0.033 [+0.027, +0.039] (main effects "
     "over the 16 combinations)", [*est(TIES_ALONE), *est(TIES_WEAKEST), len(DESIGN)]),
    ("raises both by +0.016 ([+0.013, +0.019] and [+0.013, +0.020])",
     [DTAU_ALONE.estimate.estimate, DTAU_ALONE.estimate.low, DTAU_ALONE.estimate.high, *est(DTAU_WEAKEST)[1:]]),
]


def test_no_run_with_the_shipped_goals_finds_the_generalized_policy_best_on_the_success_rate():
    """why.md: on the success rate "the generalized policy is best on average" "holds in none"."""
    assert shipped_holding(BEST_10, SUCCESS)[0] == shipped_holding(BEST_12, SUCCESS)[0] == 0


def test_the_readmes_placement_sentence_agrees_with_the_data():
    """"the first two failing claims below fail in every placement"."""
    for text in (AVERAGE_10, WEAKEST):
        assert verdicts(text, PLACEMENTS) == ["does not hold"] * len(PLACEMENTS)
    assert max(pooled(AVERAGE_10, "L100 − no_transfer")[2], pooled(WEAKEST, "L100 − L0")[2]) < 0


def findings() -> str:
    """The README's findings, without the population study's paragraph: that one is generated
    from docs/population/population.json (tests/experiments/studies/test_population_doc.py)."""
    text = README.read_text(encoding="utf-8")
    start = text.index("## What the reproduction finds")
    section = flat(text[start + len("## What the reproduction finds"):text.index("\n## ", start + 1)])
    population = summary_paragraph(json.loads(POPULATION.read_text(encoding="utf-8")))
    assert population in section, "the population paragraph is not the one its data give"
    return (section.replace(population, " ").replace(flat(digest()), " ").replace(flat(digest("reproduction-20")), " ")
            .replace(flat(digest("fig11-every-target")), " "))


def digest(folder: str = "reproduction") -> str:
    """The README's table of verdicts of the run in docs/``folder``: generated from its summary.json's claims."""
    text = README.read_text(encoding="utf-8")
    start = text.index(f"<!-- verdicts: generated from docs/{folder}/summary.json -->\n")
    return text[start:text.index("<!-- end of verdicts -->", start)].split("\n", 1)[1]


@pytest.mark.parametrize("folder", ["reproduction", "reproduction-20", "fig11-every-target"])
def test_the_readmes_verdicts_are_those_of_the_committed_summary(folder):
    summary = json.loads((ROOT / "docs" / folder / "summary.json").read_text(encoding="utf-8"))
    assert digest(folder) == verdicts_digest(read_claims(summary))


@pytest.mark.parametrize("name, text, quotes", [("why.md", WHY.read_text(encoding="utf-8"), WHY_QUOTES),
                                                ("README findings", findings(), README_QUOTES)])
def test_every_number_quoted_in_the_prose_agrees_with_the_data(name, text, quotes):
    assert problems(text, quotes) == [], name


def test_the_words_on_the_factorial_effects_follow_the_data():
    """why.md and the README say which pairs the Fig. 10 claims turn on at our defaults, and
    which effects raise, lower or leave them unclear (Holm over each claim's table)."""
    assert decisive_pair(DESIGN[0], AVERAGE_10) == "L100 − no_transfer"
    assert decisive_pair(DESIGN[0], WEAKEST) == "L100 − L0"
    raised = (TIES_ALONE, TIES_WEAKEST, DTAU_ALONE, DTAU_WEAKEST, DTAU_BY_LIBRARY["L25"], DTAU_BY_LIBRARY["L50"],
              DTAU_BY_LIBRARY["L100"])
    assert all(c.outcome == effects.RAISES for c in raised)
    assert QINIT_ALONE.outcome == effects.LOWERS and TIES_QINIT.outcome == effects.LOWERS
    assert QINIT_WEAKEST.outcome == effects.UNCLEAR and DTAU_BY_LIBRARY["L0"].outcome == effects.NOTHING
    assert round(DTAU_WEAKEST.estimate.estimate, 3) == round(DTAU_ALONE.estimate.estimate, 3)  # "raises both by"
    # "by far the most": the tie rule's main effect is the largest of every main effect on both pairs
    for text, ties in ((AVERAGE_10, TIES_ALONE), (WEAKEST, TIES_WEAKEST)):
        mains = [effect(text, f"{f}={v[1]}") for f, v in LEVELS.items()]
        assert max(abs(c.estimate.estimate) for c in mains) == ties.estimate.estimate


@pytest.mark.parametrize("summary", [SUMMARY, SUMMARY_20], ids=["4 orderings", "20 orderings"])
def test_read_as_success_rates_the_larger_libraries_reach_the_goal_more_often(summary):
    """The README: on the success rate L25, L50 and L100 are above the generalized policy, L0 below."""
    for fig in ("fig10", "fig12"):
        gen = success(summary, fig, "generalized")
        assert all(success(summary, fig, m) > gen for m in ("L25", "L50", "L100")) and success(summary, fig, "L0") < gen


def test_the_planners_choices_move_no_pair_of_any_claim():
    """why.md: "The planner's own choices move no pair of any claim (Holm)"."""
    assert not any(moves_any(v) for v in PLANNER)
    assert moves_any("learning.ties=first")  # the test can tell


def test_the_words_on_the_one_at_a_time_variants_follow_the_data():
    """why.md: which runs leave the generalized policy's lead unclear, and what the tie rule alone gives."""
    unclear = {fig: [r["name"] for r in STUDY["runs"] if r["kind"] != "placement"
                     and claim(r["numbers"], text).verdict == "unclear"] for fig, text in (("10", BEST_10), ("12", BEST_12))}
    assert unclear == {"10": ["learning.ties=first", "learning.reuse_score=undiscounted", "learning.delta_tau=0.05",
                              "knowledge.existential=true"], "12": ["learning.ties=first", "learning.delta_tau=0.05"]}
    assert claim(TIES, AVERAGE_10).verdict == claim(TIES, AVERAGE_12).verdict == "holds"
    assert claim(TIES, WEAKEST).verdict == "unclear"
    assert claim(QINIT, AVERAGE_10).verdict == claim(QINIT, WEAKEST).verdict == "unclear"
    text = "Fig. 12: L25 slightly better than L50 and L100"
    assert claim(UNDISC, BEST_10).verdict == claim(UNDISC, text).verdict == "unclear"
    assert verdicts(FIG11["rises"], PLACEMENTS).count("holds") == 0


def test_optimistic_q_gives_no_transfer_the_same_gain_under_either_tie_rule():
    """why.md quotes one no-transfer c_2000 for q_init = 1 "under either rule"."""
    values = [factorial_mean({"learning.q_init": "1.0", "learning.ties": t}, "fig10", "no_transfer")
              for t in LEVELS["learning.ties"]]
    assert len({round(v, 3) for v in values}) == 1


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


def test_the_readmes_list_of_what_differs_at_20_orderings_is_what_the_summaries_give():
    four, twenty = read_claims(SUMMARY), read_claims(SUMMARY_20)
    v4 = {(c.text, c.reading): c.verdict for c in four}
    v20 = {(c.text, c.reading): c.verdict for c in twenty}
    listed = {(WEAKEST_EARLY, GAIN), (WEAKEST_EARLY, SUCCESS), (WEAKEST, SUCCESS), (FIG11["generalized best"], GAIN),
              (FIG11["rises"], SUCCESS), ("Fig. 11: L100 declines for large n", GAIN)}
    for key in listed:
        assert (v4[key], v20[key]) == ("unclear", "holds"), key
    flat_claim = "Fig. 11: L25 and L50 flat where they stop adding policies"
    assert {v20[(flat_claim, r)] for r in READINGS} == {"not tested at this scale"}
    assert {v4[(SIZES, r)] for r in READINGS} == {"holds"} and {v20[(SIZES, r)] for r in READINGS} == {"does not hold"}
    # nothing else differs: the README lists every difference ("except for two rows": the flat and sizes rows)
    differing = {k for k in v4 if v4[k] != v20.get(k)}
    assert differing == listed | {(flat_claim, r) for r in READINGS} | {(SIZES, r) for r in READINGS}


def test_the_readmes_sentence_on_fig_11_over_every_target_is_what_its_summary_gives():
    # "On fv2006 the generalized policy's curve rises with n and every library's falls, on every
    # target" (c_K at n = 20 against n = 1, per target); "every method rises" does not hold there
    data = json.loads((ROOT / "docs" / "fig11-every-target" / "summary.json").read_text(encoding="utf-8"))
    curves = data["every-fv2006"]
    assert curves["generalized"]["n"][0] == 1 and curves["generalized"]["n"][-1] == 20
    assert all(c[-1] > c[0] for c in curves["generalized"]["per_target"].values())
    assert all(c[-1] < c[0] for m in ("L25", "L50", "L100") for c in curves[m]["per_target"].values())
    rises = next(c for c in read_claims(data) if c.text == "Experiment every-fv2006: every method rises with n to a maximum"
                 and c.reading == GAIN)
    assert rises.verdict == "does not hold"


def test_the_one_placement_run_whose_rise_does_not_hold_is_refuted_by_a_test():
    """why.md: "every method rises" does not hold in 1 placement, by the tested rule (a pair of the
    claim below 0 at BH p < alpha), not by the rule without a test that said so before."""
    refuted = [c for run in PLACEMENTS for c in read_claims(run)
               if c.text == FIG11["rises"] and c.reading == GAIN and c.verdict == "does not hold"]
    assert len(refuted) == 1
    (c,) = refuted
    assert c.estimate < 0 and c.p < 0.05 and c.high < 0
