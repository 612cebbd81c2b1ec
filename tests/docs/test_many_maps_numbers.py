"""docs/many-maps.md against the data benchmarks/many_maps.py wrote (docs/many-maps/measurement.json):
its table is the script's table of the data, each family's summary is the data's per-target
values summarised again, the planning times are the ones ``absprob plan`` printed in the logs,
and every number of "What it shows" is the data's (tests/docs/prose.py)."""

from __future__ import annotations

import json
import sys
from pathlib import Path

from absprob.tasks.policies import AbstractPolicy

from .prose import CONST, problems

ROOT = Path(__file__).resolve().parents[2]
DOC = (ROOT / "docs" / "many-maps.md").read_text(encoding="utf-8")
FOLDER = ROOT / "docs" / "many-maps"
DATA = json.loads((FOLDER / "measurement.json").read_text(encoding="utf-8"))
sys.path.insert(0, str(ROOT / "benchmarks"))
import many_maps  # noqa: E402


def test_the_table_is_the_scripts_table_of_the_data():
    assert many_maps.table(DATA["families"], DATA["planning"]) in DOC
    assert f"Run time {DATA['seconds']} s" in DOC


def test_each_familys_summary_is_its_targets_summarised():
    per = DATA["per_target"]
    for family in [*many_maps.FAMILIES, *many_maps.SHIPPED]:
        assert json.loads(json.dumps(many_maps.summary(per[family]))) == DATA["families"][family]
    pooled = [r for f in many_maps.FAMILIES for r in per[f]]
    assert json.loads(json.dumps(many_maps.summary(pooled))) == DATA["families"]["MiniGrid, all four"]
    assert all(r["seed"] < many_maps.MAX_SEED for f in many_maps.FAMILIES for r in per[f])


def test_the_planning_is_the_committed_policies():
    for name, stem in many_maps.POLICIES.items():
        policy = AbstractPolicy.load(FOLDER / f"{stem}.json")
        assert DATA["planning"][name] == {"sources": len(policy.metadata["source_tasks"]),
                                          "seconds": many_maps.planning_seconds(FOLDER / f"{stem}.log")}
    many = AbstractPolicy.load(FOLDER / "fv2006-30-buildings.json").metadata
    assert many["buildings"] == 30 and many["building_seed"] == 2014 and len(many["maps"]) == 31


def test_the_prose_quotes_the_data():
    f, p = DATA["families"], DATA["planning"]
    grid, all4 = "MiniGrid, all four", f["MiniGrid, all four"]
    text = DOC[DOC.index("## What it shows"):]
    quotes = [
        ("Over the 80 MiniGrid layouts the policy of many maps reaches 0.605 of the optimum on average, "
         "fv2006's policy alone 0.559: a paired gain of +0.046 [+0.033, +0.060].",
         [all4["targets"], all4["many maps"][0], all4["fv2006 alone"][0], *f[grid]["difference"]]),
        ("largest on MultiRoom-N6 (+0.085)", [f["MiniGrid-MultiRoom-N6-v0"]["difference"][0]]),
        ("smallest on LockedRoom (+0.014)", [f["MiniGrid-LockedRoom-v0"]["difference"][0]]),
        ("(+0.000 [-0.012, +0.012])", f["fv2006"]["difference"]),
        ("+0.020 [+0.001, +0.039] over its 10 targets", [*f["newdomain"]["difference"], f["newdomain"]["targets"]]),
        ("one draw of 30 buildings", [CONST(30)]),
        ("(W/W* at most 0.743 in any row)",
         [max(max(s["many maps"][0], s["fv2006 alone"][0]) for s in f.values())]),
        ("620 sources took 53.50 s against 1.58 s for 20",
         [p["many maps"]["sources"], p["many maps"]["seconds"], p["fv2006 alone"]["seconds"],
          p["fv2006 alone"]["sources"]]),
    ]
    assert problems(text, quotes) == []
    gains = [f[g]["difference"][0] for g in many_maps.FAMILIES]
    assert "positive on\neach of the four generators" in DOC and min(gains) > 0
    assert max(gains) == f["MiniGrid-MultiRoom-N6-v0"]["difference"][0]
    assert min(gains) == f["MiniGrid-LockedRoom-v0"]["difference"][0]
