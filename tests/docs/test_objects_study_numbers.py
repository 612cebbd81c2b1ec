"""docs/objects/OBJECTS.md against the data benchmarks/objects_study.py wrote
(docs/objects/study.json): the page is the script's rendering of the data and the reading, each
family's summary is its layouts summarised again, the seeds keep to the declared rule (0-99,
targets apart from sources), and every number of "What it shows" is the data's
(tests/docs/prose.py)."""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

import pytest

from .prose import CONST, problems

ROOT = Path(__file__).resolve().parents[2]
FOLDER = ROOT / "docs" / "objects"
DOC = (FOLDER / "OBJECTS.md").read_text(encoding="utf-8")
READING = (FOLDER / "study-reading.md").read_text(encoding="utf-8")
DATA = json.loads((FOLDER / "study.json").read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def study():
    pytest.importorskip("minigrid")
    spec = importlib.util.spec_from_file_location("objects_study", ROOT / "benchmarks" / "objects_study.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def test_the_page_is_the_scripts_rendering_of_the_data(study):
    assert not DATA["quick"]
    assert study.tables(DATA) in DOC
    assert study.refused_table(DATA) in DOC
    assert study.render(DATA, READING) == DOC


def test_each_familys_summary_is_its_layouts_summarised(study):
    for family, rows in DATA["per_layout"].items():
        assert json.loads(json.dumps(study.summarise(rows))) == DATA["families"][family], family


def test_the_run_is_the_one_declared(study):
    s = DATA["settings"]
    assert s["targets"] == study.TARGETS and s["episodes"] == study.EPISODES and s["executions"] == study.EXECUTIONS
    assert s["sources"] == [[e, list(seeds)] for e, seeds in study.SOURCES]
    assert s["counted_only"] == study.COUNTED_ONLY
    for family, rows in DATA["per_layout"].items():
        assert [r["seed"] for r in rows] == study.TARGET_SEEDS[:study.TARGETS[family]] == s["target_seeds"][family]
        for r in rows:
            for method in study.LEARNERS:
                assert all(len(r["learning"][method][k]) == study.EXECUTIONS for k in ("c_10", "c_K", "success"))
    refused = {r["family"]: r for r in DATA["refused"]}
    assert list(refused) == list(study.COUNTED_ONLY)
    assert all(r["seed"] == study.TARGET_SEEDS[0] and r["reason"] == study.COUNTED_ONLY[f] for f, r in refused.items())
    locked, blocked = refused["MiniGrid-LockedRoom-v0"], refused["MiniGrid-BlockedUnlockPickup-v0"]
    assert locked["more_than"] and locked["ground_states"] == study.MAX_STATES
    assert not blocked["more_than"] and f"{blocked['ground_states']:,}" in study.BUDGET_RULE


def test_no_seed_from_100_on_and_targets_apart_from_sources():
    sources = {int(name.rsplit(":", 1)[1]) for name in DATA["knowledge"]["sources"]}
    targets = {r["seed"] for rows in DATA["per_layout"].values() for r in rows} | {r["seed"] for r in DATA["refused"]}
    assert max(sources | targets) < 100 and min(sources | targets) >= 0
    assert not sources & targets
    assert DATA["settings"]["target_seed_rule"] in DOC


def family(name: str) -> dict:
    return DATA["families"][f"MiniGrid-{name}-v0"]


def difference(name: str, comparator: str, metric: str) -> list[float]:
    (c,) = [c for c in family(name)["comparisons"] if c["comparator"] == comparator and c["metric"] == metric]
    return c["difference"]


def layouts(name: str) -> list[dict]:
    return DATA["per_layout"][f"MiniGrid-{name}-v0"]


def test_the_reading_quotes_the_data():
    dk8, dk16 = family("DoorKey-8x8"), family("DoorKey-16x16")
    learn8 = dk8["learning"]
    seconds16 = [r["seconds"] for r in layouts("DoorKey-16x16")]
    kc3 = layouts("KeyCorridorS3R3")
    kc3_seconds = [r["seconds"] for r in kc3]
    longest = sorted(kc3, key=lambda r: r["seconds"])[-2:]
    quotes = [
        ("of at most 6x6 cells. Its W/W* is 0.782 [0.693, 0.860] on DoorKey-8x8 and 0.492 [0.388, 0.573]",
         dk8["W/W*"]["generalized"] + dk16["W/W*"]["generalized"]),
        ("probability 0.995 on DoorKey-8x8 and 0.999 on DoorKey-16x16, against 0.032 and 0.005",
         [dk8["success"]["generalized"][0], dk16["success"]["generalized"][0],
          dk8["success"]["uniform (7 MiniGrid actions)"][0], dk16["success"]["uniform (7 MiniGrid actions)"][0]]),
        ("W/W* 0.725 on DoorKey-8x8 and 0.032 on DoorKey-16x16", [dk8["W/W*"]["library"][0], dk16["W/W*"]["library"][0]]),
        ("+0.460 [+0.354, +0.539]", difference("DoorKey-16x16", "library", "W/W*")),
        ("as little as 0.70 of a DoorKey-8x8 layout's states and 0.71 of a DoorKey-16x16 one's",
         [dk8["coverage"]["library"], dk16["coverage"]["library"]]),
        ("c_K 0.398, against 0.206 without transfer (+0.192 [+0.146, +0.242]) and 0.238 with the library",
         [learn8["generalized"]["c_K"][0], learn8["no transfer"]["c_K"][0]]
         + difference("DoorKey-8x8", "no transfer", "c_K") + [learn8["library"]["c_K"][0]]),
        ("where the uniform abstract policy's is close to 0", [max(dk8["W/W*"]["uniform"][0], dk16["W/W*"]["uniform"][0])]),
        ("(the coverage is 0 on every layout)",
         [max(r["coverage"]["generalized"] for n in ("UnlockPickup", "KeyCorridorS3R1", "KeyCorridorS3R2",
                                                      "KeyCorridorS3R3") for r in layouts(n))]),
        ("1,000 episodes", [CONST(DATA["settings"]["episodes"])]),
        ("is 0.119 with the generalized policy and 0.027 without transfer",
         [dk16["learning"]["generalized"]["success"][0], dk16["learning"]["no transfer"]["success"][0]]),
        ("(UnlockPickup +0.122 [+0.101, +0.146])", difference("UnlockPickup", "uniform (7 MiniGrid actions)", "success")),
        ("KeyCorridorS3R1 (−0.084 [−0.090, −0.077]) and KeyCorridorS3R2 (−0.037 [−0.060, −0.012])",
         difference("KeyCorridorS3R1", "no transfer", "c_K") + difference("KeyCorridorS3R2", "no transfer", "c_K")),
        ("(c_K 0.280, against 0.363 with the generalized policy and 0.447 without transfer)",
         [family("KeyCorridorS3R1")["learning"][m]["c_K"][0] for m in ("library", "generalized", "no transfer")]),
        ("(10 episodes per layout, an easier task)", [CONST(DATA["settings"]["navigation_episodes"])]),
        ("(+0.215 [−0.003, +0.495]) with 10 layouts. On 50",
         difference("DoorKey-8x8", "navigation fv2006", "success") + [CONST(dk8["layouts"]), CONST(50)]),
        ("took 49-66 s", [min(seconds16), max(seconds16)]),
        ("took 31-714 s", [min(kc3_seconds), max(kc3_seconds)]),
        ("took 503 s and 672 s", [r["timing"]["W"] for r in longest]),
    ]
    assert problems(READING, quotes) == []
    # what the prose says without a number, checked here
    assert all(r["coverage"]["generalized"] == 1.0 for n in ("DoorKey-8x8", "DoorKey-16x16") for r in layouts(n))
    carry = ("UnlockPickup", "KeyCorridorS3R1", "KeyCorridorS3R2", "KeyCorridorS3R3")
    for n in carry:
        assert all(r["coverage"]["generalized"] == r["coverage"]["library"] == 0.0 for r in layouts(n)), n
        assert all(r["W/W*"]["generalized"] == r["W/W*"]["library"] == r["W/W*"]["uniform"] for r in layouts(n)), n
    assert len(DATA["knowledge"]["library_members"]) == 4  # "whose four members"
    for n in ("UnlockPickup", "KeyCorridorS3R3"):
        assert difference(n, "no transfer", "c_K")[1] < 0 < difference(n, "no transfer", "c_K")[2], n
    assert all(v < 1e-3 for m in ("generalized", "library", "no transfer") for k in ("c_10", "c_K")
               for v in dk16["learning"][m][k])
    assert difference("DoorKey-8x8", "no transfer", "c_10")[1] > 0
    assert all(max(r["seconds"] for r in rows) <= min(r["seconds"] for r in longest)
               for n, rows in DATA["per_layout"].items() if n != "MiniGrid-KeyCorridorS3R3-v0")


def test_the_cost_paragraph_of_domains_md_quotes_the_data(study):
    """docs/domains.md's paragraph on what exact evaluation costs: its numbers are the study's."""
    text = (ROOT / "docs" / "domains.md").read_text(encoding="utf-8")
    paragraph = text[text.index("Building is not the only cost"):text.index("counts BlockedUnlockPickup only.")]
    kc3 = DATA["per_layout"]["MiniGrid-KeyCorridorS3R3-v0"]
    longest = sorted(kc3, key=lambda r: r["seconds"])[-2:]
    quotes = [
        ("(up to 218,369 states)", [max(r["ground_states"] for r in kc3)]),
        ("spent 503 s and 672 s", [r["timing"]["W"] for r in longest]),
        ("at most 66 s", [max(r["seconds"] for r in DATA["per_layout"]["MiniGrid-DoorKey-16x16-v0"])]),
        ("after 21 minutes on BlockedUnlockPickup (305,337-508,129 states at MiniGrid seeds 67, 38 and 95)",
         [CONST(21), CONST(305_337), CONST(508_129)] + [CONST(s) for s in study.TARGET_SEEDS[:3]]),
    ]
    assert problems(paragraph, quotes) == []
    assert "stopped after 21 minutes" in DATA["settings"]["budget_rule"]
    assert "305,337-508,129 states at its first three layouts" in DATA["settings"]["budget_rule"]
